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

// Twin of `Lut::sample`: film `film`'s s light is in layer 2 film, its p light in the next.
fn lut_sample(film: u32, d_nm: f32, cos_theta: f32) -> FilmReflectance {
    let u = lut_axis_u(d_nm, params.lut_axes.x, params.lut_thickness_nm);
    let v = lut_axis_u(cos_theta, params.lut_axes.y, params.lut_cos);
    let tx = lut_texel_and_weight(u, params.lut_size.x);
    let ty = lut_texel_and_weight(v, params.lut_size.y);
    let corner = vec2<u32>(u32(tx.x), u32(ty.x));
    return FilmReflectance(lut_bilinear(corner, 2u * film, tx.y, ty.y), lut_bilinear(corner, 2u * film + 1u, tx.y, ty.y));
}

// The bilinear mean of the four texels from `corner` in `layer`, weights `wx` and `wy`.
fn lut_bilinear(corner: vec2<u32>, layer: u32, wx: f32, wy: f32) -> vec3<f32> {
    let t00 = textureLoad(lut_texture, corner, layer, 0).rgb;
    let t10 = textureLoad(lut_texture, corner + vec2<u32>(1u, 0u), layer, 0).rgb;
    let t01 = textureLoad(lut_texture, corner + vec2<u32>(0u, 1u), layer, 0).rgb;
    let t11 = textureLoad(lut_texture, corner + vec2<u32>(1u, 1u), layer, 0).rgb;
    let bottom = t00 + (t10 - t00) * wx;
    let top = t01 + (t11 - t01) * wx;
    return bottom + (top - bottom) * wy;
}
