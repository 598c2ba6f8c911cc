//! The spectral sum as a Fourier transform of the spectrum (MODEL.md, Eq. 19-22). The indices are
//! non-dispersive, so at one angle the Fourier coefficients of the Airy reflectance in the phase
//! (Eq. 6) do not depend on the wavelength: a film's colour is a short sum over harmonics m of one
//! complex function F_c(u) per colour channel, read at u = m phase_per_nm d. F_c depends on the
//! spectrum alone and is tabulated once, with the hat mean of Eq. 8 folded in. Truncation and
//! interpolation are bounded, so that a colour is within TAYLOR_TOLERANCE (per unit of the
//! channel's absolute weight) of Eq. 8 summed exactly, as the direct sum is.

use crate::airy::{AirySeries, FilmAtAngle, Hat, Polarised, TAYLOR_TOLERANCE};
use crate::coherence::Envelope;
use crate::kinks::Kinks;
use crate::lut::LutSpec;
use crate::spectral::{DirectSum, Spectrum};
use glam::DVec3;
use num_complex::Complex64;
use rayon::prelude::*;
use std::sync::Arc;

/// Most harmonics a film's series is kept to. Near grazing incidence (|q| -> 1) thin films need
/// more, and are summed directly; thick ones need fewer, as the transform has decayed where their
/// later harmonics read it (Eq. 21).
pub const MAX_HARMONICS: usize = 256;

/// Largest sum of |C_m| that the table's interpolation bound is sized for (Eq. 22); a film with a
/// larger one (a sharp fringe near grazing incidence) is summed directly.
const MAX_COEFFICIENT_SUM: f64 = 64.0;

/// The wavelength-free Fourier coefficients of one polarisation's reflectance, one film at one
/// angle (Eq. 20): C_m = 2 B q^(m-1), a geometric series, so that nothing is stored per harmonic.
#[derive(Clone, Copy, Debug)]
pub struct Harmonics {
    /// The incoherent reflectance A0 (Eq. 7).
    pub incoherent: f64,
    /// 4 pi n2 cos(theta_2): harmonic m of a film of thickness d is read at u = m phase_per_nm d.
    pub phase_per_nm: f64,
    b: Complex64,
    q: Complex64,
    abs_q: f64,
    /// sum_{m >= 1} |C_m| = 2 |B| / (1 - |q|): the rest after M harmonics is this times |q|^M (Eq. 21).
    abs_sum: f64,
    /// The harmonics that leave a rest within TAYLOR_TOLERANCE / 2 without the envelope, at most
    /// MAX_HARMONICS: no count is larger.
    series: usize,
}

impl Harmonics {
    /// The harmonics of s light and of p light; None for a film without a real phase (grazing
    /// incidence, evanescent film).
    pub fn of(film: &FilmAtAngle) -> Option<Polarised<Harmonics>> {
        let (phase_per_nm, s, p) = film.propagating()?;
        let one = |series: &AirySeries| {
            // R = A0 + 2 Re[B sum_m q^(m-1) e^{i m delta}] (Eq. 6): C_m takes the 2.
            let (b, q) = series.fourier();
            let (b, abs_q) = (2.0 * b, q.norm());
            let abs_sum = b.norm() / (1.0 - abs_q);
            let (mut rest, mut length) = (abs_sum, 0);
            while rest > 0.5 * TAYLOR_TOLERANCE && length < MAX_HARMONICS {
                rest *= abs_q;
                length += 1;
            }
            Harmonics { incoherent: series.incoherent(), phase_per_nm, b, q, abs_q, abs_sum, series: length }
        };
        Some(Polarised { s: one(&s), p: one(&p) })
    }

    /// How many harmonics a film with u_1 = phase_per_nm d needs (Eq. 21): the first M after which
    /// the rest, read where |F_c| is at most `envelope`'s bound from (M + 1) u_1 on (or its weight
    /// without one), is within TAYLOR_TOLERANCE / 2 per unit of weight. None where more than
    /// MAX_HARMONICS would be needed or their sum of |C_m| is beyond the table's interpolation
    /// bound (Eq. 22).
    pub fn count_at(&self, u_1: f64, envelope: Option<&Envelope>) -> Option<usize> {
        // Both factors fall with m, so the first M is found by bisection, at most `series` deep.
        let (mut m, mut end) = (0, self.series + 1);
        while m < end {
            let mid = (m + end) / 2;
            if self.within(mid, u_1, envelope) {
                end = mid;
            } else {
                m = mid + 1;
            }
        }
        self.checked(m)
    }

    /// Whether the rest after m harmonics is within TAYLOR_TOLERANCE / 2 (Eq. 21).
    fn within(&self, m: usize, u_1: f64, envelope: Option<&Envelope>) -> bool {
        let decay = envelope.map_or(1.0, |e| e.relative((m + 1) as f64 * u_1));
        self.abs_sum * self.abs_q.powi(m as i32) * decay <= 0.5 * TAYLOR_TOLERANCE
    }

    /// The count m if the table serves it: at most `series`, and a sum of |C_m| within the
    /// interpolation bound (Eq. 22).
    fn checked(&self, m: usize) -> Option<usize> {
        let prefix = self.abs_sum * (1.0 - self.abs_q.powi(m as i32));
        (m <= self.series && prefix <= MAX_COEFFICIENT_SUM).then_some(m)
    }
}

/// `Harmonics::count_at` for films of growing thickness, as along a row of a LUT: both factors
/// of Eq. 21 fall as u_1 grows, so a film needs no more harmonics than a thinner one, and each
/// count is found by stepping down from the last instead of by a bisection.
pub struct RowCounts<'a> {
    harmonics: &'a Harmonics,
    envelope: Option<&'a Envelope>,
    /// The last film's first m within the bound (`series` + 1 where none is), and its u_1.
    last: Option<(usize, f64)>,
}

impl<'a> RowCounts<'a> {
    pub fn new(harmonics: &'a Harmonics, envelope: Option<&'a Envelope>) -> Self {
        RowCounts { harmonics, envelope, last: None }
    }

    /// `count_at(u_1)`, u_1 at least the last call's.
    pub fn at(&mut self, u_1: f64) -> Option<usize> {
        let h = self.harmonics;
        let mut m = match self.last {
            Some((m, last_u_1)) => {
                assert!(u_1 >= last_u_1, "RowCounts takes films of growing thickness");
                m
            }
            None => h.series + 1,
        };
        while m > 0 && h.within(m - 1, u_1, self.envelope) {
            m -= 1;
        }
        self.last = Some((m, u_1));
        h.checked(m)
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
    /// Where |F_c| has decayed, for tables of thick films: their later harmonics are dropped.
    envelope: Option<Arc<Envelope>>,
}

impl SpectralTransform {
    /// The table for `spectrum` over u in [0, u_max], truncating series by `envelope` if given.
    /// From the density's kinks (`kinks::Kinks`) at u > 0, where G_c = -S_0,c / u^2 and its
    /// derivatives follow from the kink sums S_p,c; at u = 0 from the density's moments.
    pub fn new(spectrum: &Spectrum, u_max: f64, envelope: Option<Arc<Envelope>>) -> Self {
        let kinks = Kinks::of(spectrum).expect("a transform's spectrum has bins (Eq. 8)");
        let bins = bins(spectrum);
        let (kappa_0, du) = table_layout(&bins);
        let n = (u_max.max(0.0) / du).ceil() as usize + 2;
        // M_p,c = integral of rho_c (kappa - kappa_0)^p, from each hat's E[t] and E[t^2] about its node.
        let mut moments = [DVec3::ZERO; 3];
        for (kappa, hat, w) in &bins {
            let [m1, m2, ..] = hat.low_moments();
            let x = kappa - kappa_0;
            moments[0] += *w;
            moments[1] += *w * (x + m1);
            moments[2] += *w * (x * x + 2.0 * x * m1 + m2);
        }
        let i = Complex64::i();
        let table: Vec<[[Complex64; 3]; 3]> = kinks
            .sums::<3>(kappa_0, du, n)
            .into_iter()
            .enumerate()
            .map(|(j, [s0, s1, s2])| {
                let u = j as f64 * du;
                let (u2, u3) = (u * u, u * u * u);
                std::array::from_fn(|c| {
                    if j == 0 {
                        let [m0, m1, m2] = moments.map(|m| m[c]);
                        return [Complex64::new(m0, 0.0), i * (m1 * du), Complex64::new(-m2 * du * du, 0.0)];
                    }
                    let g = -s0[c] / u2;
                    let g1 = 2.0 * s0[c] / u3 - i * s1[c] / u2;
                    let g2 = -6.0 * s0[c] / (u2 * u2) + 4.0 * i * s1[c] / u3 + s2[c] / u2;
                    [g, g1 * du, g2 * (du * du)]
                })
            })
            .collect();
        SpectralTransform { kappa_0, du, table, white: moments[0], envelope }
    }

    /// The table for every film a LUT of this spec tabulates by the transform (`lut_rows`).
    pub fn for_lut(spec: &LutSpec, spectrum: &Spectrum) -> Self {
        let envelope = envelope_for(spec, spectrum);
        let (_, reach) = lut_rows(spec, spectrum, envelope.as_deref(), &vec![spec.width; spec.height]);
        SpectralTransform::new(spectrum, reach, envelope)
    }

    /// The direct sum's colour within its own bound (Eq. 20 where the film's harmonics allow,
    /// the direct sum itself elsewhere), for a transform built from `sum`'s spectrum.
    pub fn film_rgb_or_sum(&self, sum: &DirectSum, film: &FilmAtAngle, d_nm: f64) -> Polarised<DVec3> {
        Harmonics::of(film)
            .and_then(|h| self.film_rgb_polarised(&h, d_nm))
            .unwrap_or_else(|| sum.film_rgb_polarised_at(film, d_nm))
    }

    /// Largest u the table reaches.
    pub fn u_max(&self) -> f64 {
        (self.table.len() - 2) as f64 * self.du
    }

    /// The colours of s and of p light reflected by a film of thickness `d_nm` > 0 (Eq. 20); None
    /// where its harmonics are more than the table serves or read beyond it.
    pub fn film_rgb_polarised(
        &self,
        harmonics: &Polarised<Harmonics>,
        d_nm: f64,
    ) -> Option<Polarised<DVec3>> {
        let envelope = self.envelope.as_deref();
        self.film_rgbs_counted(harmonics, d_nm, |u_1| {
            Some([harmonics.s.count_at(u_1, envelope)?, harmonics.p.count_at(u_1, envelope)?])
        })
    }

    /// `film_rgb_polarised` at each of `thickness_nm`, which must grow (a row of a LUT), the
    /// harmonics counted by `RowCounts`.
    pub fn film_rgb_polarised_along(
        &self,
        harmonics: &Polarised<Harmonics>,
        thickness_nm: &[f64],
    ) -> Vec<Option<Polarised<DVec3>>> {
        let envelope = self.envelope.as_deref();
        let (mut s, mut p) = (RowCounts::new(&harmonics.s, envelope), RowCounts::new(&harmonics.p, envelope));
        thickness_nm
            .iter()
            .map(|&d_nm| self.film_rgbs_counted(harmonics, d_nm, |u_1| Some([s.at(u_1)?, p.at(u_1)?])))
            .collect()
    }

    /// `film_rgbs` of s and of p light, the harmonics of each counted by `counts(u_1)`.
    fn film_rgbs_counted(
        &self,
        harmonics: &Polarised<Harmonics>,
        d_nm: f64,
        counts: impl FnOnce(f64) -> Option<[usize; 2]>,
    ) -> Option<Polarised<DVec3>> {
        if d_nm.is_nan() || d_nm <= 0.0 {
            return None;
        }
        let u_1 = harmonics.s.phase_per_nm * d_nm;
        let counts = counts(u_1)?;
        self.film_rgbs([&harmonics.s, &harmonics.p], u_1, counts).map(|[s, p]| Polarised { s, p })
    }

    /// Linear reflectance factors of a film with u_1 = phase_per_nm d > 0 (Eq. 20) for several
    /// lights (the same phase_per_nm), `counts` harmonics each: A0 F_c(0) + Re[sum_m C_m F_c(m u_1)].
    /// Each harmonic's table read, the costly part, serves them all; each light's sum is the same
    /// as on its own. None where the harmonics read beyond the table.
    fn film_rgbs<const N: usize>(
        &self,
        harmonics: [&Harmonics; N],
        u_1: f64,
        counts: [usize; N],
    ) -> Option<[DVec3; N]> {
        if counts.into_iter().max().unwrap_or(0) as f64 * u_1 > self.u_max() {
            return None;
        }
        // C_m e^{i m u_1 kappa_0}, with the factor taken out of G, advances by one multiplication
        // per m: by q e^{i u_1 kappa_0}.
        let shift_1 = Complex64::from_polar(1.0, u_1 * self.kappa_0);
        let k = harmonics.map(|h| h.b * shift_1);
        let step = harmonics.map(|h| h.q * shift_1);
        let rgb = self.harmonic_sums(u_1, counts, k, step);
        let mut out = [DVec3::ZERO; N];
        for ((o, rgb), h) in out.iter_mut().zip(rgb).zip(harmonics) {
            *o = self.white * h.incoherent + DVec3::from_array(rgb);
        }
        Some(out)
    }

    /// Re[sum_m C_m F_c(m u_1)] of Eq. 20 per light and channel, for `counts` harmonics each: C_m
    /// e^{i m u_1 kappa_0} is `k` at m = 1 and advances by `step`. Compiled for AVX2 as well where
    /// the CPU has it (without FMA, so that the values are the same on either path).
    fn harmonic_sums<const N: usize>(
        &self,
        u_1: f64,
        counts: [usize; N],
        k: [Complex64; N],
        step: [Complex64; N],
    ) -> [[f64; 3]; N] {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has just been found to support AVX2.
            return unsafe { self.harmonic_sums_avx2(u_1, counts, k, step) };
        }
        self.harmonic_sums_body(u_1, counts, k, step)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn harmonic_sums_avx2<const N: usize>(
        &self,
        u_1: f64,
        counts: [usize; N],
        k: [Complex64; N],
        step: [Complex64; N],
    ) -> [[f64; 3]; N] {
        self.harmonic_sums_body(u_1, counts, k, step)
    }

    #[inline(always)]
    fn harmonic_sums_body<const N: usize>(
        &self,
        u_1: f64,
        counts: [usize; N],
        mut k: [Complex64; N],
        step: [Complex64; N],
    ) -> [[f64; 3]; N] {
        let most = counts.into_iter().max().unwrap_or(0);
        let mut rgb = [[0.0; 3]; N];
        let x_1 = u_1 / self.du;
        // The table positions and Hermite weights of a block of harmonics first, none waiting on
        // another, then their reads and sums.
        const BLOCK: usize = 8;
        for m_0 in (0..most).step_by(BLOCK) {
            let mut j = [0; BLOCK];
            let mut h = [[0.0; 6]; BLOCK];
            for b in 0..BLOCK {
                let x = (m_0 + b + 1) as f64 * x_1;
                j[b] = x as i64;
                h[b] = hermite_quintic(x - j[b] as f64);
            }
            for b in 0..BLOCK.min(most - m_0) {
                let m = m_0 + b;
                let (g_a, g_b) = (&self.table[j[b] as usize], &self.table[j[b] as usize + 1]);
                let h = &h[b];
                // G_c at x per channel, then Re[k G_c] for each light that still reads it.
                let g: [Complex64; 3] = std::array::from_fn(|c| {
                    let (a, b) = (&g_a[c], &g_b[c]);
                    a[0] * h[0] + a[1] * h[1] + a[2] * h[2] + b[0] * h[3] + b[1] * h[4] + b[2] * h[5]
                });
                for (((out, k), step), &count) in rgb.iter_mut().zip(&mut k).zip(&step).zip(&counts) {
                    if m < count {
                        for (o, g) in out.iter_mut().zip(&g) {
                            *o += k.re * g.re - k.im * g.im;
                        }
                    }
                    *k *= step;
                }
            }
        }
        rgb
    }
}

/// Each spectral sample's node kappa_j and hat (Eq. 8), and its RGB weight.
fn bins(spectrum: &Spectrum) -> Vec<(f64, Hat, DVec3)> {
    spectrum
        .samples
        .iter()
        .map(|s| {
            let (kappa, hat) = Hat::new(s.lambda_nm, s.bin_nm);
            (kappa, hat, s.rgb_weight)
        })
        .collect()
}

/// The middle of the bins' span in kappa and the table spacing (Eq. 22): the sixth derivative of
/// G_c is at most half_span^6 sum|w_c|, so the quintic Hermite error is at most
/// sqrt(2) (half_span du / 2)^6 / 720 per unit of weight; with sum |C_m| up to MAX_COEFFICIENT_SUM
/// that is TAYLOR_TOLERANCE / 2.
fn table_layout(bins: &[(f64, Hat, DVec3)]) -> (f64, f64) {
    let lo = bins.iter().map(|b| b.0 - b.1.below).fold(f64::INFINITY, f64::min);
    let hi = bins.iter().map(|b| b.0 + b.1.above).fold(0.0, f64::max);
    let (kappa_0, half_span) = (0.5 * (hi + lo), 0.5 * (hi - lo));
    let per_unit = 0.5 * TAYLOR_TOLERANCE / MAX_COEFFICIENT_SUM;
    (kappa_0, 2.0 / half_span * (per_unit * 720.0 / std::f64::consts::SQRT_2).powf(1.0 / 6.0))
}

/// What the parts of a bake cost on one core, in ns (release build, this project's 2-core
/// machine; only their ratios matter): a sample of the table, a harmonic of a texel, a texel of
/// the direct sum. Measured by `RAYON_NUM_THREADS=1 cargo bench -p thinfilm-bake --bench bake -- parts`.
const TABLE_SAMPLE_NS: f64 = 2.43e3;
const HARMONIC_NS: f64 = 17.5;
const DIRECT_TEXEL_NS: f64 = 16.8e3;
/// A texel of the direct sum on its own, without the row's stepped phasors.
const LONE_TEXEL_NS: f64 = 27.3e3;

/// Whether a table's films reach past `sizing::COHERENCE_SEARCH_FROM_NM`, where its rows may end
/// in the incoherent sum (Eq. 24).
pub fn of_thick_films(spec: &LutSpec) -> bool {
    spec.thickness_nm.1 > crate::sizing::COHERENCE_SEARCH_FROM_NM
}

/// The envelope that truncates a table's series (Eq. 21): that of `Envelope::of`, which sizing
/// builds anyway, for tables of thick films; for thinner ones the envelope up to the farthest
/// any harmonic can read, MAX_HARMONICS u_1 of the thickest film at normal incidence.
pub fn envelope_for(spec: &LutSpec, spectrum: &Spectrum) -> Option<Arc<Envelope>> {
    if of_thick_films(spec) {
        return Envelope::of(spectrum);
    }
    let phase_per_nm = 4.0 * std::f64::consts::PI * spec.stack.eta_film;
    Envelope::up_to(spectrum, MAX_HARMONICS as f64 * phase_per_nm * spec.thickness_nm.1).map(Arc::new)
}

/// The harmonics of each row of a LUT of this spec, None where the row is summed directly, and
/// the u the transform's table must reach, for the first `columns[row]` texels of each row. In a
/// transform row, the thinnest films that need more harmonics than are kept are summed directly
/// with the row's stepped phasors (`bake::transform_row`), and a later texel that needs too many
/// or reads beyond the reach is summed on its own. The reach is chosen among the rows' own to
/// minimise a cost model of measured per-sample, per-harmonic and per-texel times: a row whose
/// harmonics read far (thick films at low angles, small tables) is summed directly instead of
/// extending the table for it.
pub fn lut_rows(
    spec: &LutSpec,
    spectrum: &Spectrum,
    envelope: Option<&Envelope>,
    columns: &[usize],
) -> (Vec<Option<Polarised<Harmonics>>>, f64) {
    let rows: Vec<Option<Polarised<Harmonics>>> = (0..spec.height)
        .map(|row| {
            let film = spec.stack.at(spec.cos_at(row));
            Harmonics::of(&film)
        })
        .collect();
    let thickness: Vec<f64> = (0..spec.width).map(|i| spec.thickness_at(i)).collect();
    // Per row, each texel's reach by the transform and what the transform saves on it, in order
    // of reach (infinite: summed directly), and the row's cost without the transform.
    let needs: Vec<Option<(Vec<f64>, Vec<f64>)>> = rows
        .par_iter()
        .zip(columns)
        .map(|(h, &columns)| {
            let h = h.as_ref()?;
            let mut leading = true;
            let (mut count_s, mut count_p) = (RowCounts::new(&h.s, envelope), RowCounts::new(&h.p, envelope));
            let mut texels: Vec<(f64, f64, f64)> = thickness[..columns]
                .iter()
                .map(|&d| {
                    let u_1 = h.s.phase_per_nm * d;
                    match (count_s.at(u_1), count_p.at(u_1)) {
                        (Some(m_s), Some(m_p)) if d > 0.0 => {
                            leading = false;
                            (m_s.max(m_p) as f64 * u_1, (m_s + m_p) as f64 * HARMONIC_NS, LONE_TEXEL_NS)
                        }
                        _ => (f64::INFINITY, 0.0, if leading { DIRECT_TEXEL_NS } else { LONE_TEXEL_NS }),
                    }
                })
                .collect();
            texels.sort_by(|a, b| a.0.total_cmp(&b.0));
            // Reaches, and the cost of the row if the table reaches each: the texels within it by
            // the transform, the rest summed directly.
            let reach: Vec<f64> = texels.iter().map(|t| t.0).collect();
            let mut cost = vec![texels.iter().map(|t| t.2).sum::<f64>(); texels.len() + 1];
            for (k, t) in texels.iter().enumerate() {
                cost[k + 1] = cost[k] - t.2 + t.1;
            }
            Some((reach, cost))
        })
        .collect();
    let (_, du) = table_layout(&bins(spectrum));
    let direct_row = |columns: usize| columns as f64 * DIRECT_TEXEL_NS;
    let row_cost = |need: &Option<(Vec<f64>, Vec<f64>)>, columns: usize, reach: f64| match need {
        Some((reaches, cost)) => cost[reaches.partition_point(|&r| r <= reach)].min(direct_row(columns)),
        None => direct_row(columns),
    };
    let cost = |reach: f64| {
        reach / du * TABLE_SAMPLE_NS
            + needs.iter().zip(columns).map(|(n, &c)| row_cost(n, c, reach)).sum::<f64>()
    };
    // Candidates: each row's reach at a few quantiles of its texels, each costed once, on every core.
    let candidates: Vec<f64> = needs
        .iter()
        .flatten()
        .flat_map(|(reaches, _)| {
            let finite = reaches.partition_point(|r| r.is_finite());
            [0.25, 0.5, 0.75, 0.9, 1.0]
                .map(|f| (finite > 0).then(|| reaches[((finite - 1) as f64 * f) as usize]))
        })
        .flatten()
        .chain([0.0])
        .collect();
    let costs: Vec<f64> = candidates.par_iter().map(|&reach| cost(reach)).collect();
    let (&reach, _) =
        candidates.iter().zip(&costs).min_by(|a, b| a.1.total_cmp(b.1)).expect("at least the empty table");
    let rows = rows
        .into_iter()
        .zip(needs.iter().zip(columns))
        .map(|(h, (need, &c))| h.filter(|_| row_cost(need, c, reach) < direct_row(c)))
        .collect();
    (rows, reach)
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

    /// Counting along a row of growing films gives `count_at`'s counts, with and without an
    /// envelope, at angles from grazing to normal incidence.
    #[test]
    fn row_counts_are_the_counts() {
        let spectrum = Spectrum::reference(Illuminant::D65);
        let spec = LutSpec::soap_default();
        let envelope = envelope_for(&spec, &spectrum);
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let mut counted = 0;
        for cos_theta_1 in (1..=64).map(|i| (i as f64 / 64.0).powi(2)) {
            let Some(h) = Harmonics::of(&spec.stack.at(cos_theta_1)) else { continue };
            for envelope in [None, envelope.as_deref()] {
                for h in [&h.s, &h.p] {
                    let mut row = RowCounts::new(h, envelope);
                    let mut u_1 = 0.0;
                    for _ in 0..200 {
                        u_1 += rng.random_range(0.0..400.0) * rng.random_range(0.0..1.0f64).powi(4);
                        let count = h.count_at(u_1, envelope);
                        assert_eq!(row.at(u_1), count, "cos {cos_theta_1} u_1 {u_1}");
                        counted += count.is_some() as usize;
                    }
                }
            }
        }
        assert!(counted > 10_000, "{counted}");
    }

    /// The transform against the direct sum: each within TAYLOR_TOLERANCE per unit of absolute
    /// weight of Eq. 8 summed exactly, so within twice that of each other; with its series
    /// truncated by the weight alone and by the envelope a table of these films samples
    /// (`envelope_for`), which must cut some series short.
    #[test]
    fn transform_equals_the_direct_sum_within_its_bound() {
        let spectrum = Spectrum::reference(Illuminant::D65);
        let weight_abs: DVec3 = spectrum.samples.iter().map(|s| s.rgb_weight.abs()).sum();
        let d_max = 4000.0;
        let u_max = MAX_HARMONICS as f64 * 4.0 * std::f64::consts::PI * 3.0 * d_max;
        let envelope = Envelope::up_to(&spectrum, u_max).map(Arc::new).expect("a spectrum of bins");
        let mut transform = SpectralTransform::new(&spectrum, u_max, None);
        for truncation in ["weight", "envelope"] {
            let mut rng = rand_pcg::Pcg64::seed_from_u64(12);
            let (mut worst, mut used, mut harmonics, mut unenveloped) = (0.0f64, 0, 0, 0);
            for _ in 0..3000 {
                let stack = FilmStack {
                    eta_outer: rng.random_range(1.0..1.6),
                    eta_film: rng.random_range(1.0..3.0),
                    eta_inner: rng.random_range(1.0..2.0),
                };
                let cos_theta_1: f64 = rng.random_range(0.0..=1.0);
                let d_nm = rng.random_range(0.0..d_max) * rng.random_range(0.0..1.0);
                let film = stack.at(cos_theta_1);
                let Some(h) = Harmonics::of(&film) else { continue };
                let Some(got) = transform.film_rgb_polarised(&h, d_nm) else { continue };
                used += 1;
                let u_1 = h.s.phase_per_nm * d_nm;
                for h in [&h.s, &h.p] {
                    harmonics += h.count_at(u_1, transform.envelope.as_deref()).unwrap_or(0);
                    unenveloped += h.count_at(u_1, None).unwrap_or(0);
                }
                let want = spectrum.film_rgb_polarised_at(&film, d_nm);
                for (got, want) in [(got.s, want.s), (got.p, want.p)] {
                    let error = ((got - want).abs() / weight_abs).max_element();
                    assert!(
                        error <= 2.0 * TAYLOR_TOLERANCE,
                        "{truncation}: {stack:?} cos {cos_theta_1} d {d_nm}: {got} vs {want}"
                    );
                    worst = worst.max(error);
                }
            }
            eprintln!(
                "transform against the direct sum, truncated by the {truncation}: {used} films, \
                 {harmonics} harmonics ({unenveloped} without the envelope), worst {worst:.2e} per unit weight"
            );
            assert!(used > 2000, "{used}");
            if truncation == "envelope" {
                assert!(harmonics < unenveloped * 3 / 4, "{harmonics} of {unenveloped}");
            }
            transform.envelope = Some(envelope.clone());
        }
    }
}
