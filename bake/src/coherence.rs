//! Where thick films become colourless (MODEL.md, Eq. 24): the thickness past which a film stays
//! within dE2000 `INCOHERENT_DE` of its incoherent sum (Eq. 7) at every angle of a table, so that
//! the table's thickness axis can stop there and hand thicker films the incoherent sum.
//!
//! The spectral density is piecewise linear in wavenumber (Eq. 8), so its transform is
//! F_c(u) = -(1 / u^2) sum_j s_j e^{i u kappa_j} exactly, s_j the jumps of its slope at the nodes
//! (`kinks::Kinks`). A film's colour leaves the incoherent sum by Re[sum_m C_m F_c(m u_1)] (Eq. 20), at most
//! sum_m |C_m| E_c(m u_1) with E_c(u) = max |F_c| from u on: sampled densely up to the u where
//! sum_j |s_j| / u^2 is negligible, bounded by it beyond. The bound falls with thickness, so the
//! limit is found by bisection, row by row.

use crate::airy::FilmStack;
use crate::kinks::Kinks;
use crate::lut::LutSpec;
use crate::spectral::{SpectralSample, Spectrum};
use crate::Polarised;
use glam::DVec3;
use rayon::prelude::*;
use std::sync::{Arc, Mutex};

/// How close to the incoherent sum a film must stay, in dE2000, for the table to stop.
pub const INCOHERENT_DE: f64 = 0.01;

/// Thinnest and thickest film the limit is looked for between, nm.
const SEARCH_NM: (f64, f64) = (1.0e3, 1.0e7);

/// What the envelope may leave unaccounted per channel beyond its samples (the far bound), and
/// what a truncated harmonic series may: far below a colour difference of INCOHERENT_DE.
const NEGLIGIBLE: f64 = 1e-7;

/// A spectrum's samples and the envelope built for them.
type Built = (Vec<SpectralSample>, Option<Arc<Envelope>>);

/// The envelopes E_c of a spectrum's transform.
pub struct Envelope {
    /// Sample spacing in u, and max |F_c| from each sample on.
    du: f64,
    tail_max: Vec<DVec3>,
    /// `relative` at the samples.
    tail_relative: Vec<f64>,
    /// sum_j |s_j| per channel: |F_c(u)| <= kinks / u^2 beyond the samples.
    kinks: DVec3,
    /// sum |w_c|, the bound of |F_c| anywhere.
    weight_abs: DVec3,
}

impl Envelope {
    /// The envelope of `spectrum`'s transform, built once a process for each spectrum: a
    /// renderer's start-up asks for it to size its table (`sizing::coherent_range`) and again to
    /// bake it. None for a spectrum of points (no density, so no decay).
    pub fn of(spectrum: &Spectrum) -> Option<Arc<Envelope>> {
        static BUILT: Mutex<Vec<Built>> = Mutex::new(Vec::new());
        let mut built = BUILT.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        if let Some((_, envelope)) = built.iter().find(|(samples, _)| *samples == spectrum.samples) {
            return envelope.clone();
        }
        let envelope = Envelope::up_to(spectrum, f64::INFINITY).map(Arc::new);
        built.push((spectrum.samples.clone(), envelope.clone()));
        envelope
    }

    /// The envelope sampled only up to `u_max` (and bounded by sum |s_j| / u^2 beyond): all that
    /// a table whose harmonics read no further needs, at a fraction of `of`'s cost.
    pub fn up_to(spectrum: &Spectrum, u_max: f64) -> Option<Envelope> {
        let kinks = Kinks::of(spectrum)?;
        let kinks_abs = kinks.abs_sum();
        let weight_abs: DVec3 = spectrum.samples.iter().map(|s| s.rgb_weight.abs()).sum();
        let (lo, hi) = kinks.span();
        // |F_c| turns at most as fast as the density's half-span: an eighth of a turn a sample.
        let du = std::f64::consts::PI / 8.0 / (0.5 * (hi - lo));
        let u_far = (kinks_abs.max_element() / NEGLIGIBLE).sqrt().min(u_max.max(du));
        let n = (u_far / du).ceil() as usize + 1;
        let magnitudes: Vec<DVec3> = kinks
            .sums::<1>(0.5 * (hi + lo), du, n)
            .into_iter()
            .enumerate()
            .map(|(i, [sum])| {
                let u = i as f64 * du;
                // The kink form cancels near u = 0, where |F_c| is anyway near sum |w_c|.
                if u * (hi - lo) < 50.0 {
                    weight_abs
                } else {
                    DVec3::from_array(sum.map(|s| s.norm())) / (u * u)
                }
            })
            .collect();
        let mut tail_max = magnitudes;
        let mut running = kinks_abs / (u_far * u_far);
        for m in tail_max.iter_mut().rev() {
            running = running.max(*m);
            *m = running;
        }
        let tail_relative = tail_max.iter().map(|e| (*e / weight_abs).max_element().min(1.0)).collect();
        Some(Envelope { du, tail_max, tail_relative, kinks: kinks_abs, weight_abs })
    }

    /// max_c E_c(u) / sum |w_c|: how far |F_c| has decayed from u on, relative to its bound anywhere.
    pub fn relative(&self, u: f64) -> f64 {
        // `as usize` truncates and saturates at 0: the floor, without a call to libm's floor.
        let i = (u / self.du) as usize;
        match self.tail_relative.get(i) {
            Some(&e) => e,
            None => (self.kinks / (u * u) / self.weight_abs).max_element().min(1.0),
        }
    }

    /// E_c(u): at least max |F_c(u')| over u' >= u, per channel.
    pub fn at(&self, u: f64) -> DVec3 {
        let i = (u / self.du) as usize;
        match self.tail_max.get(i) {
            Some(&e) => e,
            None => self.kinks / (u * u),
        }
    }
}

/// The thickness, nm, past which every row of `spec` (its stack, at each of its angles) stays
/// within INCOHERENT_DE of the incoherent sum for s and for p light, under `spectrum`; None where
/// no film up to SEARCH_NM.1 does (or the spectrum is one of points).
pub fn coherence_limit(spec: &LutSpec, spectrum: &Spectrum, envelope: &Envelope) -> Option<f64> {
    let rows = row_limits(spec, spectrum, envelope);
    rows.into_iter().try_fold(SEARCH_NM.0, |limit, row| row.map(|d| limit.max(d)))
}

/// `coherence_limit` of each row of `spec` alone.
pub fn row_limits(spec: &LutSpec, spectrum: &Spectrum, envelope: &Envelope) -> Vec<Option<f64>> {
    (0..spec.height)
        .into_par_iter()
        .map(|row| {
            let film = spec.stack.at(spec.cos_at(row));
            let Some((phase_per_nm, s, p)) = film.propagating() else {
                // Grazing, bare or evanescent: no fringes, only a monotone decay to the limit.
                let limit = incoherent(&spec.stack, spec.cos_at(row)).map(DVec3::splat);
                return bisect(|d_nm| {
                    let rgb = spectrum.film_rgb_polarised_at(&film, d_nm);
                    spectrum.delta_e(rgb.s, limit.s).max(spectrum.delta_e(rgb.p, limit.p)) <= INCOHERENT_DE
                });
            };
            let far = |d_nm: f64| {
                [s, p].iter().all(|series| {
                    let (b, q) = series.fourier();
                    let incoherent = DVec3::splat(series.incoherent());
                    let off = deviation_bound(envelope, 2.0 * b.norm(), q.norm(), phase_per_nm * d_nm);
                    corners(off)
                        .iter()
                        .all(|&off| spectrum.delta_e(incoherent, incoherent + off) <= INCOHERENT_DE)
                })
            };
            bisect(far)
        })
        .collect()
}

/// The coherence limit over several stacks laid out alike (a renderer's LUT layers): the largest.
pub fn coherence_limit_of(spec: &LutSpec, stacks: &[FilmStack], spectrum: &Spectrum) -> Option<f64> {
    let envelope = Envelope::of(spectrum)?;
    stacks.iter().try_fold(0.0f64, |limit, &stack| {
        coherence_limit(&LutSpec { stack, ..*spec }, spectrum, &envelope).map(|d| limit.max(d))
    })
}

/// sum_m |C_m| E_c(m u_1) with |C_m| = c_1 |q|^(m-1), until the rest is NEGLIGIBLE: past m it
/// weighs at most c_1 |q|^m / (1 - |q|) times E_c(m u_1), and E_c falls as 1 / u^2 far out.
fn deviation_bound(envelope: &Envelope, c_1: f64, q_abs: f64, u_1: f64) -> DVec3 {
    let mut sum = DVec3::ZERO;
    let mut c_m = c_1;
    for m in 1..=1_000_000u32 {
        let e = envelope.at(m as f64 * u_1);
        sum += e * c_m;
        c_m *= q_abs;
        let rest = c_m / (1.0 - q_abs) * e.max_element();
        if rest < NEGLIGIBLE {
            return sum;
        }
    }
    sum + envelope.weight_abs * (c_m / (1.0 - q_abs))
}

/// The eight sign combinations of a deviation per channel.
fn corners(off: DVec3) -> [DVec3; 8] {
    std::array::from_fn(|k| {
        DVec3::new(
            if k & 1 == 0 { off.x } else { -off.x },
            if k & 2 == 0 { off.y } else { -off.y },
            if k & 4 == 0 { off.z } else { -off.z },
        )
    })
}

/// The smallest thickness in SEARCH_NM from which `far` holds on, to 1% (it holds from some
/// thickness on, since the bound falls with d), or None.
fn bisect(far: impl Fn(f64) -> bool) -> Option<f64> {
    let (mut lo, mut hi) = SEARCH_NM;
    if far(lo) {
        return Some(lo);
    }
    if !far(hi) {
        return None;
    }
    while hi > 1.01 * lo {
        let mid = (lo * hi).sqrt();
        if far(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// The incoherent reflectance of a film at one angle for s and p light (Eq. 7): what a film far
/// thicker than its coherence limit reflects. Grazing light is reflected whole; an evanescent film
/// thick enough to stop the wave reflects as its outer face alone, totally.
pub fn incoherent(stack: &FilmStack, cos_theta_1: f64) -> Polarised {
    let film = stack.at(cos_theta_1);
    match film.propagating() {
        Some((_, s, p)) => Polarised { s: s.incoherent(), p: p.incoherent() },
        None => film.reflectance(f64::INFINITY, 500.0, 0.0),
    }
}
