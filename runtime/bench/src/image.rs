//! Each configuration's frame against the ground truth: the image scenes
//! (`thinfilm_render::image_scenes`) rendered on the GPU and compared with the CPU's spectral,
//! polarised, all-bounces truth (`image_error`), as the `ground_truth` tests measure the LUT path.

use crate::frames::settings;
use crate::methods::Config;
use crate::BenchError;
use thinfilm_bake::Primaries;
use thinfilm_render::film::FilmMethod;
use thinfilm_render::frame::{Aov, Frame};
use thinfilm_render::gpu::{Gpu, GpuRenderer};
use thinfilm_render::ground_truth::GroundTruth;
use thinfilm_render::image_error::{first_crossing_cos, image_error, Grid, ImageError};
use thinfilm_render::image_scenes::{image_scenes, ImageScene};
use thinfilm_render::trace::{Transport, MAX_REFLECTED_BOUNCES};

/// The image scenes are rendered at the renderer's default size, so that the real-time path reads
/// the environment with the footprint of a real frame's pixels, and compared on a 64 x 36 grid of
/// those pixels, which is all the ground truth traces (as in `tests/ground_truth.rs`).
pub const SIZE: (u32, u32) = (1280, 720);
pub const GRID: Grid = Grid { step: 20 };

/// One configuration's image error on each image scene, beside its frame time.
#[derive(Clone, Debug)]
pub struct ImageRow {
    pub name: String,
    pub transport: Transport,
    /// GPU ms per frame of the benchmark scene at 1280x720.
    pub frame_ms: f64,
    /// In the order of `image_scenes()`.
    pub scenes: Vec<ImageError>,
}

/// The worst of a row's scenes, statistic by statistic.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Worst {
    /// Mean, p99 and max dE2000 of the interior pixels.
    pub interior: [f64; 3],
    /// Mean, p99 and max dE2000 of the rim pixels.
    pub rim: [f64; 3],
    /// The luminance bias of largest magnitude, with its sign.
    pub luminance_bias: f64,
}

impl ImageRow {
    pub fn worst(&self) -> Worst {
        let max = |f: &dyn Fn(&ImageError) -> f64| self.scenes.iter().map(f).fold(0.0, f64::max);
        let bias =
            self.scenes
                .iter()
                .map(|e| e.luminance_bias)
                .fold(0.0f64, |a, b| if b.abs() > a.abs() { b } else { a });
        Worst {
            interior: [max(&|e| e.interior.mean), max(&|e| e.interior.p99), max(&|e| e.interior.max)],
            rim: [max(&|e| e.rim.mean), max(&|e| e.rim.p99), max(&|e| e.rim.max)],
            luminance_bias: bias,
        }
    }

    /// The p99 the image-level Pareto front is drawn on: the worse of interior and rim, over the
    /// scenes.
    pub fn p99(&self) -> f64 {
        let w = self.worst();
        w.interior[1].max(w.rim[1])
    }
}

/// "s and p apart, 3 bounces" (", no diagonal" where the w_U of a turn is dropped, Eq. M2;
/// ", rest whole" where what is left after the last bounce leaves whole, Eq. M5 off; ", no
/// onward reflections" with Eq. M6 off; ", spectral bands" with Eq. M9 on): how a transport is
/// written in the tables.
pub fn transport_name(t: Transport) -> String {
    let sp = match (t.polarised, t.diagonal) {
        (true, true) => "s and p apart",
        (true, false) => "s and p apart, no diagonal",
        (false, _) => "s and p averaged",
    };
    let plural = if t.reflected_bounces == 1 { "" } else { "s" };
    let rest = if t.chord_rest { "" } else { ", rest whole" };
    let onward = if t.onward_reflections { "" } else { ", no onward reflections" };
    let bands = if t.bands { ", spectral bands" } else { "" };
    format!("{sp}, {} bounce{plural}{rest}{onward}{bands}", t.reflected_bounces)
}

/// The built-in LUT (the one of `films` with no file) with each transport option other than the
/// default, which `films` already has: the first real-time model, each of its shortcuts alone,
/// the w_U of a turn dropped, fewer bounces and more, the onward reflections (Eq. M6) left off,
/// the default of earlier versions (6 bounces, no onward reflections), whose frame time the
/// default spends on them instead, and the products of RGB colours alone, without the spectral
/// bands (Eq. M9).
pub fn transport_configs(films: &[Config]) -> Vec<Config> {
    let lut = films
        .iter()
        .find(|c| c.film == FilmMethod::Lut && c.lut.is_none())
        .expect("the film methods include the built-in LUT");
    let default = Transport::DEFAULT;
    [
        Transport::SIMPLE,
        Transport { polarised: false, ..default },
        Transport { diagonal: false, ..default },
        Transport { reflected_bounces: 1, ..default },
        Transport { reflected_bounces: 6, ..default },
        Transport { chord_rest: false, ..default },
        Transport { onward_reflections: false, ..default },
        Transport { reflected_bounces: 6, onward_reflections: false, ..default },
        Transport { reflected_bounces: MAX_REFLECTED_BOUNCES, ..default },
        Transport::RGB_PRODUCTS,
    ]
    .into_iter()
    .map(|transport| Config { name: format!("lut, {}", transport_name(transport)), transport, ..lut.clone() })
    .collect()
}

/// The 1 nm ground truth of one image scene at the pixels of `GRID`, and their classes.
struct Truth {
    frame: Frame,
    first_cos: Vec<Option<f32>>,
}

fn truth(scene: &ImageScene) -> Result<Truth, BenchError> {
    let prepared = scene.prepare(&settings(FilmMethod::Spectral(None), SIZE.0, SIZE.1, Aov::Beauty))?;
    let truth = GroundTruth::for_prepared(&prepared, 0.0).expect("the spectral beauty has a ground truth");
    Ok(Truth {
        frame: truth.grid_frame(&prepared.view, 1, GRID),
        first_cos: first_crossing_cos(&prepared, GRID),
    })
}

/// The image error of each of `configs` (whose frame times are `frame_ms`), against the truth
/// traced once for all.
pub fn image_rows(
    gpu: &Gpu,
    configs: &[&Config],
    frame_ms: &[f64],
    log: &dyn Fn(&str),
) -> Result<Vec<ImageRow>, BenchError> {
    let scenes = image_scenes();
    let truths = scenes
        .iter()
        .map(|scene| {
            log(&format!("ground truth: {}", scene.name));
            truth(scene)
        })
        .collect::<Result<Vec<_>, _>>()?;
    configs
        .iter()
        .zip(frame_ms)
        .map(|(config, &frame_ms)| {
            log(&format!("image error: {}", config.name));
            let errors = scenes
                .iter()
                .zip(&truths)
                .map(|(scene, truth)| {
                    let prepared = scene.prepare(&config.settings(SIZE.0, SIZE.1, Aov::Beauty))?;
                    let frame = GRID.of(&GpuRenderer::new(gpu, &prepared)?.render(0.0)?);
                    Ok(image_error(&frame, &truth.frame, &truth.first_cos, 1.0, Primaries::Rec709))
                })
                .collect::<Result<Vec<_>, BenchError>>()?;
            Ok(ImageRow { name: config.name.clone(), transport: config.transport, frame_ms, scenes: errors })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use thinfilm_render::image_error::RegionError;

    fn error(interior_p99: f64, rim_p99: f64, luminance_bias: f64) -> ImageError {
        let region = |p99: f64| RegionError { pixels: 10, mean: p99 / 2.0, p99, max: p99 * 2.0 };
        ImageError { interior: region(interior_p99), rim: region(rim_p99), luminance_bias }
    }

    #[test]
    fn the_worst_is_taken_statistic_by_statistic_and_keeps_the_bias_sign() {
        let row = ImageRow {
            name: String::new(),
            transport: Transport::DEFAULT,
            frame_ms: 1.0,
            scenes: vec![error(1.0, 3.0, 0.02), error(2.0, 0.5, -0.05), error(0.5, 1.0, 0.01)],
        };
        let w = row.worst();
        assert_eq!(w.interior, [1.0, 2.0, 4.0]);
        assert_eq!(w.rim, [1.5, 3.0, 6.0]);
        assert_eq!(w.luminance_bias, -0.05);
        assert_eq!(row.p99(), 3.0);
    }

    #[test]
    fn the_transport_options_are_the_default_lut_with_other_transports() {
        let film = |name: &str, film, lut: Option<&str>| Config {
            name: name.into(),
            film,
            lut: lut.map(Into::into),
            transport: Transport::DEFAULT,
        };
        let films = [
            film("none", FilmMethod::None, None),
            film("lut 256x64 half", FilmMethod::Lut, Some("small.exr")),
            film("lut (default)", FilmMethod::Lut, None),
        ];
        let options = transport_configs(&films);
        let transports: Vec<Transport> = options.iter().map(|c| c.transport).collect();
        let default = Transport::DEFAULT;
        assert_eq!(
            transports,
            [
                Transport::SIMPLE,
                Transport { polarised: false, ..default },
                Transport { diagonal: false, ..default },
                Transport { reflected_bounces: 1, ..default },
                Transport { reflected_bounces: 6, ..default },
                Transport { chord_rest: false, ..default },
                Transport { onward_reflections: false, ..default },
                Transport { reflected_bounces: 6, onward_reflections: false, ..default },
                Transport { reflected_bounces: MAX_REFLECTED_BOUNCES, ..default },
                Transport::RGB_PRODUCTS,
            ]
        );
        assert!(!transports.contains(&Transport::DEFAULT), "the default is a film method's row");
        assert!(options.iter().all(|c| c.film == FilmMethod::Lut && c.lut.is_none()));
        assert_eq!(options[0].name, "lut, s and p averaged, 1 bounce, rest whole, no onward reflections");
        assert_eq!(options[2].name, "lut, s and p apart, no diagonal, 2 bounces, spectral bands");
        assert_eq!(options[5].name, "lut, s and p apart, 2 bounces, rest whole, spectral bands");
        assert_eq!(options[6].name, "lut, s and p apart, 2 bounces, no onward reflections, spectral bands");
        assert_eq!(options[7].name, "lut, s and p apart, 6 bounces, no onward reflections, spectral bands");
        assert_eq!(options[9].name, "lut, s and p apart, 2 bounces");
    }
}
