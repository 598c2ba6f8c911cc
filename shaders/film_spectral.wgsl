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
// Largest error accepted from a Taylor form of the hat mean (MODEL.md Eq. 8).
const FILM_TAYLOR_TOLERANCE: f32 = 1e-7;
// Below this |q|, and over hats narrower in phase than FILM_SERIES_MAX_WIDTH (twin of
// `airy::SERIES_MAX_WIDTH`), the closed form sums the hat's harmonics (|q|^k under f32's
// resolution within FILM_HARMONICS terms); elsewhere, the dilogarithm's second differences, which
// cancel only over narrow hats.
const FILM_SERIES_MAX_Q: f32 = 0.5;
const FILM_SERIES_MAX_WIDTH: f32 = 1.0;
const FILM_HARMONICS: u32 = 26u;

// Eq. 6 for real r12 and r23 = -r12.
struct AiryReal {
    a0: f32,
    b: f32,
    q: f32,
    // 1 - q, from the cosines rather than by subtraction: near grazing incidence q -> 1, and the
    // reflectance of a thin film there hangs on 1 - q (R ~ delta^2 / (1 - q)^2).
    one_minus_q: f32,
    // The Taylor forms' remainder factors for R (orders 1, 3, 5), over the tolerance: 2 |B| P_2 / 2,
    // 2 |B| P_4 / 24 and 2 |B| P_6 / 720.
    bounds: vec3<f32>,
}

fn film_airy(r12: f32, one_minus_q: f32) -> AiryReal {
    let q = r12 * r12;
    let t = -r12 * one_minus_q;
    let one_minus_q_sq = one_minus_q * (1.0 + q);
    let a0 = q + t * t / one_minus_q_sq;
    let b = t * r12 + q * t * t / one_minus_q_sq;
    let p_2 = 1.0 + q;
    let p_4 = 1.0 + q * (11.0 + q * (11.0 + q));
    let p_6 = 1.0 + q * (57.0 + q * (302.0 + q * (302.0 + q * (57.0 + q))));
    let per = 2.0 * abs(b) / FILM_TAYLOR_TOLERANCE;
    return AiryReal(a0, b, q, one_minus_q, per * vec3<f32>(p_2 / 2.0, p_4 / 24.0, p_6 / 720.0));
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

// i a
fn film_ci(a: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(-a.y, a.x);
}

// psi(x) = (1 + i x - e^{i x}) / x^2, by its series where the closed form cancels (Eq. 19).
fn film_psi(x: f32) -> vec2<f32> {
    if abs(x) < 0.5 {
        let x2 = x * x;
        return vec2<f32>(0.5 - x2 / 24.0 * (1.0 - x2 / 30.0 * (1.0 - x2 / 56.0)),
                         x / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0 * (1.0 - x2 / 72.0))));
    }
    return vec2<f32>(1.0 - cos(x), x - sin(x)) / (x * x);
}

// The unit-area hat of reaches a below and b above, transformed at unit frequency:
// (2 / (a + b)) (a psi(-a) + b psi(b)).
fn film_hat_transform(a: f32, b: f32) -> vec2<f32> {
    return (a * film_psi(-a) + b * film_psi(b)) * (2.0 / (a + b));
}

// Li2(u) summed from its Bernoulli series in u = -ln(1 - w): sum_n B_n u^(n+1) / (n+1)!.
fn film_li2_series(u: vec2<f32>) -> vec2<f32> {
    let u2 = film_cmul(u, u);
    var odd = vec2<f32>(1.0 / 1.12097e12, 0.0);
    odd = film_cmul(odd, u2) + vec2<f32>(-1.0 / 2.46024e10, 0.0);
    odd = film_cmul(odd, u2) + vec2<f32>(1.0 / 526901760.0, 0.0);
    odd = film_cmul(odd, u2) + vec2<f32>(-1.0 / 10886400.0, 0.0);
    odd = film_cmul(odd, u2) + vec2<f32>(1.0 / 211680.0, 0.0);
    odd = film_cmul(odd, u2) + vec2<f32>(-1.0 / 3600.0, 0.0);
    odd = film_cmul(odd, u2) + vec2<f32>(1.0 / 36.0, 0.0);
    odd = film_cmul(odd, u2) + vec2<f32>(1.0, 0.0);
    return film_cmul(odd, u) - 0.25 * u2;
}

// Re Li2(q e^{i angle}) for 0 < q < 1: the series directly where Re w <= 1/2, through
// Li2(w) = pi^2 / 6 - ln(w) ln(1 - w) - Li2(1 - w) elsewhere, with 1 - w formed without
// cancellation and ln(w) = (ln q, angle).
fn film_li2_re(airy: AiryReal, angle: f32) -> f32 {
    let wrapped = angle - 2.0 * FILM_PI * round(angle / (2.0 * FILM_PI));
    let one_minus_w = film_one_minus_qz(airy, wrapped);
    let ln_one_minus_w = vec2<f32>(0.5 * log(dot(one_minus_w, one_minus_w)), atan2(one_minus_w.y, one_minus_w.x));
    if airy.q * cos(wrapped) <= 0.5 {
        return film_li2_series(-ln_one_minus_w).x;
    }
    let ln_w = vec2<f32>(log(airy.q), wrapped);
    return FILM_PI * FILM_PI / 6.0 - film_cmul(ln_w, ln_one_minus_w).x - film_li2_series(-ln_w).x;
}

// Eq. 8: the mean of R over the sample's hat, which reaches `below` and `above` in phase from the
// node at `delta`. Taylor forms of order 3 and 5 where their bounds allow (m bounds |1 - q z|
// from below across the hat), the closed form elsewhere. The f64 twin is `AirySeries::bin_average`.
fn film_bin_average(airy: AiryReal, delta: f32, below: f32, above: f32) -> f32 {
    if airy.b == 0.0 {
        return airy.a0;
    }
    let a = below;
    let b = above;
    let a2 = a * a;
    let b2 = b * b;
    let mu_4 = (a2 * a2 - a2 * a * b + a2 * b2 - a * b2 * b + b2 * b2) / 15.0;
    let e_6 = (b2 * b2 * b2 + a * (-b2 * b2 * b + a * (b2 * b2 + a * (-b2 * b + a * (b2 + a * (-b + a)))))) / 28.0;
    let den = film_one_minus_qz(airy, delta);
    let m = length(den) - airy.q * max(a, b);
    let m2 = m * m;
    let third = m > 0.0 && airy.bounds.y * mu_4 <= m2 * m2 * m;
    if third || (m > 0.0 && airy.bounds.z * e_6 <= m2 * m2 * m2 * m) {
        let z = vec2<f32>(cos(delta), sin(delta));
        let zeta = airy.q * z;
        let d = vec2<f32>(den.x, -den.y) / dot(den, den);
        let y = film_cmul(z, d);
        // g^(k) = i^k y d^k P_k(zeta).
        let yd = film_cmul(y, d);
        let ydd = film_cmul(yd, d);
        let yddd = film_cmul(ydd, d);
        let zeta2 = film_cmul(zeta, zeta);
        let g_1 = film_ci(yd);
        let g_2 = -film_cmul(ydd, vec2<f32>(1.0 + zeta.x, zeta.y));
        let g_3 = -film_ci(film_cmul(yddd, vec2<f32>(1.0, 0.0) + 4.0 * zeta + zeta2));
        let mu_1 = (b - a) / 3.0;
        let mu_2 = (a2 - a * b + b2) / 6.0;
        let mu_3 = (b - a) * (a2 + b2) / 10.0;
        var mean = y + mu_1 * g_1 + (mu_2 / 2.0) * g_2 + (mu_3 / 6.0) * g_3;
        if !third {
            let yd4 = film_cmul(yddd, d);
            let p_4 = vec2<f32>(1.0, 0.0) + film_cmul(zeta, vec2<f32>(11.0, 0.0) + film_cmul(zeta, vec2<f32>(11.0, 0.0) + zeta));
            let p_5 = vec2<f32>(1.0, 0.0) + film_cmul(zeta, vec2<f32>(26.0, 0.0) + film_cmul(zeta, vec2<f32>(66.0, 0.0) + film_cmul(zeta, vec2<f32>(26.0, 0.0) + zeta)));
            let mu_5 = (b - a) * (a2 * a2 + a2 * b2 + b2 * b2) / 21.0;
            mean += (mu_4 / 24.0) * film_cmul(yd4, p_4) + (mu_5 / 120.0) * film_ci(film_cmul(film_cmul(yd4, d), p_5));
        }
        return airy.a0 + 2.0 * airy.b * mean.x;
    }
    if airy.q < FILM_SERIES_MAX_Q && a + b < FILM_SERIES_MAX_WIDTH {
        // sum_k q^(k-1) Re[z^k phi(k)], phi the hat's transform at frequency k.
        var sum = 0.0;
        var weight = 1.0;
        for (var k = 1u; k <= FILM_HARMONICS; k++) {
            let kf = f32(k);
            let z_k = vec2<f32>(cos(kf * delta), sin(kf * delta));
            sum += weight * film_cmul(z_k, film_hat_transform(kf * a, kf * b)).x;
            weight *= airy.q;
        }
        return airy.a0 + 2.0 * airy.b * sum;
    }
    // (2 / (A + B)) [(H(delta + B) - H(delta)) / B - (H(delta) - H(delta - A)) / A],
    // Re H = -Re Li2(q z) / q.
    let h_a = film_li2_re(airy, delta - a);
    let h_c = film_li2_re(airy, delta);
    let h_b = film_li2_re(airy, delta + b);
    let mean = -((h_b - h_c) / b - (h_c - h_a) / a) * (2.0 / (a + b)) / airy.q;
    return airy.a0 + 2.0 * airy.b * mean;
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
            // The hat reaches the neighbours' nodes, step = bin_nm away (Hat::new).
            let lambda = sample.lambda_nm;
            let below = phase * sample.bin_nm / (lambda * (lambda + sample.bin_nm));
            let above = phase * sample.bin_nm / (lambda * (lambda - sample.bin_nm));
            let delta = phase / lambda;
            rgb.s += sample.rgb_weight.xyz * film_bin_average(s, delta, below, above);
            rgb.p += sample.rgb_weight.xyz * film_bin_average(p, delta, below, above);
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
