// Environment probe lookups. Each function is the twin of one in runtime/src/env/sample.rs, so
// the GPU and the CPU reference path read the same radiance: change them together (the renderer
// tests `render::gpu_and_cpu_agree_from_the_lut` and `env` unit tests hold them).
// Functions only (no bindings, no entry points): this file is concatenated with the others.

const ENV_PI: f32 = 3.14159265358979;

// Twin of `env::dir_to_uv`: lat-long with -Z in the centre column and +Y (v = 0) at the top row.
fn env_dir_to_uv(dir: vec3<f32>) -> vec2<f32> {
    let u = 0.5 + atan2(dir.x, -dir.z) / (2.0 * ENV_PI);
    let v = acos(clamp(dir.y, -1.0, 1.0)) / ENV_PI;
    return vec2<f32>(u, v);
}

// Twin of `EnvMap::rotate`; takes `EnvMap::rotation_cos_sin` rather than an angle so both sides
// rotate with identical numbers.
fn env_rotate(dir: vec3<f32>, cos_sin: vec2<f32>) -> vec3<f32> {
    return vec3<f32>(
        cos_sin.x * dir.x + cos_sin.y * dir.z,
        dir.y,
        -cos_sin.y * dir.x + cos_sin.x * dir.z,
    );
}

// Twin of `EnvMap::sample`. The sampler must filter linearly (mag, min and mipmap), repeat in U
// and clamp to edge in V; `scale` is `EnvMap::scale`, which undoes the half-float headroom and
// applies the intensity.
fn env_sample(
    probe: texture_2d<f32>,
    probe_sampler: sampler,
    dir: vec3<f32>,
    level: f32,
    cos_sin: vec2<f32>,
    scale: f32,
) -> vec3<f32> {
    let uv = env_dir_to_uv(env_rotate(dir, cos_sin));
    return textureSampleLevel(probe, probe_sampler, uv, level).rgb * scale;
}
