//! How far a LUT, read as the renderer reads it, is from the direct 1 nm spectral sum, in CIEDE2000.
//! The reference colours come from the spectrum's transform where a film's harmonics allow, which
//! is the direct sum to within its own bound (MODEL.md, Eq. 22), at a fraction of the cost.

use crate::lut::{Lut, LutSpec};
use crate::measure::percentile;
use crate::spectral::{DirectSum, Spectrum};
use crate::transform::SpectralTransform;
use glam::DVec3;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;

/// Below this cos(theta) a film is at grazing incidence, where the goals are looser.
pub const GRAZING_COS: f64 = 0.02;

/// A query point: film thickness and cos(theta), as the renderer would pass them (f32).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    pub d_nm: f32,
    pub cos_theta: f32,
}

/// The error of a set of points.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ErrorStats {
    pub count: usize,
    pub mean: f64,
    pub p99: f64,
    pub max: f64,
    /// Where `max` was reached.
    pub worst: Option<(f32, f32)>,
}

impl ErrorStats {
    fn of(errors: &[(f64, Point)]) -> Self {
        let Some(&(max, worst)) = errors.iter().max_by(|a, b| a.0.total_cmp(&b.0)) else {
            return ErrorStats::default();
        };
        let mut values: Vec<f64> = errors.iter().map(|e| e.0).collect();
        values.par_sort_unstable_by(f64::total_cmp);
        ErrorStats {
            count: values.len(),
            mean: values.iter().sum::<f64>() / values.len() as f64,
            p99: percentile(&values, 0.99),
            max,
            worst: Some((worst.d_nm, worst.cos_theta)),
        }
    }
}

impl std::fmt::Display for ErrorStats {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "mean {:.4} / p99 {:.4} / max {:.4} dE2000 ({} points)",
            self.mean, self.p99, self.max, self.count
        )
    }
}

/// The error split at GRAZING_COS, as the accuracy goals are stated.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Accuracy {
    /// cos(theta) >= GRAZING_COS, for unpolarised light (the mean of s and p)
    pub main: ErrorStats,
    /// cos(theta) < GRAZING_COS, unpolarised
    pub grazing: ErrorStats,
    /// The same two regions for s and for p light apart: the larger of their errors at each
    /// point. Near Brewster's angle p is all but black, where dE2000 is most sensitive.
    pub main_s_or_p: ErrorStats,
    pub grazing_s_or_p: ErrorStats,
}

/// `n_random` seeded uniform points over the LUT's domain, a tenth as many again at grazing
/// incidence and in films under 10 nm (thin slivers that uniform points would barely visit), and
/// the domain's edges and corners.
pub fn test_points(spec: &LutSpec, n_random: usize, seed: u64) -> Vec<Point> {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let (d_min, d_max) = spec.thickness_nm;
    let (c_min, c_max) = spec.cos_range;
    let mut points = Vec::new();
    let mut region = |n: usize, d: (f64, f64), c: (f64, f64), points: &mut Vec<Point>| {
        for _ in 0..n {
            let d_nm = rng.random_range(d.0..=d.1) as f32;
            let cos_theta = rng.random_range(c.0..=c.1) as f32;
            points.push(Point { d_nm, cos_theta });
        }
    };
    region(n_random, (d_min, d_max), (c_min, c_max), &mut points);
    region(n_random / 10, (d_min, d_max), (c_min, GRAZING_COS.min(c_max)), &mut points);
    region(n_random / 10, (d_min, (d_min + 10.0).min(d_max)), (GRAZING_COS.max(c_min), c_max), &mut points);
    const EDGE: usize = 1025;
    for i in 0..EDGE {
        let t = i as f64 / (EDGE - 1) as f64;
        let d_nm = (d_min + (d_max - d_min) * t) as f32;
        let cos_theta = (c_min + (c_max - c_min) * t) as f32;
        for c in [c_min, GRAZING_COS, c_max] {
            points.push(Point { d_nm, cos_theta: c as f32 });
        }
        for d in [d_min, d_max] {
            points.push(Point { d_nm: d as f32, cos_theta });
        }
    }
    points
}

/// dE2000 between what `lut` returns at each point and the direct sum of `reference` there, the
/// sum taken in the LUT's primaries: for unpolarised light, and for s and p apart.
pub fn measure(lut: &Lut, reference: &Spectrum, points: &[Point]) -> Accuracy {
    let reference = reference.clone().in_primaries(lut.spec.primaries);
    let transform = SpectralTransform::for_lut(&lut.spec, &reference);
    measure_with(lut, &reference, &transform, points)
}

/// `measure`, reading the reference colours from `transform`, which must have been built from
/// `reference` in the LUT's primaries (as `bake::bake_with_transform` builds it when the LUT's
/// spectrum is the reference: `step_nm` 1); films beyond its reach are summed directly.
pub fn measure_with(
    lut: &Lut,
    reference: &Spectrum,
    transform: &SpectralTransform,
    points: &[Point],
) -> Accuracy {
    let reference = &reference.clone().in_primaries(lut.spec.primaries);
    let sum = DirectSum::new(reference);
    let errors: Vec<(f64, f64, Point)> = points
        .par_iter()
        .with_max_len(64)
        .map(|&p| {
            let film = lut.spec.stack.at(p.cos_theta as f64);
            let want = transform.film_rgb_or_sum(&sum, &film, p.d_nm as f64);
            let got = lut.sample(p.d_nm, p.cos_theta).map(|rgb| DVec3::from_array(rgb.map(f64::from)));
            let unpolarised = reference.delta_e(got.unpolarised(), want.unpolarised());
            (unpolarised, reference.delta_e(got.s, want.s).max(reference.delta_e(got.p, want.p)), p)
        })
        .collect();
    let (grazing, main): (Vec<_>, Vec<_>) =
        errors.into_iter().partition(|(_, _, p)| (p.cos_theta as f64) < GRAZING_COS);
    let stats = |errors: &[(f64, f64, Point)], apart: bool| {
        let errors: Vec<(f64, Point)> =
            errors.iter().map(|&(u, sp, p)| (if apart { sp } else { u }, p)).collect();
        ErrorStats::of(&errors)
    };
    let ((main_u, main_s_or_p), (grazing_u, grazing_s_or_p)) = rayon::join(
        || rayon::join(|| stats(&main, false), || stats(&main, true)),
        || rayon::join(|| stats(&grazing, false), || stats(&grazing, true)),
    );
    Accuracy { main: main_u, grazing: grazing_u, main_s_or_p, grazing_s_or_p }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::airy::TAYLOR_TOLERANCE;
    use crate::Illuminant;

    /// The report's reference colours against the direct sum itself: the mean of s and p as dE2000
    /// at each point, and each of s and p within the transform's own bound (MODEL.md Eq. 21-22,
    /// TAYLOR_TOLERANCE per unit of a channel's absolute weight). dE2000 is no measure for s and p
    /// alone: near Brewster's angle p is all but black, where L* grows 903 times as fast as Y.
    #[test]
    fn the_reference_colours_are_the_direct_sum() {
        let spec = LutSpec::soap_default();
        let reference = Spectrum::reference(Illuminant::D65);
        let transform = SpectralTransform::for_lut(&spec, &reference);
        let sum = DirectSum::new(&reference);
        let points = test_points(&spec, 3000, 5);
        let weight: DVec3 = reference.samples.iter().map(|s| s.rgb_weight.abs()).sum();
        let (worst_de, worst_ratio) = points
            .par_iter()
            .map(|p| {
                let film = spec.stack.at(p.cos_theta as f64);
                let fast = transform.film_rgb_or_sum(&sum, &film, p.d_nm as f64);
                let direct = reference.film_rgb_polarised_at(&film, p.d_nm as f64);
                let ratio = |a: DVec3, b: DVec3| ((a - b).abs() / (weight * TAYLOR_TOLERANCE)).max_element();
                let de = reference.delta_e(fast.unpolarised(), direct.unpolarised());
                (de, ratio(fast.s, direct.s).max(ratio(fast.p, direct.p)))
            })
            .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)));
        eprintln!(
            "report reference against the direct sum: worst dE2000 {worst_de:.1e} (mean of s and p), \
             worst s or p difference {worst_ratio:.2} of the bound, over {} points",
            points.len()
        );
        assert!(worst_de < 1e-4, "{worst_de}");
        assert!(worst_ratio <= 1.0, "{worst_ratio}");
    }
}
