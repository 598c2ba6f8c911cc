//! Helpers shared by the cross-crate tests.

use std::path::PathBuf;
use std::sync::OnceLock;
use thinfilm_render::film::FilmMethod;
use thinfilm_render::frame::Aov;
use thinfilm_render::frame::Frame;
use thinfilm_render::gpu::{Gpu, GpuRenderer};
use thinfilm_render::prepare::{Prepared, Settings};
use thinfilm_render::render::render_cpu;
use thinfilm_render::scene::Scene;

/// A path inside the repository.
pub fn repo_path(relative: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..").join(relative)
}

/// The one device the tests share (`WGPU_BACKEND` picks its API). CI installs Mesa's software
/// Vulkan and GL drivers, so a missing adapter is a broken setup, not a reason to skip.
pub fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Gpu> = OnceLock::new();
    GPU.get_or_init(|| {
        Gpu::new().unwrap_or_else(|e| {
            panic!("{e} (install mesa-vulkan-drivers libvulkan1, or libegl1 libgl1-mesa-dri for GL)")
        })
    })
}

pub fn settings(width: u32, height: u32, samples: u32, film: FilmMethod, aov: Aov) -> Settings {
    Settings::new(width, height, samples, film, aov)
}

pub fn render_gpu(scene: &Scene, settings: &Settings, time: f32) -> Frame {
    let prepared = Prepared::new(scene, settings).unwrap();
    GpuRenderer::new(gpu(), &prepared).unwrap().render(time).unwrap()
}

pub fn render_on_cpu(scene: &Scene, settings: &Settings, time: f32) -> Frame {
    render_cpu(&Prepared::new(scene, settings).unwrap(), time)
}
