//! Choosing a backend and drawing frames with it.

use crate::frame::Frame;
use crate::gpu::{Gpu, GpuError, GpuRenderer};
use crate::ground_truth::GroundTruth;
use crate::image_error::Grid;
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
    match GroundTruth::for_prepared(prepared, time) {
        Some(truth) => render_pixels(prepared, Grid::ALL, |x, y| {
            truth.pixel(&prepared.view, prepared.samples, x, y).as_vec3()
        }),
        None => render_realtime_cpu(prepared, time),
    }
}

/// The CPU twin of the GPU's frame, whatever the film method: the real-time path's transport in
/// f32, the tiles no bubble covers from the environment alone.
pub fn render_realtime_cpu(prepared: &Prepared, time: f32) -> Frame {
    render_realtime_cpu_at(prepared, time, Grid::ALL)
}

/// The pixels of `grid` of `render_realtime_cpu`'s frame, as a frame of their own: each traced
/// with the footprint of a pixel of the whole frame.
pub fn render_realtime_cpu_at(prepared: &Prepared, time: f32, grid: Grid) -> Frame {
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
        transport: prepared.transport,
        band_colours: prepared.band_colours(),
    };
    let tiles = &prepared.tiles;
    let mut covered = vec![false; tiles.covered.len() + tiles.uncovered.len()];
    for &t in &tiles.covered {
        covered[t as usize] = true;
    }
    render_pixels(prepared, grid, |x, y| {
        if covered[((y / TILE) * tiles.tiles_x + x / TILE) as usize] {
            tracer.pixel(x, y)
        } else {
            tracer.background(x, y)
        }
    })
}

/// The pixels of `grid` from `pixel`, in parallel, stored as the GPU target stores them.
fn render_pixels(prepared: &Prepared, grid: Grid, pixel: impl Fn(u32, u32) -> glam::Vec3 + Sync) -> Frame {
    let (width, height) = (prepared.view.width, prepared.view.height);
    let to_half = prepared.output_is_half();
    let at: Vec<(u32, u32)> = grid.pixels(width, height).collect();
    let pixels = at
        .par_iter()
        .map(|&(x, y)| {
            let v = pixel(x, y);
            if to_half {
                let v = v.clamp(glam::Vec3::splat(-HALF_MAX), glam::Vec3::splat(HALF_MAX));
                v.to_array().map(|c| half::f16::from_f32(c).to_f32())
            } else {
                v.to_array()
            }
        })
        .collect();
    Frame { width: width / grid.step, height: height / grid.step, pixels }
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
