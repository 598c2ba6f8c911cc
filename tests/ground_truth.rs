//! The ground truth (`ground_truth`): its own checks against closed forms and the furnace, its
//! spectral convergence, and the real-time LUT path measured against it (`image_error`).

use glam::{DMat3, DVec3, Vec3};
use num_complex::Complex64;
use thinfilm_bake::{FilmStack, Primaries};
use thinfilm_render::env::EnvSource;
use thinfilm_render::film::FilmMethod;
use thinfilm_render::frame::Aov;
use thinfilm_render::frame::Frame;
use thinfilm_render::gpu::GpuRenderer;
use thinfilm_render::ground_truth::{GroundTruth, Polarisation, Radiance};
use thinfilm_render::image_error::{first_crossing_cos, image_error, Grid, ImageError};
use thinfilm_render::image_scenes::{image_scenes, uniform_bubble, ImageScene};
use thinfilm_render::polarisation::{diagonal_sign, Diattenuation};
use thinfilm_render::prepare::{Prepared, Settings};
use thinfilm_render::render::render_realtime_cpu_at;
use thinfilm_render::scene::Scene;
use thinfilm_render::trace::{Transport, MAX_REFLECTED_BOUNCES};
use thinfilm_tests::{gpu, settings};

/// A linear environment a + B dir: along a chord family its series sums in closed form.
struct Linear {
    a: DVec3,
    b: DMat3,
}

impl Linear {
    fn at(&self, dir: DVec3) -> DVec3 {
        self.a + self.b * dir
    }
}

/// sum_k R^k L(dir_k) where dir_k is `dir` turned k times by the angle from `dir` to `dir_1` (the
/// chord family's rotation): a geometric series, 1 / (1 - R e^{i alpha}) on the turning part.
fn chord_series(env: &Linear, dir: DVec3, dir_1: DVec3, r: f64) -> DVec3 {
    let u = dir.cross(dir_1).normalize();
    let alpha = dir.cross(dir_1).dot(u).atan2(dir.dot(dir_1));
    let g = 1.0 / (1.0 - r * Complex64::from_polar(1.0, alpha));
    let turned = dir * g.re + u.cross(dir) * g.im;
    env.a / (1.0 - r) + env.b * turned
}

/// The whole series of one uniform sphere (centre 0, `radius`), per wavelength and polarisation,
/// for a ray from `origin` along `dir`, filtered to RGB as the ground truth filters.
fn closed_form(
    truth: &GroundTruth,
    env: &Linear,
    radius: f64,
    d_nm: f64,
    origin: DVec3,
    dir: DVec3,
) -> DVec3 {
    let stack = FilmStack::SOAP_BUBBLE;
    let half_b = origin.dot(dir);
    let c = origin.length_squared() - radius * radius;
    let inside = c < 0.0;
    let t =
        if inside { -half_b + (half_b * half_b - c).sqrt() } else { -half_b - (half_b * half_b - c).sqrt() };
    let p1 = origin + dir * t;
    let n1 = p1 / radius;
    let cos = dir.dot(n1).abs();
    let reflect = |d: DVec3, n: DVec3| d - n * (2.0 * d.dot(n));
    let film = stack.at(cos);
    truth
        .spectrum
        .samples
        .iter()
        .map(|s| {
            let rp = film.reflectance(d_nm, s.lambda_nm, s.bin_nm);
            let per_polarisation = |r: f64| {
                if inside {
                    // T out at once, or R, R^2, ... inside first: sum_k T R^k L(dir_k).
                    chord_series(env, dir, reflect(dir, n1), r) * (1.0 - r)
                } else {
                    // R off the front; T in, then T R^k out after k bounces inside.
                    let n2 = (p1 + dir * (2.0 * radius * cos)) / radius;
                    env.at(reflect(dir, n1)) * r
                        + chord_series(env, dir, reflect(dir, n2), r) * (1.0 - r).powi(2)
                }
            };
            s.rgb_weight * (0.5 * (per_polarisation(rp.s) + per_polarisation(rp.p)))
        })
        .sum()
}

#[test]
fn one_sphere_equals_its_closed_form_from_outside_and_inside() {
    let env = Linear {
        a: DVec3::new(0.5, 0.45, 0.4),
        b: DMat3::from_cols_array(&[0.2, -0.1, 0.05, 0.05, 0.15, -0.1, -0.1, 0.05, 0.2]),
    };
    let field = |dir: DVec3| env.at(dir);
    for d_nm in [400.0, 800.0] {
        let mut scene = Scene::builtin();
        scene.bubbles = vec![uniform_bubble(Vec3::ZERO, 1.0, d_nm)];
        let prepared =
            Prepared::new(&scene, &settings(8, 8, 1, FilmMethod::Spectral(None), Aov::Beauty)).unwrap();
        let truth = GroundTruth {
            radiance: Radiance::Function(&field),
            ..GroundTruth::for_prepared(&prepared, 0.0).unwrap()
        };
        let mut worst = 0.0f64;
        for (origin, aim) in [
            (DVec3::new(0.0, 0.3, 3.6), DVec3::ZERO),
            (DVec3::new(0.3, 0.2, 0.5), DVec3::new(0.0, 0.0, -0.5)),
        ] {
            // From through the centre out to a few thousandths of the silhouette.
            for h in [0.02, 0.3, 0.6, 0.8, 0.95, 0.99, 0.999] {
                for side in [DVec3::X, DVec3::new(-0.3, 0.9, 0.1).normalize()] {
                    let dir = (aim + side * h - origin).normalize();
                    let got = truth.trace(origin, dir);
                    let want = closed_form(&truth, &env, 1.0, d_nm as f64, origin, dir);
                    let error = (got.radiance - want).abs().max_element();
                    worst = worst.max(error);
                    assert!(
                        error <= 1e-6,
                        "d {d_nm} from {origin} along {dir}: {} against {want}",
                        got.radiance
                    );
                    // What is cut bounds what is missing.
                    assert!(
                        error <= got.remainder.abs().max_element() * 2.0 + 1e-12,
                        "{error} {:?}",
                        got.remainder
                    );
                }
            }
        }
        eprintln!("{d_nm} nm: ground truth against the closed form, worst {worst:e}");
    }
}

#[test]
fn a_uniform_environment_gives_its_radiance_back() {
    // Exactly representable in half floats, as the environment stores it.
    let radiance = [0.75f32, 0.5, 0.25];
    let mut scenes: Vec<Scene> = image_scenes().into_iter().map(|s| s.scene).collect();
    // Noisy films crossing each other's reflections.
    scenes.push(Scene::builtin());
    for mut scene in scenes {
        scene.environment.source = EnvSource::Color(radiance);
        let prepared =
            Prepared::new(&scene, &settings(32, 18, 1, FilmMethod::Spectral(None), Aov::Beauty)).unwrap();
        let truth = GroundTruth::for_prepared(&prepared, 0.0).unwrap();
        let l = Vec3::from(radiance).as_dvec3();
        let (mut worst, mut worst_account, mut crossings) = (0.0f64, 0.0f64, 0);
        for y in 0..18 {
            for x in 0..32 {
                let dir = prepared.view.ray(x, y, glam::Vec2::splat(0.5)).as_dvec3();
                let traced = truth.trace(prepared.view.origin.as_dvec3(), dir);
                worst = worst.max((traced.radiance - l).abs().max_element());
                // Energy is conserved exactly: what reaches the camera and what was cut add up to L.
                worst_account =
                    worst_account.max((traced.radiance + traced.remainder * l - l).abs().max_element());
                crossings += traced.crossings;
            }
        }
        eprintln!(
            "furnace, {} bubbles: worst {worst:e}, accounting {worst_account:e}, {crossings} crossings",
            scene.bubbles.len()
        );
        assert!(worst <= 1e-6, "{} bubbles: {worst:e}", scene.bubbles.len());
        assert!(worst_account <= 1e-12, "{worst_account:e}");
    }
}

/// The image scenes are rendered at the renderer's default size, so that the real-time path
/// reads the environment with the footprint of a real frame's pixels, and measured on a 64 x 36
/// grid of those pixels, which is all the ground truth traces (it takes seconds a scene there).
const SIZE: (u32, u32) = (1280, 720);
const GRID: Grid = Grid { step: 20 };

/// Who draws an image scene.
#[derive(Clone, Copy, PartialEq)]
enum Path {
    /// The ground truth (the settings' film must be a spectral method).
    Truth,
    /// The real-time path on the CPU, at the grid's pixels only.
    RealTimeCpu,
    /// The real-time path on the GPU, the whole frame.
    Gpu,
}

/// An image scene with `settings` at one sample, at the pixels of `GRID`, with their classes.
fn render(scene: &ImageScene, settings: &Settings, path: Path) -> (Frame, Vec<Option<f32>>) {
    let prepared = scene.prepare(settings).unwrap();
    let frame = match path {
        Path::Truth => GroundTruth::for_prepared(&prepared, 0.0).unwrap().grid_frame(&prepared.view, 1, GRID),
        Path::RealTimeCpu => render_realtime_cpu_at(&prepared, 0.0, GRID),
        Path::Gpu => GRID.of(&GpuRenderer::new(gpu(), &prepared).unwrap().render(0.0).unwrap()),
    };
    (frame, first_crossing_cos(&prepared, GRID))
}

/// The settings of the image-level tests: `film` with `transport`, at `SIZE`, one sample.
fn image_settings(film: FilmMethod, transport: Transport) -> Settings {
    Settings { transport, ..settings(SIZE.0, SIZE.1, 1, film, Aov::Beauty) }
}

fn row(name: &str, e: &ImageError) -> String {
    format!(
        "| {name} | {:.3} / {:.3} / {:.3} | {:.3} / {:.3} / {:.3} | {:+.2}% |",
        e.interior.mean,
        e.interior.p99,
        e.interior.max,
        e.rim.mean,
        e.rim.p99,
        e.rim.max,
        100.0 * e.luminance_bias
    )
}

/// The 1 nm ground truth of every image scene, and its pixel classes, rendered once for the tests
/// that need them (two overlapping bubbles take most of a minute).
fn truths() -> &'static [(Frame, Vec<Option<f32>>)] {
    static TRUTHS: std::sync::OnceLock<Vec<(Frame, Vec<Option<f32>>)>> = std::sync::OnceLock::new();
    TRUTHS.get_or_init(|| {
        let truth = image_settings(FilmMethod::Spectral(None), Transport::DEFAULT);
        image_scenes().iter().map(|scene| render(scene, &truth, Path::Truth)).collect()
    })
}

#[test]
fn the_truth_at_81_bins_is_within_0_1_of_the_1_nm_truth() {
    for (scene, (reference, classes)) in image_scenes().iter().zip(truths()) {
        let (coarse, _) =
            render(scene, &image_settings(FilmMethod::Spectral(Some(81)), Transport::DEFAULT), Path::Truth);
        let e = image_error(&coarse, reference, classes, 1.0, Primaries::Rec709);
        eprintln!("{}", row(scene.name, &e));
        assert!(e.interior.pixels + e.rim.pixels > 200, "{}: the bubble covers the view", scene.name);
        assert!(e.interior.p99 <= 0.1 && e.rim.p99 <= 0.1, "{}: {e:?}", scene.name);
    }
}

/// Bounds on the real-time LUT path (the default transport) against the ground truth, per scene
/// (in `image_scenes`' order): interior p99, rim p99 and |luminance bias|, the aims (interior
/// 1.0, rim 2.0, bias 0.5%). Measured on both twins: interior p99 0.859, 0.142, 0.728, 0.362,
/// 0.687 and rim 1.217, 0.249, 0.630, 0.457, 0.858. The spectral bands (Eq. M9) take the two-tone
/// sky's interior within its aim (1.014 with RGB products alone, where the film is the exact
/// film's to 0.04, `where_the_lut_path_error_comes_from`, and more bounces leave it within 0.05);
/// the rest of each chord series (Eq. M5) follows the rim's bounces (without it the two-tone rim
/// was at 2.474); the onward reflections (Eq. M6) take the overlapping bubbles' interior from
/// 2.119 to 0.942 before the bands (`onward_reflections_bring_overlapping_bubbles_closer_to_the_truth`).
const LUT_PATH_ERROR: [(f64, f64, f64); 5] = [(1.0, 2.0, 0.005); 5];

#[test]
fn the_lut_path_against_the_truth() {
    eprintln!("| scene | path | interior dE2000 mean / p99 / max | rim mean / p99 / max | luminance bias |");
    for ((scene, (truth, classes)), bound) in image_scenes().iter().zip(truths()).zip(LUT_PATH_ERROR) {
        let started = std::time::Instant::now();
        let lut = image_settings(FilmMethod::Lut, Transport::DEFAULT);
        let (cpu, _) = render(scene, &lut, Path::RealTimeCpu);
        let (gpu, _) = render(scene, &lut, Path::Gpu);
        let zero = image_error(truth, truth, classes, 1.0, Primaries::Rec709);
        assert_eq!((zero.interior.max, zero.rim.max, zero.luminance_bias), (0.0, 0.0, 0.0));
        for (path, frame) in [("lut, CPU", &cpu), ("lut, GPU", &gpu)] {
            let e = image_error(frame, truth, classes, 1.0, Primaries::Rec709);
            eprintln!("{}", row(&format!("{} | {path}", scene.name), &e));
            let (interior, rim, bias) = bound;
            assert!(
                e.interior.p99 <= interior && e.rim.p99 <= rim && e.luminance_bias.abs() <= bias,
                "{} | {path}: {e:?} against {bound:?}",
                scene.name
            );
        }
        // Both real-time twins share one transport model: they differ only by f32 rounding.
        let twins = image_error(&gpu, &cpu, classes, 1.0, Primaries::Rec709);
        eprintln!("{}", row(&format!("{} | GPU against CPU", scene.name), &twins));
        eprintln!("({:.1} s)", started.elapsed().as_secs_f64());
        assert!(twins.interior.p99 <= 0.1 && twins.rim.p99 <= 0.1, "{}: {twins:?}", scene.name);
    }
}

#[test]
fn where_the_lut_path_error_comes_from() {
    // Each of the real-time path's shortcuts turned back on alone, with the exact film (the CPU
    // twin of the GPU's --film spectral) and with the LUT, against the ground truth.
    eprintln!("| scene | against the truth | interior dE2000 mean / p99 / max | rim mean / p99 / max | luminance bias |");
    let mut averaged_against_default = Vec::new();
    for (scene, (truth, classes)) in image_scenes().iter().zip(truths()) {
        let mut errors = Vec::new();
        for (what, film, transport) in [
            (
                "the first real-time model (s and p averaged, one bounce)",
                FilmMethod::Spectral(None),
                Transport::SIMPLE,
            ),
            (
                "s and p averaged",
                FilmMethod::Spectral(None),
                Transport { polarised: false, ..Transport::DEFAULT },
            ),
            (
                "one bounce, the rest whole",
                FilmMethod::Spectral(None),
                Transport { reflected_bounces: 1, chord_rest: false, ..Transport::DEFAULT },
            ),
            (
                "the rest whole",
                FilmMethod::Spectral(None),
                Transport { chord_rest: false, ..Transport::DEFAULT },
            ),
            (
                "one bounce",
                FilmMethod::Spectral(None),
                Transport { reflected_bounces: 1, ..Transport::DEFAULT },
            ),
            ("default transport, exact film", FilmMethod::Spectral(None), Transport::DEFAULT),
            ("default transport without the bands, LUT", FilmMethod::Lut, Transport::RGB_PRODUCTS),
        ] {
            let (frame, _) = render(scene, &image_settings(film, transport), Path::RealTimeCpu);
            let e = image_error(&frame, truth, classes, 1.0, Primaries::Rec709);
            eprintln!("{}", row(&format!("{} | {what}", scene.name), &e));
            errors.push(e);
        }
        let [simple, averaged, one_bounce_whole, rest_whole, one_bounce, exact, lut] = errors[..] else {
            unreachable!()
        };
        // The film's share is the LUT's: the exact film's transport error is the LUT path's.
        assert!((exact.interior.p99 - lut.interior.p99).abs() < 0.1, "{}: {exact:?} {lut:?}", scene.name);
        // The default transport is closer to the truth than the first model, and than one bounce
        // with the rest left whole, in every scene; averaging s and p is compared over the scenes.
        let worst = |e: &ImageError| e.interior.p99.max(e.rim.p99);
        for (what, e) in [("one bounce, rest whole", one_bounce_whole), ("first model", simple)] {
            assert!(worst(&e) > worst(&exact), "{}: {what} {e:?} against {exact:?}", scene.name);
        }
        averaged_against_default.push((worst(&averaged), worst(&exact)));
        // The rest of a chord series (Eq. M5) acts at the rim, where R is large after the last
        // bounce. In one bubble of uniform film it is the series itself: one bounce and the rest is
        // the default's image to the f32 rounding of the two walks (measured p99 within 0.01). Where
        // a second bubble's films reflect or pass the exits, the bounces still see them and the
        // exits do not.
        assert!(rest_whole.rim.p99 >= exact.rim.p99, "{}: {rest_whole:?} against {exact:?}", scene.name);
        if scene.scene.bubbles.len() == 1 {
            assert!(rest_whole.rim.p99 > exact.rim.p99, "{}: {rest_whole:?} against {exact:?}", scene.name);
            let near = |a: f64, b: f64| (a - b).abs() <= 0.02;
            assert!(
                near(one_bounce.interior.p99, exact.interior.p99) && near(one_bounce.rim.p99, exact.rim.p99),
                "{}: {one_bounce:?} against {exact:?}",
                scene.name
            );
        }
    }
    // Averaging s and p costs accuracy in the worst scene (the two-tone sky, p99 4.3 against 1.0)
    // and in every other but one: under the 800 nm film's coloured lobes it measured lower than
    // the default (p99 0.74 against 0.87), an error of the default's that averaging happens to
    // offset there, not a gain of averaging elsewhere.
    let worse = averaged_against_default.iter().filter(|(a, d)| a > d).count();
    let max = |f: fn(&(f64, f64)) -> f64| averaged_against_default.iter().map(f).fold(0.0, f64::max);
    assert!(max(|e| e.0) > max(|e| e.1) && worse >= 4, "{averaged_against_default:?}");
}

#[test]
fn the_most_reflected_bounces_are_no_worse_than_the_default() {
    // More bounces follow more of each chord series at its own films before the rest (Eq. M5)
    // takes the last one's, so following the most a run may ask for brings each scene as close to
    // the truth as the default does, or closer. Near
    // grazing incidence a film's RGB reflectance can exceed 1 in one channel (the colour of a
    // spectrum just under 1, outside the gamut); passed on as it is, a chord series R^k inside a
    // bubble grew with k instead of dying out, and the overlapping bubbles' rim p99 went from 2.0
    // at 6 bounces to 7.0 at 16.
    eprintln!("| scene | path, bounces | interior dE2000 mean / p99 / max | rim mean / p99 / max | luminance bias |");
    for (scene, (truth, classes)) in image_scenes().iter().zip(truths()) {
        let error = |bounces, path| {
            let transport = Transport { reflected_bounces: bounces, ..Transport::DEFAULT };
            let (frame, _) = render(scene, &image_settings(FilmMethod::Lut, transport), path);
            let e = image_error(&frame, truth, classes, 1.0, Primaries::Rec709);
            let name = if path == Path::Gpu { "GPU" } else { "CPU" };
            eprintln!("{}", row(&format!("{} | {name}, {bounces}", scene.name), &e));
            e
        };
        for path in [Path::RealTimeCpu, Path::Gpu] {
            let (default, most) =
                (error(Transport::DEFAULT.reflected_bounces, path), error(MAX_REFLECTED_BOUNCES, path));
            assert!(
                most.interior.p99 <= default.interior.p99 + 0.1 && most.rim.p99 <= default.rim.p99 + 0.1,
                "{}: {most:?} at {MAX_REFLECTED_BOUNCES} bounces against {default:?}",
                scene.name
            );
        }
    }
}

#[test]
fn two_reflections_at_brewster_angle_follow_malus_law() {
    // A ray reflects off bubble A at Brewster's angle (tan theta = 1.33), where a soap film of any
    // thickness reflects no p (r12_p = r23_p = 0), so the light it sends to the camera is pure s.
    // Before that it reflected off bubble B, also at Brewster's angle, in a plane of incidence
    // turned by psi about the ray: B passes s_B, and A keeps the cos^2(psi) of it that is s_A. The
    // environment is a narrow lobe about that path's exit direction, so the pixel is its weight:
    // 1/2 cos^2(psi) R_s,A R_s,B per wavelength, and 1/4 R_A R_B with s and p averaged.
    let theta = 1.33f64.atan();
    let (sin, cos) = theta.sin_cos();
    let dir = DVec3::NEG_Z;
    let p_a = DVec3::new(0.0, 0.0, -5.0);
    let n_a = DVec3::new(sin, 0.0, cos);
    let r_a = dir - n_a * (2.0 * dir.dot(n_a));
    let p_b = p_a + r_a * 5.0;
    let d_nm = 300.0;
    for psi_deg in [0.0f64, 30.0, 60.0, 90.0] {
        let psi = psi_deg.to_radians();
        // The normal at B: Brewster's angle from -r_a, its plane turned by psi from A's (x-z).
        let across = DVec3::Y * psi.sin() + r_a.cross(DVec3::Y) * psi.cos();
        let n_b = -r_a * cos + across * sin;
        let r_b = r_a - n_b * (2.0 * r_a.dot(n_b));
        let mut scene = Scene::builtin();
        scene.bubbles = vec![
            uniform_bubble((p_a - n_a).as_vec3(), 1.0, d_nm as f32),
            uniform_bubble((p_b - n_b).as_vec3(), 1.0, d_nm as f32),
        ];
        let prepared =
            Prepared::new(&scene, &settings(8, 8, 1, FilmMethod::Spectral(None), Aov::Beauty)).unwrap();
        // The bubbles are stored in f32: take the geometry they have.
        let centre = |i: usize| DVec3::from_array(prepared.bubbles[i].center.map(f64::from));
        let (n_a, n_b) = ((p_a - centre(0)).normalize(), (p_b - centre(1)).normalize());
        let (cos_a, cos_b) = (-dir.dot(n_a), -r_a.dot(n_b));
        // 1 mrad wide: the f32 centres turn the path by ~1e-7 rad, which then costs 1e-8 of it.
        let lobe = move |d: DVec3| DVec3::splat((-(d - r_b).length_squared() / 1e-6).exp());
        let truth = GroundTruth {
            radiance: Radiance::Function(&lobe),
            ..GroundTruth::for_prepared(&prepared, 0.0).unwrap()
        };
        let got = truth.trace(DVec3::ZERO, dir).radiance;
        let unpolarised =
            GroundTruth { polarisation: Polarisation::Averaged, ..truth }.trace(DVec3::ZERO, dir).radiance;
        let stack = FilmStack::SOAP_BUBBLE;
        let (film_a, film_b) = (stack.at(cos_a), stack.at(cos_b));
        let (mut want, mut want_unpolarised) = (DVec3::ZERO, DVec3::ZERO);
        for s in &truth.spectrum.samples {
            let r_a = film_a.reflectance(d_nm, s.lambda_nm, s.bin_nm);
            let r_b = film_b.reflectance(d_nm, s.lambda_nm, s.bin_nm);
            // In the f32 geometry p is extinguished only to ~1e-14, so it is kept.
            let (c2, s2) = (psi.cos().powi(2), psi.sin().powi(2));
            let weight = 0.5 * (c2 * (r_a.s * r_b.s + r_a.p * r_b.p) + s2 * (r_a.s * r_b.p + r_a.p * r_b.s));
            want += s.rgb_weight * weight;
            want_unpolarised += s.rgb_weight * (r_a.unpolarised() * r_b.unpolarised());
        }
        eprintln!(
            "psi {psi_deg}: {got} (Malus: {want}), averaged s and p: {unpolarised} ({want_unpolarised})"
        );
        assert!((got - want).abs().max_element() < 1e-6 * want_unpolarised.max_element(), "psi {psi_deg}");
        assert!((unpolarised - want_unpolarised).abs().max_element() < 1e-6 * want_unpolarised.max_element());
    }
}

/// with every colour (LUT, environment, truth, and the CIELAB comparison) in each working space.
/// The truth here sums 81 bins, within p99 0.1 of the 1 nm truth in Rec.709 (the test above),
/// so that the three spaces fit in the suite's time.
#[test]
fn the_lut_path_against_the_truth_in_each_primaries() {
    eprintln!(
        "| scene | primaries | interior dE2000 mean / p99 / max | rim mean / p99 / max | luminance bias |"
    );
    for scene in image_scenes() {
        let mut interior_p99 = Vec::new();
        for primaries in Primaries::ALL {
            let in_primaries = |film| Settings { primaries, ..image_settings(film, Transport::DEFAULT) };
            let (truth, classes) = render(&scene, &in_primaries(FilmMethod::Spectral(Some(81))), Path::Truth);
            let (lut, _) = render(&scene, &in_primaries(FilmMethod::Lut), Path::RealTimeCpu);
            let e = image_error(&lut, &truth, &classes, 1.0, primaries);
            eprintln!("{}", row(&format!("{} | {}", scene.name, primaries.name()), &e));
            assert!(e.interior.pixels + e.rim.pixels > 200, "{}: the bubble covers the view", scene.name);
            interior_p99.push(e.interior.p99);
        }
        // The basis changes only the RGB products' part of the error.
        for (p, e) in Primaries::ALL.iter().zip(&interior_p99) {
            assert!(
                *e <= 2.0 * interior_p99[0],
                "{}: {}: interior p99 {e:.3} against Rec.709's {:.3}",
                scene.name,
                p.name(),
                interior_p99[0]
            );
        }
    }
}

/// The first two image scenes with 150 to 900 nm of five-octave noise for a film, each with its
/// 1 nm ground truth and pixel classes.
fn varying_films() -> impl Iterator<Item = (ImageScene, Frame, Vec<Option<f32>>)> {
    image_scenes().into_iter().take(2).map(|mut scene| {
        let b = &mut scene.scene.bubbles[0];
        (b.thickness_min_nm, b.thickness_max_nm, b.noise_scale, b.noise_octaves, b.drainage) =
            (150.0, 900.0, 1.6, 5, 0.35);
        let truth = image_settings(FilmMethod::Spectral(None), Transport::DEFAULT);
        let (truth, classes) = render(&scene, &truth, Path::Truth);
        (scene, truth, classes)
    })
}

#[test]
fn the_rest_of_a_chord_series_helps_where_the_film_varies() {
    // The five scenes' films are uniform, where the rest's exits (Eq. M5) are the series itself.
    // Over a film that varies (150 to 900 nm, five octaves of noise) they take the mean
    // reflectance of the bounces followed, which must do better at the rim than leaving the rest
    // whole, at the default's 2 bounces and at 6 (measured rim p99, rest against whole: 5.02
    // against 5.45 and 5.06 against 5.21 under the two-tone sky; 1.92 against 3.46 and 1.68
    // against 2.31 under the lobes; the last bounce's reflectance alone did worse than whole).
    // After 6 bounces the interiors do not change; after 2 the rest carries part of them too,
    // which helps under the lobes (interior p99 0.52 against 0.79) and moves the two-tone sky's
    // by 0.014 (2.532 against 2.518). One bounce and the rest: rim 10.0 and 3.3. The bounces read
    // the film at their own crossings, so 6 do better than 2 under the lobes (interior 0.36, rim
    // 1.68) and the same under the two-tone sky (2.53, 5.06).
    // Without the bands (`the_spectral_bands_help_where_the_film_varies` adds them), so that the
    // rest is what changes.
    for (scene, truth, classes) in varying_films() {
        let base = Transport::RGB_PRODUCTS;
        let six = Transport { reflected_bounces: 6, ..base };
        let [rest, whole, rest_6, whole_6, one_bounce] = [
            ("2 bounces, no spectral bands", base),
            ("the rest whole", Transport { chord_rest: false, ..base }),
            ("6 bounces", six),
            ("6 bounces, the rest whole", Transport { chord_rest: false, ..six }),
            ("one bounce", Transport { reflected_bounces: 1, ..base }),
        ]
        .map(|(what, transport)| {
            let (frame, _) = render(&scene, &image_settings(FilmMethod::Lut, transport), Path::RealTimeCpu);
            let e = image_error(&frame, &truth, &classes, 1.0, Primaries::Rec709);
            eprintln!("{}", row(&format!("{}, varying film | {what}", scene.name), &e));
            e
        });
        for (rest, whole) in [(rest, whole), (rest_6, whole_6)] {
            assert!(
                rest.rim.p99 < whole.rim.p99 && rest.rim.mean < whole.rim.mean,
                "{}: {rest:?} {whole:?}",
                scene.name
            );
        }
        assert!(
            (rest_6.interior.p99 - whole_6.interior.p99).abs() < 0.01,
            "{}: {rest_6:?} {whole_6:?}",
            scene.name
        );
        assert!(rest.interior.p99 < whole.interior.p99 + 0.02, "{}: {rest:?} {whole:?}", scene.name);
        // Where the film varies the bounces read it at their own crossings, which the exits
        // cannot: one bounce and the rest, as good as the default on uniform films, is not here.
        assert!(one_bounce.rim.p99 > rest.rim.p99, "{}: {one_bounce:?} {rest:?}", scene.name);
    }
}

/// Outside the aims: the first scene's uniform film made thicker. Under the two-tone sky the LUT
/// path without the bands is further from the truth over films of 0.7 to 4 um than over the 400
/// nm the aims are set on (measured interior / rim p99: 2.95 / 6.36 at 700 nm, 2.80 / 8.02 at
/// 1 um, 2.33 / 4.57 at 2 um, 2.31 / 4.58 at 4 um, against 1.01 / 1.77), and the exact film at
/// each crossing (`--film spectral` on the same transport) is as far: it is the transport's
/// product of film colours (runtime/MODEL.md §11), not the table. The default's bands do not take
/// it away: interior p99 3.21 at 700 nm and 3.31 at 1 um (rim 5.37 and 8.31), 2.36 at 2 um; past
/// their tables' end, 2 um, a film takes none.
#[test]
fn thicker_films_under_the_two_tone_sky() {
    let base = image_scenes().into_iter().next().expect("the two-tone scene");
    for d_nm in [700.0, 1000.0, 2000.0, 4000.0] {
        let mut scene = base.clone();
        for b in &mut scene.scene.bubbles {
            (b.thickness_min_nm, b.thickness_max_nm) = (d_nm, d_nm);
        }
        let truth = image_settings(FilmMethod::Spectral(None), Transport::DEFAULT);
        let (truth, classes) = render(&scene, &truth, Path::Truth);
        let [lut, bands, exact] = [
            ("lut, no spectral bands", FilmMethod::Lut, Transport::RGB_PRODUCTS),
            ("lut, default (spectral bands)", FilmMethod::Lut, Transport::DEFAULT),
            ("exact film, the same transport", FilmMethod::Spectral(None), Transport::RGB_PRODUCTS),
        ]
        .map(|(what, film, transport)| {
            let (frame, _) = render(&scene, &image_settings(film, transport), Path::RealTimeCpu);
            let e = image_error(&frame, &truth, &classes, 1.0, Primaries::Rec709);
            eprintln!("{}", row(&format!("one bubble, {d_nm} nm, two-tone sky | {what}"), &e));
            e
        });
        for (l, x) in [(lut.interior.p99, exact.interior.p99), (lut.rim.p99, exact.rim.p99)] {
            assert!((l - x).abs() <= 0.05, "{d_nm} nm: {lut:?} against the exact film's {exact:?}");
        }
        assert!(lut.interior.p99 > 2.0, "{d_nm} nm: {lut:?}: the aims reached, say so");
        if d_nm > thinfilm_bake::bands::BAND_THICKNESS_NM as f32 {
            assert_eq!(bands, lut, "{d_nm} nm: past the band tables' end, no correction");
        }
    }
}

/// Onward reflections (runtime/MODEL.md Eq. M6), which the default follows: over the overlapping
/// bubbles the reflections of the films that the light passed at a bounce crosses on its way on
/// are followed instead of read from the environment, on both twins. In one bubble a ray that
/// leaves its film meets no other, so the other scenes do not change at all. Measured interior /
/// rim p99 at the default's 2 bounces: 2.119 / 1.928 without, 0.942 / 1.007 with, on both twins:
/// the interior and rim aims (at 6 bounces, before the default took onward reflections: 2.125 /
/// 1.957 and 0.947 / 1.007; with w_U dropped, Eq. M2, 2.615 and 1.180; then a build with
/// ONWARD_RAYS at 4 gave 1.487 / 1.007, at 32 the same as 8).
#[test]
fn onward_reflections_bring_overlapping_bubbles_closer_to_the_truth() {
    // Without the bands (`the_spectral_bands_bring_the_lut_path_within_the_aims` adds them).
    let onward = image_settings(FilmMethod::Lut, Transport::RGB_PRODUCTS);
    let without_onward =
        image_settings(FilmMethod::Lut, Transport { onward_reflections: false, ..Transport::RGB_PRODUCTS });
    eprintln!("| scene | path | interior dE2000 mean / p99 / max | rim mean / p99 / max | luminance bias |");
    for (scene, (truth, classes)) in image_scenes().iter().zip(truths()) {
        let (cpu, _) = render(scene, &onward, Path::RealTimeCpu);
        if scene.scene.bubbles.len() == 1 {
            let (without, _) = render(scene, &without_onward, Path::RealTimeCpu);
            assert!(cpu.pixels == without.pixels, "{}: one bubble has no onward reflections", scene.name);
            continue;
        }
        let (gpu, _) = render(scene, &onward, Path::Gpu);
        let (without, _) = render(scene, &without_onward, Path::RealTimeCpu);
        let before = image_error(&without, truth, classes, 1.0, Primaries::Rec709);
        eprintln!("{}", row(&format!("{} | lut, CPU, no onward reflections", scene.name), &before));
        for (path, frame) in [("lut, CPU, onward reflections", &cpu), ("lut, GPU, onward reflections", &gpu)]
        {
            let e = image_error(frame, truth, classes, 1.0, Primaries::Rec709);
            eprintln!("{}", row(&format!("{} | {path}", scene.name), &e));
            assert!(
                e.interior.p99 <= 1.0 && e.rim.p99 <= 2.0 && e.luminance_bias.abs() <= 0.005,
                "{path}: {e:?}"
            );
            assert!(e.interior.p99 < 0.5 * before.interior.p99, "{path}: {e:?} against {before:?}");
        }
        let twins = image_error(&gpu, &cpu, classes, 1.0, Primaries::Rec709);
        assert!(twins.interior.p99 <= 0.1 && twins.rim.p99 <= 0.1, "{}: {twins:?}", scene.name);
    }
}

/// Where the plane of incidence turns between bubbles, light gains a diagonal linear polarisation
/// (w_U), which the next turn turns back into w_Q and the next film into intensity. The real-time
/// path carries it (Eq. M2) with the films' cross terms taken without retardance; dropped, it was
/// what was left of the overlapping bubbles' interior once onward reflections are followed.
/// Measured interior p99 with the default's onward reflections: 1.180 without w_U against the
/// truth, 0.947 against a truth that drops it too (`Polarisation::SAndP`), 0.942 with it against
/// the truth; without onward reflections 2.616 and 2.119. The truth with the real-time path's cross terms
/// (`Polarisation::NoRetardance`) is within p99 0.001 of itself there. The bounds leave room for
/// the twins' rounding.
#[test]
fn carrying_the_diagonal_polarisation_brings_overlapping_bubbles_to_the_truth() {
    let scenes = image_scenes();
    let (scene, (truth, classes)) =
        scenes.iter().zip(truths()).find(|(s, _)| s.scene.bubbles.len() > 1).expect("a scene of two bubbles");
    let prepared = scene.prepare(&image_settings(FilmMethod::Spectral(None), Transport::DEFAULT)).unwrap();
    let truth_with = |polarisation| {
        GroundTruth { polarisation, ..GroundTruth::for_prepared(&prepared, 0.0).unwrap() }.grid_frame(
            &prepared.view,
            1,
            GRID,
        )
    };
    let (s_and_p, no_retardance) = (truth_with(Polarisation::SAndP), truth_with(Polarisation::NoRetardance));
    let against = |frame: &Frame, truth: &Frame, what: &str| {
        let e = image_error(frame, truth, classes, 1.0, Primaries::Rec709);
        eprintln!("{}", row(&format!("{} | {what}", scene.name), &e));
        e
    };
    let cross_terms = against(&no_retardance, truth, "the truth with no retardance, against the truth");
    assert!(cross_terms.interior.p99 <= 0.05 && cross_terms.rim.p99 <= 0.05, "{cross_terms:?}");
    let lut = |onward_reflections, diagonal| {
        let transport = Transport { onward_reflections, diagonal, ..Transport::RGB_PRODUCTS };
        render(scene, &image_settings(FilmMethod::Lut, transport), Path::RealTimeCpu).0
    };
    for onward in [false, true] {
        let (with, without) = (lut(onward, true), lut(onward, false));
        let name = if onward { "no spectral bands" } else { "no onward reflections, no spectral bands" };
        let e_without = against(&without, truth, &format!("lut, CPU, {name}, no w_U, against the truth"));
        let e_dropped =
            against(&without, &s_and_p, &format!("lut, CPU, {name}, no w_U, against the truth without w_U"));
        let e_with = against(&with, truth, &format!("lut, CPU, {name}, with w_U, against the truth"));
        assert!(e_with.interior.p99 < e_without.interior.p99 - 0.15, "{e_with:?} against {e_without:?}");
        assert!(
            e_dropped.interior.p99 < e_without.interior.p99 - 0.15,
            "{e_dropped:?} against {e_without:?}"
        );
        if onward {
            assert!(e_with.interior.p99 <= 1.0 && e_with.rim.p99 <= 2.0, "{e_with:?}");
        }
    }
}

/// The real-time path's cross terms (Eq. M2: x = -+sqrt(R_s R_p) reflected, sqrt(T_s T_p)
/// passed, from the RGB of R_s and R_p) against the colour of the films' own (the real part of
/// each wavelength's hat mean of r_s conj(r_p) and of the scaled t_s conj(t_p), TRANSPORT.md
/// Eq. T6), over d = 0-2000 nm and cos = 0.02-1: the larger of the two differences in any channel
/// at each point. Measured: median 0.005, p90 0.019, p99 0.15, max 0.35; the largest are in the
/// out-of-gamut red of films near 300 and 1000 nm at cos 0.3 and below, and near grazing
/// incidence, where the films' retardance is largest.
#[test]
fn the_real_time_cross_terms_are_close_to_the_films_own() {
    let spectrum = thinfilm_bake::Spectrum::reference(thinfilm_bake::Illuminant::D65);
    let stack = FilmStack::SOAP_BUBBLE;
    let mut differences = Vec::new();
    for d_nm in (0..=2000).step_by(20).map(f64::from) {
        for cos_theta in (1..=50).map(|i| i as f64 / 50.0) {
            let (film, cross) = (stack.at(cos_theta), stack.cross_terms_at(cos_theta));
            let (mut r_cross, mut t_cross) = (DVec3::ZERO, DVec3::ZERO);
            for s in &spectrum.samples {
                let [r, t] = cross.at(d_nm, s.lambda_nm, s.bin_nm);
                (r_cross, t_cross) = (r_cross + s.rgb_weight * r.re, t_cross + s.rgb_weight * t.re);
            }
            let rgb = spectrum.film_rgb_polarised_at(&film, d_nm).map(|c| c.as_vec3());
            let sign = diagonal_sign(cos_theta as f32, stack.eta_film as f32);
            let (reflected, passed) = Diattenuation::reflected_and_passed(rgb, Some(sign), None);
            let difference =
                (reflected.x.as_dvec3() - r_cross).abs().max((passed.x.as_dvec3() - t_cross).abs());
            differences.push(difference.max_element());
        }
    }
    differences.sort_by(f64::total_cmp);
    let at = |q: f64| differences[((differences.len() - 1) as f64 * q) as usize];
    eprintln!("median {:.4}, p90 {:.4}, p99 {:.4}, max {:.4}", at(0.5), at(0.9), at(0.99), at(1.0));
    assert!(at(0.5) <= 0.01 && at(0.9) <= 0.03, "{:?}", [at(0.5), at(0.9), at(0.99)]);
}

/// The spectral bands (Eq. M7-M9), which the default carries, correct the products of film
/// colours along a path: with RGB products alone (`--no-spectral-bands`) the two-tone sky's
/// interior misses its aim, and no scene's interior p99 is better than with the bands (measured
/// on the CPU twin, interior p99 without / with: 1.014 / 0.859, 0.202 / 0.142, 0.805 / 0.728,
/// 0.525 / 0.362, 0.942 / 0.687; rim 1.767 / 1.217, 0.246 / 0.249, 0.873 / 0.630, 0.666 / 0.457,
/// 1.007 / 0.858: the lobes' rim, far inside its aim, moves by 0.003; the default on both twins
/// is `the_lut_path_against_the_truth`). With one bounce instead of the default's 2 (the rest of
/// each chord series takes the later ones, Eq. M5) the bands meet the aims too (the same p99 to
/// 0.001 in the one-bubble scenes; overlapping bubbles 0.675 / 0.902).
#[test]
fn the_spectral_bands_bring_the_lut_path_within_the_aims() {
    eprintln!("| scene | path | interior dE2000 mean / p99 / max | rim mean / p99 / max | luminance bias |");
    let mut missed = 0;
    for (scene, (truth, classes)) in image_scenes().iter().zip(truths()) {
        let against_truth = |transport| {
            let (frame, _) = render(scene, &image_settings(FilmMethod::Lut, transport), Path::RealTimeCpu);
            image_error(&frame, truth, classes, 1.0, Primaries::Rec709)
        };
        let (before, after) = (against_truth(Transport::RGB_PRODUCTS), against_truth(Transport::DEFAULT));
        eprintln!("{}", row(&format!("{} | lut, no spectral bands, CPU", scene.name), &before));
        eprintln!("{}", row(&format!("{} | lut, default (spectral bands), CPU", scene.name), &after));
        assert!(
            after.interior.p99 <= before.interior.p99,
            "{}: {after:?} against {before:?} without the bands",
            scene.name
        );
        missed += usize::from(before.interior.p99 > 1.0);
        let one = Transport { reflected_bounces: 1, ..Transport::DEFAULT };
        let (one, _) = render(scene, &image_settings(FilmMethod::Lut, one), Path::RealTimeCpu);
        let e = image_error(&one, truth, classes, 1.0, Primaries::Rec709);
        eprintln!("{}", row(&format!("{} | lut, 1 bounce, spectral bands, CPU", scene.name), &e));
        assert!(e.interior.p99 <= 1.0 && e.rim.p99 <= 2.0 && e.luminance_bias.abs() <= 0.005, "{e:?}");
    }
    assert_eq!(missed, 1, "RGB products alone miss the interior aim under the two-tone sky only");
}

/// Over a film that varies (the films of `the_rest_of_a_chord_series_helps_where_the_film_varies`),
/// outside the aims, the bands help too: measured interior p99 without / with 2.532 / 1.795
/// (two-tone sky) and 0.522 / 0.428 (lobes), rim 5.023 / 3.941 and 1.923 / 1.910. With one bounce
/// they bring the rim part of the way back to the default's (measured rim p99 one bounce without
/// / with the bands: 10.0 / 7.3 and 3.3 / 1.9; interior 1.72 and 0.55 with them).
#[test]
fn the_spectral_bands_help_where_the_film_varies() {
    for (scene, truth, classes) in varying_films() {
        let [without, with] = [false, true].map(|bands| {
            let lut = image_settings(FilmMethod::Lut, Transport { bands, ..Transport::DEFAULT });
            let e = image_error(
                &render(&scene, &lut, Path::RealTimeCpu).0,
                &truth,
                &classes,
                1.0,
                Primaries::Rec709,
            );
            eprintln!("{}", row(&format!("{}, varying film | spectral bands {bands}", scene.name), &e));
            e
        });
        assert!(with.interior.p99 < without.interior.p99, "{}: {with:?} against {without:?}", scene.name);
        assert!(with.rim.p99 <= without.rim.p99, "{}: {with:?} against {without:?}", scene.name);
        let [without, with] = [false, true].map(|bands| {
            let one = Transport { bands, reflected_bounces: 1, ..Transport::DEFAULT };
            let (frame, _) = render(&scene, &image_settings(FilmMethod::Lut, one), Path::RealTimeCpu);
            let e = image_error(&frame, &truth, &classes, 1.0, Primaries::Rec709);
            eprintln!(
                "{}",
                row(&format!("{}, varying film | 1 bounce, spectral bands {bands}", scene.name), &e)
            );
            e
        });
        assert!(with.rim.p99 < without.rim.p99, "{}: {with:?} against {without:?}", scene.name);
    }
}
