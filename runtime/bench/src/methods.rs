//! Each film method measured alone: CPU and GPU cost per evaluation, and the error of its
//! reflectance AOV against the CPU's direct 1 nm spectral sum (its cost per frame is timed with
//! the other configurations', `crate::run`).

use crate::film_pass::film_pass;
use crate::frames::{fastest, settings};
use crate::BenchError;
use glam::DVec3;
use std::path::{Path, PathBuf};
use std::time::Instant;
use thinfilm_bake::lut::{Lut, LutSpec, Precision};
use thinfilm_bake::measure::{elapsed_ms, percentile};
use thinfilm_bake::{lut_file, Illuminant, Spectrum};
use thinfilm_render::compute::ListPass;
use thinfilm_render::film::{FilmMethod, FilmShading};
use thinfilm_render::frame::{Aov, Frame};
use thinfilm_render::gpu::{Gpu, GpuRenderer};
use thinfilm_render::prepare::{Prepared, Settings};
use thinfilm_render::render::render_cpu;
use thinfilm_render::scene::Scene;
use thinfilm_render::trace::Transport;

/// One configuration the benchmark renders: a film method (and its LUT file, if not the built-in
/// one) with a real-time transport.
#[derive(Clone, Debug)]
pub struct Config {
    pub name: String,
    pub film: FilmMethod,
    pub lut: Option<PathBuf>,
    pub transport: Transport,
}

impl Config {
    /// The benchmark's settings (`frames::settings`) for this configuration.
    pub fn settings(&self, width: u32, height: u32, aov: Aov) -> Settings {
        Settings {
            lut: self.lut.clone(),
            transport: self.transport,
            ..settings(self.film, width, height, aov)
        }
    }
}

/// One film method's measurements.
#[derive(Clone, Debug)]
pub struct Row {
    pub method: String,
    pub cpu_ns: f64,
    pub gpu_ns: f64,
    /// At 1280x720 and 1920x1080, one sample per pixel (filled in by `crate::run`).
    pub frame_ms: [f64; 2],
    /// Mean, p99 and max dE2000 of the reflectance AOV.
    pub error: [f64; 3],
}

/// Points of the per-evaluation timings: a Weyl sequence over d in [0, 2000] nm and cos in [0, 1].
fn points(n: usize) -> Vec<[f32; 2]> {
    (0..n)
        .map(|i| {
            let i = i as f64;
            [((i * 0.618_033_988_7).fract() * 2000.0) as f32, ((i * 0.414_213_562_4).fract()) as f32]
        })
        .collect()
}

/// The film methods compared, each with the default transport (the spectral bands with the LUT
/// only, as the renderer carries them): each film method, and the LUT at several sizes and
/// precisions (baked into `dir`; the built-in one has no file).
pub fn film_configs(dir: &Path) -> Result<Vec<Config>, BenchError> {
    let config =
        |name: String, film, lut| Config { name, film, lut, transport: Transport::DEFAULT.for_film(film) };
    let mut list =
        vec![config("none".into(), FilmMethod::None, None), config("rgb3".into(), FilmMethod::Rgb3, None)];
    for n in [8, 16, 32, 81] {
        list.push(config(format!("spectral:{n}"), FilmMethod::Spectral(Some(n)), None));
    }
    list.push(config("spectral (471)".into(), FilmMethod::Spectral(None), None));
    list.push(config("belcour".into(), FilmMethod::Belcour, None));
    let default = LutSpec::soap_default();
    let default_name = format!("{} (default)", lut_name(default.width, default.height, default.precision));
    list.push(config(default_name, FilmMethod::Lut, None));
    for (w, h, precision) in
        [(256, 64, Precision::Half), (640, 192, Precision::Half), (2048, 512, Precision::Float)]
    {
        let spec = LutSpec { width: w, height: h, precision, ..LutSpec::soap_default() };
        let path = dir.join(format!("lut_{w}x{h}_{}.exr", precision.name()));
        lut_file::write_lut(&path, &bake_quietly(&spec))?;
        list.push(config(lut_name(w, h, precision), FilmMethod::Lut, Some(path)));
    }
    Ok(list)
}

fn lut_name(width: usize, height: usize, precision: Precision) -> String {
    format!("lut {width}x{height} {}", precision.name())
}

pub fn bake_quietly(spec: &LutSpec) -> Lut {
    thinfilm_bake::bake::bake(spec, &|_| {})
}

/// CPU ns per evaluation: the CPU path's own film code (f32 LUT sampler, or the f64 sums), the
/// fastest of 3 runs over `points`.
fn cpu_ns_per_eval(film: &FilmShading, points: &[[f32; 2]]) -> f64 {
    fastest(
        (0..3)
            .map(|_| {
                let started = Instant::now();
                let sum: f32 = points.iter().map(|p| film.unpolarised(0, p[0], p[1]).x).sum();
                std::hint::black_box(sum);
                elapsed_ms(started) * 1e6 / points.len() as f64
            })
            .collect(),
    )
}

/// GPU ns per evaluation in the film-only pass, the fastest of 3 runs after one to warm up.
fn gpu_ns_per_eval(pass: &ListPass, count: usize) -> Result<f64, BenchError> {
    pass.run::<[f32; 4]>()?;
    let runs = (0..3).map(|_| pass.run::<[f32; 4]>().map(|(s, _)| s * 1e9 / count as f64));
    Ok(fastest(runs.collect::<Result<_, _>>()?))
}

/// Mean, p99 and max dE2000 of a reflectance AOV against the reference, over bubble pixels.
fn aov_error(frame: &Frame, reference: &Frame, spectrum: &Spectrum) -> [f64; 3] {
    let to_d = |p: &[f32; 3]| DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
    let mut errors: Vec<f64> = frame
        .pixels
        .iter()
        .zip(&reference.pixels)
        .filter(|(_, r)| **r != [0.0; 3])
        .map(|(g, r)| spectrum.delta_e(to_d(g), to_d(r)))
        .collect();
    errors.sort_by(f64::total_cmp);
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    [mean, percentile(&errors, 0.99), percentile(&errors, 1.0)]
}

/// The per-evaluation costs and the AOV error of each of `films`, frame times left at zero.
pub fn method_rows(
    gpu: &Gpu,
    scene: &Scene,
    films: &[Config],
    log: &dyn Fn(&str),
) -> Result<Vec<Row>, BenchError> {
    let (aov_w, aov_h) = (320, 180);
    let reference = render_cpu(
        &Prepared::new(scene, &settings(FilmMethod::Spectral(None), aov_w, aov_h, Aov::Reflectance))?,
        0.0,
    );
    let spectrum = Spectrum::reference(Illuminant::D65);
    let gpu_points = points(1 << 20);
    let mut rows = Vec::new();
    for config in films {
        log(&format!("measuring {}", config.name));
        let prepared = Prepared::new(scene, &config.settings(64, 36, Aov::Beauty))?;
        let slow = matches!(config.film, FilmMethod::Spectral(_) | FilmMethod::Belcour);
        let cpu_ns = cpu_ns_per_eval(&prepared.film_shading(), &points(if slow { 20_000 } else { 400_000 }));
        let gpu_ns = gpu_ns_per_eval(&film_pass(gpu, &prepared, &gpu_points)?, gpu_points.len())?;
        let prepared = Prepared::new(scene, &config.settings(aov_w, aov_h, Aov::Reflectance))?;
        let frame = GpuRenderer::new(gpu, &prepared)?.render(0.0)?;
        let error = aov_error(&frame, &reference, &spectrum);
        rows.push(Row { method: config.name.clone(), cpu_ns, gpu_ns, frame_ms: [0.0; 2], error });
    }
    Ok(rows)
}
