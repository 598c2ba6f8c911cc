//! Reflectance of a single thin film: the multiple-beam (Airy) sum, per polarisation
//! (MODEL.md, Eq. 4-9).

use crate::fresnel::{cos_theta_in, fresnel_r};
use num_complex::Complex64;
use std::f64::consts::PI;

/// Outer medium | film of thickness d | inner medium, with real (lossless) refractive indices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilmStack {
    pub eta_outer: f64,
    pub eta_film: f64,
    pub eta_inner: f64,
}

impl FilmStack {
    /// A soap film in air: water's index, air on both sides.
    pub const SOAP_BUBBLE: FilmStack = FilmStack { eta_outer: 1.0, eta_film: 1.33, eta_inner: 1.0 };
    /// Oil on water, seen from the air.
    pub const OIL_ON_WATER: FilmStack = FilmStack { eta_outer: 1.0, eta_film: 1.5, eta_inner: 1.33 };

    /// Everything about the film that does not depend on thickness or wavelength (the indices are
    /// non-dispersive), so that a caller summing many wavelengths or thicknesses computes it once.
    pub fn at(&self, cos_theta_1: f64) -> FilmAtAngle {
        let FilmStack { eta_outer: eta_1, eta_film: eta_2, eta_inner: eta_3 } = *self;
        let cos_1 = Complex64::new(cos_theta_1, 0.0);
        let cos_2 = cos_theta_in(eta_1, cos_theta_1, eta_2);
        let cos_3 = cos_theta_in(eta_1, cos_theta_1, eta_3);
        let (r13_s, r13_p) = fresnel_r(eta_1, cos_1, eta_3, cos_3);
        let bare = Polarised { s: r13_s.norm_sqr(), p: r13_p.norm_sqr() };
        // At grazing incidence any film reflects everything, unless the film is the outer medium
        // itself (no interface to reflect at, only the bare n1|n3 one).
        let regime = if cos_theta_1 <= 0.0 && eta_2 != eta_1 {
            Regime::Grazing
        } else if cos_theta_1 <= 0.0 {
            Regime::Bare
        } else {
            let (r12_s, r12_p) = fresnel_r(eta_1, cos_1, eta_2, cos_2);
            let (r23_s, r23_p) = fresnel_r(eta_2, cos_2, eta_3, cos_3);
            if cos_2.im == 0.0 {
                Regime::Propagating {
                    phase_per_nm: 4.0 * PI * eta_2 * cos_2.re,
                    s: AirySeries::new(r12_s.re, r23_s),
                    p: AirySeries::new(r12_p.re, r23_p),
                }
            } else {
                Regime::Evanescent {
                    decay_per_nm: 4.0 * PI * eta_2 * cos_2.im,
                    r12: [r12_s, r12_p],
                    r23: [r23_s, r23_p],
                }
            }
        };
        FilmAtAngle { bare, regime }
    }
}

/// A quantity for s and p polarisation (a reflectance, or its colour); unpolarised light gets
/// their mean.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Polarised<T = f64> {
    pub s: T,
    pub p: T,
}

impl<T: Copy + std::ops::Add<Output = T> + std::ops::Mul<f64, Output = T>> Polarised<T> {
    pub fn unpolarised(self) -> T {
        (self.s + self.p) * 0.5
    }
}

impl<T> Polarised<T> {
    pub fn map<U>(self, f: impl Fn(T) -> U) -> Polarised<U> {
        Polarised { s: f(self.s), p: f(self.p) }
    }
}

/// A film stack at one angle of incidence.
#[derive(Clone, Copy, Debug)]
pub struct FilmAtAngle {
    bare: Polarised,
    regime: Regime,
}

#[derive(Clone, Copy, Debug)]
enum Regime {
    /// cos(theta_1) = 0: any film reflects everything (Eq. 9).
    Grazing,
    /// cos(theta_1) = 0 with a film of the outer medium's index: only the n1|n3 interface is left.
    Bare,
    /// Real angle inside the film: the phase is real and the Airy sum is a Fourier series in it.
    Propagating { phase_per_nm: f64, s: AirySeries, p: AirySeries },
    /// Total internal reflection at the outer face: the film is crossed by an evanescent wave
    /// (frustrated total internal reflection), e^{i delta} is real and decays with thickness.
    Evanescent { decay_per_nm: f64, r12: [Complex64; 2], r23: [Complex64; 2] },
}

impl FilmAtAngle {
    /// Reflectance of a film of thickness `d_nm` at wavelength `lambda_nm`, averaged over a
    /// spectral bin of width `bin_nm` around it (0 for monochromatic light; Eq. 8).
    pub fn reflectance(&self, d_nm: f64, lambda_nm: f64, bin_nm: f64) -> Polarised {
        let r = self.reflectance_unclamped(d_nm, lambda_nm, bin_nm);
        // A lossless film reflects at most everything: total reflection can round to 1 + 2e-16.
        Polarised { s: r.s.clamp(0.0, 1.0), p: r.p.clamp(0.0, 1.0) }
    }

    fn reflectance_unclamped(&self, d_nm: f64, lambda_nm: f64, bin_nm: f64) -> Polarised {
        if d_nm <= 0.0 {
            return self.bare;
        }
        match self.regime {
            Regime::Grazing => Polarised { s: 1.0, p: 1.0 },
            Regime::Bare => self.bare,
            Regime::Propagating { phase_per_nm, s, p } => {
                let bin = PhaseBin::new(phase_per_nm * d_nm, lambda_nm, bin_nm);
                Polarised { s: s.bin_average(&bin), p: p.bin_average(&bin) }
            }
            Regime::Evanescent { decay_per_nm, r12, r23 } => {
                let z = (-decay_per_nm * d_nm / lambda_nm).exp();
                let r = |i: usize| ((r12[i] + r23[i] * z) / (1.0 + r12[i] * r23[i] * z)).norm_sqr();
                Polarised { s: r(0), p: r(1) }
            }
        }
    }

    /// The propagating regime's pieces, for callers that step the phasor along a thickness grid
    /// themselves (the bake); `None` at grazing incidence or for an evanescent film.
    pub fn propagating(&self) -> Option<(f64, AirySeries, AirySeries)> {
        match self.regime {
            Regime::Propagating { phase_per_nm, s, p } => Some((phase_per_nm, s, p)),
            _ => None,
        }
    }
}

/// The phase interval that a spectral bin sweeps: delta = phase_nm / lambda for lambda across
/// [lambda - bin/2, lambda + bin/2] (Eq. 8).
#[derive(Clone, Copy, Debug)]
pub struct PhaseBin {
    /// Centre of the interval, and e^{i delta_centre}.
    pub delta: f64,
    pub z: Complex64,
    /// Width W of the interval in radians.
    pub width: f64,
}

impl PhaseBin {
    /// `phase_nm` = 4 pi eta_2 cos(theta_2) d.
    pub fn new(phase_nm: f64, lambda_nm: f64, bin_nm: f64) -> Self {
        let (c, w) = PhaseBin::factors(lambda_nm, bin_nm);
        let (delta, width) = (phase_nm * c, phase_nm * w);
        PhaseBin { delta, z: Complex64::from_polar(1.0, delta), width }
    }

    /// (centre, width) of the interval per unit of `phase_nm`.
    pub fn factors(lambda_nm: f64, bin_nm: f64) -> (f64, f64) {
        let (hi, lo) = (1.0 / (lambda_nm - 0.5 * bin_nm), 1.0 / (lambda_nm + 0.5 * bin_nm));
        (0.5 * (hi + lo), hi - lo)
    }
}

/// R(delta) = A0 + 2 Re[B z / (1 - q z)] with z = e^{i delta} (Eq. 6, 7): the Airy reflectance
/// |(r12 + r23 z) / (1 + r12 r23 z)|^2 written as its Fourier series in delta and summed in closed
/// form, for r12 real (a propagating film). Its antiderivative in delta is closed too, which gives
/// the exact average over a spectral bin (Eq. 8).
#[derive(Clone, Copy, Debug)]
pub struct AirySeries {
    a0: f64,
    b: Complex64,
    q: Complex64,
    q_abs: f64,
    /// |B| (1 + |q|) / 12, |B| P_4(|q|) / 960 and |B| P_6(|q|) / 161280, over TAYLOR_TOLERANCE:
    /// the error bounds of the point value, the Taylor form and the fourth-order form in
    /// `bin_average`, but for their W and distance factors.
    point_bound: f64,
    taylor_bound: f64,
    fourth_bound: f64,
    /// i B / q, the factor of the logarithms in the closed-form bin average.
    i_b_over_q: Complex64,
}

impl AirySeries {
    fn new(r12: f64, r23: Complex64) -> Self {
        let one_minus_r12_sq = (1.0 - r12) * (1.0 + r12);
        let t = r23 * one_minus_r12_sq;
        let q = -r23 * r12;
        let q_abs = q.norm();
        let one_minus_q_sq = (1.0 - q_abs) * (1.0 + q_abs);
        let t_sq = t.norm_sqr();
        let a0 = r12 * r12 + t_sq / one_minus_q_sq;
        let b = t * r12 + q * (t_sq / one_minus_q_sq);
        // The Eulerian polynomials P_4 and P_6 of the fourth and sixth derivatives' bounds.
        let eulerian = 1.0 + q_abs * (11.0 + q_abs * (11.0 + q_abs));
        let eulerian_6 = 1.0 + q_abs * (57.0 + q_abs * (302.0 + q_abs * (302.0 + q_abs * (57.0 + q_abs))));
        AirySeries {
            a0,
            b,
            q,
            q_abs,
            point_bound: b.norm() * (1.0 + q_abs) / (12.0 * TAYLOR_TOLERANCE),
            taylor_bound: b.norm() * eulerian / (960.0 * TAYLOR_TOLERANCE),
            fourth_bound: b.norm() * eulerian_6 / (161280.0 * TAYLOR_TOLERANCE),
            i_b_over_q: if q == Complex64::ZERO { Complex64::ZERO } else { Complex64::i() * b / q },
        }
    }

    /// The incoherent limit: R12 + (1 - R12)^2 R23 / (1 - R12 R23), the mean of R over a period.
    pub fn incoherent(&self) -> f64 {
        self.a0
    }

    /// B and q of Eq. 6, so that R(delta) = A0 + 2 Re[B sum_{m>=1} q^(m-1) e^{i m delta}]: the
    /// wavelength-free Fourier coefficients that the transform bake sums (Eq. 20).
    pub fn fourier(&self) -> (Complex64, Complex64) {
        (self.b, self.q)
    }

    /// The mean of R(delta) over the bin's phase interval (Eq. 8). Where the interval is narrow
    /// against the fringes, the point value R, the second-order Taylor form R + W^2 R'' / 24 or the
    /// fourth-order form R + W^2 R'' / 24 + W^4 R'''' / 1920 is within TAYLOR_TOLERANCE and needs no
    /// logarithm; elsewhere the closed-form integral
    /// A0 + 2 Re[B (i / q) (ln(1 - q z_b) - ln(1 - q z_a))] / W is used.
    ///
    /// The bounds: averaging over width W leaves at most W^2 / 24 max|R''| of the point value,
    /// W^4 / 1920 max|R''''| of the Taylor form and W^6 / 322560 max|R''''''| of the fourth-order
    /// form. With g = z / (1 - q z), the k-th derivative in delta is i^k z P_k(q z) / (1 - q z)^(k+1)
    /// (P_k the Eulerian polynomial: P_2 = 1 + x, P_4 = 1 + 11x + 11x^2 + x^3,
    /// P_6 = 1 + 57x + 302x^2 + 302x^3 + 57x^4 + x^5), so |g^(k)| <= P_k(|q|) / m^(k+1), where
    /// m = |1 - q z| - |q| W / 2 bounds |1 - q z| from below over the bin: only bins near a sharp
    /// fringe's peak need logarithms.
    #[inline(always)]
    pub fn bin_average(&self, bin: &PhaseBin) -> f64 {
        let one = Complex64::ONE;
        let w2 = bin.width * bin.width;
        let qz = self.q * bin.z;
        let den = one - qz;
        let den_sq = den.norm_sqr();
        let m = den_sq.sqrt() - 0.5 * self.q_abs * bin.width;
        let m3 = m * m * m;
        if m > 0.0 && self.point_bound * w2 <= m3 {
            let num = self.b * bin.z;
            self.a0 + 2.0 * (num.re * den.re + num.im * den.im) / den_sq
        } else if m > 0.0 && self.taylor_bound * w2 * w2 <= m3 * m * m {
            let inv = den.conj() * den_sq.recip();
            let r = self.b * bin.z * inv;
            // d^2/d delta^2 of z / (1 - q z) is -z (1 + q z) / (1 - q z)^3.
            let r_second = r * (one + qz) * inv * inv;
            self.a0 + 2.0 * (r.re - r_second.re * (w2 / 24.0))
        } else if m > 0.0 && self.fourth_bound * w2 * w2 * w2 <= m3 * m3 * m {
            let inv = den.conj() * den_sq.recip();
            let r = self.b * bin.z * inv;
            let r_second = r * (one + qz) * inv * inv;
            // d^4/d delta^4 of z / (1 - q z) is z P_4(q z) / (1 - q z)^5.
            let p_4 = one + qz * (11.0 + qz * (11.0 + qz));
            let r_fourth = r * p_4 * inv * inv * inv * inv;
            self.a0 + 2.0 * (r.re - r_second.re * (w2 / 24.0) + r_fourth.re * (w2 * w2 / 1920.0))
        } else {
            // Re[(i B / q) (ln u_b - ln u_a)] with u = 1 - q z at the two ends: one logarithm of
            // |u_b|^2 / |u_a|^2 and one angle of u_b conj(u_a). Both u have a positive real part
            // (|q| < 1), so the angle difference needs no unwrapping.
            let k = self.i_b_over_q;
            let half_turn = Complex64::from_polar(1.0, 0.5 * bin.width);
            let u_a = one - qz * half_turn.conj();
            let u_b = one - qz * half_turn;
            let ratio = u_b * u_a.conj();
            let d_ln_abs = 0.5 * (u_b.norm_sqr() / u_a.norm_sqr()).ln();
            let d_arg = ratio.im.atan2(ratio.re);
            self.a0 + 2.0 * (k.re * d_ln_abs - k.im * d_arg) / bin.width
        }
    }

    /// `bin_average`'s point value and Taylor form in real arithmetic, without branches: the one
    /// its bounds pick, clamped to [0, 1], and whether either bound holds (false where
    /// `bin_average` needs its fourth-order form or the logarithms). The same operations in the
    /// same order, so the same values.
    #[inline(always)]
    fn cheap_average(&self, z_re: f64, z_im: f64, w: f64) -> (f64, bool) {
        let w2 = w * w;
        let (q, b) = (self.q, self.b);
        // qz, den = 1 - qz, |den|^2 and the distance bound m.
        let (qz_re, qz_im) = (q.re * z_re - q.im * z_im, q.re * z_im + q.im * z_re);
        let (den_re, den_im) = (1.0 - qz_re, -qz_im);
        let den_sq = den_re * den_re + den_im * den_im;
        let m = den_sq.sqrt() - 0.5 * self.q_abs * w;
        let m3 = m * m * m;
        let (num_re, num_im) = (b.re * z_re - b.im * z_im, b.re * z_im + b.im * z_re);
        let point = self.a0 + 2.0 * (num_re * den_re + num_im * den_im) / den_sq;
        // inv = conj(den) / |den|^2, r = B z inv, r'' = r (1 + qz) inv^2.
        let den_sq_inv = den_sq.recip();
        let (inv_re, inv_im) = (den_re * den_sq_inv, -den_im * den_sq_inv);
        let (r_re, r_im) = (num_re * inv_re - num_im * inv_im, num_re * inv_im + num_im * inv_re);
        let (a_re, a_im) = (r_re * (1.0 + qz_re) - r_im * qz_im, r_re * qz_im + r_im * (1.0 + qz_re));
        let (c_re, c_im) = (a_re * inv_re - a_im * inv_im, a_re * inv_im + a_im * inv_re);
        let r_second_re = c_re * inv_re - c_im * inv_im;
        let taylor = self.a0 + 2.0 * (r_re - r_second_re * (w2 / 24.0));
        let point_ok = (m > 0.0) & (self.point_bound * w2 <= m3);
        let taylor_ok = (m > 0.0) & (self.taylor_bound * w2 * w2 <= m3 * m * m);
        let value = if point_ok { point } else { taylor };
        (value.clamp(0.0, 1.0), point_ok | taylor_ok)
    }
}

/// The bin averages R_s and R_p of Eq. 8 at many spectral bins of one film at once, into
/// `out.0` and `out.1`, each clamped to [0, 1] as `FilmAtAngle::reflectance` clamps. Bin k has phasor
/// e^{i delta_k} = `z_re[k]` + i `z_im[k]`, centre phase `phase_nm centre[k]` and width
/// `phase_nm width[k]` (`PhaseBin::factors`). Every bin first takes the point value or the Taylor
/// form, as `bin_average` chooses them, in one branch-free pass over plain arrays that the compiler
/// vectorises; the few bins near a sharp fringe's peak, where either polarisation needs the
/// fourth-order form or the logarithms, then go through `bin_average` itself. So each value is the one
/// `FilmAtAngle::reflectance` gives.
pub fn bin_averages(
    (s, p): (&AirySeries, &AirySeries),
    phase_nm: f64,
    (centre, width): (&[f64], &[f64]),
    (z_re, z_im): (&[f64], &[f64]),
    out: (&mut [f64], &mut [f64]),
) {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has just been found to support AVX2.
        return unsafe { bin_averages_avx2((s, p), phase_nm, (centre, width), (z_re, z_im), out) };
    }
    bin_averages_body((s, p), phase_nm, (centre, width), (z_re, z_im), out)
}

/// `bin_averages` compiled for AVX2 as well, four bins to a vector instead of two (without FMA,
/// whose single rounding would change the values).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn bin_averages_avx2(
    airy: (&AirySeries, &AirySeries),
    phase_nm: f64,
    bins: (&[f64], &[f64]),
    z: (&[f64], &[f64]),
    out: (&mut [f64], &mut [f64]),
) {
    bin_averages_body(airy, phase_nm, bins, z, out)
}

#[inline(always)]
fn bin_averages_body(
    (s, p): (&AirySeries, &AirySeries),
    phase_nm: f64,
    (centre, width): (&[f64], &[f64]),
    (z_re, z_im): (&[f64], &[f64]),
    (out_s, out_p): (&mut [f64], &mut [f64]),
) {
    let n = out_s.len();
    let (out_p, width, z_re, z_im) = (&mut out_p[..n], &width[..n], &z_re[..n], &z_im[..n]);
    for k in 0..n {
        let w = phase_nm * width[k];
        let (r_s, ok_s) = s.cheap_average(z_re[k], z_im[k], w);
        let (r_p, ok_p) = p.cheap_average(z_re[k], z_im[k], w);
        out_s[k] = if ok_s { r_s } else { f64::NAN };
        out_p[k] = if ok_p { r_p } else { f64::NAN };
    }
    for (series, out) in [(s, out_s), (p, out_p)] {
        for (k, o) in out.iter_mut().enumerate() {
            if o.is_nan() {
                let z = Complex64::new(z_re[k], z_im[k]);
                let bin = PhaseBin { delta: phase_nm * centre[k], z, width: phase_nm * width[k] };
                *o = series.bin_average(&bin).clamp(0.0, 1.0);
            }
        }
    }
}

/// The s-p cross terms of one film crossing at one angle: the bin averages of r_s conj(r_p) and
/// of t_s conj(t_p) (the latter scaled to intensity transmittance), which, with R and T = 1 - R
/// per polarisation, make the crossing's Mueller matrices (runtime/TRANSPORT.md, Eq. T3-T5).
/// Both are written like Eq. 6, K0 + K_s g(q_s) + conj(K_p g(q_p)) with g(q) = z / (1 - q z), so
/// that a spectral bin averages them in closed form as Eq. 8 averages R (Eq. T6).
#[derive(Clone, Copy, Debug)]
pub struct FilmCrossTerms {
    /// The bare n1|n3 interface's (r_s conj(r_p), t_s conj(t_p)), for d = 0.
    bare: [Complex64; 2],
    regime: CrossRegime,
}

#[derive(Clone, Copy, Debug)]
enum CrossRegime {
    /// Wavelength- and thickness-free: grazing incidence on a film, or a film of the outer index.
    Constant([Complex64; 2]),
    Propagating {
        phase_per_nm: f64,
        /// (q_s, q_p) of Eq. 6.
        q: [Complex64; 2],
        reflect: CrossSeries,
        transmit: CrossSeries,
    },
    /// The amplitudes at z = e^{-decay d / lambda}: no fringes to average (Eq. 9).
    Evanescent { decay_per_nm: f64, r12: [Complex64; 2], r23: [Complex64; 2], tau: [Complex64; 2], gain: f64 },
}

/// K0 + K_s g(q_s) + conj(K_p g(q_p)), g(q) = z / (1 - q z) (Eq. T6).
#[derive(Clone, Copy, Debug)]
struct CrossSeries {
    k0: Complex64,
    k_s: Complex64,
    k_p: Complex64,
}

impl CrossSeries {
    /// The series at the bin averages `g` = (mean g(q_s), mean g(q_p)), which the reflected and
    /// the transmitted series share.
    fn at(&self, g: [Complex64; 2]) -> Complex64 {
        self.k0 + self.k_s * g[0] + (self.k_p * g[1]).conj()
    }
}

/// The mean of g = z / (1 - q z), z = e^{i delta}, over the bin's phase interval (Eq. T7): the
/// antiderivative (i / q) ln(1 - q z) taken between the ends as one logarithm of their ratio,
/// 1 + x, so that a narrow bin (small x) loses nothing to cancellation. |q| < 1 keeps 1 - q z in
/// the right half-plane, so the logarithm is continuous and a bin spanning many fringes is exact.
fn harmonic_bin_average(q: Complex64, bin: &PhaseBin) -> Complex64 {
    let (w, z_c) = (bin.width, bin.z);
    if w == 0.0 {
        return z_c / (1.0 - q * z_c);
    }
    let (sin_half, cos_half) = (0.5 * w).sin_cos();
    if q == Complex64::ZERO {
        return z_c * (sin_half / (0.5 * w));
    }
    let z_a = z_c * Complex64::new(cos_half, -sin_half);
    // (1 - q z_b) / (1 - q z_a) = 1 + x, with z_b - z_a = 2 i sin(W / 2) z_c.
    let x = -(q * z_c * Complex64::new(0.0, 2.0 * sin_half)) / (1.0 - q * z_a);
    let ln = Complex64::new(0.5 * (x.re * (2.0 + x.re) + x.im * x.im).ln_1p(), x.im.atan2(1.0 + x.re));
    Complex64::i() * ln / (q * w)
}

impl FilmStack {
    /// The cross terms at one angle of incidence, the companion of [`FilmStack::at`].
    pub fn cross_terms_at(&self, cos_theta_1: f64) -> FilmCrossTerms {
        let FilmStack { eta_outer: eta_1, eta_film: eta_2, eta_inner: eta_3 } = *self;
        let cos_1 = Complex64::new(cos_theta_1, 0.0);
        let cos_2 = cos_theta_in(eta_1, cos_theta_1, eta_2);
        let cos_3 = cos_theta_in(eta_1, cos_theta_1, eta_3);
        // Intensity transmittance is |t|^2 eta_3 cos_3 / (eta_1 cos_1) (Born & Wolf, Sec. 1.5.3);
        // at grazing incidence only the no-interface case transmits (Eq. 9).
        let gain = if cos_theta_1 > 0.0 {
            eta_3 * cos_3.re / (eta_1 * cos_theta_1)
        } else if eta_3 == eta_1 {
            1.0
        } else {
            0.0
        };
        let bare = {
            let r13 = fresnel_r(eta_1, cos_1, eta_3, cos_3);
            let t13 = fresnel_t(eta_1, eta_3, r13);
            [r13.0 * r13.1.conj(), t13.0 * t13.1.conj() * gain]
        };
        let regime = if cos_theta_1 <= 0.0 && eta_2 != eta_1 {
            // r12 = -1 for both polarisations: everything reflects, nothing passes.
            CrossRegime::Constant([Complex64::ONE, Complex64::ZERO])
        } else if cos_theta_1 <= 0.0 {
            CrossRegime::Constant(bare)
        } else {
            let r12 = fresnel_r(eta_1, cos_1, eta_2, cos_2);
            let r23 = fresnel_r(eta_2, cos_2, eta_3, cos_3);
            let (t12, t23) = (fresnel_t(eta_1, eta_2, r12), fresnel_t(eta_2, eta_3, r23));
            let tau = [t12.0 * t23.0, t12.1 * t23.1];
            let (r12, r23) = ([r12.0, r12.1], [r23.0, r23.1]);
            if cos_2.im == 0.0 {
                let q = [-r12[0] * r23[0], -r12[1] * r23[1]];
                let den = 1.0 - q[0] * q[1].conj();
                // r = r12 + t g(q) with t = r23 (1 - r12^2) (Eq. 6), and
                // g_s conj(g_p) = (1 + q_s g_s + conj(q_p g_p)) / (1 - q_s conj(q_p)).
                let t = [r23[0] * (1.0 - r12[0] * r12[0]), r23[1] * (1.0 - r12[1] * r12[1])];
                let tt = t[0] * t[1].conj() / den;
                let reflect = CrossSeries {
                    k0: r12[0] * r12[1].conj() + tt,
                    k_s: r12[1].conj() * t[0] + tt * q[0],
                    k_p: r12[0].conj() * t[1] + tt.conj() * q[1],
                };
                // t = tau e^{i delta / 2} / (1 - q z): the common phase cancels in t_s conj(t_p).
                let k0 = tau[0] * tau[1].conj() * gain / den;
                let transmit = CrossSeries { k0, k_s: k0 * q[0], k_p: k0.conj() * q[1] };
                CrossRegime::Propagating { phase_per_nm: 4.0 * PI * eta_2 * cos_2.re, q, reflect, transmit }
            } else {
                CrossRegime::Evanescent { decay_per_nm: 4.0 * PI * eta_2 * cos_2.im, r12, r23, tau, gain }
            }
        };
        FilmCrossTerms { bare, regime }
    }
}

impl FilmCrossTerms {
    /// (r_s conj(r_p), T-scaled t_s conj(t_p)) for a film of `d_nm` at `lambda_nm`, averaged over a
    /// spectral bin of `bin_nm` (Eq. T6, T7).
    pub fn at(&self, d_nm: f64, lambda_nm: f64, bin_nm: f64) -> [Complex64; 2] {
        if d_nm <= 0.0 {
            return self.bare;
        }
        match self.regime {
            CrossRegime::Constant(terms) => terms,
            CrossRegime::Propagating { phase_per_nm, q, reflect, transmit } => {
                let bin = PhaseBin::new(phase_per_nm * d_nm, lambda_nm, bin_nm);
                let g = q.map(|q| harmonic_bin_average(q, &bin));
                [reflect.at(g), transmit.at(g)]
            }
            CrossRegime::Evanescent { decay_per_nm, r12, r23, tau, gain } => {
                let z = (-decay_per_nm * d_nm / lambda_nm).exp();
                let den = |i: usize| 1.0 + r12[i] * r23[i] * z;
                let r = |i: usize| (r12[i] + r23[i] * z) / den(i);
                let t = |i: usize| tau[i] * z.sqrt() / den(i);
                [r(0) * r(1).conj(), t(0) * t(1).conj() * gain]
            }
        }
    }
}

/// Amplitude transmission coefficients (t_s, t_p) from medium i into medium t, from the
/// reflection ones (Hecht, Sec. 4.6.2): t_s = 1 + r_s, t_p = (eta_i / eta_t) (1 + r_p).
fn fresnel_t(eta_i: f64, eta_t: f64, (r_s, r_p): (Complex64, Complex64)) -> (Complex64, Complex64) {
    (1.0 + r_s, (1.0 + r_p) * (eta_i / eta_t))
}

/// Largest error in reflectance that `bin_average` accepts from its Taylor form: far below what a
/// colour difference can show (dE2000 = 0.1 is about 3e-4 in reflectance).
pub const TAYLOR_TOLERANCE: f64 = 1e-7;

#[cfg(test)]
mod tests {
    use super::*;

    /// The textbook Airy formula, for checking the series form against.
    fn airy_direct(stack: &FilmStack, cos_theta_1: f64, d_nm: f64, lambda_nm: f64) -> Polarised {
        let (e1, e2, e3) = (stack.eta_outer, stack.eta_film, stack.eta_inner);
        let c1 = Complex64::new(cos_theta_1, 0.0);
        let c2 = cos_theta_in(e1, cos_theta_1, e2);
        let c3 = cos_theta_in(e1, cos_theta_1, e3);
        let (a_s, a_p) = fresnel_r(e1, c1, e2, c2);
        let (b_s, b_p) = fresnel_r(e2, c2, e3, c3);
        let z = (Complex64::i() * 4.0 * PI * e2 * c2 * d_nm / lambda_nm).exp();
        let r = |a: Complex64, b: Complex64| ((a + b * z) / (1.0 + a * b * z)).norm_sqr();
        Polarised { s: r(a_s, b_s), p: r(a_p, b_p) }
    }

    #[test]
    fn series_form_equals_the_airy_formula() {
        let stacks = [
            FilmStack::SOAP_BUBBLE,
            FilmStack::OIL_ON_WATER,
            FilmStack { eta_outer: 1.5, eta_film: 1.33, eta_inner: 1.0 },
            FilmStack { eta_outer: 1.0, eta_film: 2.4, eta_inner: 1.5 },
        ];
        for stack in stacks {
            for &cos in &[1.0, 0.9, 0.5, 0.2, 0.05] {
                let film = stack.at(cos);
                for &d in &[1.0, 37.0, 250.0, 1999.0] {
                    for &lambda in &[380.0, 555.0, 780.0] {
                        let got = film.reflectance(d, lambda, 0.0);
                        let want = airy_direct(&stack, cos, d, lambda);
                        assert!((got.s - want.s).abs() < 1e-12, "{stack:?} {cos} {d} {lambda}");
                        assert!((got.p - want.p).abs() < 1e-12, "{stack:?} {cos} {d} {lambda}");
                    }
                }
            }
        }
    }

    /// The film's amplitudes straight from their definitions (Born & Wolf, Sec. 7.6.1), at one
    /// phase: (r_s, r_p), (t_s, t_p) and the intensity gain eta_3 cos_3 / (eta_1 cos_1).
    fn amplitudes_direct(stack: &FilmStack, cos_theta_1: f64, delta: Complex64) -> ([Complex64; 4], f64) {
        let (e1, e2, e3) = (stack.eta_outer, stack.eta_film, stack.eta_inner);
        let c1 = Complex64::new(cos_theta_1, 0.0);
        let c2 = cos_theta_in(e1, cos_theta_1, e2);
        let c3 = cos_theta_in(e1, cos_theta_1, e3);
        let r12 = fresnel_r(e1, c1, e2, c2);
        let r23 = fresnel_r(e2, c2, e3, c3);
        let t_s = |ti: f64, ci: Complex64, tt: f64, ct: Complex64| 2.0 * ti * ci / (ti * ci + tt * ct);
        let t_p = |ti: f64, ci: Complex64, tt: f64, ct: Complex64| 2.0 * ti * ci / (tt * ci + ti * ct);
        let z = (Complex64::i() * delta).exp();
        let half = (Complex64::i() * delta * 0.5).exp();
        let r = |a: Complex64, b: Complex64| (a + b * z) / (1.0 + a * b * z);
        let t = |a: Complex64, b: Complex64, ta: Complex64, tb: Complex64| ta * tb * half / (1.0 + a * b * z);
        let amplitudes = [
            r(r12.0, r23.0),
            r(r12.1, r23.1),
            t(r12.0, r23.0, t_s(e1, c1, e2, c2), t_s(e2, c2, e3, c3)),
            t(r12.1, r23.1, t_p(e1, c1, e2, c2), t_p(e2, c2, e3, c3)),
        ];
        (amplitudes, e3 * c3.re / (e1 * cos_theta_1))
    }

    const STACKS: [FilmStack; 4] = [
        FilmStack::SOAP_BUBBLE,
        FilmStack::OIL_ON_WATER,
        FilmStack { eta_outer: 1.5, eta_film: 1.33, eta_inner: 1.5 },
        FilmStack { eta_outer: 1.0, eta_film: 2.4, eta_inner: 1.5 },
    ];

    /// Every form of `bin_average` (point value, Taylor, fourth order, logarithms) within
    /// TAYLOR_TOLERANCE of the exact mean of R over the bin, the integral of Eq. 8 taken with
    /// complex logarithms, on bins of every width from near a sharp fringe's peak to far from it.
    #[test]
    fn bin_averages_are_within_their_tolerance_of_the_integral() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
        let mut forms = [0usize; 4];
        let mut worst = [0.0f64; 4];
        for stack in STACKS {
            for &cos in &[1.0, 0.5, 0.05, 1e-3, 1e-5] {
                let Some((_, s, p)) = stack.at(cos).propagating() else { continue };
                for a in [s, p] {
                    for _ in 0..20_000 {
                        let width = 10f64.powf(rng.random_range(-4.0..0.5));
                        // Half the bins near the peak of the fringe, where 1 - q z is smallest.
                        let offset = if rng.random_bool(0.5) {
                            10f64.powf(rng.random_range(-5.0..0.5))
                                * if rng.random_bool(0.5) { 1.0 } else { -1.0 }
                        } else {
                            rng.random_range(-PI..PI)
                        };
                        let delta = -a.q.arg() + offset;
                        let bin = PhaseBin { delta, z: Complex64::from_polar(1.0, delta), width };
                        let end = |side: f64| {
                            (1.0 - a.q * Complex64::from_polar(1.0, delta + 0.5 * side * width)).ln()
                        };
                        let exact = if a.q == Complex64::ZERO {
                            a.bin_average(&bin)
                        } else {
                            a.a0 + 2.0 * (Complex64::i() * a.b / a.q * (end(1.0) - end(-1.0))).re / width
                        };
                        let error = (a.bin_average(&bin) - exact).abs();
                        assert!(
                            error <= TAYLOR_TOLERANCE,
                            "{stack:?} cos {cos} delta {delta} width {width}: {error}"
                        );
                        let w2 = width * width;
                        let m = (1.0 - a.q * bin.z).norm() - 0.5 * a.q_abs * width;
                        let form = if m > 0.0 && a.point_bound * w2 <= m.powi(3) {
                            0
                        } else if m > 0.0 && a.taylor_bound * w2 * w2 <= m.powi(5) {
                            1
                        } else if m > 0.0 && a.fourth_bound * w2 * w2 * w2 <= m.powi(7) {
                            2
                        } else {
                            3
                        };
                        forms[form] += 1;
                        worst[form] = worst[form].max(error);
                    }
                }
            }
        }
        eprintln!(
            "bins by form (point, Taylor, fourth order, logarithms): {forms:?}, worst error {:?}",
            worst.map(|w| format!("{w:.2e}"))
        );
        assert!(forms.iter().all(|&n| n > 1000), "{forms:?}");
    }

    /// The batched bin averages, portable and AVX2, are `bin_average`'s values exactly: the same
    /// choice of form and the same operations, bin by bin.
    #[test]
    fn batched_bin_averages_are_bin_average() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        for stack in STACKS {
            for &cos in &[1.0, 0.5, 0.05, 1e-3, 1e-5] {
                let Some((phase_per_nm, s, p)) = stack.at(cos).propagating() else { continue };
                for &d in &[3.0, 400.0, 2000.0, 1e5] {
                    let n = 203;
                    let lambdas: Vec<f64> = (0..n).map(|_| rng.random_range(360.0..830.0)).collect();
                    let (centre, width): (Vec<f64>, Vec<f64>) =
                        lambdas.iter().map(|&l| PhaseBin::factors(l, 1.0)).unzip();
                    let phase_nm = phase_per_nm * d;
                    let (z_im, z_re): (Vec<f64>, Vec<f64>) =
                        centre.iter().map(|c| (phase_nm * c).sin_cos()).unzip();
                    let want = |series: &AirySeries| -> Vec<f64> {
                        (0..n)
                            .map(|k| {
                                let bin = PhaseBin {
                                    delta: phase_nm * centre[k],
                                    z: Complex64::new(z_re[k], z_im[k]),
                                    width: phase_nm * width[k],
                                };
                                series.bin_average(&bin).clamp(0.0, 1.0)
                            })
                            .collect()
                    };
                    let (mut portable, mut dispatched) =
                        ([vec![0.0; n], vec![0.0; n]], [vec![0.0; n], vec![0.0; n]]);
                    let args = ((&s, &p), phase_nm, (&centre[..], &width[..]), (&z_re[..], &z_im[..]));
                    let [ps, pp] = &mut portable;
                    bin_averages_body(args.0, args.1, args.2, args.3, (ps, pp));
                    let [ds, dp] = &mut dispatched;
                    bin_averages(args.0, args.1, args.2, args.3, (ds, dp));
                    let want = [want(&s), want(&p)];
                    assert_eq!(portable, want, "{stack:?} cos {cos} d {d}");
                    assert_eq!(dispatched, want, "{stack:?} cos {cos} d {d}");
                }
            }
        }
    }

    #[test]
    fn cross_terms_equal_the_amplitudes_and_transmittance_is_one_minus_reflectance() {
        for stack in STACKS {
            // cos 0.3 from glass is past the critical angle of its 1.33 film: evanescent.
            for &cos in &[1.0, 0.9, 0.5, 0.3, 0.05] {
                let (film, cross) = (stack.at(cos), stack.cross_terms_at(cos));
                let c2 = cos_theta_in(stack.eta_outer, cos, stack.eta_film);
                for &d in &[1.0, 37.0, 250.0, 1999.0] {
                    for &lambda in &[380.0, 555.0, 780.0] {
                        let delta = 4.0 * PI * stack.eta_film * c2 * d / lambda;
                        let ([r_s, r_p, t_s, t_p], gain) = amplitudes_direct(&stack, cos, delta);
                        let got = cross.at(d, lambda, 0.0);
                        let want = [r_s * r_p.conj(), t_s * t_p.conj() * gain];
                        let at = format!("{stack:?} cos {cos} d {d} lambda {lambda}");
                        assert!((got[0] - want[0]).norm() < 1e-12, "{at}: {} against {}", got[0], want[0]);
                        assert!((got[1] - want[1]).norm() < 1e-12, "{at}: {} against {}", got[1], want[1]);
                        let r = film.reflectance(d, lambda, 0.0);
                        assert!((t_s.norm_sqr() * gain - (1.0 - r.s)).abs() < 1e-12, "{at}");
                        assert!((t_p.norm_sqr() * gain - (1.0 - r.p)).abs() < 1e-12, "{at}");
                    }
                }
            }
        }
    }

    #[test]
    fn cross_terms_average_a_bin_as_the_integral_over_its_phase() {
        for stack in STACKS {
            for &cos in &[1.0, 0.5, 0.05] {
                let cross = stack.cross_terms_at(cos);
                let c2 = cos_theta_in(stack.eta_outer, cos, stack.eta_film);
                if c2.im != 0.0 {
                    continue;
                }
                // From a bin far narrower than a fringe to one spanning about a hundred.
                for &(d, bin_nm) in &[(5.0, 1.0), (400.0, 1.0), (3000.0, 5.0), (1e5, 8.0)] {
                    let lambda = 555.0;
                    let bin = PhaseBin::new(4.0 * PI * stack.eta_film * c2.re * d, lambda, bin_nm);
                    let n = 20_000;
                    let mut want = [Complex64::ZERO; 2];
                    for k in 0..n {
                        let delta = bin.delta + bin.width * ((k as f64 + 0.5) / n as f64 - 0.5);
                        let ([r_s, r_p, t_s, t_p], gain) =
                            amplitudes_direct(&stack, cos, Complex64::new(delta, 0.0));
                        want[0] += r_s * r_p.conj() / n as f64;
                        want[1] += t_s * t_p.conj() * gain / n as f64;
                    }
                    let got = cross.at(d, lambda, bin_nm);
                    for i in 0..2 {
                        let at = format!("{stack:?} cos {cos} d {d} bin {bin_nm}: term {i}");
                        assert!((got[i] - want[i]).norm() < 1e-8, "{at}: {} against {}", got[i], want[i]);
                    }
                }
            }
        }
    }
}
