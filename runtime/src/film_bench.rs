//! Run time against error for every film method (`thinfilm-render bench`): cost per film
//! evaluation on the CPU and in a GPU film-only pass, cost per frame of the default scene, and
//! the error of the reflectance AOV against the CPU's direct 1 nm spectral sum.

use crate::film::FilmMethod;
use crate::film_pass::FilmPass;
use crate::gpu::{Gpu, GpuError, GpuRenderer};
use crate::prepare::{PrepareError, Prepared, Settings};
use crate::render::render_cpu;
use crate::scene::Scene;
use crate::trace::Aov;
use glam::DVec3;
use std::path::PathBuf;
use std::time::Instant;
use thinfilm_bake::lut::{LutSpec, Precision};
use thinfilm_bake::{bake, lut_file, Illuminant, Spectrum};

/// One method's measurements.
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

#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error(transparent)]
    Prepare(#[from] PrepareError),
    #[error("writing a LUT for the benchmark: {0}")]
    Lut(#[from] thinfilm_bake::lut_file::LutError),
    #[error("{0}")]
    Io(#[from] std::io::Error),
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
fn methods(dir: &std::path::Path) -> Result<Vec<(String, FilmMethod, Option<PathBuf>)>, BenchError> {
    let mut list =
        vec![("none".to_string(), FilmMethod::None, None), ("rgb3".into(), FilmMethod::Rgb3, None)];
    for n in [8, 16, 32, 81] {
        list.push((format!("spectral:{n}"), FilmMethod::Spectral(Some(n)), None));
    }
    list.push(("spectral (471)".into(), FilmMethod::Spectral(None), None));
    list.push(("lut 640x192 half (default)".into(), FilmMethod::Lut, None));
    for (w, h, precision) in
        [(256, 64, Precision::Half), (1024, 256, Precision::Half), (2048, 512, Precision::Float)]
    {
        let spec = LutSpec { width: w, height: h, precision, ..LutSpec::soap_default() };
        let path = dir.join(format!("lut_{w}x{h}_{}.exr", precision.name()));
        lut_file::write_lut(&path, &bake::bake(&spec, &|_| {}))?;
        list.push((format!("lut {w}x{h} {}", precision.name()), FilmMethod::Lut, Some(path)));
    }
    Ok(list)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Measures every method on `scene`, reporting progress through `log`.
pub fn run(gpu: &Gpu, scene: &Scene, log: &dyn Fn(&str)) -> Result<Vec<Row>, BenchError> {
    let dir = tempfile::tempdir()?;
    let settings = |film, lut: &Option<PathBuf>, width, height, aov| Settings {
        width,
        height,
        samples: 1,
        film,
        aov,
        lut: lut.clone(),
        lut_cache: None,
    };
    let (aov_w, aov_h) = (320, 180);
    let reference = render_cpu(
        &Prepared::new(scene, &settings(FilmMethod::Spectral(None), &None, aov_w, aov_h, Aov::Reflectance))?,
        0.0,
    );
    let spectrum = Spectrum::reference(Illuminant::D65);
    let gpu_points = points(1 << 20);
    let mut rows = Vec::new();
    for (name, method, lut) in methods(dir.path())? {
        log(&format!("measuring {name}"));
        // CPU: the path's own film evaluation (f32 LUT sampler, or the f64 spectral sum).
        let prepared = Prepared::new(scene, &settings(method, &lut, 64, 36, Aov::Beauty))?;
        let film = prepared.film_shading();
        let cpu_points = points(if matches!(method, FilmMethod::Spectral(_)) { 20_000 } else { 400_000 });
        let cpu_ns = median(
            (0..3)
                .map(|_| {
                    let started = Instant::now();
                    let sum: f32 = cpu_points.iter().map(|p| film.reflectance(0, p[0], p[1]).x).sum();
                    std::hint::black_box(sum);
                    started.elapsed().as_secs_f64() * 1e9 / cpu_points.len() as f64
                })
                .collect(),
        );
        let pass = FilmPass::new(gpu, &prepared, &gpu_points)?;
        pass.run()?;
        let gpu_ns = median(
            (0..3)
                .map(|_| pass.run().map(|(s, _)| s * 1e9 / gpu_points.len() as f64))
                .collect::<Result<_, _>>()?,
        );
        let mut frame_ms = [0.0; 2];
        for (k, (w, h)) in [(1280, 720), (1920, 1080)].into_iter().enumerate() {
            let prepared = Prepared::new(scene, &settings(method, &lut, w, h, Aov::Beauty))?;
            let mut renderer = GpuRenderer::new(gpu, &prepared)?;
            renderer.render(0.0)?;
            let mut times = Vec::new();
            for i in 0..3 {
                let started = Instant::now();
                renderer.render(i as f32 / 24.0)?;
                times.push(started.elapsed().as_secs_f64() * 1e3);
            }
            frame_ms[k] = median(times);
        }
        let prepared = Prepared::new(scene, &settings(method, &lut, aov_w, aov_h, Aov::Reflectance))?;
        let frame = GpuRenderer::new(gpu, &prepared)?.render(0.0)?;
        let to_d = |p: &[f32; 3]| DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
        let mut errors: Vec<f64> = frame
            .pixels
            .iter()
            .zip(&reference.pixels)
            .filter(|(_, r)| **r != [0.0; 3])
            .map(|(g, r)| spectrum.delta_e(to_d(g), to_d(r)))
            .collect();
        errors.sort_by(f64::total_cmp);
        let n = errors.len();
        let error = [errors.iter().sum::<f64>() / n as f64, errors[(n * 99 / 100).min(n - 1)], errors[n - 1]];
        rows.push(Row { method: name, cpu_ns, gpu_ns, frame_ms, error });
    }
    Ok(rows)
}

/// Whether no other row is both cheaper per GPU evaluation and lower in max error.
fn on_pareto_front(r: &Row, rows: &[Row]) -> bool {
    !rows.iter().any(|o| o.gpu_ns < r.gpu_ns && o.error[2] < r.error[2])
}

const HEADER: [&str; 9] = [
    "method",
    "CPU ns/eval",
    "GPU ns/eval",
    "GPU ms/frame 1280x720",
    "GPU ms/frame 1920x1080",
    "dE2000 mean",
    "p99",
    "max",
    "Pareto front (GPU ns, max dE)",
];

fn cells(r: &Row, rows: &[Row]) -> [String; 9] {
    [
        r.method.clone(),
        format!("{:.1}", r.cpu_ns),
        format!("{:.2}", r.gpu_ns),
        format!("{:.0}", r.frame_ms[0]),
        format!("{:.0}", r.frame_ms[1]),
        format!("{:.3}", r.error[0]),
        format!("{:.3}", r.error[1]),
        format!("{:.3}", r.error[2]),
        if on_pareto_front(r, rows) { "yes" } else { "" }.to_string(),
    ]
}

pub fn csv(rows: &[Row]) -> String {
    let mut out = HEADER.join(",") + "\n";
    for r in rows {
        out += &(cells(r, rows).join(",") + "\n");
    }
    out
}

pub fn markdown(rows: &[Row]) -> String {
    let mut out = format!("| {} |\n|{}\n", HEADER.join(" | "), "---|".repeat(HEADER.len()));
    for r in rows {
        out += &format!("| {} |\n", cells(r, rows).join(" | "));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(gpu_ns: f64, max: f64) -> Row {
        Row { method: String::new(), cpu_ns: 0.0, gpu_ns, frame_ms: [0.0; 2], error: [0.0, 0.0, max] }
    }

    #[test]
    fn the_pareto_front_keeps_only_undominated_methods() {
        let rows = [row(10.0, 1.0), row(20.0, 0.5), row(30.0, 0.7), row(5.0, 3.0)];
        let front: Vec<bool> = rows.iter().map(|r| on_pareto_front(r, &rows)).collect();
        assert_eq!(front, [true, true, false, true]);
    }
}
