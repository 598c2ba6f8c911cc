//! Frame cost against the number of bubbles: layers of 1 to 3000 covering about the same share
//! of a 1920x1080 image (`Scene::bubble_layer`), in the benchmark scene's environment.

use crate::frames::{frame_ms, settings};
use crate::{layer, BenchError};
use thinfilm_render::film::FilmMethod;
use thinfilm_render::frame::Aov;
use thinfilm_render::gpu::{Gpu, GpuRenderer};
use thinfilm_render::prepare::{Prepared, Settings};
use thinfilm_render::scene::Scene;
use thinfilm_render::tiles::TILE;

/// Frame cost of a cloud of bubbles at 1920x1080.
#[derive(Clone, Debug)]
pub struct ScaleRow {
    pub bubbles: usize,
    /// Share of the pixels in tiles a bubble may cover (those the tracer runs on).
    pub covered: f64,
    /// Share of the pixels whose centre ray meets a film.
    pub film: f64,
    pub frame_ms: f64,
}

/// Bubble counts of the scaling run.
pub const LAYER_SIZES: [usize; 5] = [1, 3, 30, 300, 3000];

pub fn scaling_rows(gpu: &Gpu, scene: &Scene, log: &dyn Fn(&str)) -> Result<Vec<ScaleRow>, BenchError> {
    LAYER_SIZES
        .iter()
        .map(|&n| {
            log(&format!("{n} bubbles at 1920x1080"));
            let scene = layer(scene, n);
            let s = settings(FilmMethod::Lut, 1920, 1080, Aov::Beauty);
            let prepared = Prepared::new(&scene, &Settings { aov: Aov::Thickness, ..s.clone() })?;
            let pixels = (1920 * 1080) as f64;
            let covered = prepared.tiles.covered.len() as f64 * (TILE * TILE) as f64 / pixels;
            let thickness = GpuRenderer::new(gpu, &prepared)?.render(0.0)?;
            let film = thickness.pixels.iter().filter(|p| p[0] > 0.0).count() as f64 / pixels;
            Ok(ScaleRow { bubbles: n, covered, film, frame_ms: frame_ms(gpu, &scene, &s)? })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_layer_has_the_bubbles_asked_for_inside_the_view() {
        for n in LAYER_SIZES {
            let scene = layer(&crate::bench_scene(), n);
            assert_eq!(scene.bubbles.len(), n);
            let prepared = Prepared::new(&scene, &settings(FilmMethod::None, 192, 108, Aov::Beauty)).unwrap();
            assert!(!prepared.tiles.covered.is_empty(), "{n} bubbles cover something");
        }
    }
}
