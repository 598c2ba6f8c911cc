//! Choosing a LUT's size from an error target, and its thickness range from the films a scene
//! holds: the smallest table that is as accurate as asked.

use crate::accuracy::{self, Accuracy};
use crate::airy::FilmStack;
use crate::coherence;
use crate::lut::{Lut, LutSpec};
use crate::Spectrum;
use std::time::{Duration, Instant};

/// Sizes tried for an error target, smallest first.
pub const SIZE_LADDER: [(usize, usize); 11] = [
    (128, 32),
    (256, 32),
    (256, 64),
    (512, 64),
    (512, 128),
    (640, 192),
    (1024, 128),
    (1024, 192),
    (1024, 256),
    (2048, 256),
    (2048, 512),
];

/// One size tried: the table, its measured error and how long it took to bake.
pub struct Trial {
    pub lut: Lut,
    pub error: Accuracy,
    pub bake_time: Duration,
}

/// Bakes `base` at each ladder size in turn until the max dE2000 where cos >= GRAZING_COS is at
/// most `max_de`, measured at `points` seeded points, and returns that size (or the largest, if
/// none meets it: the caller compares). `on_trial` sees every size tried.
pub fn smallest_meeting(
    base: &LutSpec,
    max_de: f64,
    points: usize,
    seed: u64,
    bake_one: &dyn Fn(&LutSpec) -> Lut,
    on_trial: &dyn Fn(&Trial),
) -> Trial {
    let reference = Spectrum::reference(base.illuminant);
    let mut last = None;
    for &(width, height) in &SIZE_LADDER {
        let spec = LutSpec { width, height, ..*base };
        let started = Instant::now();
        let lut = bake_one(&spec);
        let bake_time = started.elapsed();
        let error = accuracy::measure(&lut, &reference, &accuracy::test_points(&spec, points, seed));
        let trial = Trial { lut, error, bake_time };
        on_trial(&trial);
        if trial.error.main.max <= max_de {
            return trial;
        }
        last = Some(trial);
    }
    last.expect("the ladder is not empty")
}

/// Films thinner than this are never handed the incoherent sum, and their tables never search for
/// the coherence limit (a few tenths of a second): the limit is tens of micrometres for soap and
/// oil on water (MODEL.md Eq. 24).
pub const COHERENCE_SEARCH_FROM_NM: f64 = 10_000.0;

/// The thickness range a table needs for films over `range` (`spec`'s spectrum and angles,
/// laid out alike for every stack of `stacks`), and whether it ends in the incoherent sum: where
/// every stack's colour has come within dE2000 `coherence::INCOHERENT_DE` of it for good before
/// the range's end, the table stops there; otherwise it is the range itself.
pub fn coherent_range(spec: &LutSpec, (min, max): (f64, f64), stacks: &[FilmStack]) -> ((f64, f64), bool) {
    if max <= COHERENCE_SEARCH_FROM_NM {
        return ((min, max), false);
    }
    let spectrum = crate::bake::spectrum_for(spec);
    match coherence::coherence_limit_of(spec, stacks, &spectrum) {
        Some(limit) if min < limit && limit < max => ((min, limit), true),
        _ => ((min, max), false),
    }
}

/// `spec` over the thickness range `(min, max)` with as many thickness samples per unit of the
/// warped axis as before, so the table keeps its accuracy there: smaller for a narrower range.
/// A range under 1 nm (a film of one thickness) is widened to 1 nm.
pub fn for_range(spec: &LutSpec, (min, max): (f64, f64)) -> LutSpec {
    let range = (min, max.max(min + 1.0));
    let axis = spec.thickness_axis;
    let span = |(a, b): (f64, f64)| axis.warp(b) - axis.warp(a);
    let fraction = span(range) / span(spec.thickness_nm);
    let width = ((spec.width - 1) as f64 * fraction).ceil() as usize + 1;
    LutSpec { width: width.max(2), thickness_nm: range, ..*spec }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bake;

    #[test]
    fn a_narrower_range_keeps_the_sample_density_and_the_error() {
        let full = LutSpec { width: 256, height: 32, ..LutSpec::soap_default() };
        let narrow = for_range(&full, (100.0, 900.0));
        // sqrt axis: (30 - 10) / sqrt(2000) of the warped span.
        let want = (255.0 * (900f64.sqrt() - 100f64.sqrt()) / 2000f64.sqrt()).ceil() as usize + 1;
        assert_eq!(narrow.width, want);
        assert!(narrow.width < full.width / 2);
        let reference = Spectrum::reference(full.illuminant);
        let points = accuracy::test_points(&narrow, 4000, 3);
        let error =
            |spec: &LutSpec| accuracy::measure(&bake::bake(spec, &|_| {}), &reference, &points).main.max;
        let (e_full, e_narrow) = (error(&full), error(&narrow));
        // Same density, so about the same error over the narrow range (within 15% either way).
        assert!((e_narrow / e_full - 1.0).abs() < 0.15, "full {e_full}, narrow {e_narrow}");
    }
}
