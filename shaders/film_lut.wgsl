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

// Films whose optical thickness n2 d is under this take the thin-film limit (bake/MODEL.md Eq. 25),
// which the table, bilinear in sqrt(d) and sqrt(cos), cannot follow into the corner d, cos -> 0.
// Twin of `THIN_FILM_OPTICAL_NM`.
const LUT_THIN_FILM_OPTICAL_NM: f32 = 4.0;

// sigma_s, sigma_p of Eq. 25 as ratios (a_s / b, a_p / b) for a film of index `eta_film` in air;
// twin of `thin_film_terms`.
fn lut_thin_film_terms(eta_film: f32, d_nm: f32, cos_theta: f32) -> vec3<f32> {
    let n2 = eta_film * eta_film;
    let a_s = FILM_PI * max(d_nm, 0.0) * (n2 - 1.0);
    let a_p = a_s * abs((1.0 + n2) * cos_theta * cos_theta - 1.0) / n2;
    return vec3<f32>(a_s, a_p, cos_theta);
}

// sigma^2 / (lambda^2 + sigma^2) with sigma = a / b and lb = lambda b; no film (a = 0) reflects
// nothing, even at grazing incidence (b = 0). Twin of `thin_film_share`.
fn lut_thin_film_share(a: f32, lb: f32) -> f32 {
    if a == 0.0 {
        return 0.0;
    }
    return a * a / (lb * lb + a * a);
}

// The thin-film limit summed at its nodes (Eq. 26), which the renderer puts in `spectral_samples`
// for the LUT method; twin of `ThinFilm::reflectance`.
fn lut_thin_film(eta_film: f32, d_nm: f32, cos_theta: f32) -> FilmReflectance {
    let t = lut_thin_film_terms(eta_film, d_nm, cos_theta);
    var r = FilmReflectance(vec3<f32>(0.0), vec3<f32>(0.0));
    for (var k = 0u; k < params.spectral_count; k++) {
        let node = spectral_samples[k];
        let lb = node.lambda_nm * t.z;
        r.s += node.rgb_weight.xyz * lut_thin_film_share(t.x, lb);
        r.p += node.rgb_weight.xyz * lut_thin_film_share(t.y, lb);
    }
    return r;
}

// Whether some film of the run can be thin enough for the thin-film limit (`Prepared::thin_films`):
// the scenes whose films are all thicker do without it: compiled in and never taken, the branch
// made the built-in scene's frame 7-11% slower on llvmpipe (a build without this constant, timed
// in turns with the build before the limit: medians over 13 rounds).
override LUT_THIN_FILM: bool = true;

// Twin of `Lut::sample`: a bubble's film (air on both sides) denser than air and optically thinner
// than LUT_THIN_FILM_OPTICAL_NM takes the thin-film limit (`ThinFilm::covers`).
fn lut_sample(film: u32, eta_film: f32, d_nm: f32, cos_theta: f32) -> FilmReflectance {
    if LUT_THIN_FILM && eta_film > 1.0 && eta_film * d_nm < LUT_THIN_FILM_OPTICAL_NM {
        return lut_thin_film(eta_film, d_nm, cos_theta);
    }
    let c = lut_corner(params.lut_size, params.lut_thickness_nm, d_nm, cos_theta);
    let bottom = lut_lerp(lut_texel(c.texel, film), lut_texel(c.texel + vec2<u32>(1u, 0u), film), c.weight.x);
    let top = lut_lerp(lut_texel(c.texel + vec2<u32>(0u, 1u), film), lut_texel(c.texel + 1u, film), c.weight.x);
    return lut_lerp(bottom, top, c.weight.y);
}

// The lower corner of the four texels around (d, cos theta) in a table of `size` samples on the
// LUT's axes, over `thickness_nm` and the LUT's angles, and the bilinear weights: what
// `lut_sample` and `band_sample` read.
struct LutCorner {
    texel: vec2<u32>,
    weight: vec2<f32>,
}

// Twin of `lut::corner`.
fn lut_corner(size: vec2<u32>, thickness_nm: vec2<f32>, d_nm: f32, cos_theta: f32) -> LutCorner {
    let u = lut_axis_u(d_nm, params.lut_axes.x, thickness_nm);
    let v = lut_axis_u(cos_theta, params.lut_axes.y, params.lut_cos);
    let tx = lut_texel_and_weight(u, size.x);
    let ty = lut_texel_and_weight(v, size.y);
    return LutCorner(vec2<u32>(u32(tx.x), u32(ty.x)), vec2<f32>(tx.y, ty.y));
}
