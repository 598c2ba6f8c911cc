//! Each skip the renderer makes, measured with it and without it in the same run.

use crate::frames::{fastest, frame_ms, frame_ms_of, settings, FRAMES};
use crate::methods::bake_quietly;
use crate::{layer, BenchError};
use std::time::Instant;
use thinfilm_bake::lut::{LutSpec, Precision};
use thinfilm_bake::measure::elapsed_ms;
use thinfilm_bake::{accuracy, sizing, Spectrum};
use thinfilm_render::film::FilmMethod;
use thinfilm_render::frame::Aov;
use thinfilm_render::gpu::{Gpu, GpuRenderer};
use thinfilm_render::prepare::{Prepared, Settings, Skips};
use thinfilm_render::scene::Scene;

/// One skip, timed with it and without it.
#[derive(Clone, Debug)]
pub struct SkipRow {
    pub skip: &'static str,
    pub case: String,
    pub unit: &'static str,
    pub without: f64,
    pub with: f64,
}

/// The skips' experiments, each on the case where it acts.
pub fn skip_rows(gpu: &Gpu, scene: &Scene, log: &dyn Fn(&str)) -> Result<Vec<SkipRow>, BenchError> {
    let hd = settings(FilmMethod::Lut, 1920, 1080, Aov::Beauty);
    let mut rows = frame_skips(gpu, scene, &hd, log)?;
    log("rebuilding between frames: on and off");
    rows.push(rebuilding(gpu, scene, &hd)?);
    log("environment levels: all and only those read");
    rows.push(environment_levels(scene)?);
    log("LUT cache: cold and warm start-up");
    rows.push(lut_cache(scene, &hd)?);
    log("range-only bake and LUT size from the error target");
    rows.push(range_only_bake(scene));
    rows.push(size_from_error_target());
    Ok(rows)
}

/// The skips inside a frame (tiles, hierarchy, reflection tests), each off against all on.
fn frame_skips(
    gpu: &Gpu,
    scene: &Scene,
    hd: &Settings,
    log: &dyn Fn(&str),
) -> Result<Vec<SkipRow>, BenchError> {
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
        ("bounding volume hierarchy", "300 bubbles", layer(scene, 300), Skips { bvh: false, ..all }),
        (
            "no reflected-ray tests of other bubbles",
            "one bubble",
            single,
            Skips { reflections: false, ..all },
        ),
    ];
    let mut rows = Vec::new();
    for (skip, case, scene, without) in cases {
        log(&format!("{skip}: on and off"));
        let ms = frame_ms_of(gpu, &scene, &[Settings { skips: without, ..hd.clone() }, hd.clone()])?;
        let case = format!("{case}, LUT, 1920x1080");
        rows.push(SkipRow { skip, case, unit: "ms/frame", without: ms[0], with: ms[1] });
    }
    Ok(rows)
}

/// Everything prepared and uploaded anew for each frame, against once for all.
fn rebuilding(gpu: &Gpu, scene: &Scene, hd: &Settings) -> Result<SkipRow, BenchError> {
    let rebuilt = (0..FRAMES).map(|i| {
        let started = Instant::now();
        let prepared = Prepared::new(scene, hd)?;
        GpuRenderer::new(gpu, &prepared)?.render(i as f32 / 24.0)?;
        Ok(elapsed_ms(started))
    });
    Ok(SkipRow {
        skip: "nothing rebuilt between frames",
        case: "default scene, LUT, 1920x1080".into(),
        unit: "ms/frame",
        without: fastest(rebuilt.collect::<Result<_, BenchError>>()?),
        with: frame_ms(gpu, scene, hd)?,
    })
}

/// Environment texels held for a thumbnail, with every level and with only those read.
fn environment_levels(scene: &Scene) -> Result<SkipRow, BenchError> {
    let thumbnail = settings(FilmMethod::Lut, 96, 54, Aov::Beauty);
    let env_kib = |skips: Skips| -> Result<f64, BenchError> {
        let prepared = Prepared::new(scene, &Settings { skips, ..thumbnail.clone() })?;
        let texels: usize = prepared.env.levels.iter().map(|l| l.texels.len()).sum();
        // Rgba16Float on the GPU.
        Ok((texels * 8) as f64 / 1024.0)
    };
    let all = Skips::default();
    Ok(SkipRow {
        skip: "only the environment levels a footprint reads",
        case: "built-in 1024x512 sky, 96x54 thumbnail (a pixel spans 2 texels)".into(),
        unit: "KiB of texels",
        without: env_kib(Skips { env_levels: false, ..all })?,
        with: env_kib(all)?,
    })
}

/// Start-up of a film no built-in LUT covers: baked (cold cache), then read back (warm).
fn lut_cache(scene: &Scene, hd: &Settings) -> Result<SkipRow, BenchError> {
    let cache = tempfile::tempdir()?;
    let mut other_film = scene.clone();
    other_film.bubbles[0].film_ior = 1.45;
    let cached = Settings { lut_cache: Some(cache.path().to_path_buf()), ..hd.clone() };
    let start_up = || -> Result<f64, BenchError> {
        let started = Instant::now();
        Prepared::new(&other_film, &cached)?;
        Ok(elapsed_ms(started))
    };
    let (cold, warm) = (start_up()?, start_up()?);
    Ok(SkipRow {
        skip: "LUT cache across runs",
        case: "a film of index 1.45, start-up".into(),
        unit: "ms",
        without: cold,
        with: warm,
    })
}

fn texel_kib(spec: &LutSpec) -> f64 {
    let texel_bytes = match spec.precision {
        Precision::Half => 6,
        Precision::Float => 12,
    };
    (spec.width * spec.height * texel_bytes) as f64 / 1024.0
}

/// A LUT over only the scene's thickness range, against the default over 0-2000 nm.
fn range_only_bake(scene: &Scene) -> SkipRow {
    let default_spec = LutSpec::soap_default();
    let range = scene.thickness_range();
    let narrow = sizing::for_range(&default_spec, range);
    let reference = Spectrum::reference(default_spec.illuminant);
    let points = accuracy::test_points(&narrow, 20_000, 1);
    let max_error = |spec: &LutSpec| accuracy::measure(&bake_quietly(spec), &reference, &points).main.max;
    SkipRow {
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
        without: texel_kib(&default_spec),
        with: texel_kib(&narrow),
    }
}

/// The smallest LUT meeting max dE 0.1, against the largest size the ladder offers.
fn size_from_error_target() -> SkipRow {
    let target = 0.1;
    let quiet = |_: &sizing::Trial| {};
    let chosen = sizing::smallest_meeting(&LutSpec::soap_default(), target, 20_000, 1, &bake_quietly, &quiet);
    let spec = chosen.lut.spec;
    SkipRow {
        skip: "LUT size from the error target",
        case: format!(
            "max dE {target}: {}x{} (max dE {:.3}) instead of the largest, 2048x512",
            spec.width, spec.height, chosen.error.main.max
        ),
        unit: "KiB of texels",
        without: texel_kib(&LutSpec { width: 2048, height: 512, ..spec }),
        with: texel_kib(&spec),
    }
}
