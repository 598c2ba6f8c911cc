//! Timing frames fairly on a shared machine: the fastest of several, configurations taking turns.

use crate::BenchError;
use std::time::Instant;
use thinfilm_bake::measure::elapsed_ms;
use thinfilm_render::film::FilmMethod;
use thinfilm_render::frame::Aov;
use thinfilm_render::gpu::{Gpu, GpuRenderer};
use thinfilm_render::prepare::{Prepared, Settings};
use thinfilm_render::scene::Scene;

/// Timed frames per measurement, after one to warm up.
pub const FRAMES: usize = 5;

/// The fastest of several timings: on a shared machine, the run least disturbed by other work.
pub fn fastest(v: Vec<f64>) -> f64 {
    v.into_iter().fold(f64::INFINITY, f64::min)
}

/// One sample per pixel: the benchmark's settings for `film` at `width` x `height`.
pub fn settings(film: FilmMethod, width: u32, height: u32, aov: Aov) -> Settings {
    Settings::new(width, height, 1, film, aov)
}

/// Fastest ms per frame of `FRAMES` for each of `settings`, after one to warm up, each renderer
/// built once. The renderers take turns frame by frame, so that a burst of other work on the
/// machine slows them all alike rather than one of them.
pub fn frame_ms_of(gpu: &Gpu, scene: &Scene, settings: &[Settings]) -> Result<Vec<f64>, BenchError> {
    let prepared = settings.iter().map(|s| Prepared::new(scene, s)).collect::<Result<Vec<_>, _>>()?;
    let mut renderers = prepared.iter().map(|p| GpuRenderer::new(gpu, p)).collect::<Result<Vec<_>, _>>()?;
    let mut best = vec![f64::INFINITY; renderers.len()];
    for i in 0..=FRAMES {
        for (r, best) in renderers.iter_mut().zip(&mut best) {
            let started = Instant::now();
            r.render(i as f32 / 24.0)?;
            if i > 0 {
                *best = best.min(elapsed_ms(started));
            }
        }
    }
    Ok(best)
}

/// `frame_ms_of` for one renderer.
pub fn frame_ms(gpu: &Gpu, scene: &Scene, settings: &Settings) -> Result<f64, BenchError> {
    Ok(frame_ms_of(gpu, scene, std::slice::from_ref(settings))?[0])
}
