//! The spectral sum as a Fourier transform of the spectrum (MODEL.md, Eq. 19-22). The indices are
//! non-dispersive, so at one angle the Fourier coefficients of the Airy reflectance in the phase
//! (Eq. 6) do not depend on the wavelength: a film's colour is a short sum over harmonics m of one
//! complex function F_c(u) per colour channel, read at u = m phase_per_nm d. F_c depends on the
//! spectrum alone and is tabulated once, with the bin average of Eq. 8 folded in. Truncation and
//! interpolation are bounded, so that a colour is within TAYLOR_TOLERANCE (per unit of the
//! channel's absolute weight) of Eq. 8 summed exactly, as the direct sum is.

use crate::airy::{FilmAtAngle, PhaseBin, Polarised, TAYLOR_TOLERANCE};
use crate::lut::LutSpec;
use crate::spectral::{DirectSum, Spectrum};
use glam::DVec3;
use num_complex::Complex64;
use rayon::prelude::*;

/// Most harmonics a film may take; beyond (near grazing incidence, where |q| -> 1) the direct sum
/// is cheaper and is used instead.
pub const MAX_HARMONICS: usize = 128;

/// Largest sum of |C_m| that the table's interpolation bound is sized for (Eq. 22); a film with a
/// larger one (a sharp fringe near grazing incidence) is summed directly.
const MAX_COEFFICIENT_SUM: f64 = 64.0;

/// Unpolarised light: half s, half p.
pub const UNPOLARISED: Polarised = Polarised { s: 0.5, p: 0.5 };
/// s light alone, and p light alone: a polarised LUT's two halves.
pub const ONLY_S: Polarised = Polarised { s: 1.0, p: 0.0 };
pub const ONLY_P: Polarised = Polarised { s: 0.0, p: 1.0 };

/// The wavelength-free Fourier coefficients of one film at one angle for light of given
/// polarisation (Eq. 20).
#[derive(Clone, Debug)]
pub struct Harmonics {
    /// The incoherent reflectance (Eq. 7), (A0_s + A0_p) / 2 for unpolarised light.
    pub incoherent: f64,
    /// 4 pi n2 cos(theta_2): harmonic m of a film of thickness d is read at u = m phase_per_nm d.
    pub phase_per_nm: f64,
    /// C_m = B_s q_s^(m-1) + B_p q_p^(m-1) for m = 1, 2, ..., as many as keep the truncation
    /// within TAYLOR_TOLERANCE / 2 (Eq. 21).
    pub c: Vec<Complex64>,
    /// sum |C_m|, the factor of the interpolation error (Eq. 22).
    pub c_abs_sum: f64,
}

impl Harmonics {
    /// None for a film without a real phase (grazing incidence, evanescent film), or one whose
    /// series needs more than MAX_HARMONICS terms or a finer table than the transform holds.
    pub fn new(film: &FilmAtAngle) -> Option<Harmonics> {
        Harmonics::of_light(film, UNPOLARISED)
    }

    /// The harmonics of light that is the fraction `light.s` s and `light.p` p polarised.
    pub fn of_light(film: &FilmAtAngle, light: Polarised) -> Option<Harmonics> {
        let (phase_per_nm, s, p) = film.propagating()?;
        let ((b_s, q_s), (b_p, q_p)) = (s.fourier(), p.fourier());
        // Eq. 20 with the weights of each polarisation (1/2 each for unpolarised light).
        let (b_s, b_p) = (b_s * (2.0 * light.s), b_p * (2.0 * light.p));
        let abs = |c: Complex64| c.norm_sqr().sqrt();
        let (qs, qp) = (abs(q_s), abs(q_p));
        // Eq. 21: the terms after the first M weigh at most |B| |q|^M / (1 - |q|) each polarisation,
        // tail_s + tail_p; each step of M multiplies tail_s by |q_s| and tail_p by |q_p|.
        let (mut tail_s, mut tail_p) = (abs(b_s) / (1.0 - qs), abs(b_p) / (1.0 - qp));
        let mut count = 0;
        while tail_s + tail_p > 0.5 * TAYLOR_TOLERANCE {
            if count == MAX_HARMONICS {
                return None;
            }
            (tail_s, tail_p, count) = (tail_s * qs, tail_p * qp, count + 1);
        }
        let (mut term_s, mut term_p) = (b_s, b_p);
        let c: Vec<Complex64> = (0..count)
            .map(|_| {
                let c_m = term_s + term_p;
                term_s *= q_s;
                term_p *= q_p;
                c_m
            })
            .collect();
        let c_abs_sum: f64 = c.iter().map(|&c| abs(c)).sum();
        let incoherent = light.s * s.incoherent() + light.p * p.incoherent();
        (c_abs_sum <= MAX_COEFFICIENT_SUM).then_some(Harmonics { incoherent, phase_per_nm, c, c_abs_sum })
    }

    /// Largest u the harmonics of a film of thickness `d_nm` read.
    pub fn u_max(&self, d_nm: f64) -> f64 {
        self.c.len() as f64 * self.phase_per_nm * d_nm
    }
}

/// F_c(u) of a spectrum (Eq. 19), tabulated for quintic Hermite interpolation (Eq. 22).
pub struct SpectralTransform {
    /// The middle of the spectrum's wavenumber span: the table holds G_c(u) = F_c(u) e^{-i u kappa_0},
    /// which varies only as fast as the span's half-width.
    kappa_0: f64,
    /// Table spacing in u.
    du: f64,
    /// At u_j = j du, per channel: [G_c, du G_c', du^2 G_c''].
    table: Vec<[[Complex64; 3]; 3]>,
    /// F_c(0) = sum of the channel's weights: the colour of the incoherent reflectance 1.
    white: DVec3,
}

impl SpectralTransform {
    /// The table for `spectrum` over u in [0, u_max].
    pub fn new(spectrum: &Spectrum, u_max: f64) -> Self {
        let bins = bins(spectrum);
        let (kappa_0, du) = table_layout(&bins);
        let n = (u_max.max(0.0) / du).ceil() as usize + 2;
        // Stepped phasors in u, re-anchored every CHUNK samples so that rounding cannot accumulate.
        const CHUNK: usize = 64;
        let table = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .flat_map_iter(|k| {
                let first = k * CHUNK;
                let mut out = vec![[[Complex64::ZERO; 3]; 3]; CHUNK.min(n - first)];
                for &(kappa, width, w) in &bins {
                    let (a, b) = (kappa - kappa_0, 0.5 * width);
                    let u_first = first as f64 * du;
                    let (mut shift, shift_step) =
                        (Complex64::from_polar(1.0, u_first * a), Complex64::from_polar(1.0, du * a));
                    let (mut cis_x, cis_x_step) =
                        (Complex64::from_polar(1.0, u_first * b), Complex64::from_polar(1.0, du * b));
                    for (i, o) in out.iter_mut().enumerate() {
                        let x = (first + i) as f64 * du * b;
                        let [s0, s1, s2] = sinc_and_derivatives(x, cis_x.re, cis_x.im);
                        // d^n/du^n of e^{i a u} sinc(b u), scaled by du^n.
                        let f0 = shift * s0;
                        let f1 = shift * Complex64::new(b * s1, a * s0) * du;
                        let f2 =
                            shift * Complex64::new(b * b * s2 - a * a * s0, 2.0 * a * b * s1) * (du * du);
                        for c in 0..3 {
                            o[c][0] += f0 * w[c];
                            o[c][1] += f1 * w[c];
                            o[c][2] += f2 * w[c];
                        }
                        shift *= shift_step;
                        cis_x *= cis_x_step;
                    }
                }
                out
            })
            .collect();
        let white = bins.iter().map(|b| b.2).sum();
        SpectralTransform { kappa_0, du, table, white }
    }

    /// The table for every film a LUT of this spec tabulates by the transform: the rows whose
    /// harmonics are few enough, at every thickness of the table.
    pub fn for_lut(spec: &LutSpec, spectrum: &Spectrum) -> Self {
        let rows = lut_rows(spec, spectrum);
        SpectralTransform::new(spectrum, u_max_of(&rows, spec))
    }

    /// The direct sum's colour within its own bound (Eq. 20 where the film's harmonics allow,
    /// the direct sum itself elsewhere), for a transform built from `sum`'s spectrum.
    pub fn film_rgb_or_sum(&self, sum: &DirectSum, film: &FilmAtAngle, d_nm: f64) -> Polarised<DVec3> {
        let of = |light: Polarised| Harmonics::of_light(film, light).and_then(|h| self.film_rgb(&h, d_nm));
        match (of(ONLY_S), of(ONLY_P)) {
            (Some(s), Some(p)) => Polarised { s, p },
            _ => sum.film_rgb_polarised_at(film, d_nm),
        }
    }

    /// Largest u the table reaches.
    pub fn u_max(&self) -> f64 {
        (self.table.len() - 2) as f64 * self.du
    }

    /// Linear Rec.709 reflectance factor of a film of thickness `d_nm > 0` (Eq. 20):
    /// A0 F_c(0) + Re[sum_m C_m F_c(m u_1)], u_1 = phase_per_nm d. None where the harmonics read
    /// beyond the table.
    pub fn film_rgb(&self, harmonics: &Harmonics, d_nm: f64) -> Option<DVec3> {
        if d_nm.is_nan() || d_nm <= 0.0 || harmonics.u_max(d_nm) > self.u_max() {
            return None;
        }
        let u_1 = harmonics.phase_per_nm * d_nm;
        // e^{i m u_1 kappa_0}, the factor taken out of G, advances by one multiplication per m.
        let shift_1 = Complex64::from_polar(1.0, u_1 * self.kappa_0);
        let mut shift = shift_1;
        let mut rgb = [0.0; 3];
        for (m, &c_m) in harmonics.c.iter().enumerate() {
            let x = (m + 1) as f64 * u_1 / self.du;
            let j = x as usize;
            let k = c_m * shift;
            let h = hermite_quintic(x - j as f64);
            let (g_a, g_b) = (&self.table[j], &self.table[j + 1]);
            for (out, (a, b)) in rgb.iter_mut().zip(g_a.iter().zip(g_b)) {
                // G_c at x, then Re[k G_c].
                let g = a[0] * h[0] + a[1] * h[1] + a[2] * h[2] + b[0] * h[3] + b[1] * h[4] + b[2] * h[5];
                *out += k.re * g.re - k.im * g.im;
            }
            shift *= shift_1;
        }
        let rgb = DVec3::from_array(rgb);
        Some(self.white * harmonics.incoherent + rgb)
    }
}

/// Each spectral sample's bin as (centre, width) in kappa (Eq. 8), and its RGB weight.
fn bins(spectrum: &Spectrum) -> Vec<(f64, f64, DVec3)> {
    spectrum
        .samples
        .iter()
        .map(|s| {
            let (kappa, width) = PhaseBin::factors(s.lambda_nm, s.bin_nm);
            (kappa, width, s.rgb_weight)
        })
        .collect()
}

/// The middle of the bins' span in kappa and the table spacing (Eq. 22): the sixth derivative of
/// G_c is at most half_span^6 sum|w_c|, so the quintic Hermite error is at most
/// sqrt(2) (half_span du / 2)^6 / 720 per unit of weight; with sum |C_m| up to MAX_COEFFICIENT_SUM
/// that is TAYLOR_TOLERANCE / 2.
fn table_layout(bins: &[(f64, f64, DVec3)]) -> (f64, f64) {
    let lo = bins.iter().map(|b| b.0 - 0.5 * b.1).fold(f64::INFINITY, f64::min);
    let hi = bins.iter().map(|b| b.0 + 0.5 * b.1).fold(0.0, f64::max);
    let (kappa_0, half_span) = (0.5 * (hi + lo), 0.5 * (hi - lo));
    let per_unit = 0.5 * TAYLOR_TOLERANCE / MAX_COEFFICIENT_SUM;
    (kappa_0, 2.0 / half_span * (per_unit * 720.0 / std::f64::consts::SQRT_2).powf(1.0 / 6.0))
}

/// What the parts of a bake cost on one core, in ns (release build, this project's 2-core
/// machine; only their ratios matter): a sample of the table, a harmonic of a texel, a texel of
/// the direct sum.
const TABLE_SAMPLE_NS: f64 = 9.0e3;
const HARMONIC_NS: f64 = 30.0;
const DIRECT_TEXEL_NS: f64 = 9.6e3;

/// The harmonics of each row of a LUT of this spec, None where the row is summed directly: rows
/// whose series is too long (Eq. 21), and those whose harmonics reach so far in u that extending
/// the table for them would cost more than summing them directly (thick films at low angles).
pub fn lut_rows(spec: &LutSpec, spectrum: &Spectrum) -> Vec<Option<Polarised<Harmonics>>> {
    let mut rows: Vec<Option<Polarised<Harmonics>>> = (0..spec.height)
        .map(|row| {
            let film = spec.stack.at(spec.cos_at(row));
            Some(Polarised { s: Harmonics::of_light(&film, ONLY_S)?, p: Harmonics::of_light(&film, ONLY_P)? })
        })
        .collect();
    let (_, du) = table_layout(&bins(spectrum));
    let d_max = spec.thickness_nm.1;
    let width = spec.width as f64;
    // The table's reach, chosen among the rows' own reaches to minimise the modelled cost.
    let cost = |reach: f64| {
        let rows_cost: f64 = rows
            .iter()
            .map(|h| match h {
                Some(h) if u_max(h, d_max) <= reach => {
                    width * (h.s.c.len() + h.p.c.len()) as f64 * HARMONIC_NS
                }
                _ => width * DIRECT_TEXEL_NS,
            })
            .sum();
        reach / du * TABLE_SAMPLE_NS + rows_cost
    };
    let reach = rows
        .iter()
        .flatten()
        .map(|h| u_max(h, d_max))
        .chain([0.0])
        .min_by(|a, b| cost(*a).total_cmp(&cost(*b)))
        .expect("at least the empty table");
    for h in &mut rows {
        if h.as_ref().is_some_and(|h| u_max(h, d_max) > reach) {
            *h = None;
        }
    }
    rows
}

/// The largest u that these rows read, over the spec's thickness range.
pub fn u_max_of(rows: &[Option<Polarised<Harmonics>>], spec: &LutSpec) -> f64 {
    rows.iter().flatten().map(|h| u_max(h, spec.thickness_nm.1)).fold(0.0, f64::max)
}

/// The largest u either polarisation's harmonics read at thickness `d_nm`.
fn u_max(h: &Polarised<Harmonics>, d_nm: f64) -> f64 {
    h.s.u_max(d_nm).max(h.p.u_max(d_nm))
}

/// sinc(x) = sin(x) / x and its first two derivatives, from x, cos x and sin x; Taylor series
/// near 0, where the closed forms cancel.
fn sinc_and_derivatives(x: f64, cos_x: f64, sin_x: f64) -> [f64; 3] {
    if x < 0.05 {
        let x2 = x * x;
        [
            1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0)),
            -x / 3.0 * (1.0 - x2 / 10.0 * (1.0 - x2 / 28.0)),
            -1.0 / 3.0 + x2 / 10.0 - x2 * x2 / 168.0,
        ]
    } else {
        let inv_x = x.recip();
        let s0 = sin_x * inv_x;
        let s1 = (cos_x - s0) * inv_x;
        [s0, s1, -s0 - 2.0 * s1 * inv_x]
    }
}

/// Quintic Hermite basis on [0, 1]: weights of p(0), p'(0), p''(0), p(1), p'(1), p''(1).
fn hermite_quintic(t: f64) -> [f64; 6] {
    let (t2, t3) = (t * t, t * t * t);
    let (t4, t5) = (t3 * t, t3 * t2);
    [
        1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5,
        t - 6.0 * t3 + 8.0 * t4 - 3.0 * t5,
        0.5 * (t2 - 3.0 * t3 + 3.0 * t4 - t5),
        10.0 * t3 - 15.0 * t4 + 6.0 * t5,
        -4.0 * t3 + 7.0 * t4 - 3.0 * t5,
        0.5 * (t3 - 2.0 * t4 + t5),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::airy::FilmStack;
    use crate::Illuminant;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn quintic_hermite_reproduces_a_quintic() {
        let p =
            |t: f64| [1.0 - 2.0 * t + 3.0 * t.powi(4) - t.powi(5), -2.0 + 12.0 * t.powi(3) - 5.0 * t.powi(4)];
        let p2 = |t: f64| 36.0 * t * t - 20.0 * t.powi(3);
        for t in [0.0, 0.1, 0.5, 0.77, 1.0] {
            let h = hermite_quintic(t);
            let got = h[0] * p(0.0)[0]
                + h[1] * p(0.0)[1]
                + h[2] * p2(0.0)
                + h[3] * p(1.0)[0]
                + h[4] * p(1.0)[1]
                + h[5] * p2(1.0);
            assert!((got - p(t)[0]).abs() < 1e-14, "{t}: {got}");
        }
    }

    #[test]
    fn sinc_series_and_closed_forms_meet() {
        for x in [0.0499999, 0.05] {
            let a = sinc_and_derivatives(x, x.cos(), x.sin());
            let b = sinc_and_derivatives(x + 1e-9, (x + 1e-9).cos(), (x + 1e-9).sin());
            for k in 0..3 {
                assert!((a[k] - b[k]).abs() < 1e-9, "{x} {k}: {a:?} {b:?}");
            }
        }
    }

    /// The transform against the direct sum: each within TAYLOR_TOLERANCE per unit of absolute
    /// weight of Eq. 8 summed exactly, so within twice that of each other.
    #[test]
    fn transform_equals_the_direct_sum_within_its_bound() {
        let spectrum = Spectrum::reference(Illuminant::D65);
        let weight_abs: DVec3 = spectrum.samples.iter().map(|s| s.rgb_weight.abs()).sum();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(12);
        let d_max = 4000.0;
        let u_max = MAX_HARMONICS as f64 * 4.0 * std::f64::consts::PI * 3.0 * d_max;
        let transform = SpectralTransform::new(&spectrum, u_max);
        let (mut worst, mut used) = (0.0f64, 0);
        for _ in 0..3000 {
            let stack = FilmStack {
                eta_outer: rng.random_range(1.0..1.6),
                eta_film: rng.random_range(1.0..3.0),
                eta_inner: rng.random_range(1.0..2.0),
            };
            let cos_theta_1: f64 = rng.random_range(0.0..=1.0);
            let d_nm = rng.random_range(0.0..d_max) * rng.random_range(0.0..1.0);
            let film = stack.at(cos_theta_1);
            let Some(h) = Harmonics::new(&film) else { continue };
            let Some(got) = transform.film_rgb(&h, d_nm) else { continue };
            used += 1;
            let want = spectrum.film_rgb_at(&film, d_nm);
            let error = ((got - want).abs() / weight_abs).max_element();
            assert!(error <= 2.0 * TAYLOR_TOLERANCE, "{stack:?} cos {cos_theta_1} d {d_nm}: {got} vs {want}");
            worst = worst.max(error);
        }
        eprintln!("transform against the direct sum: {used} films, worst {worst:.2e} per unit weight");
        assert!(used > 2000, "{used}");
    }
}
