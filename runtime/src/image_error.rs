//! How far a rendered frame is from the ground truth's frame of the same scene and rays, over the
//! pixels where a bubble is: CIEDE2000 mean / p99 / max, split into the interior (the pixel
//! centre's first film crossing at cos(theta) > `RIM_COS`) and the rim, and the bias of the mean
//! luminance. Both are compared at a `Grid` of a frame's pixels: the real-time path renders the
//! whole frame, with the footprint of its pixels, and the ground truth traces the grid alone.

use crate::frame::Frame;
use crate::prepare::Prepared;
use glam::{DVec3, Vec3};
use thinfilm_bake::measure::percentile;
use thinfilm_bake::{Illuminant, Primaries, Spectrum};

/// Where the interior ends and the rim begins, in cos(theta) of the first crossing.
pub const RIM_COS: f32 = 0.3;

/// The colour difference over one set of pixels.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RegionError {
    pub pixels: usize,
    pub mean: f64,
    pub p99: f64,
    pub max: f64,
}

impl RegionError {
    fn of(mut delta_e: Vec<f64>) -> Self {
        if delta_e.is_empty() {
            return RegionError::default();
        }
        delta_e.sort_by(f64::total_cmp);
        let n = delta_e.len();
        RegionError {
            pixels: n,
            mean: delta_e.iter().sum::<f64>() / n as f64,
            p99: percentile(&delta_e, 0.99),
            max: percentile(&delta_e, 1.0),
        }
    }
}

/// A frame against the ground truth.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ImageError {
    pub interior: RegionError,
    pub rim: RegionError,
    /// (mean Y of the frame - mean Y of the truth) / mean Y of the truth, over the bubble pixels.
    pub luminance_bias: f64,
}

/// The pixels of a frame an error is measured at: the centre pixel of each `step` x `step` block.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Grid {
    pub step: u32,
}

impl Grid {
    /// Every pixel.
    pub const ALL: Grid = Grid { step: 1 };

    /// The grid's pixels of a `width` x `height` frame, row by row.
    pub fn pixels(self, width: u32, height: u32) -> impl Iterator<Item = (u32, u32)> {
        let at = move |i: u32| i * self.step + self.step / 2;
        (0..height / self.step).flat_map(move |y| (0..width / self.step).map(move |x| (at(x), at(y))))
    }

    /// The grid's pixels of `frame`, as a frame of their own.
    pub fn of(self, frame: &Frame) -> Frame {
        let pixels = self
            .pixels(frame.width, frame.height)
            .map(|(x, y)| frame.pixels[(y * frame.width + x) as usize])
            .collect();
        Frame { width: frame.width / self.step, height: frame.height / self.step, pixels }
    }
}

/// cos(theta) of the first film crossing of the centre ray of each pixel of `grid` (row by row),
/// `None` where that ray meets no bubble.
pub fn first_crossing_cos(prepared: &Prepared, grid: Grid) -> Vec<Option<f32>> {
    let view = &prepared.view;
    let centre = glam::Vec2::splat(0.5);
    grid.pixels(view.width, view.height)
        .map(|(x, y)| {
            let dir = view.ray(x, y, centre);
            let hit = prepared.bvh.next_crossing(&prepared.bubbles, view.origin, dir, 0.0)?;
            let b = &prepared.bubbles[hit.bubble as usize];
            let normal = (view.origin + dir * hit.t - Vec3::from_array(b.center)) / b.radius;
            Some(dir.dot(normal).abs().min(1.0))
        })
        .collect()
}

/// `frame` against `truth` (same size, both in `primaries`, both a grid's pixels or whole frames),
/// over the pixels `first_cos` marks as
/// bubble pixels. Colours are compared in CIELAB with the D65 white at radiance `white` (RGB
/// (white, white, white) is L* = 100), as the film's error is (bake/MODEL.md, Eq. 12, 13).
pub fn image_error(
    frame: &Frame,
    truth: &Frame,
    first_cos: &[Option<f32>],
    white: f64,
    primaries: Primaries,
) -> ImageError {
    assert_eq!((frame.width, frame.height), (truth.width, truth.height), "frames of one size");
    assert_eq!(first_cos.len(), truth.pixels.len(), "one class per pixel");
    let spectrum = Spectrum::reference(Illuminant::D65).in_primaries(primaries);
    let luminance = |rgb: DVec3| (spectrum.rgb_to_xyz * rgb).y;
    let (mut interior, mut rim) = (Vec::new(), Vec::new());
    let (mut y_frame, mut y_truth) = (0.0, 0.0);
    for ((got, want), cos) in frame.pixels.iter().zip(&truth.pixels).zip(first_cos) {
        let Some(cos) = cos else { continue };
        let (got, want) = (Vec3::from(*got).as_dvec3() / white, Vec3::from(*want).as_dvec3() / white);
        let delta_e = spectrum.delta_e(got, want);
        if *cos > RIM_COS {
            interior.push(delta_e)
        } else {
            rim.push(delta_e)
        }
        y_frame += luminance(got);
        y_truth += luminance(want);
    }
    ImageError {
        interior: RegionError::of(interior),
        rim: RegionError::of(rim),
        luminance_bias: if y_truth > 0.0 { y_frame / y_truth - 1.0 } else { 0.0 },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn p99_is_the_value_below_which_99_percent_lie() {
        let e = RegionError::of((1..=200).rev().map(f64::from).collect());
        assert_eq!((e.pixels, e.p99, e.max, e.mean), (200, 198.0, 200.0, 100.5));
        assert_eq!(RegionError::of(vec![]), RegionError::default());
    }

    #[test]
    fn pixels_split_at_the_rim_and_luminance_bias_is_relative() {
        let frame = |v: f32| Frame { width: 3, height: 1, pixels: vec![[v; 3], [v; 3], [9.0; 3]] };
        let classes = [Some(0.9), Some(0.1), None];
        let e = image_error(&frame(0.55), &frame(0.5), &classes, 1.0, Primaries::Rec709);
        assert_eq!((e.interior.pixels, e.rim.pixels), (1, 1));
        assert!((e.luminance_bias - 0.1).abs() < 1e-6, "{e:?}");
        assert!(e.interior.max > 1.0 && e.interior.max == e.rim.max);
        assert_eq!(image_error(&frame(0.5), &frame(0.5), &classes, 1.0, Primaries::Rec709).interior.max, 0.0);
    }
}
