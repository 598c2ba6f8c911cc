//! Run time against error (`thinfilm-bench`): every film method's cost per evaluation (on the CPU,
//! and in a GPU film-only pass), its cost per frame of the default scene, and the error of its
//! reflectance AOV against the CPU's direct 1 nm spectral sum; every film method and transport
//! option's image against the ground truth on the image scenes; then frame cost against the number
//! of bubbles, and the gain of each skip, timed with it on and off. The renderer library knows
//! nothing of this crate.

pub mod film_pass;
pub mod frames;
pub mod image;
pub mod methods;
pub mod plot;
pub mod scaling;
pub mod skips;
pub mod tables;

use thinfilm_render::env::EnvSource;
use thinfilm_render::frame::Aov;
use thinfilm_render::gpu::{Gpu, GpuError};
use thinfilm_render::prepare::PrepareError;
use thinfilm_render::scene::Scene;

pub struct Report {
    pub methods: Vec<methods::Row>,
    /// The film methods in the order of `methods`, then the transport options.
    pub image: Vec<image::ImageRow>,
    pub scaling: Vec<scaling::ScaleRow>,
    pub skips: Vec<skips::SkipRow>,
}

#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error(transparent)]
    Prepare(#[from] PrepareError),
    #[error("writing a LUT for the benchmark: {0}")]
    Lut(#[from] thinfilm_bake::lut_file::LutError),
    #[error(transparent)]
    Plot(#[from] plot::PlotError),
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

/// The scene the benchmark measures: the built-in bubbles before the procedural sky, unturned, as
/// the figures the README shows were measured.
pub fn bench_scene() -> Scene {
    let mut scene = Scene::builtin();
    scene.environment.source = EnvSource::Sky;
    scene.environment.rotation_deg = 0.0;
    scene
}

/// `Scene::bubble_layer(n)` in `scene`'s environment.
pub fn layer(scene: &Scene, n: usize) -> Scene {
    Scene { environment: scene.environment.clone(), ..Scene::bubble_layer(n) }
}

/// Measures every method on `scene`, then every configuration's frames and image error, then the
/// scaling and the skips, reporting progress to `log`.
pub fn run(gpu: &Gpu, scene: &Scene, log: &dyn Fn(&str)) -> Result<Report, BenchError> {
    let lut_dir = tempfile::tempdir()?;
    let films = methods::film_configs(lut_dir.path())?;
    let transports = image::transport_configs(&films);
    let mut methods = methods::method_rows(gpu, scene, &films, log)?;
    // Frames after the evaluations, every configuration taking its turn in each round, so that
    // their ratios are fair: at 1280x720 the transport options too, at 1920x1080 the film methods.
    let configs: Vec<&methods::Config> = films.iter().chain(&transports).collect();
    let frame_ms = |configs: &[&methods::Config], (w, h): (u32, u32)| {
        log(&format!("frames at {w}x{h}"));
        let settings: Vec<_> = configs.iter().map(|c| c.settings(w, h, Aov::Beauty)).collect();
        frames::frame_ms_of(gpu, scene, &settings)
    };
    let hd_ms = frame_ms(&configs, (1280, 720))?;
    let full_hd_ms = frame_ms(&configs[..films.len()], (1920, 1080))?;
    for ((row, hd), full_hd) in methods.iter_mut().zip(&hd_ms).zip(full_hd_ms) {
        row.frame_ms = [*hd, full_hd];
    }
    let image = image::image_rows(gpu, &configs, &hd_ms, log)?;
    let scaling = scaling::scaling_rows(gpu, scene, log)?;
    let skips = skips::skip_rows(gpu, scene, log)?;
    Ok(Report { methods, image, scaling, skips })
}
