//! Run time against error (`thinfilm-render bench`): every film method's cost per evaluation (on
//! the CPU, and in a GPU film-only pass), its cost per frame of the default scene, and the error of
//! its reflectance AOV against the CPU's direct 1 nm spectral sum; then frame cost against the
//! number of bubbles, and the gain of each skip, timed with it on and off.

use crate::bench_plot::{self, PlotPoint};
use crate::film::FilmMethod;
use crate::film_pass::FilmPass;
use crate::gpu::{Gpu, GpuError, GpuRenderer};
use crate::prepare::{PrepareError, Prepared, Settings, Skips};
use crate::render::render_cpu;
use crate::scene::{Bubble, Scene};
use crate::tiles::TILE;
use crate::trace::Aov;
use glam::{DVec3, Vec3};
use std::path::{Path, PathBuf};
use std::time::Instant;
use thinfilm_bake::lut::{LutSpec, Precision};
use thinfilm_bake::{accuracy, lut_file, sizing, Illuminant, Spectrum};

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

/// One skip, timed with it and without it.
#[derive(Clone, Debug)]
pub struct SkipRow {
    pub skip: &'static str,
    pub case: String,
    pub unit: &'static str,
    pub without: f64,
    pub with: f64,
}

pub struct Report {
    pub methods: Vec<Row>,
    pub scaling: Vec<ScaleRow>,
    pub skips: Vec<SkipRow>,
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
    Plot(#[from] bench_plot::PlotError),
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

fn bake_quietly(spec: &LutSpec) -> thinfilm_bake::lut::Lut {
    thinfilm_bake::bake::bake(spec, &|_| {})
}

/// The fastest of several timings: on a shared machine, the run least disturbed by other work.
fn fastest(v: Vec<f64>) -> f64 {
    v.into_iter().fold(f64::INFINITY, f64::min)
}

/// Timed frames per measurement, after one to warm up.
const FRAMES: usize = 5;

fn settings(film: FilmMethod, width: u32, height: u32, aov: Aov) -> Settings {
    Settings { width, height, samples: 1, film, aov, lut: None, lut_cache: None, skips: Skips::default() }
}

/// Fastest ms per frame of `FRAMES` for each of `settings`, after one to warm up, each renderer
/// built once. The renderers take turns frame by frame, so that a burst of other work on the
/// machine slows them all alike rather than one of them.
fn frame_ms_of(gpu: &Gpu, scene: &Scene, settings: &[Settings]) -> Result<Vec<f64>, BenchError> {
    let prepared = settings.iter().map(|s| Prepared::new(scene, s)).collect::<Result<Vec<_>, _>>()?;
    let mut renderers = prepared.iter().map(|p| GpuRenderer::new(gpu, p)).collect::<Result<Vec<_>, _>>()?;
    let mut best = vec![f64::INFINITY; renderers.len()];
    for i in 0..=FRAMES {
        for (r, best) in renderers.iter_mut().zip(&mut best) {
            let started = Instant::now();
            r.render(i as f32 / 24.0)?;
            if i > 0 {
                *best = best.min(started.elapsed().as_secs_f64() * 1e3);
            }
        }
    }
    Ok(best)
}

/// `frame_ms_of` for one renderer.
fn frame_ms(gpu: &Gpu, scene: &Scene, settings: &Settings) -> Result<f64, BenchError> {
    Ok(frame_ms_of(gpu, scene, std::slice::from_ref(settings))?[0])
}

/// `n` bubbles in one layer across the view of the built-in scene, smaller as they get more so
/// that together they cover about the same share of the image and a ray meets about one: frame
/// cost should then stay with the pixels covered, whatever `n` is.
pub fn bubble_layer(n: usize) -> Scene {
    let mut scene = Scene::builtin();
    let template = scene.bubbles[0];
    // 7 x 3.6 scene units seen at about 6 units; n pi r^2 = 8 of its 25.
    let radius = (8.0 / (std::f32::consts::PI * n as f32)).sqrt().min(1.2);
    scene.bubbles = (0..n)
        .map(|i| {
            let weyl = |a: f32| (0.5 + i as f32 * a).fract();
            let center = Vec3::new(
                (weyl(0.754_877_7) - 0.5) * 7.0,
                (weyl(0.569_840_3) - 0.5) * 3.6,
                -weyl(0.1) * radius,
            );
            Bubble { center, radius, ..template }
        })
        .collect();
    scene
}

/// Measures every method on `scene`, then the scaling and the skips, reporting progress to `log`.
pub fn run(gpu: &Gpu, scene: &Scene, log: &dyn Fn(&str)) -> Result<Report, BenchError> {
    let methods = method_rows(gpu, scene, log)?;
    let scaling = scaling_rows(gpu, log)?;
    let skips = skip_rows(gpu, scene, log)?;
    Ok(Report { methods, scaling, skips })
}

fn method_rows(gpu: &Gpu, scene: &Scene, log: &dyn Fn(&str)) -> Result<Vec<Row>, BenchError> {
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
        let (method, lut) = (*method, lut);
        log(&format!("measuring {name}"));
        let with_lut = |s: Settings| Settings { lut: lut.clone(), ..s };
        // CPU: the path's own film evaluation (f32 LUT sampler, or the f64 sums).
        let prepared = Prepared::new(scene, &with_lut(settings(method, 64, 36, Aov::Beauty)))?;
        let film = prepared.film_shading();
        let slow = matches!(method, FilmMethod::Spectral(_) | FilmMethod::Belcour);
        let cpu_points = points(if slow { 20_000 } else { 400_000 });
        let cpu_ns = fastest(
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
        let gpu_ns = fastest(
            (0..3)
                .map(|_| pass.run().map(|(s, _)| s * 1e9 / gpu_points.len() as f64))
                .collect::<Result<_, _>>()?,
        );
        let prepared = Prepared::new(scene, &with_lut(settings(method, aov_w, aov_h, Aov::Reflectance)))?;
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

/// Bubble counts of the scaling run.
pub const LAYER_SIZES: [usize; 5] = [1, 3, 30, 300, 3000];

fn scaling_rows(gpu: &Gpu, log: &dyn Fn(&str)) -> Result<Vec<ScaleRow>, BenchError> {
    LAYER_SIZES
        .iter()
        .map(|&n| {
            log(&format!("{n} bubbles at 1920x1080"));
            let scene = bubble_layer(n);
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

fn skip_rows(gpu: &Gpu, scene: &Scene, log: &dyn Fn(&str)) -> Result<Vec<SkipRow>, BenchError> {
    let mut rows = Vec::new();
    let hd = settings(FilmMethod::Lut, 1920, 1080, Aov::Beauty);
    let off = |skips: Skips| Settings { skips, ..hd.clone() };
    let all = Skips::default();
    let mut single = scene.clone();
    single.bubbles.truncate(1);
    let cases = [
        (
            "background pass + covered tiles only",
            "default scene",
            scene.clone(),
            Skips { tiles: false, ..all },
        ),
        ("bounding volume hierarchy", "300 bubbles", bubble_layer(300), Skips { bvh: false, ..all }),
        (
            "no reflected-ray tests of other bubbles",
            "one bubble",
            single,
            Skips { reflections: false, ..all },
        ),
    ];
    for (skip, case, scene, without) in cases {
        log(&format!("{skip}: on and off"));
        let ms = frame_ms_of(gpu, &scene, &[off(without), hd.clone()])?;
        rows.push(SkipRow {
            skip,
            case: format!("{case}, LUT, 1920x1080"),
            unit: "ms/frame",
            without: ms[0],
            with: ms[1],
        });
    }

    log("rebuilding between frames: on and off");
    let rebuilt = fastest(
        (0..FRAMES)
            .map(|i| {
                let started = Instant::now();
                let prepared = Prepared::new(scene, &hd)?;
                GpuRenderer::new(gpu, &prepared)?.render(i as f32 / 24.0)?;
                Ok(started.elapsed().as_secs_f64() * 1e3)
            })
            .collect::<Result<_, BenchError>>()?,
    );
    rows.push(SkipRow {
        skip: "nothing rebuilt between frames",
        case: "default scene, LUT, 1920x1080".into(),
        unit: "ms/frame",
        without: rebuilt,
        with: frame_ms(gpu, scene, &hd)?,
    });

    log("environment levels: all and only those read");
    let thumbnail = settings(FilmMethod::Lut, 96, 54, Aov::Beauty);
    let env_kib = |skips: Skips| -> Result<f64, BenchError> {
        let prepared = Prepared::new(scene, &Settings { skips, ..thumbnail.clone() })?;
        let texels: usize = prepared.env.levels.iter().map(|l| l.texels.len()).sum();
        // Rgba16Float on the GPU.
        Ok((texels * 8) as f64 / 1024.0)
    };
    rows.push(SkipRow {
        skip: "only the environment levels a footprint reads",
        case: "built-in 1024x512 sky, 96x54 thumbnail (a pixel spans 2 texels)".into(),
        unit: "KiB of texels",
        without: env_kib(Skips { env_levels: false, ..all })?,
        with: env_kib(all)?,
    });

    log("LUT cache: cold and warm start-up");
    let cache = tempfile::tempdir()?;
    let mut other_film = scene.clone();
    other_film.bubbles[0].film_ior = 1.45;
    let cached = Settings { lut_cache: Some(cache.path().to_path_buf()), ..hd.clone() };
    let start_up = || -> Result<f64, BenchError> {
        let started = Instant::now();
        Prepared::new(&other_film, &cached)?;
        Ok(started.elapsed().as_secs_f64() * 1e3)
    };
    let (cold, warm) = (start_up()?, start_up()?);
    rows.push(SkipRow {
        skip: "LUT cache across runs",
        case: "a film of index 1.45, start-up".into(),
        unit: "ms",
        without: cold,
        with: warm,
    });

    log("range-only bake and LUT size from the error target");
    let default_spec = LutSpec::soap_default();
    let range = scene.thickness_range();
    let narrow = sizing::for_range(&default_spec, range);
    let reference = Spectrum::reference(default_spec.illuminant);
    let points = accuracy::test_points(&narrow, 20_000, 1);
    let max_error = |spec: &LutSpec| accuracy::measure(&bake_quietly(spec), &reference, &points).main.max;
    let texel_bytes = |p: Precision| match p {
        Precision::Half => 6,
        Precision::Float => 12,
    };
    let kib = |spec: &LutSpec| (spec.width * spec.height * texel_bytes(spec.precision)) as f64 / 1024.0;
    rows.push(SkipRow {
        skip: "bake only the scene's thickness range",
        case: format!(
            "{:.0}..{:.0} nm: {}x{} (max dE {:.3} there) instead of {}x{} (max dE {:.3})",
            range.0,
            range.1,
            narrow.width,
            narrow.height,
            max_error(&narrow),
            default_spec.width,
            default_spec.height,
            max_error(&default_spec)
        ),
        unit: "KiB of texels",
        without: kib(&default_spec),
        with: kib(&narrow),
    });
    let target = 0.1;
    let quiet = |_: &sizing::Trial| {};
    let chosen = sizing::smallest_meeting(&default_spec, target, 20_000, 1, &bake_quietly, &quiet);
    let spec = chosen.lut.spec;
    rows.push(SkipRow {
        skip: "LUT size from the error target",
        case: format!(
            "max dE {target}: {}x{} (max dE {:.3}) instead of the largest, 2048x512",
            spec.width, spec.height, chosen.error.main.max
        ),
        unit: "KiB of texels",
        without: kib(&LutSpec { width: 2048, height: 512, ..spec }),
        with: kib(&spec),
    });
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

/// The film methods' table as CSV.
pub fn csv(rows: &[Row]) -> String {
    let mut out = HEADER.join(",") + "\n";
    for r in rows {
        out += &(cells(r, rows).join(",") + "\n");
    }
    out
}

fn table(header: &[&str], rows: impl Iterator<Item = Vec<String>>) -> String {
    let mut out = format!("| {} |\n|{}\n", header.join(" | "), "---|".repeat(header.len()));
    for cells in rows {
        out += &format!("| {} |\n", cells.join(" | "));
    }
    out
}

/// The three tables as markdown.
pub fn markdown(report: &Report) -> String {
    let rows = &report.methods;
    let methods = table(&HEADER, rows.iter().map(|r| cells(r, rows).to_vec()));
    let scaling = table(
        &[
            "bubbles",
            "pixels meeting a film",
            "pixels in covered tiles",
            "GPU ms/frame 1920x1080",
            "ms per megapixel of film",
        ],
        report.scaling.iter().map(|s| {
            vec![
                s.bubbles.to_string(),
                format!("{:.1}%", s.film * 100.0),
                format!("{:.1}%", s.covered * 100.0),
                format!("{:.0}", s.frame_ms),
                format!("{:.0}", s.frame_ms / (s.film * 1920.0 * 1080.0 / 1e6)),
            ]
        }),
    );
    let skips = table(
        &["skip", "case", "without", "with", "gain"],
        report.skips.iter().map(|s| {
            vec![
                s.skip.to_string(),
                s.case.clone(),
                format!("{:.0} {}", s.without, s.unit),
                format!("{:.0} {}", s.with, s.unit),
                format!("{:.1}x", s.without / s.with),
            ]
        }),
    );
    format!("{methods}\n{scaling}\n{skips}")
}

/// The plot of GPU time per evaluation against max error, one point per method and size.
pub fn plot(report: &Report, adapter: &str, path: &Path) -> Result<(), BenchError> {
    let rows = &report.methods;
    let points: Vec<PlotPoint> = rows
        .iter()
        .map(|r| PlotPoint {
            label: r.method.clone(),
            ns_per_eval: r.gpu_ns,
            max_de: r.error[2],
            pareto: on_pareto_front(r, rows),
        })
        .collect();
    bench_plot::plot_png(&points, &format!("film methods on {adapter}: time against error"), path)?;
    Ok(())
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

    #[test]
    fn the_layer_has_the_bubbles_asked_for_inside_the_view() {
        for n in LAYER_SIZES {
            let scene = bubble_layer(n);
            assert_eq!(scene.bubbles.len(), n);
            let prepared = Prepared::new(&scene, &settings(FilmMethod::None, 192, 108, Aov::Beauty)).unwrap();
            assert!(!prepared.tiles.covered.is_empty(), "{n} bubbles cover something");
        }
    }
}
