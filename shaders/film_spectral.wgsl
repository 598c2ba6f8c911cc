// Film colour from the direct spectral sum, in f32: bake/MODEL.md Eq. 1-11 for a film with the
// same medium on both sides (a bubble: r23 = -r12, so q = r12^2 and B are real), for s and for p
// light. The f64 twin is `Spectrum::film_rgb_polarised_at` in bake/src/spectral.rs; the test `shader_twins::spectral_shader_matches_the_f64_core`
// bounds their difference.

struct SpectralSample {
    lambda_nm: f32,
    bin_nm: f32,
    pad: vec2<f32>,
    rgb_weight: vec4<f32>,
}

const FILM_PI: f32 = 3.14159265358979;
// Largest error accepted from the Taylor form of the bin average (MODEL.md Eq. 8).
const FILM_TAYLOR_TOLERANCE: f32 = 1e-7;

// Eq. 6 for real r12 and r23 = -r12.
struct AiryReal {
    a0: f32,
    b: f32,
    q: f32,
    // 1 - q, from the cosines rather than by subtraction: near grazing incidence q -> 1, and the
    // reflectance of a thin film there hangs on 1 - q (R ~ delta^2 / (1 - q)^2).
    one_minus_q: f32,
    taylor_max_w4: f32,
}

fn film_airy(r12: f32, one_minus_q: f32) -> AiryReal {
    let q = r12 * r12;
    let t = -r12 * one_minus_q;
    let one_minus_q_sq = one_minus_q * (1.0 + q);
    let a0 = q + t * t / one_minus_q_sq;
    let b = t * r12 + q * t * t / one_minus_q_sq;
    let eulerian = 1.0 + q * (11.0 + q * (11.0 + q));
    let error_per_w4 = abs(b) * eulerian / (960.0 * one_minus_q * one_minus_q * one_minus_q * one_minus_q * one_minus_q);
    return AiryReal(a0, b, q, one_minus_q, FILM_TAYLOR_TOLERANCE / max(error_per_w4, 1e-30));
}

// 1 - q e^{i angle} = (1 - q) + 2 q sin^2(angle / 2) - i q sin(angle), free of the cancellation
// of 1 - q cos(angle).
fn film_one_minus_qz(airy: AiryReal, angle: f32) -> vec2<f32> {
    let h = sin(0.5 * angle);
    return vec2<f32>(airy.one_minus_q + 2.0 * airy.q * h * h, -airy.q * sin(angle));
}

fn film_cmul(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x);
}

// Eq. 8: the mean of R over the bin's phase interval [delta - w/2, delta + w/2].
fn film_bin_average(airy: AiryReal, delta: f32, width: f32) -> f32 {
    if airy.b == 0.0 {
        return airy.a0;
    }
    let z = vec2<f32>(cos(delta), sin(delta));
    let qz = airy.q * z;
    let w2 = width * width;
    if w2 * w2 <= airy.taylor_max_w4 {
        let den = film_one_minus_qz(airy, delta);
        let inv = vec2<f32>(den.x, -den.y) / dot(den, den);
        let r = airy.b * film_cmul(z, inv);
        let r_second = film_cmul(film_cmul(r, vec2<f32>(1.0 + qz.x, qz.y)), film_cmul(inv, inv));
        return airy.a0 + 2.0 * (r.x - r_second.x * (w2 / 24.0));
    }
    // With B and q real only the angle term of the logarithms survives.
    let u_a = film_one_minus_qz(airy, delta - 0.5 * width);
    let u_b = film_one_minus_qz(airy, delta + 0.5 * width);
    let ratio = film_cmul(u_b, vec2<f32>(u_a.x, -u_a.y));
    return airy.a0 - 2.0 * (airy.b / airy.q) * atan2(ratio.y, ratio.x) / width;
}

// The cases every method colours alike (Eq. 9), for a film of index eta in air: no film (no
// interface between equal media), and grazing light, which a film reflects whole unless it is
// made of the outer medium. w = 1 where one applies.
fn film_degenerate(d_nm: f32, cos_theta: f32, eta: f32) -> vec4<f32> {
    if d_nm <= 0.0 {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    if cos_theta <= 0.0 {
        return vec4<f32>(vec3<f32>(select(1.0, 0.0, eta == 1.0)), 1.0);
    }
    return vec4<f32>(0.0);
}

// cos^2(theta_2) in the film (Snell), as (eta^2 - sin^2) / eta^2 written so that f32 keeps c1^2
// beside 1 at grazing incidence; negative beyond the critical angle.
fn film_cos2_sq(eta: f32, c1: f32) -> f32 {
    return (eta * eta - 1.0 + c1 * c1) / (eta * eta);
}

// r12 for s (x) and p (y), Eq. 2-3 with real cosines.
fn film_r12(eta: f32, c1: f32, c2: f32) -> vec2<f32> {
    return vec2<f32>((c1 - eta * c2) / (c1 + eta * c2), (eta * c1 - c2) / (eta * c1 + c2));
}

// 1 - r12^2 = (1 - r12)(1 + r12) for s (x) and p (y), each factor from Eq. 2-3 without cancellation.
fn film_one_minus_r12_sq(eta: f32, c1: f32, c2: f32) -> vec2<f32> {
    let sum_s = c1 + eta * c2;
    let sum_p = eta * c1 + c2;
    return vec2<f32>(4.0 * c1 * eta * c2 / (sum_s * sum_s), 4.0 * eta * c1 * c2 / (sum_p * sum_p));
}

fn film_spectral(d_nm: f32, cos_theta: f32, eta: f32) -> FilmReflectance {
    let degenerate = film_degenerate(d_nm, cos_theta, eta);
    if degenerate.w == 1.0 {
        return FilmReflectance(degenerate.rgb, degenerate.rgb);
    }
    let c1 = cos_theta;
    let cos2_sq = film_cos2_sq(eta, c1);
    var rgb = FilmReflectance(vec3<f32>(0.0), vec3<f32>(0.0));
    if cos2_sq >= 0.0 {
        let c2 = sqrt(cos2_sq);
        let r12 = film_r12(eta, c1, c2);
        let one_minus_q = film_one_minus_r12_sq(eta, c1, c2);
        let s = film_airy(r12.x, one_minus_q.x);
        let p = film_airy(r12.y, one_minus_q.y);
        let phase = 4.0 * FILM_PI * eta * c2 * d_nm;
        for (var k = 0u; k < params.spectral_count; k++) {
            let sample = spectral_samples[k];
            let hi = 1.0 / (sample.lambda_nm - 0.5 * sample.bin_nm);
            let lo = 1.0 / (sample.lambda_nm + 0.5 * sample.bin_nm);
            let delta = phase * 0.5 * (hi + lo);
            let width = phase * (hi - lo);
            rgb.s += sample.rgb_weight.xyz * film_bin_average(s, delta, width);
            rgb.p += sample.rgb_weight.xyz * film_bin_average(p, delta, width);
        }
        return rgb;
    }
    // Evanescent film (eta < 1 beyond its critical angle): cos(theta_2) = i kappa, unit-modulus
    // r12 = (a - i b) / (a + i b), and r = r12 (1 - z) / (1 - r12^2 z) with real
    // z = e^{-x}, x = 4 pi eta kappa d / lambda. Near grazing incidence r12^2 -> 1 and for thin
    // films z -> 1, so |r|^2 = (1 - z)^2 / |(1 - r12^2) + (1 - z) r12^2|^2 is formed from 1 - z
    // and 1 - r12^2 = 4 i a b / (a + i b)^2 directly.
    let kappa = sqrt(-cos2_sq);
    let ab = array<vec2<f32>, 2>(vec2<f32>(c1, eta * kappa), vec2<f32>(eta * c1, kappa));
    var r12_sq = array<vec2<f32>, 2>();
    var one_minus_r12_sq = array<vec2<f32>, 2>();
    for (var pol = 0u; pol < 2u; pol++) {
        let w = ab[pol];
        let r12 = film_cdiv(vec2<f32>(w.x, -w.y), w);
        r12_sq[pol] = film_cmul(r12, r12);
        one_minus_r12_sq[pol] = film_cdiv(vec2<f32>(0.0, 4.0 * w.x * w.y), film_cmul(w, w));
    }
    for (var k = 0u; k < params.spectral_count; k++) {
        let sample = spectral_samples[k];
        let x = 4.0 * FILM_PI * eta * kappa * d_nm / sample.lambda_nm;
        // 1 - e^{-x}, by its series where the subtraction would cancel.
        let one_minus_z = select(1.0 - exp(-x), x * (1.0 - x * (0.5 - x / 6.0)), x < 1e-2);
        var r = vec2<f32>(0.0);
        for (var pol = 0u; pol < 2u; pol++) {
            let den = one_minus_r12_sq[pol] + one_minus_z * r12_sq[pol];
            r[pol] = one_minus_z * one_minus_z / dot(den, den);
        }
        rgb.s += sample.rgb_weight.xyz * r.x;
        rgb.p += sample.rgb_weight.xyz * r.y;
    }
    return rgb;
}

fn film_cdiv(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    return film_cmul(a, vec2<f32>(b.x, -b.y)) / dot(b, b);
}
