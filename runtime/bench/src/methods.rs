//! Each film method measured alone and in a frame: CPU and GPU cost per evaluation, GPU cost per
//! frame, and the error of its reflectance AOV against the CPU's direct 1 nm spectral sum.

use crate::film_pass::film_pass;
use crate::frames::{fastest, frame_ms_of, settings};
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

/// One film method's measurements.
#[derive(Clone, Debug)]
pub struct Row {
    pub method: String,
    pub cpu_ns: f64,
    pub gpu_ns: f64,
    /// At 1280x720 and 1920x1080, one sample per pixel.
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

/// The methods compared: each film method, and the LUT at several sizes and precisions.
fn methods(dir: &Path) -> Result<Vec<(String, FilmMethod, Option<PathBuf>)>, BenchError> {
    let mut list =
        vec![("none".to_string(), FilmMethod::None, None), ("rgb3".into(), FilmMethod::Rgb3, None)];
    for n in [8, 16, 32, 81] {
        list.push((format!("spectral:{n}"), FilmMethod::Spectral(Some(n)), None));
    }
    list.push(("spectral (471)".into(), FilmMethod::Spectral(None), None));
    list.push(("belcour".into(), FilmMethod::Belcour, None));
    let default = LutSpec::soap_default();
    let name = |w: usize, h: usize, p: Precision| format!("lut {w}x{h} {}", p.name());
    list.push((
        format!("{} (default)", name(default.width, default.height, default.precision)),
        FilmMethod::Lut,
        None,
    ));
    for (w, h, precision) in
        [(256, 64, Precision::Half), (640, 192, Precision::Half), (2048, 512, Precision::Float)]
    {
        let spec = LutSpec { width: w, height: h, precision, ..LutSpec::soap_default() };
        let path = dir.join(format!("lut_{w}x{h}_{}.exr", precision.name()));
        lut_file::write_lut(&path, &bake_quietly(&spec))?;
        list.push((name(w, h, precision), FilmMethod::Lut, Some(path)));
    }
    Ok(list)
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

pub fn method_rows(gpu: &Gpu, scene: &Scene, log: &dyn Fn(&str)) -> Result<Vec<Row>, BenchError> {
    let dir = tempfile::tempdir()?;
    let (aov_w, aov_h) = (320, 180);
    let reference = render_cpu(
        &Prepared::new(scene, &settings(FilmMethod::Spectral(None), aov_w, aov_h, Aov::Reflectance))?,
        0.0,
    );
    let spectrum = Spectrum::reference(Illuminant::D65);
    let gpu_points = points(1 << 20);
    let mut rows = Vec::new();
    let methods = methods(dir.path())?;
    for (name, method, lut) in &methods {
        let method = *method;
        log(&format!("measuring {name}"));
        let with_lut = |s: Settings| Settings { lut: lut.clone(), ..s };
        let prepared = Prepared::new(scene, &with_lut(settings(method, 64, 36, Aov::Beauty)))?;
        let slow = matches!(method, FilmMethod::Spectral(_) | FilmMethod::Belcour);
        let cpu_ns = cpu_ns_per_eval(&prepared.film_shading(), &points(if slow { 20_000 } else { 400_000 }));
        let gpu_ns = gpu_ns_per_eval(&film_pass(gpu, &prepared, &gpu_points)?, gpu_points.len())?;
        let prepared = Prepared::new(scene, &with_lut(settings(method, aov_w, aov_h, Aov::Reflectance)))?;
        let frame = GpuRenderer::new(gpu, &prepared)?.render(0.0)?;
        let error = aov_error(&frame, &reference, &spectrum);
        rows.push(Row { method: name.clone(), cpu_ns, gpu_ns, frame_ms: [0.0; 2], error });
    }
    // Frames last, every method taking its turn in each round, so that their ratios are fair.
    for (k, (w, h)) in [(1280, 720), (1920, 1080)].into_iter().enumerate() {
        log(&format!("frames at {w}x{h}"));
        let all: Vec<Settings> = methods
            .iter()
            .map(|(_, method, lut)| Settings { lut: lut.clone(), ..settings(*method, w, h, Aov::Beauty) })
            .collect();
        for (row, ms) in rows.iter_mut().zip(frame_ms_of(gpu, scene, &all)?) {
            row.frame_ms[k] = ms;
        }
    }
    Ok(rows)
}
