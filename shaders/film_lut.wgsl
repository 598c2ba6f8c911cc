// Film colour from the baked LUT. Twin of `Lut::sample` in bake/src/lut.rs: an explicit bilinear
// filter of four texel loads in f32, so the CPU can return exactly what this returns (a filtering
// sampler's sub-texel precision is left to the hardware). See bake/MODEL.md, "The lookup table".
// The test `shader_twins::the_film_only_pass_evaluates_the_film_methods` holds the two to 1e-6.

// `Axis::code`: how samples are spaced along a LUT axis.
const LUT_AXIS_LINEAR: u32 = 0u;
const LUT_AXIS_SQRT: u32 = 1u;

// u in [0, 1] of x on an axis mapping; twin of `Axis::u_f32`.
fn lut_axis_u(x: f32, axis: u32, range: vec2<f32>) -> f32 {
    var v = vec3<f32>(x, range.x, range.y);
    if axis == LUT_AXIS_SQRT {
        v = sqrt(max(v, vec3<f32>(0.0)));
    }
    return clamp((v.x - v.y) / (v.z - v.y), 0.0, 1.0);
}

// Lower texel and weight of u over n end-point samples; twin of `texel_and_weight`.
fn lut_texel_and_weight(u: f32, n: u32) -> vec2<f32> {
    let x = u * f32(n - 1u);
    let i = min(floor(x), f32(n - 2u));
    return vec2<f32>(i, x - i);
}

// Whether the LUT's texels are halves (one Rgba32Uint texel a film: s.r s.g | s.b p.r | p.g p.b)
// or f32 bit patterns (two texels, in layers 2 film and 2 film + 1); `gpu::lut_words` packs them.
override LUT_HALF: bool = true;

// A film's s and p colour at one texel.
fn lut_texel(texel: vec2<u32>, film: u32) -> FilmReflectance {
    if LUT_HALF {
        let w = textureLoad(lut_texture, texel, film, 0);
        let a = unpack2x16float(w.x);
        let b = unpack2x16float(w.y);
        let c = unpack2x16float(w.z);
        return FilmReflectance(vec3<f32>(a, b.x), vec3<f32>(b.y, c));
    }
    let w0 = bitcast<vec4<f32>>(textureLoad(lut_texture, texel, 2u * film, 0));
    let w1 = bitcast<vec4<f32>>(textureLoad(lut_texture, texel, 2u * film + 1u, 0));
    return FilmReflectance(w0.xyz, vec3<f32>(w0.w, w1.xy));
}

fn lut_lerp(a: FilmReflectance, b: FilmReflectance, t: f32) -> FilmReflectance {
    return FilmReflectance(a.s + (b.s - a.s) * t, a.p + (b.p - a.p) * t);
}

// Twin of `Lut::sample`.
fn lut_sample(film: u32, d_nm: f32, cos_theta: f32) -> FilmReflectance {
    let u = lut_axis_u(d_nm, params.lut_axes.x, params.lut_thickness_nm);
    let v = lut_axis_u(cos_theta, params.lut_axes.y, params.lut_cos);
    let tx = lut_texel_and_weight(u, params.lut_size.x);
    let ty = lut_texel_and_weight(v, params.lut_size.y);
    let x0 = u32(tx.x);
    let y0 = u32(ty.x);
    let bottom = lut_lerp(lut_texel(vec2<u32>(x0, y0), film), lut_texel(vec2<u32>(x0 + 1u, y0), film), tx.y);
    let top = lut_lerp(lut_texel(vec2<u32>(x0, y0 + 1u), film), lut_texel(vec2<u32>(x0 + 1u, y0 + 1u), film), tx.y);
    return lut_lerp(bottom, top, ty.y);
}
