//! Choosing a backend and drawing frames with it.

use crate::frame::Frame;
use crate::gpu::{Gpu, GpuError, GpuRenderer};
use crate::ground_truth::GroundTruth;
use crate::prepare::Prepared;
use crate::reuse::Reuse;
use crate::tiles::TILE;
use crate::trace::Tracer;
use rayon::prelude::*;

/// The CPU path: every pixel traced in f32 (rayon over rows), the tiles no bubble covers from the
/// environment alone, as on the GPU; or, for the beauty of the spectral film methods, every pixel
/// from the ground truth (`ground_truth`). Beauty is stored at the GPU target's half precision so that
/// both backends hand out identical kinds of frame; the AOVs stay f32.
pub fn render_cpu(prepared: &Prepared, time: f32) -> Frame {
    let film = prepared.film_shading();
    let tracer = Tracer {
        view: prepared.view,
        samples: prepared.samples,
        aov: prepared.aov,
        time,
        bubbles: &prepared.bubbles,
        bvh: &prepared.bvh,
        reflection_tests: prepared.reflection_tests,
        env: &prepared.env,
        film: &film,
    };
    let (width, height) = (prepared.view.width, prepared.view.height);
    let tiles = &prepared.tiles;
    let mut covered = vec![false; tiles.covered.len() + tiles.uncovered.len()];
    for &t in &tiles.covered {
        covered[t as usize] = true;
    }
    let truth = GroundTruth::for_prepared(prepared, time);
    let to_half = prepared.output_is_half();
    let pixels = (0..height)
        .into_par_iter()
        .flat_map_iter(|y| {
            let (tracer, covered, truth) = (&tracer, &covered, &truth);
            (0..width).map(move |x| {
                let tile = (y / TILE) * tiles.tiles_x + x / TILE;
                let v = match truth {
                    Some(truth) => truth.pixel(&prepared.view, prepared.samples, x, y).as_vec3(),
                    None if covered[tile as usize] => tracer.pixel(x, y),
                    None => tracer.background(x, y),
                };
                if to_half {
                    let v = v.clamp(glam::Vec3::splat(-HALF_MAX), glam::Vec3::splat(HALF_MAX));
                    v.to_array().map(|c| half::f16::from_f32(c).to_f32())
                } else {
                    v.to_array()
                }
            })
        })
        .collect();
    Frame { width, height, pixels }
}

/// Largest finite half float: the ceiling of a half target (the shader clamps to it too).
const HALF_MAX: f32 = 65504.0;

/// Draws frames on whichever backend was chosen.
pub enum Renderer<'g> {
    Gpu(Box<GpuRenderer<'g>>),
    Cpu,
}

impl<'g> Renderer<'g> {
    /// A renderer for `prepared` on `gpu` (the CPU if none), taking from `reuse` what an earlier
    /// renderer on that device built alike (the start-up self-check's pipeline and textures).
    pub fn new(gpu: Option<&'g Gpu>, prepared: &Prepared, reuse: &mut Reuse) -> Result<Self, GpuError> {
        match gpu {
            Some(gpu) => Ok(Renderer::Gpu(Box::new(GpuRenderer::reusing(gpu, prepared, reuse)?))),
            None => Ok(Renderer::Cpu),
        }
    }

    pub fn render(&mut self, prepared: &Prepared, time: f32) -> Result<Frame, GpuError> {
        match self {
            Renderer::Gpu(gpu) => gpu.render(time),
            Renderer::Cpu => Ok(render_cpu(prepared, time)),
        }
    }
}
