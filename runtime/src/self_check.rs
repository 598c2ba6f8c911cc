//! The start-up self-check. The tests here reach two software adapters (Mesa's lavapipe and
//! llvmpipe); a vendor driver, Metal or DX12 may compile the shader differently or lay a resource
//! out otherwise (as wgpu's GL backend once did with a one-layer LUT array, and no bubble was
//! drawn). So before the first frame a tiny fixed scene is rendered on the chosen adapter and on
//! the CPU path and compared: bubbles from the built-in LUT, the built-in environment through its
//! mip pyramid, and reflected rays that meet other bubbles.

use crate::film::FilmMethod;
use crate::frame::{srgb_encode, tone_map, Aov, Frame};
use crate::gpu::{Gpu, GpuError, GpuRenderer};
use crate::prepare::{PrepareError, Prepared, Settings};
use crate::render::render_cpu;
use crate::reuse::Reuse;
use crate::scene::Scene;
use std::time::Instant;
use thinfilm_bake::measure::elapsed_ms;

/// Test hook: a number in this variable is added to every channel of the adapter's self-check
/// frame (never to a frame that is written), so that tests can show a wrong adapter being caught.
/// Read only when the check runs.
pub const PERTURB_VAR: &str = "THINFILM_SELF_CHECK_PERTURB";

/// The check's bounds, the goals every adapter is held to against the CPU path (llvmpipe on
/// Vulkan and GL: mean 0.012/255, no pixel over 1/255, on the built-in scene): a mean display
/// difference of at most 0.5/255 and at most 0.2% of the pixels more than 2/255 apart.
pub const MAX_MEAN_DIFFERENCE: f32 = 0.5 / 255.0;
pub const MAX_SHARE_OVER_2: f32 = 0.002;

/// The check's image: 64x36 pixels at one sample, about 2,300 rays on each path.
const WIDTH: u32 = 64;
const HEIGHT: u32 = 36;

/// What the check measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SelfCheck {
    /// Mean over the pixels of the largest channel's display difference (0..1).
    pub mean_difference: f32,
    /// Share of the pixels whose display values differ by more than 2/255.
    pub share_over_2: f32,
    /// Milliseconds the check took: set-up, both renders and the comparison.
    pub ms: f64,
}

impl SelfCheck {
    pub fn passed(&self) -> bool {
        self.mean_difference <= MAX_MEAN_DIFFERENCE && self.share_over_2 <= MAX_SHARE_OVER_2
    }
}

impl std::fmt::Display for SelfCheck {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(
            f,
            "mean display difference {:.2}/255 (at most {:.1}), {:.2}% of pixels over 2/255 (at most {:.1}%)",
            self.mean_difference * 255.0,
            MAX_MEAN_DIFFERENCE * 255.0,
            self.share_over_2 * 100.0,
            MAX_SHARE_OVER_2 * 100.0
        )
    }
}

#[derive(Debug, thiserror::Error)]
pub enum SelfCheckError {
    #[error("{adapter} fails the start-up self-check against the CPU path: {check}")]
    Mismatch { adapter: String, check: SelfCheck },
    #[error("the start-up self-check cannot run on {adapter}: {source}")]
    Gpu { adapter: String, source: GpuError },
    #[error("the start-up self-check scene: {0}")]
    Prepare(#[from] PrepareError),
    #[error("{PERTURB_VAR}={value}: expected a number")]
    Perturb { value: String },
}

/// The fixed scene: the built-in bubbles and environment, framed closer so that films fill much
/// of the small image, and reflected rays meet the other bubbles.
fn scene() -> Scene {
    let mut scene = Scene::builtin();
    scene.camera.fov_y_deg = 30.0;
    scene
}

/// The check's settings: drawn as a render draws it, the tiles no bubble covers (six of forty) by
/// the background pass, so that both of the tracer's pipelines are checked and handed on.
fn settings(aov: Aov) -> Settings {
    Settings::new(WIDTH, HEIGHT, 1, FilmMethod::Lut, aov)
}

/// Renders the fixed scene on `gpu` and on the CPU and compares them; `Mismatch` when the adapter
/// is out of bounds. What the check built on `gpu` is left in `reuse` for the render after it.
pub fn run(gpu: &Gpu, reuse: &mut Reuse) -> Result<SelfCheck, SelfCheckError> {
    let started = Instant::now();
    let perturb = match std::env::var(PERTURB_VAR) {
        Ok(value) => value.parse::<f32>().map_err(|_| SelfCheckError::Perturb { value })?,
        Err(_) => 0.0,
    };
    let prepared = Prepared::new(&scene(), &settings(Aov::Beauty))?;
    // The CPU reference is traced while the pipeline compiles and the GPU renders (a software
    // adapter's compiler runs on one core).
    let (on_gpu, on_cpu) = std::thread::scope(|scope| {
        let on_cpu = scope.spawn(|| render_cpu(&prepared, 0.0));
        let on_gpu = GpuRenderer::reusing(gpu, &prepared, reuse).and_then(|mut r| r.render(0.0));
        (on_gpu, on_cpu.join().expect("the CPU path does not panic"))
    });
    let mut on_gpu = on_gpu.map_err(|source| SelfCheckError::Gpu { adapter: gpu.describe(), source })?;
    for pixel in &mut on_gpu.pixels {
        *pixel = pixel.map(|c| c + perturb);
    }
    let differences = display_differences(&on_gpu, &on_cpu);
    let n = differences.len() as f32;
    let check = SelfCheck {
        mean_difference: differences.iter().sum::<f32>() / n,
        share_over_2: differences.iter().filter(|&&d| d > 2.0 / 255.0).count() as f32 / n,
        ms: elapsed_ms(started),
    };
    if check.passed() {
        Ok(check)
    } else {
        Err(SelfCheckError::Mismatch { adapter: gpu.describe(), check })
    }
}

/// Per pixel, the largest difference of the channels' display values (exposure 0, tone-mapped,
/// sRGB-encoded, 0..1) between two frames of one size.
pub fn display_differences(a: &Frame, b: &Frame) -> Vec<f32> {
    let display = |p: &[f32; 3]| p.map(|c| srgb_encode(tone_map(c)));
    a.pixels
        .iter()
        .zip(&b.pixels)
        .map(|(p, q)| display(p).iter().zip(display(q)).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fixed scene draws tiles of both passes, films over much of the image, and reflected
    /// rays that test the other bubbles.
    #[test]
    fn the_fixed_scene_covers_both_passes_films_and_reflections() {
        let prepared = Prepared::new(&scene(), &settings(Aov::Beauty)).unwrap();
        let (covered, uncovered) = (prepared.tiles.covered.len(), prepared.tiles.uncovered.len());
        assert!(covered > 0 && uncovered > 0, "{covered} covered and {uncovered} uncovered tiles");
        assert!(prepared.reflection_tests && prepared.bubbles.len() > 1);
        let thickness = render_cpu(&Prepared::new(&scene(), &settings(Aov::Thickness)).unwrap(), 0.0);
        let films = thickness.pixels.iter().filter(|p| p[0] > 0.0).count();
        assert!(films * 4 > thickness.pixels.len(), "{films} film pixels");
    }
}
