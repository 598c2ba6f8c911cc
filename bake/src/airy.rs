//! Reflectance of a single thin film: the multiple-beam (Airy) sum, per polarisation
//! (MODEL.md, Eq. 4-9).

use crate::fresnel::{cos_theta_in, fresnel_r};
use num_complex::Complex64;
use polylog::Li2;
use std::f64::consts::{PI, TAU};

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
        let regime = if self.reflects_whole(cos_theta_1) {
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

    /// Whether light at `cos_theta_1` meets a film (of an index other than the outer medium's)
    /// as at grazing incidence, reflecting everything (Eq. 9): at cos theta_1 = 0, and so near it
    /// that r12 rounds to -1 (below about 1e-17), where Eq. 6 would divide 0 by 0 for a
    /// reflectance within 1e-16 of 1.
    fn reflects_whole(&self, cos_theta_1: f64) -> bool {
        let FilmStack { eta_outer: eta_1, eta_film: eta_2, .. } = *self;
        if eta_2 == eta_1 {
            return false;
        }
        if cos_theta_1 <= 0.0 {
            return true;
        }
        let cos_2 = cos_theta_in(eta_1, cos_theta_1, eta_2);
        // An evanescent film (cos_2 imaginary) reflects totally at its outer face for any angle:
        // that is frustrated total internal reflection, not grazing light.
        let (r12_s, r12_p) = fresnel_r(eta_1, Complex64::new(cos_theta_1, 0.0), eta_2, cos_2);
        cos_2.im == 0.0 && (r12_s.re.abs() >= 1.0 || r12_p.re.abs() >= 1.0)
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
    /// sample whose hat reaches its neighbours `bin_nm` away (0 for monochromatic light; Eq. 8).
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

/// A spectral sample's share of the spectrum, per unit of `phase_nm` = 4 pi eta_2 cos(theta_2) d
/// (Eq. 8): the spectral density in wavenumber kappa is joined linearly between the samples, so
/// sample j's weight lies on the hat that rises from its red neighbour's kappa to its own,
/// kappa_j = 1 / lambda_j, and falls to its blue neighbour's (one step beyond the tables at the
/// ends, where the density falls to zero). `below` and `above` are the hat's reaches, the other
/// fields its moments about kappa_j, which the Taylor forms of the hat mean take.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hat {
    pub below: f64,
    pub above: f64,
    /// The neighbours' nodes 1 / (lambda + step) and 1 / (lambda - step), where the hat ends.
    pub lo: f64,
    pub hi: f64,
    /// E[t], E[t^2], E[t^3], E[t^4] and E[|t|^6] of the unit-area hat, t = kappa - kappa_j.
    moments: [f64; 5],
}

impl Hat {
    /// kappa_j, and the hat of a sample at `lambda_nm` whose neighbours are `bin_nm` away (0 for
    /// monochromatic light: a point).
    pub fn new(lambda_nm: f64, bin_nm: f64) -> (f64, Hat) {
        // kappa_j - 1 / (lambda + step) and 1 / (lambda - step) - kappa_j, without cancellation.
        let a = bin_nm / (lambda_nm * (lambda_nm + bin_nm));
        let b = bin_nm / (lambda_nm * (lambda_nm - bin_nm));
        let (a2, b2) = (a * a, b * b);
        // E[t^k] = 2 (b^(k+1) + (-a)^(k+1) (-1)) / ((a + b) (k + 1) (k + 2)), each divided out.
        let moments = [
            (b - a) / 3.0,
            (a2 - a * b + b2) / 6.0,
            (b - a) * (a2 + b2) / 10.0,
            (a2 * a2 - a2 * a * b + a2 * b2 - a * b2 * b + b2 * b2) / 15.0,
            (b2 * b2 * b2 + a * (-b2 * b2 * b + a * (b2 * b2 + a * (-b2 * b + a * (b2 + a * (-b + a))))))
                / 28.0,
        ];
        let (lo, hi) = (1.0 / (lambda_nm + bin_nm), 1.0 / (lambda_nm - bin_nm));
        (1.0 / lambda_nm, Hat { below: a, above: b, lo, hi, moments })
    }

    /// E[t], E[t^2], E[t^3], E[t^4] and the reach above: what the vectorised Taylor forms read.
    pub fn low_moments(&self) -> [f64; 5] {
        let [m1, m2, m3, m4, _] = self.moments;
        [m1, m2, m3, m4, self.above]
    }
}

/// A sample's hat at one film: the phase delta = phase_nm kappa_j of its node and e^{i delta},
/// and the phases of its ends, phase_nm times the neighbours' nodes (so that on an exact grid
/// neighbouring hats meet at the same number, and the closed form shares its antiderivatives).
#[derive(Clone, Copy, Debug)]
pub struct PhaseBin {
    pub delta: f64,
    pub z: Complex64,
    pub phase_nm: f64,
    pub hat: Hat,
    pub ends: [f64; 2],
}

impl PhaseBin {
    pub fn new(phase_nm: f64, lambda_nm: f64, bin_nm: f64) -> Self {
        let (kappa, hat) = Hat::new(lambda_nm, bin_nm);
        PhaseBin::at(phase_nm, kappa, Complex64::from_polar(1.0, phase_nm * kappa), hat)
    }

    /// The sample of node `kappa` and hat `hat` at `phase_nm`, e^{i phase_nm kappa} = `z` given.
    #[inline(always)]
    pub fn at(phase_nm: f64, kappa: f64, z: Complex64, hat: Hat) -> Self {
        let ends = [phase_nm * hat.lo, phase_nm * hat.hi];
        PhaseBin { delta: phase_nm * kappa, z, phase_nm, hat, ends }
    }
}

/// The factors of the Taylor forms' remainders (Eq. 8), over TAYLOR_TOLERANCE: with
/// m = |1 - q z| - |q| reach bounding |1 - q z| from below across the hat, the form of order n
/// leaves at most factor_n E|t|^(n+1) / m^(n+2) of the mean of `scale` g.
#[derive(Clone, Copy, Debug)]
struct HatBounds([f64; 3]);

impl HatBounds {
    /// |g^(k)| <= P_k(|q|) / m^(k+1), and the order-n form leaves E|t|^(n+1) / (n+1)! of it.
    fn new(q_abs: f64, scale: f64) -> Self {
        let x = q_abs;
        let p_2 = 1.0 + x;
        let p_4 = 1.0 + x * (11.0 + x * (11.0 + x));
        let p_6 = 1.0 + x * (57.0 + x * (302.0 + x * (302.0 + x * (57.0 + x))));
        let per = scale / TAYLOR_TOLERANCE;
        HatBounds([per * p_2 / 2.0, per * p_4 / 24.0, per * p_6 / 720.0])
    }
}

/// g = z / (1 - q z) of one film and polarisation, with what its hat means take from q alone,
/// formed once a film: |q|, ln(q) (the pole form, Eq. 8a) and the Taylor forms' bounds for g
/// scaled by `scale`.
#[derive(Clone, Copy, Debug)]
struct Geometric {
    q: Complex64,
    q_abs: f64,
    ln_q: Complex64,
    bounds: HatBounds,
}

impl Geometric {
    fn new(q: Complex64, scale: f64) -> Self {
        let q_abs = q.norm();
        Geometric { q, q_abs, ln_q: q.ln(), bounds: HatBounds::new(q_abs, scale) }
    }
}

/// The hat mean of g = z / (1 - q z) at orders 1 and 3 of its Taylor series about the node
/// (g + E[t] g' and + E[t^2] g'' / 2 + E[t^3] g''' / 6, with
/// g^(k) = i^k z P_k(q z) / (1 - q z)^(k+1)), in real arithmetic without branches, and the
/// distance bound m. `mu` holds E[t], E[t^2] / 2, E[t^3] / 6 at this phase. The one code of both
/// the scalar and the vectorised paths, so that they agree bit for bit.
#[inline(always)]
fn low_orders(q: Complex64, z_re: f64, z_im: f64, mu: [f64; 3], q_reach: f64) -> ([f64; 2], [f64; 2], f64) {
    let (zeta_re, zeta_im) = (q.re * z_re - q.im * z_im, q.re * z_im + q.im * z_re);
    let (den_re, den_im) = (1.0 - zeta_re, -zeta_im);
    let den_sq = den_re * den_re + den_im * den_im;
    let m = den_sq.sqrt() - q_reach;
    // d = 1 / (1 - zeta), y = z d = g.
    let inv = den_sq.recip();
    let (d_re, d_im) = (den_re * inv, -den_im * inv);
    let (y_re, y_im) = (z_re * d_re - z_im * d_im, z_re * d_im + z_im * d_re);
    // y d, then g' = i y d, g'' = -y d^2 (1 + zeta), g''' = -i y d^3 (1 + 4 zeta + zeta^2).
    let (yd_re, yd_im) = (y_re * d_re - y_im * d_im, y_re * d_im + y_im * d_re);
    let (ydd_re, ydd_im) = (yd_re * d_re - yd_im * d_im, yd_re * d_im + yd_im * d_re);
    let (p2_re, p2_im) = (1.0 + zeta_re, zeta_im);
    let (g2_re, g2_im) = (-(ydd_re * p2_re - ydd_im * p2_im), -(ydd_re * p2_im + ydd_im * p2_re));
    let (yddd_re, yddd_im) = (ydd_re * d_re - ydd_im * d_im, ydd_re * d_im + ydd_im * d_re);
    let (zeta2_re, zeta2_im) = (zeta_re * zeta_re - zeta_im * zeta_im, 2.0 * zeta_re * zeta_im);
    let (p3_re, p3_im) = (1.0 + 4.0 * zeta_re + zeta2_re, 4.0 * zeta_im + zeta2_im);
    let (t_re, t_im) = (yddd_re * p3_re - yddd_im * p3_im, yddd_re * p3_im + yddd_im * p3_re);
    let (g3_re, g3_im) = (t_im, -t_re);
    let first = [y_re - mu[0] * yd_im, y_im + mu[0] * yd_re];
    let third = [first[0] + mu[1] * g2_re + mu[2] * g3_re, first[1] + mu[1] * g2_im + mu[2] * g3_im];
    (first, third, m)
}

/// The hat mean of g = z / (1 - q z) over a sample's hat (Eq. 8): by the Taylor form of order 1,
/// 3 or 5 where its remainder bound (`bounds`, for g scaled as they were built) is within
/// TAYLOR_TOLERANCE, else in closed form (`hat_mean_closed`).
fn hat_mean(g: &Geometric, bin: &PhaseBin, memo: &mut Antiderivatives) -> Complex64 {
    let Geometric { q, q_abs, bounds, .. } = *g;
    let phi = bin.phase_nm;
    let [m1, m2, m3, m4, _] = bin.hat.moments;
    let (phi2, phi3) = (phi * phi, phi * phi * phi);
    let mu = [phi * m1, phi2 * m2 / 2.0, phi3 * m3 / 6.0];
    let (first, third, m) = low_orders(q, bin.z.re, bin.z.im, mu, q_abs * phi * bin.hat.above);
    let [b_1, b_3, _] = bounds.0;
    let m_cubed = m * m * m;
    if m > 0.0 && b_1 * (phi2 * m2) <= m_cubed {
        return Complex64::new(first[0], first[1]);
    }
    if m > 0.0 && b_3 * (phi2 * phi2 * m4) <= m_cubed * m * m {
        return Complex64::new(third[0], third[1]);
    }
    hat_mean_past_third(g, bin, third, m, memo)
}

/// `hat_mean` for a sample whose Taylor forms of order 1 and 3 are not enough: the fifth-order
/// form where its bound allows, the closed form elsewhere. `third` and `m` are the order-3 form
/// and the distance bound that `low_orders` gave.
fn hat_mean_past_third(
    g: &Geometric,
    bin: &PhaseBin,
    third: [f64; 2],
    m: f64,
    memo: &mut Antiderivatives,
) -> Complex64 {
    let Geometric { q, ln_q, bounds, .. } = *g;
    let phi = bin.phase_nm;
    let [_, _, _, m4, e6] = bin.hat.moments;
    let (phi2, phi3) = (phi * phi, phi * phi * phi);
    let b_5 = bounds.0[2];
    let m_cubed = m * m * m;
    if m > 0.0 && b_5 * (phi3 * phi3 * e6) <= m_cubed * m_cubed * m {
        // + E[t^4] g'''' / 24 + E[t^5] g''''' / 120, g'''' = z P_4 / (1 - zeta)^5,
        // g''''' = i z P_5 / (1 - zeta)^6; E[t^5] from the hat's reaches.
        let (a, b) = (phi * bin.hat.below, phi * bin.hat.above);
        let (a2, b2) = (a * a, b * b);
        let mu_5 = (b - a) * (a2 * a2 + a2 * b2 + b2 * b2) / 21.0;
        let zeta = q * bin.z;
        let d = (1.0 - zeta).inv();
        let y = bin.z * d;
        let d4 = (d * d) * (d * d);
        let p_4 = 1.0 + zeta * (11.0 + zeta * (11.0 + zeta));
        let p_5 = 1.0 + zeta * (26.0 + zeta * (66.0 + zeta * (26.0 + zeta)));
        let g_4 = y * p_4 * d4;
        let g_5 = Complex64::i() * y * p_5 * d4 * d;
        return Complex64::new(third[0], third[1]) + g_4 * (phi2 * phi2 * m4 / 24.0) + g_5 * (mu_5 / 120.0);
    }
    hat_mean_closed(q, ln_q, bin, memo)
}

/// Which second antiderivative a closed form takes: H = -Li2(q z) / q, or the pole form's
/// -v ln(-v) on the branch `turns` (Eq. 8a).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Antiderivative {
    Dilogarithm,
    Pole { turns: f64 },
}

/// The closed forms' antiderivatives at the last few phases asked for: neighbouring hats share
/// their ends, so a run of samples that all need the closed form takes one dilogarithm (or
/// logarithm) each, not three. A value is reused only for the same phase, the same number, and
/// the same antiderivative, so the values are those of a fresh memo.
#[derive(Default)]
pub struct Antiderivatives {
    seen: [Option<(f64, Antiderivative, Complex64)>; 3],
    next: usize,
}

impl Antiderivatives {
    fn get(&mut self, delta: f64, kind: Antiderivative, value: impl FnOnce() -> Complex64) -> Complex64 {
        if let Some((_, _, h)) = self.seen.iter().flatten().find(|(d, k, _)| *d == delta && *k == kind) {
            return *h;
        }
        let h = value();
        self.seen[self.next] = Some((delta, kind, h));
        self.next = (self.next + 1) % self.seen.len();
        h
    }

    fn h(&mut self, q: Complex64, delta: f64) -> Complex64 {
        self.get(delta, Antiderivative::Dilogarithm, || -(q * Complex64::from_polar(1.0, delta)).li2() / q)
    }
}

/// Widest reach of a hat in phase, and largest |w| = |ln(q z)| across it, that the pole form takes
/// (Eq. 8a): within both, what it leaves out is under 1e-9 of q g.
const POLE_FORM_MAX_REACH: f64 = 0.3;
const POLE_FORM_MAX_W: f64 = 1.0;

/// Q(w) = e^w / (1 - e^w) + 1 / w, the Bernoulli series -1/2 - w/12 + w^3/720 - ... (Eq. 8a), to
/// w^9: the coefficients of w^0, w^1, w^3, ..., w^9.
const POLE_Q: [f64; 6] = [-0.5, -1.0 / 12.0, 1.0 / 720.0, -1.0 / 30240.0, 1.0 / 1209600.0, -1.0 / 47900160.0];

/// The closed form of `hat_mean` near a sharp fringe's pole (Eq. 8a). With w = ln(q z) on the
/// branch nearest the node, q g = e^w / (1 - e^w) = -1 / w + Q(w): the mean of 1 / w over the hat
/// is the second differences of its antiderivative -v ln(-v) (v = w along the hat; Re v < 0, so
/// ln(-v) never meets its cut), one complex logarithm a sample along a run, where the dilogarithm
/// would cost several; Q is smooth within |w| < 2 pi, and its mean is its Taylor series about the
/// node in the hat's moments, to the fifth. None where the hat reaches too far for either.
fn hat_mean_near_pole(
    q: Complex64,
    ln_q: Complex64,
    bin: &PhaseBin,
    memo: &mut Antiderivatives,
) -> Option<Complex64> {
    let (a, b) = (bin.phase_nm * bin.hat.below, bin.phase_nm * bin.hat.above);
    let turns = ((ln_q.im + bin.delta) / TAU).round();
    let theta = |phase: f64| ln_q.im + phase - TAU * turns;
    let (theta_c, reach) = (theta(bin.delta), a.max(b));
    let theta_max = theta_c.abs() + reach;
    if reach > POLE_FORM_MAX_REACH || ln_q.re * ln_q.re + theta_max * theta_max > POLE_FORM_MAX_W.powi(2) {
        return None;
    }
    let kind = Antiderivative::Pole { turns };
    let mut lambda = |phase: f64| {
        memo.get(phase, kind, || {
            // ln(-v) from |v|^2, which cannot overflow here (|v| <= 1): no hypot.
            let minus_v = Complex64::new(-ln_q.re, -theta(phase));
            minus_v * Complex64::new(0.5 * minus_v.norm_sqr().ln(), minus_v.im.atan2(minus_v.re))
        })
    };
    // The upper end first, as for the dilogarithm.
    let (l_b, l_c, l_a) = (lambda(bin.ends[1]), lambda(bin.delta), lambda(bin.ends[0]));
    let mean_inv_w = ((l_b - l_c) / b - (l_c - l_a) / a) * (2.0 / (a + b));
    // Q's Taylor coefficients c_k = Q^(k)(w_c) / k! (Q odd but for its constant, so in y = w_c^2),
    // against E[(i t)^k] along the hat w = w_c + i t.
    let w = Complex64::new(ln_q.re, theta_c);
    let y = w * w;
    let [q0, q1, q3, q5, q7, q9] = POLE_Q;
    let c0 = q0 + w * (q1 + y * (q3 + y * (q5 + y * (q7 + y * q9))));
    let c1 = q1 + y * (3.0 * q3 + y * (5.0 * q5 + y * (7.0 * q7 + y * (9.0 * q9))));
    let c2 = w * (3.0 * q3 + y * (10.0 * q5 + y * (21.0 * q7 + y * (36.0 * q9))));
    let c3 = q3 + y * (10.0 * q5 + y * (35.0 * q7 + y * (84.0 * q9)));
    let c4 = w * (5.0 * q5 + y * (35.0 * q7 + y * (126.0 * q9)));
    let c5 = q5 + y * (21.0 * q7 + y * (126.0 * q9));
    let phi = bin.phase_nm;
    let [m1, m2, m3, m4, _] = bin.hat.moments;
    let (a2, b2) = (a * a, b * b);
    let e = [
        phi * m1,
        phi * phi * m2,
        phi * phi * phi * m3,
        (phi * phi) * (phi * phi) * m4,
        (b - a) * (a2 * a2 + a2 * b2 + b2 * b2) / 21.0,
    ];
    let i = Complex64::i();
    let mean_q = c0 + i * (c1 * e[0] - c3 * e[2] + c5 * e[4]) - c2 * e[1] + c4 * e[3];
    Some((mean_q - mean_inv_w) / q)
}

/// Widest hat, in phase, that the closed form sums as its harmonic series: over a narrower one the
/// dilogarithm's second differences would cancel, over a wider one they lose little and cost a
/// few dilogarithms where the series takes dozens of terms (coarse spectral grids, thick films).
pub const SERIES_MAX_WIDTH: f64 = 1.0;

/// The closed form of `hat_mean`, exact at any width: the pole form near a sharp fringe where
/// the hat is narrow enough (`hat_mean_near_pole`), the harmonic series where |q| < 1/2 and the
/// hat is narrower than SERIES_MAX_WIDTH, the dilogarithm's second differences elsewhere
/// (`hat_mean_dilogarithm`). `ln_q` is ln(q).
fn hat_mean_closed(q: Complex64, ln_q: Complex64, bin: &PhaseBin, memo: &mut Antiderivatives) -> Complex64 {
    let (a, b) = (bin.phase_nm * bin.hat.below, bin.phase_nm * bin.hat.above);
    if a + b == 0.0 {
        return bin.z / (1.0 - q * bin.z);
    }
    if q == Complex64::ZERO {
        // The hat's own transform at unit frequency: (2 / (A + B)) (A psi(-A) + B psi(B)).
        return bin.z * hat_transform(a, b, 1.0)[0];
    }
    if let Some(mean) = hat_mean_near_pole(q, ln_q, bin, memo) {
        return mean;
    }
    if q.norm_sqr() < 0.25 && a + b < SERIES_MAX_WIDTH {
        // sum_k q^(k-1) z^k phi(k), phi the hat's transform at frequency k: no differences to
        // lose digits to, and |q|^k falls below 1e-17 within 57 terms.
        let (mut term, step) = (bin.z, q * bin.z);
        let (mut e_a, mut e_b) = (Complex64::ONE, Complex64::ONE);
        let (step_a, step_b) = (Complex64::from_polar(1.0, -a), Complex64::from_polar(1.0, b));
        let mut sum = Complex64::ZERO;
        for k in 1..=60 {
            e_a *= step_a;
            e_b *= step_b;
            sum += term * hat_transform_at(a, b, k as f64, e_a, e_b)[0];
            term *= step;
        }
        return sum;
    }
    hat_mean_dilogarithm(q, bin, memo)
}

/// The closed form of `hat_mean` at any width from the second antiderivative of g,
/// H = -Li2(q z) / q: (2 / (A + B)) [(H(delta + B) - H(delta)) / B - (H(delta) - H(delta - A)) / A],
/// A and B the hat's reaches in phase.
fn hat_mean_dilogarithm(q: Complex64, bin: &PhaseBin, memo: &mut Antiderivatives) -> Complex64 {
    let (a, b) = (bin.phase_nm * bin.hat.below, bin.phase_nm * bin.hat.above);
    // The upper end first: samples in order of wavelength share it with the one before.
    let h_b = memo.h(q, bin.ends[1]);
    let h_c = memo.h(q, bin.delta);
    let h_a = memo.h(q, bin.ends[0]);
    ((h_b - h_c) / b - (h_c - h_a) / a) * (2.0 / (a + b))
}

/// The transform of the unit-area hat of reaches `below` and `above` about 0,
/// phi(u) = integral hat(t) e^{i u t} dt = (2 / (a + b)) (a psi(-u a) + b psi(u b)) with
/// psi(x) = (1 + i x - e^{i x}) / x^2, and its first two derivatives in u (Eq. 19). Taylor series
/// near 0, where the closed forms cancel.
pub fn hat_transform(below: f64, above: f64, u: f64) -> [Complex64; 3] {
    hat_transform_at(
        below,
        above,
        u,
        Complex64::from_polar(1.0, -u * below),
        Complex64::from_polar(1.0, u * above),
    )
}

/// `hat_transform` with e^{-i u below} and e^{i u above} given, for callers that step them.
#[inline(always)]
pub fn hat_transform_at(
    below: f64,
    above: f64,
    u: f64,
    e_below: Complex64,
    e_above: Complex64,
) -> [Complex64; 3] {
    let psi = |x: f64, e: Complex64| -> [Complex64; 3] {
        if x.abs() < 0.05 {
            let x2 = x * x;
            [
                Complex64::new(
                    0.5 - x2 / 24.0 + x2 * x2 / 720.0,
                    x / 6.0 - x * x2 / 120.0 + x * x2 * x2 / 5040.0,
                ),
                Complex64::new(-x / 12.0 + x * x2 / 180.0, 1.0 / 6.0 - x2 / 40.0 + x2 * x2 / 1008.0),
                Complex64::new(-1.0 / 12.0 + x2 / 60.0 - x2 * x2 / 1344.0, -x / 20.0 + x * x2 / 252.0),
            ]
        } else {
            let (inv, i) = (x.recip(), Complex64::i());
            let p0 = (Complex64::new(1.0, x) - e) * (inv * inv);
            let p1 = (i - i * e) * (inv * inv) - p0 * (2.0 * inv);
            let p2 = e * (inv * inv) - p1 * (4.0 * inv) - p0 * (2.0 * inv * inv);
            [p0, p1, p2]
        }
    };
    let (a, b) = (below, above);
    let scale = 2.0 / (a + b);
    let (pa, pb) = (psi(-u * a, e_below), psi(u * b, e_above));
    [
        (pa[0] * a + pb[0] * b) * scale,
        (pb[1] * (b * b) - pa[1] * (a * a)) * scale,
        (pa[2] * (a * a * a) + pb[2] * (b * b * b)) * scale,
    ]
}

/// R(delta) = A0 + 2 Re[B z / (1 - q z)] with z = e^{i delta} (Eq. 6, 7): the Airy reflectance
/// |(r12 + r23 z) / (1 + r12 r23 z)|^2 written as its Fourier series in delta and summed in closed
/// form, for r12 real (a propagating film). Its second antiderivative in delta is closed too, which
/// gives the exact mean over a sample's hat (Eq. 8).
#[derive(Clone, Copy, Debug)]
pub struct AirySeries {
    a0: f64,
    b: Complex64,
    /// g and its Taylor forms' remainder factors for R = A0 + 2 Re[B g]: g's, scaled by 2 |B|.
    g: Geometric,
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
        AirySeries { a0, b, g: Geometric::new(q, 2.0 * b.norm()) }
    }

    /// The incoherent limit: R12 + (1 - R12)^2 R23 / (1 - R12 R23), the mean of R over a period.
    pub fn incoherent(&self) -> f64 {
        self.a0
    }

    /// B and q of Eq. 6, so that R(delta) = A0 + 2 Re[B sum_{m>=1} q^(m-1) e^{i m delta}]: the
    /// wavelength-free Fourier coefficients that the transform bake sums (Eq. 20).
    pub fn fourier(&self) -> (Complex64, Complex64) {
        (self.b, self.g.q)
    }

    /// The mean of R over the sample's hat (Eq. 8): A0 + 2 Re[B mean(g)], `hat_mean`.
    #[inline(always)]
    pub fn bin_average(&self, bin: &PhaseBin) -> f64 {
        let memo = &mut Antiderivatives::default();
        self.a0 + 2.0 * (self.b * hat_mean(&self.g, bin, memo)).re
    }

    /// `bin_average` by its Taylor forms of order 1 and 3 only, without branches: the one its
    /// bounds pick, clamped to [0, 1], or NaN where neither holds (where `bin_average` needs its
    /// fifth-order or closed form); and the order-3 form and distance bound, which those forms
    /// take on from (`past_third`). The same operations in the same order, so the same values.
    #[inline(always)]
    fn cheap_average(&self, z_re: f64, z_im: f64, phi: f64, moments: [f64; 4], above: f64) -> Cheap {
        let [m1, m2, m3, m4] = moments;
        let (phi2, phi3) = (phi * phi, phi * phi * phi);
        let mu = [phi * m1, phi2 * m2 / 2.0, phi3 * m3 / 6.0];
        let (first, third, m) = low_orders(self.g.q, z_re, z_im, mu, self.g.q_abs * phi * above);
        let [b_1, b_3, _] = self.g.bounds.0;
        let m_cubed = m * m * m;
        let first_ok = (m > 0.0) & (b_1 * (phi2 * m2) <= m_cubed);
        let third_ok = (m > 0.0) & (b_3 * (phi2 * phi2 * m4) <= m_cubed * m * m);
        let g = if first_ok { first } else { third };
        let value = self.a0 + 2.0 * (self.b.re * g[0] - self.b.im * g[1]);
        Cheap { value: if first_ok | third_ok { value.clamp(0.0, 1.0) } else { f64::NAN }, third, m }
    }

    /// `bin_average` of a sample whose order-1 and order-3 forms do not hold, from what
    /// `cheap_average` left.
    #[inline(always)]
    fn past_third(&self, bin: &PhaseBin, cheap: (f64, f64, f64), memo: &mut Antiderivatives) -> f64 {
        let (third_re, third_im, m) = cheap;
        let g = hat_mean_past_third(&self.g, bin, [third_re, third_im], m, memo);
        self.a0 + 2.0 * (self.b * g).re
    }
}

/// What `AirySeries::cheap_average` gives: the value of the Taylor form of order 1 or 3 that its
/// bounds pick (NaN where neither holds), and the order-3 form and distance bound `m`.
struct Cheap {
    value: f64,
    third: [f64; 2],
    m: f64,
}

/// Per polarisation, what the branch-free pass of `bin_averages` leaves for the samples that need
/// more: the order-3 forms' real and imaginary parts and the distance bounds, one array each.
pub type PastThird = [Vec<f64>; 3];

/// The hat means R_s and R_p of Eq. 8 at many spectral samples of one film at once, into
/// `out.0` and `out.1`, each clamped to [0, 1] as `FilmAtAngle::reflectance` clamps. Sample k has
/// phasor e^{i delta_k} = `z_re[k]` + i `z_im[k]` at its node's phase `phase_nm kappa[k]` and the
/// hat `hats[k]`, whose first four moments and upper reach are also laid out as plain arrays in
/// `moments` (E[t], E[t^2], E[t^3], E[t^4], reach above). Every sample first takes the Taylor
/// form of order 1 or 3, as `bin_average` chooses them, in one branch-free pass that the compiler
/// vectorises, which also keeps the order-3 form and distance bound in `scratch`; the few near a
/// sharp fringe's peak or on a thick film, where either polarisation needs more, then go on from
/// there as `bin_average` does. So each value is the one `FilmAtAngle::reflectance` gives.
pub fn bin_averages(
    (s, p): (&AirySeries, &AirySeries),
    phase_nm: f64,
    samples: (&[f64], &[Hat], &[[f64; 5]]),
    (z_re, z_im): (&[f64], &[f64]),
    out: (&mut [f64], &mut [f64]),
    scratch: &mut [PastThird; 2],
) {
    for v in scratch.iter_mut().flatten() {
        v.resize(out.0.len(), 0.0);
    }
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has just been found to support AVX2.
        return unsafe { bin_averages_avx2((s, p), phase_nm, samples, (z_re, z_im), out, scratch) };
    }
    bin_averages_body((s, p), phase_nm, samples, (z_re, z_im), out, scratch)
}

/// `bin_averages` compiled for AVX2 as well, four samples to a vector instead of two (without FMA,
/// whose single rounding would change the values).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn bin_averages_avx2(
    airy: (&AirySeries, &AirySeries),
    phase_nm: f64,
    samples: (&[f64], &[Hat], &[[f64; 5]]),
    z: (&[f64], &[f64]),
    out: (&mut [f64], &mut [f64]),
    scratch: &mut [PastThird; 2],
) {
    bin_averages_body(airy, phase_nm, samples, z, out, scratch)
}

#[inline(always)]
fn bin_averages_body(
    (s, p): (&AirySeries, &AirySeries),
    phase_nm: f64,
    (kappa, hats, moments): (&[f64], &[Hat], &[[f64; 5]]),
    (z_re, z_im): (&[f64], &[f64]),
    (out_s, out_p): (&mut [f64], &mut [f64]),
    [[re_s, im_s, m_s], [re_p, im_p, m_p]]: &mut [PastThird; 2],
) {
    let n = out_s.len();
    let (out_p, moments, z_re, z_im) = (&mut out_p[..n], &moments[..n], &z_re[..n], &z_im[..n]);
    let (re_s, im_s, m_s) = (&mut re_s[..n], &mut im_s[..n], &mut m_s[..n]);
    let (re_p, im_p, m_p) = (&mut re_p[..n], &mut im_p[..n], &mut m_p[..n]);
    for k in 0..n {
        let [m1, m2, m3, m4, above] = moments[k];
        let c_s = s.cheap_average(z_re[k], z_im[k], phase_nm, [m1, m2, m3, m4], above);
        let c_p = p.cheap_average(z_re[k], z_im[k], phase_nm, [m1, m2, m3, m4], above);
        (out_s[k], re_s[k], im_s[k], m_s[k]) = (c_s.value, c_s.third[0], c_s.third[1], c_s.m);
        (out_p[k], re_p[k], im_p[k], m_p[k]) = (c_p.value, c_p.third[0], c_p.third[1], c_p.m);
    }
    for (series, out, (re, im, m)) in [(s, out_s, (re_s, im_s, m_s)), (p, out_p, (re_p, im_p, m_p))] {
        let mut memo = Antiderivatives::default();
        for (k, o) in out.iter_mut().enumerate() {
            if o.is_nan() {
                let z = Complex64::new(z_re[k], z_im[k]);
                let bin = PhaseBin::at(phase_nm, kappa[k], z, hats[k]);
                *o = series.past_third(&bin, (re[k], im[k], m[k]), &mut memo).clamp(0.0, 1.0);
            }
        }
    }
}

/// The s-p cross terms of one film crossing at one angle: the hat means of r_s conj(r_p) and
/// of t_s conj(t_p) (the latter scaled to intensity transmittance), which, with R and T = 1 - R
/// per polarisation, make the crossing's Mueller matrices (runtime/TRANSPORT.md, Eq. T3-T5).
/// Both are written like Eq. 6, K0 + K_s g(q_s) + conj(K_p g(q_p)) with g(q) = z / (1 - q z), so
/// that a spectral sample's hat averages them as Eq. 8 averages R (Eq. T6).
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
        /// g(q_s) and g(q_p), q of Eq. 6.
        g: [Geometric; 2],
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
    /// The series at the hat means `g` = (mean g(q_s), mean g(q_p)), which the reflected and
    /// the transmitted series share.
    fn at(&self, g: [Complex64; 2]) -> Complex64 {
        self.k0 + self.k_s * g[0] + (self.k_p * g[1]).conj()
    }
}

impl FilmStack {
    /// The cross terms at one angle of incidence, the companion of [`FilmStack::at`].
    pub fn cross_terms_at(&self, cos_theta_1: f64) -> FilmCrossTerms {
        let FilmStack { eta_outer: eta_1, eta_film: eta_2, eta_inner: eta_3 } = *self;
        let cos_1 = Complex64::new(cos_theta_1, 0.0);
        let cos_2 = cos_theta_in(eta_1, cos_theta_1, eta_2);
        let cos_3 = cos_theta_in(eta_1, cos_theta_1, eta_3);
        // Intensity transmittance is |t|^2 eta_3 cos_3 / (eta_1 cos_1) (Born & Wolf, Sec. 1.5.3);
        // at grazing incidence only the no-interface case transmits (Eq. 9), and so where f64
        // cannot form the ratio (cos theta_1 under about 1e-308), which is that limit's.
        let ratio = eta_3 * cos_3.re / (eta_1 * cos_theta_1);
        let gain = if cos_theta_1 > 0.0 && ratio.is_finite() {
            ratio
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
        let regime = if self.reflects_whole(cos_theta_1) {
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
                // The mean of each g over a sample's hat (Eq. T7) is `hat_mean`'s, within
                // TAYLOR_TOLERANCE of the closed form.
                let g = q.map(|q| Geometric::new(q, 1.0));
                CrossRegime::Propagating { phase_per_nm: 4.0 * PI * eta_2 * cos_2.re, g, reflect, transmit }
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
            CrossRegime::Propagating { phase_per_nm, g, reflect, transmit } => {
                let bin = PhaseBin::new(phase_per_nm * d_nm, lambda_nm, bin_nm);
                let g = g.map(|g| hat_mean(&g, &bin, &mut Antiderivatives::default()));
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

    /// A random sample hat at a random film phase, of total reach 10^-4..3 radians, with the node
    /// near the peak of q's fringe for half of them.
    fn random_bin(rng: &mut rand_pcg::Pcg64, q: Complex64, reach: std::ops::Range<f64>) -> PhaseBin {
        use rand::RngExt;
        let lambda = rng.random_range(361.0..829.0);
        let step = [1.0, 5.0, 29.375][rng.random_range(0..3)];
        let (_, hat) = Hat::new(lambda, step);
        let width = 10f64.powf(rng.random_range(reach));
        let offset = if rng.random_bool(0.5) {
            10f64.powf(rng.random_range(-5.0..0.5)) * if rng.random_bool(0.5) { 1.0 } else { -1.0 }
        } else {
            rng.random_range(-PI..PI)
        };
        let delta = -q.arg() + offset;
        let phase_nm = width / (hat.below + hat.above);
        let ends = [delta - phase_nm * hat.below, delta + phase_nm * hat.above];
        PhaseBin { delta, z: Complex64::from_polar(1.0, delta), phase_nm, hat, ends }
    }

    /// The mean of f over the bin's hat by composite Simpson on each side, 2n panels a side.
    fn hat_quadrature(bin: &PhaseBin, n: usize, f: impl Fn(f64) -> Complex64) -> Complex64 {
        let (a, b) = (bin.phase_nm * bin.hat.below, bin.phase_nm * bin.hat.above);
        let side = |reach: f64, sign: f64| {
            let h = reach / (2 * n) as f64;
            (0..=2 * n)
                .map(|k| {
                    let t = k as f64 * h;
                    let simpson = if k == 0 || k == 2 * n {
                        1.0
                    } else if k % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    };
                    f(bin.delta + sign * t) * ((1.0 - t / reach) * simpson * h / 3.0)
                })
                .sum::<Complex64>()
        };
        (side(a, -1.0) + side(b, 1.0)) * (2.0 / (a + b))
    }

    /// The closed form of the hat mean (the dilogarithm's second differences) against quadrature,
    /// away from the sharpest fringes, where Simpson's rule converges, and on hats of at least
    /// 0.01 rad (narrower ones lose digits to the differences, and take the Taylor forms).
    #[test]
    fn the_closed_hat_mean_is_the_integral() {
        use rand::SeedableRng;
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        let mut worst = 0.0f64;
        for stack in STACKS {
            for &cos in &[1.0, 0.5, 0.05] {
                let Some((_, s, p)) = stack.at(cos).propagating() else { continue };
                for a in [s, p] {
                    for _ in 0..40 {
                        let bin = random_bin(&mut rng, a.g.q, -2.0..0.5);
                        let want = hat_quadrature(&bin, 4000, |d| {
                            Complex64::from_polar(1.0, d) / (1.0 - a.g.q * Complex64::from_polar(1.0, d))
                        });
                        let got = hat_mean_closed(a.g.q, a.g.ln_q, &bin, &mut Antiderivatives::default());
                        worst = worst.max((got - want).norm());
                        assert!(
                            (got - want).norm() < 1e-9,
                            "{stack:?} cos {cos} {bin:?}: {got} against {want}"
                        );
                    }
                }
            }
        }
        eprintln!("closed hat mean against quadrature: worst {worst:.2e}");
    }

    /// The pole form of the closed hat mean (Eq. 8a) against the dilogarithm's, near the peaks of
    /// fringes from soft to the sharpest (cos down to 1e-5, |q| to 1 - 3e-5), on hats from 0.01 rad
    /// wide (narrower ones lose digits to either form's differences) to the widest it takes.
    #[test]
    fn the_pole_form_is_the_dilogarithm_form() {
        use rand::SeedableRng;
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        let (mut taken, mut worst) = (0, 0.0f64);
        for stack in STACKS {
            for &cos in &[0.3, 0.05, 0.01, 1e-3, 1e-5] {
                let Some((_, s, p)) = stack.at(cos).propagating() else { continue };
                for a in [s, p] {
                    for _ in 0..5000 {
                        let bin = random_bin(&mut rng, a.g.q, -2.0..0.6f64.log10());
                        let memo = &mut Antiderivatives::default();
                        let Some(pole) = hat_mean_near_pole(a.g.q, a.g.ln_q, &bin, memo) else { continue };
                        let dilogarithm = hat_mean_dilogarithm(a.g.q, &bin, memo);
                        // What the form leaves out is bounded for q g (Eq. 8a).
                        let error = (pole - dilogarithm).norm() * a.g.q_abs;
                        taken += 1;
                        worst = worst.max(error);
                        assert!(error < 1e-9, "{stack:?} cos {cos} {bin:?}: {pole} against {dilogarithm}");
                    }
                }
            }
        }
        eprintln!("pole form against the dilogarithm: {taken} hats, worst {worst:.2e} of q g");
        assert!(taken > 20_000, "{taken}");
    }

    /// The hat's transform (series and closed forms, with their derivatives) against the integral.
    #[test]
    fn the_hat_transform_is_the_integral() {
        let (_, hat) = Hat::new(400.0, 1.0);
        for u in [0.0, 1e3, 0.049 / hat.above, 0.051 / hat.above, 1e5, 3e6] {
            let got = hat_transform(hat.below, hat.above, u);
            let bin =
                PhaseBin { delta: 0.0, z: Complex64::ONE, phase_nm: 1.0, hat, ends: [-hat.below, hat.above] };
            for (k, got) in got.iter().enumerate() {
                let want = hat_quadrature(&bin, 20000, |t| {
                    Complex64::new(0.0, t).powu(k as u32) * Complex64::from_polar(1.0, u * t)
                });
                let scale = (hat.above + hat.below).powi(k as i32);
                assert!((got - want).norm() < 1e-10 * scale, "u {u} derivative {k}: {got} against {want}");
            }
        }
    }

    /// The hat mean to full precision: the Taylor series about the node summed until its terms
    /// vanish where the fringe's pole is over twice the hat's reach away (its terms then fall at
    /// least as 2^-k), the dilogarithm's closed form elsewhere (not the pole form, which is
    /// among the forms checked against this).
    fn hat_mean_reference(q: Complex64, bin: &PhaseBin) -> Complex64 {
        let (a, b) = (bin.phase_nm * bin.hat.below, bin.phase_nm * bin.hat.above);
        let zeta = q * bin.z;
        let m = (1.0 - zeta).norm() - q.norm() * b;
        if m <= 2.0 * b.max(a) * q.norm() || a + b > 1.0 {
            return hat_mean_dilogarithm(q, bin, &mut Antiderivatives::default());
        }
        // g^(k) = i^k z P_k(zeta) / (1 - zeta)^(k+1), P_k the Eulerian polynomial (coefficients by
        // A(n, j) = (n - j) A(n-1, j-1) + (j + 1) A(n-1, j)), and E[t^k] of the hat; in scaled
        // factors that cannot overflow: P_k / k!, (d s)^k and E[t^k] / s^k with s = the larger reach.
        let d = (1.0 - zeta).inv();
        let scale = b.max(a);
        let (a_s, b_s) = (a / scale, b / scale);
        let mut eulerian = vec![1.0f64];
        let (mut sum, mut ds_k, mut i_k) = (Complex64::ZERO, Complex64::ONE, Complex64::ONE);
        for k in 0..200usize {
            if k > 0 {
                eulerian = (0..k)
                    .map(|j| {
                        let left = if j > 0 { (k - j) as f64 * eulerian[j - 1] } else { 0.0 };
                        let right = if j < eulerian.len() { (j + 1) as f64 * eulerian[j] } else { 0.0 };
                        (left + right) / k as f64
                    })
                    .collect();
                ds_k *= d * scale;
                i_k *= Complex64::i();
            }
            let p_k = eulerian.iter().rev().fold(Complex64::ZERO, |acc, &c| acc * zeta + c);
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            let moment = 2.0 * (b_s.powi(k as i32 + 1) + sign * a_s.powi(k as i32 + 1)) * scale
                / ((a + b) * ((k + 1) * (k + 2)) as f64);
            let term = i_k * bin.z * d * p_k * ds_k * moment;
            sum += term;
            if k > 4 && term.norm() < 1e-18 * sum.norm() {
                break;
            }
        }
        sum
    }

    /// Every form of `bin_average` (Taylor of order 1, 3 and 5, closed) within TAYLOR_TOLERANCE of
    /// the hat mean to full precision, on hats of every width from near a sharp fringe's peak to
    /// far from it.
    #[test]
    fn bin_averages_are_within_their_tolerance_of_the_integral() {
        use rand::SeedableRng;
        let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
        let mut forms = [0usize; 4];
        let mut worst = [0.0f64; 4];
        for stack in STACKS {
            for &cos in &[1.0, 0.5, 0.05, 1e-3, 1e-5] {
                let Some((_, s, p)) = stack.at(cos).propagating() else { continue };
                for a in [s, p] {
                    for _ in 0..20_000 {
                        let bin = random_bin(&mut rng, a.g.q, -4.0..0.5);
                        let exact = a.a0 + 2.0 * (a.b * hat_mean_reference(a.g.q, &bin)).re;
                        let error = (a.bin_average(&bin) - exact).abs();
                        assert!(error <= TAYLOR_TOLERANCE, "{stack:?} cos {cos} {bin:?}: {error}");
                        let phi = bin.phase_nm;
                        let [_, m2, _, m4, e6] = bin.hat.moments;
                        let m = (1.0 - a.g.q * bin.z).norm() - a.g.q_abs * phi * bin.hat.above;
                        let [b_1, b_3, b_5] = a.g.bounds.0;
                        let form = if m > 0.0 && b_1 * phi.powi(2) * m2 <= m.powi(3) {
                            0
                        } else if m > 0.0 && b_3 * phi.powi(4) * m4 <= m.powi(5) {
                            1
                        } else if m > 0.0 && b_5 * phi.powi(6) * e6 <= m.powi(7) {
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
            "hats by form (order 1, 3, 5, closed): {forms:?}, worst error {:?}",
            worst.map(|w| format!("{w:.2e}"))
        );
        assert!(forms.iter().all(|&n| n > 1000), "{forms:?}");
    }

    /// The batched hat means, portable and AVX2, are `bin_average`'s values exactly: the same
    /// choice of form and the same operations, sample by sample.
    #[test]
    fn batched_bin_averages_are_bin_average() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        for stack in STACKS {
            for &cos in &[1.0, 0.5, 0.05, 1e-3, 1e-5] {
                let Some((phase_per_nm, s, p)) = stack.at(cos).propagating() else { continue };
                for &d in &[3.0, 400.0, 2000.0, 1e5] {
                    let n = 203;
                    let (kappa, hats): (Vec<f64>, Vec<Hat>) =
                        (0..n).map(|_| Hat::new(rng.random_range(360.0..830.0), 1.0)).unzip();
                    let moments: Vec<[f64; 5]> = hats.iter().map(Hat::low_moments).collect();
                    let phase_nm = phase_per_nm * d;
                    let (z_im, z_re): (Vec<f64>, Vec<f64>) =
                        kappa.iter().map(|c| (phase_nm * c).sin_cos()).unzip();
                    let want = |series: &AirySeries| -> Vec<f64> {
                        (0..n)
                            .map(|k| {
                                let z = Complex64::new(z_re[k], z_im[k]);
                                let bin = PhaseBin::at(phase_nm, kappa[k], z, hats[k]);
                                series.bin_average(&bin).clamp(0.0, 1.0)
                            })
                            .collect()
                    };
                    let (mut portable, mut dispatched) =
                        ([vec![0.0; n], vec![0.0; n]], [vec![0.0; n], vec![0.0; n]]);
                    let args =
                        ((&s, &p), phase_nm, (&kappa[..], &hats[..], &moments[..]), (&z_re[..], &z_im[..]));
                    let [ps, pp] = &mut portable;
                    let mut scratch = [[vec![0.0; n], vec![0.0; n], vec![0.0; n]], Default::default()];
                    scratch[1] = scratch[0].clone();
                    bin_averages_body(args.0, args.1, args.2, args.3, (ps, pp), &mut scratch);
                    let [ds, dp] = &mut dispatched;
                    bin_averages(args.0, args.1, args.2, args.3, (ds, dp), &mut Default::default());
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
                    let term = |i: usize| {
                        hat_quadrature(&bin, 10_000, |delta| {
                            let ([r_s, r_p, t_s, t_p], gain) =
                                amplitudes_direct(&stack, cos, Complex64::new(delta, 0.0));
                            [r_s * r_p.conj(), t_s * t_p.conj() * gain][i]
                        })
                    };
                    let want = [term(0), term(1)];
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
