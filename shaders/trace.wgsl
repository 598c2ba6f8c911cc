// The bubble tracer: one invocation per pixel. Twin of runtime/src/trace.rs and camera.rs,
// function for function. A bubble is a thin spherical shell: at every film crossing it reflects
// R times the radiance from the mirror direction and passes (1 - R) straight on, unbent.

struct Params {
    origin: vec3<f32>,
    tan_half_fov_y: f32,
    forward: vec3<f32>,
    aspect: f32,
    right: vec3<f32>,
    pixel_angle: f32,
    up: vec3<f32>,
    time: f32,
    width: u32,
    height: u32,
    samples: u32,
    aov: u32,
    bubble_count: u32,
    env_max_level: f32,
    env_scale: f32,
    env_texel_angle: f32,
    env_rotation: vec2<f32>,
    film_method: u32,
    spectral_count: u32,
    lut_size: vec2<u32>,
    lut_axes: vec2<u32>,
    lut_thickness_nm: vec2<f32>,
    lut_cos: vec2<f32>,
}

struct Bubble {
    center: vec3<f32>,
    radius: f32,
    thickness_min_nm: f32,
    thickness_max_nm: f32,
    noise_scale: f32,
    noise_octaves: u32,
    noise_speed: f32,
    drainage: f32,
    seed: f32,
    film_layer: u32,
    film_ior: f32,
    pad0: f32,
    pad1: f32,
    pad2: f32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> bubbles: array<Bubble>;
@group(0) @binding(2) var env_texture: texture_2d<f32>;
@group(0) @binding(3) var env_sampler: sampler;
@group(0) @binding(4) var lut_texture: texture_2d_array<f32>;
@group(0) @binding(5) var<storage, read> spectral_samples: array<SpectralSample>;
@group(0) @binding(6) var output: texture_storage_2d<rgba16float, write>;

const MAX_CROSSINGS: u32 = 32u;

// Twin of `View::ray`.
fn primary_ray(x: u32, y: u32, offset: vec2<f32>) -> vec3<f32> {
    let sx = ((f32(x) + offset.x) / f32(params.width) * 2.0 - 1.0) * params.aspect * params.tan_half_fov_y;
    let sy = (1.0 - (f32(y) + offset.y) / f32(params.height) * 2.0) * params.tan_half_fov_y;
    return normalize(params.forward + params.right * sx + params.up * sy);
}

// Twin of `sample_offset`: the R2 sequence, starting at the pixel centre.
fn sample_offset(s: u32) -> vec2<f32> {
    return fract(vec2<f32>(0.5) + f32(s) * vec2<f32>(0.7548777, 0.5698403));
}

struct Crossing {
    t: f32,
    bubble: u32,
    found: bool,
}

// Twin of `next_crossing`.
fn next_crossing(origin: vec3<f32>, dir: vec3<f32>, t_min: f32) -> Crossing {
    var best = Crossing(0.0, 0u, false);
    for (var i = 0u; i < params.bubble_count; i++) {
        let b = bubbles[i];
        let oc = origin - b.center;
        let half_b = dot(oc, dir);
        let c = dot(oc, oc) - b.radius * b.radius;
        let disc = half_b * half_b - c;
        if disc < 0.0 {
            continue;
        }
        let root = sqrt(disc);
        let t0 = -half_b - root;
        let t1 = -half_b + root;
        let t = select(t1, t0, t0 > t_min);
        if t > t_min && (!best.found || t < best.t) {
            best = Crossing(t, i, true);
        }
    }
    return best;
}

// Twin of `Tracer::env`.
fn env_lookup(dir: vec3<f32>, spread: f32) -> vec3<f32> {
    let level = log2(max(spread, 1e-8) / params.env_texel_angle);
    return env_sample(env_texture, env_sampler, dir, clamp(level, 0.0, params.env_max_level),
        params.env_rotation, params.env_scale);
}

// Twin of `film::CONSTANT_REFLECTANCE`.
const FILM_CONSTANT_REFLECTANCE: f32 = 0.04;

// Twin of `FilmShading::reflectance`, by `params.film_method` (0 LUT, 1 samples, 2 constant).
fn film_reflectance(b: Bubble, d_nm: f32, cos_theta: f32) -> vec3<f32> {
    if params.film_method == 1u {
        return film_spectral(d_nm, cos_theta, b.film_ior);
    } else if params.film_method == 2u {
        return vec3<f32>(FILM_CONSTANT_REFLECTANCE);
    }
    return lut_sample(b.film_layer, d_nm, cos_theta);
}

struct Shaded {
    point: vec3<f32>,
    reflected: vec3<f32>,
    thickness_nm: f32,
    reflectance: vec3<f32>,
    spread_gain: f32,
}

// Twin of `Tracer::shade`.
fn shade_crossing(origin: vec3<f32>, dir: vec3<f32>, hit: Crossing, footprint: f32) -> Shaded {
    let b = bubbles[hit.bubble];
    let point = origin + dir * hit.t;
    let normal = (point - b.center) / b.radius;
    let cos_theta = min(abs(dot(dir, normal)), 1.0);
    let film = NoiseFilm(b.thickness_min_nm, b.thickness_max_nm, b.noise_scale, b.noise_octaves,
        b.noise_speed, b.drainage, b.seed);
    var d_nm = 0.0;
    if params.film_method != 2u {
        d_nm = noise_thickness_nm(normal, film, params.time);
    }
    let reflectance = film_reflectance(b, d_nm, cos_theta);
    let reflected = dir - normal * (2.0 * dot(dir, normal));
    return Shaded(point, reflected, d_nm, reflectance, 2.0 * footprint / b.radius);
}

// Twin of `Tracer::trace_reflected`: crossings along a reflected ray reflect the environment only.
fn trace_reflected(origin: vec3<f32>, dir: vec3<f32>, spread: f32, t_start: f32) -> vec3<f32> {
    var radiance = vec3<f32>(0.0);
    var throughput = vec3<f32>(1.0);
    var t_min = t_start;
    for (var i = 0u; i < MAX_CROSSINGS; i++) {
        let hit = next_crossing(origin, dir, t_min);
        if !hit.found {
            break;
        }
        let s = shade_crossing(origin, dir, hit, spread * hit.t);
        radiance += throughput * s.reflectance * env_lookup(s.reflected, spread + s.spread_gain);
        throughput *= vec3<f32>(1.0) - s.reflectance;
        t_min = hit.t;
    }
    return radiance + throughput * env_lookup(dir, spread);
}

struct Primary {
    radiance: vec3<f32>,
    thickness_nm: f32,
    reflectance: vec3<f32>,
}

// Twin of `Tracer::trace_primary`.
fn trace_primary(dir: vec3<f32>) -> Primary {
    let origin = params.origin;
    let spread = params.pixel_angle;
    var radiance = vec3<f32>(0.0);
    var throughput = vec3<f32>(1.0);
    var first = Primary(vec3<f32>(0.0), 0.0, vec3<f32>(0.0));
    var have_first = false;
    var t_min = 0.0;
    for (var i = 0u; i < MAX_CROSSINGS; i++) {
        let hit = next_crossing(origin, dir, t_min);
        if !hit.found {
            break;
        }
        let s = shade_crossing(origin, dir, hit, spread * hit.t);
        if !have_first {
            first = Primary(vec3<f32>(0.0), s.thickness_nm, s.reflectance);
            have_first = true;
        }
        let self_offset = 1e-4 * bubbles[hit.bubble].radius;
        let incoming = trace_reflected(s.point, s.reflected, spread + s.spread_gain, self_offset);
        radiance += throughput * s.reflectance * incoming;
        throughput *= vec3<f32>(1.0) - s.reflectance;
        t_min = hit.t;
    }
    radiance += throughput * env_lookup(dir, spread);
    return Primary(radiance, first.thickness_nm, first.reflectance);
}

// Largest finite half float: the output texture's ceiling.
const HALF_MAX: f32 = 65504.0;

// Twin of `Tracer::pixel`.
@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= params.width || id.y >= params.height {
        return;
    }
    var sum = vec3<f32>(0.0);
    for (var s = 0u; s < params.samples; s++) {
        let p = trace_primary(primary_ray(id.x, id.y, sample_offset(s)));
        if params.aov == 1u {
            sum += vec3<f32>(p.thickness_nm / 1000.0);
        } else if params.aov == 2u {
            sum += p.reflectance;
        } else {
            sum += p.radiance;
        }
    }
    let value = clamp(sum / f32(params.samples), vec3<f32>(-HALF_MAX), vec3<f32>(HALF_MAX));
    textureStore(output, vec2<u32>(id.xy), vec4<f32>(value, 1.0));
}
