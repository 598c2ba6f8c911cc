//! The half-float mip pyramid the GPU uploads level for level, built once from level 0.

use super::{EnvLevel, EnvMap, EnvOptions};
use glam::Vec2;
use half::f16;
use rayon::prelude::*;
use std::f32::consts::TAU;

/// Half floats overflow at 65504; keeping the peak at 2^15 leaves headroom for filtering and
/// rounding while still using the full exponent range.
const HALF_HEADROOM: f32 = 32768.0;

impl EnvMap {
    /// Builds the half-float pyramid from full-precision level-0 radiance.
    pub fn from_base_level(mut base: EnvLevel, options: &EnvOptions) -> EnvMap {
        let peak = base.texels.iter().flat_map(|texel| texel[..3].iter().copied()).fold(0.0_f32, f32::max);
        let headroom = if peak > HALF_HEADROOM { peak / HALF_HEADROOM } else { 1.0 };
        for texel in &mut base.texels {
            for channel in &mut texel[..3] {
                *channel /= headroom;
            }
        }

        let mut levels = vec![base];
        while let Some(finest) = levels.last().filter(|level| level.width > 1 || level.height > 1) {
            let coarser = downsample(finest);
            levels.push(coarser);
        }
        // Round after filtering, exactly once, because the GPU stores each uploaded level in half.
        for level in &mut levels {
            for texel in &mut level.texels {
                for channel in texel.iter_mut() {
                    *channel = f16::from_f32(*channel).to_f32();
                }
            }
        }

        let (sin, cos) = options.rotation_deg.to_radians().sin_cos();
        let texel_angle = TAU / levels[0].width as f32;
        EnvMap {
            levels,
            scale: headroom * options.intensity,
            rotation_cos_sin: Vec2::new(cos, sin),
            first_level: 0,
            texel_angle,
        }
    }

    /// Drops the levels finer than a lookup of `footprint` radians reads. No lookup is finer than
    /// a pixel, so a map with more texels than the image has pixels across the view need not be
    /// uploaded (or held) at full size. Every lookup samples exactly what it did before.
    pub fn keep_levels_for(&mut self, footprint: f32) {
        let finest = (footprint / self.texel_angle).log2().floor().max(0.0) as usize;
        let drop = finest.saturating_sub(self.first_level).min(self.levels.len() - 1);
        self.levels.drain(..drop);
        self.first_level += drop;
    }

    /// The full pyramid's index of the coarsest level held.
    pub fn max_level(&self) -> usize {
        self.first_level + self.levels.len() - 1
    }
}

/// Area-weighted box filter to WebGPU's next mip size (`max(1, size / 2)`): a 2x2 average for even
/// sizes; for odd ones each coarse texel covers a fractional span (2.5 texels for 5 -> 2), so no
/// texel is dropped and the mean is preserved.
pub(super) fn downsample(fine: &EnvLevel) -> EnvLevel {
    let width = (fine.width / 2).max(1);
    let height = (fine.height / 2).max(1);
    let column_taps = box_taps(fine.width, width);
    let row_taps = box_taps(fine.height, height);

    let mut narrowed = vec![[0.0_f32; 4]; width * fine.height];
    narrowed.par_chunks_mut(width).zip(fine.texels.par_chunks(fine.width)).for_each(
        |(narrow_row, fine_row)| {
            for (texel, taps) in narrow_row.iter_mut().zip(&column_taps) {
                *texel = weighted_sum(taps.iter().map(|&(x, weight)| (fine_row[x], weight)));
            }
        },
    );

    let mut texels = vec![[0.0_f32; 4]; width * height];
    texels.par_chunks_mut(width).zip(&row_taps).for_each(|(coarse_row, taps)| {
        for (x, texel) in coarse_row.iter_mut().enumerate() {
            *texel = weighted_sum(taps.iter().map(|&(y, weight)| (narrowed[y * width + x], weight)));
        }
    });
    EnvLevel { width, height, texels }
}

/// For each coarse texel along one axis, the fine texels it overlaps and the fraction of it each
/// covers.
fn box_taps(fine: usize, coarse: usize) -> Vec<Vec<(usize, f32)>> {
    let ratio = fine as f64 / coarse as f64;
    (0..coarse)
        .map(|i| {
            let (start, end) = (i as f64 * ratio, (i + 1) as f64 * ratio);
            (start.floor() as usize..(end.ceil() as usize).min(fine))
                .map(|j| {
                    let overlap = end.min(j as f64 + 1.0) - start.max(j as f64);
                    (j, (overlap / ratio) as f32)
                })
                .filter(|&(_, weight)| weight > 0.0)
                .collect()
        })
        .collect()
}

fn weighted_sum(taps: impl Iterator<Item = ([f32; 4], f32)>) -> [f32; 4] {
    taps.fold([0.0; 4], |mut sum, (texel, weight)| {
        for (total, value) in sum.iter_mut().zip(texel) {
            *total += value * weight;
        }
        sum
    })
}
