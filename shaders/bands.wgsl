// The spectral bands that correct the RGB products of film colours along a ray (runtime/MODEL.md
// §11, Eq. M7-M9). Twin of `polarisation::Bands` and `bands::BandTables::sample`.

// Twin of `Transport::bands`: whether the bands are carried (with the LUT only).
override SPECTRAL_BANDS: bool = true;

// A film's means over the four bands of `bands::SPECTRAL_BANDS`, for s and for p light.
struct BandMeans {
    s: vec4<f32>,
    p: vec4<f32>,
}

// Twin of `polarisation::Bands`: the product of the band means of the films crossed and the
// product of their band colours, for s and for p.
struct Bands {
    means: BandMeans,
    colour_s: vec3<f32>,
    colour_p: vec3<f32>,
}

// No film crossed: every band passes whole (`Weight::bands` None on the CPU, which multiplies
// nothing until the first band factor).
fn bands_none() -> Bands {
    return Bands(BandMeans(vec4<f32>(1.0), vec4<f32>(1.0)), vec3<f32>(1.0), vec3<f32>(1.0));
}

// Twin of `band_colour` (Eq. M8): sum_b m_b B_b.
fn band_colour(b: vec4<f32>) -> vec3<f32> {
    return params.band_colours * b;
}

// Twin of `Bands::reflected_and_passed`, its reflected half; `bands_passed` the other, whose
// colour is white less the reflected one's (the band colours sum to white).
fn bands_reflected(r: BandMeans) -> Bands {
    return Bands(r, band_colour(r.s), band_colour(r.p));
}

fn bands_passed(reflected: Bands) -> Bands {
    let one = vec3<f32>(1.0);
    return Bands(BandMeans(vec4<f32>(1.0) - reflected.means.s, vec4<f32>(1.0) - reflected.means.p),
        one - reflected.colour_s, one - reflected.colour_p);
}

// Twin of `Bands::times`.
fn bands_times(a: Bands, b: Bands) -> Bands {
    return Bands(BandMeans(a.means.s * b.means.s, a.means.p * b.means.p), a.colour_s * b.colour_s,
        a.colour_p * b.colour_p);
}

// Twin of `Bands::turned`: s and p mixed by cos 2 phi.
fn bands_turned(b: Bands, cos_2phi: f32) -> Bands {
    let i = 0.5 * (b.means.s + b.means.p);
    let q = 0.5 * (b.means.s - b.means.p) * cos_2phi;
    let i_c = 0.5 * (b.colour_s + b.colour_p);
    let q_c = 0.5 * (b.colour_s - b.colour_p) * cos_2phi;
    return Bands(BandMeans(i + q, i - q), i_c + q_c, i_c - q_c);
}

// Twin of `Bands::correction` (Eq. M9), for s light; `bands_correction_p` for p, and
// `bands_correction_mean` for their mean, what unpolarised light sees.
fn bands_correction_s(b: Bands) -> vec3<f32> {
    return band_colour(b.means.s) - b.colour_s;
}

fn bands_correction_p(b: Bands) -> vec3<f32> {
    return band_colour(b.means.p) - b.colour_p;
}

fn bands_correction_mean(b: Bands) -> vec3<f32> {
    return 0.5 * (band_colour(b.means.s + b.means.p) - (b.colour_s + b.colour_p));
}

// A film's band means at one texel: one Rgba32Uint texel a film, two halves a word
// (s0 s1 | s2 s3 | p0 p1 | p2 p3), as `gpu::band_words` packs them.
fn band_texel(texel: vec2<u32>, film: u32) -> BandMeans {
    let w = textureLoad(lut_band_texture, texel, film, 0);
    let s = vec4<f32>(unpack2x16float(w.x), unpack2x16float(w.y));
    let p = vec4<f32>(unpack2x16float(w.z), unpack2x16float(w.w));
    return BandMeans(s, p);
}

// Twin of `BandTables::sample`: the nearest texel of the band tables' own grid, whose thickness
// axis ends sooner than the LUT's (`bands::BAND_THICKNESS_NM`).
fn band_sample(film: u32, d_nm: f32, cos_theta: f32) -> BandMeans {
    let c = lut_corner(params.lut_band_size, params.band_thickness_nm, d_nm, cos_theta);
    return band_texel(c.texel + select(vec2<u32>(0u), vec2<u32>(1u), c.weight > vec2<f32>(0.5)), film);
}
