//! The renderer end to end: GPU against CPU, against the spectral reference, and against the
//! physical facts a thin shell must obey.

use glam::{DVec3, Vec3};
use thinfilm_bake::measure::percentile;
use thinfilm_bake::{Illuminant, Spectrum};
use thinfilm_render::env::EnvSource;
use thinfilm_render::film::FilmMethod;
use thinfilm_render::frame::{Aov, Frame};
use thinfilm_render::prepare::{Settings, Skips};
use thinfilm_render::scene::{Bubble, Camera, Scene};
use thinfilm_render::trace::Transport;
use thinfilm_tests::{render_gpu, render_on_cpu, settings};

fn bubble(center: Vec3, radius: f32) -> Bubble {
    Bubble { center, radius, ..Scene::builtin().bubbles[0] }
}

fn with_env(mut scene: Scene, source: EnvSource) -> Scene {
    scene.environment.source = source;
    scene
}

/// Pixels on a silhouette: whose first film differs from a neighbour's by over 50 nm of
/// thickness, or which meet a film where a neighbour meets none.
fn silhouette_pixels(scene: &Scene, s: &Settings, time: f32) -> usize {
    let f = render_on_cpu(scene, &Settings { aov: Aov::Thickness, samples: 1, ..s.clone() }, time);
    let (w, h) = (f.width as usize, f.height as usize);
    let d = |x: usize, y: usize| f.pixels[y * w + x][0];
    let edge = |a: f32, b: f32| (a > 0.0) != (b > 0.0) || (a - b).abs() > 0.05;
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            (x + 1 < w && edge(d(x, y), d(x + 1, y))) || (y + 1 < h && edge(d(x, y), d(x, y + 1)))
        })
        .count()
}

/// Renders `scene` on both paths and checks that they agree in display values.
fn assert_gpu_matches_cpu(scene: &Scene, s: &Settings, time: f32, label: &str) {
    let (gpu, cpu) = (render_gpu(scene, s, time), render_on_cpu(scene, s, time));
    // The two paths run the same f32 code, but not the same instructions: the shader compiler may
    // fuse multiply-adds and has its own atan2/acos/exp/log2, the hardware sampler filters the
    // environment with fixed-point weights, and the shader packs its output into half floats. One
    // half-float step is about 0.075/255 of display value at mid-grey, so the mean difference must
    // stay under 0.1/255: about one step at most, on average (llvmpipe: 0.012/255). A sample that
    // grazes a silhouette can land on either side and move its pixel by up to 1/samples of the edge
    // contrast: at most 1% of the silhouette pixels may differ by more than one 8-bit step.
    let diffs = thinfilm_render::self_check::display_differences(&gpu, &cpu);
    let mean = diffs.iter().sum::<f32>() / diffs.len() as f32;
    let over = diffs.iter().filter(|&&d| d > 1.0 / 255.0).count();
    let silhouette = silhouette_pixels(scene, s, time);
    eprintln!(
        "GPU vs CPU ({label}): mean display difference {:.4}/255, {over} of {} pixels over 1/255 \
         ({silhouette} on silhouettes)",
        mean * 255.0,
        diffs.len()
    );
    assert!(mean < 0.1 / 255.0, "{label}: mean display difference {} / 255", mean * 255.0);
    assert!(over * 100 <= silhouette, "{label}: {over} pixels differ by more than one 8-bit step");
}

/// The built-in bubbles before the procedural sky (unturned), smooth at the scale of a texel: what
/// is left between the paths is the tracer's own arithmetic.
fn in_the_sky(scene: Scene) -> Scene {
    let mut scene = with_env(scene, EnvSource::Sky);
    scene.environment.rotation_deg = 0.0;
    scene
}

#[test]
fn gpu_and_cpu_agree_from_the_lut() {
    let s = settings(320, 180, 2, FilmMethod::Lut, Aov::Beauty);
    assert_gpu_matches_cpu(&in_the_sky(Scene::builtin()), &s, 1.5, "LUT");
}

/// The band tables end at `bands::BAND_THICKNESS_NM` and hand thicker films flat bands, on both
/// paths: the largest bubble's film reaches past that end. And the products of RGB colours
/// alone (`--no-spectral-bands`), which the default corrects.
#[test]
fn gpu_and_cpu_agree_with_the_spectral_bands_past_their_tables_end_and_without_them() {
    let mut scene = in_the_sky(Scene::builtin());
    scene.bubbles[0].thickness_max_nm = 2.5 * thinfilm_bake::bands::BAND_THICKNESS_NM as f32;
    let s = settings(320, 180, 2, FilmMethod::Lut, Aov::Beauty);
    assert!(s.transport.bands, "the default carries the bands");
    assert_gpu_matches_cpu(&scene, &s, 1.5, "LUT, spectral bands past their tables");
    let rgb = Settings { transport: Transport::RGB_PRODUCTS, ..s };
    assert_gpu_matches_cpu(&in_the_sky(Scene::builtin()), &rgb, 1.5, "LUT, no spectral bands");
}

/// The renderer's half LUTs take one texel a film on the GPU, float ones two (`gpu::lut_words`):
/// the second layout held to the CPU's reading.
#[test]
fn a_float_lut_renders_the_same_on_gpu_and_cpu() {
    use thinfilm_bake::lut::{LutSpec, Precision};
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("float.exr");
    let spec = LutSpec { width: 256, height: 64, precision: Precision::Float, ..LutSpec::soap_default() };
    thinfilm_bake::lut_file::write_lut(&path, &thinfilm_bake::bake::bake(&spec, &|_| {})).unwrap();
    let s = Settings { lut: Some(path), ..settings(320, 180, 2, FilmMethod::Lut, Aov::Beauty) };
    assert_gpu_matches_cpu(&in_the_sky(Scene::builtin()), &s, 1.5, "float LUT");
}

/// The built-in scene as it is shipped, in the city photograph. The hardware sampler filters the
/// environment with fixed-point weights where the CPU
/// weighs in f32; on a photo's sharp texel-to-texel edges that moves a pixel by up to 2.9/255
/// with no bubble in the view at all (0.08/255 on average, 199 of 57,600 pixels over 1/255). So
/// this frame is held to the goals every adapter is held to at start-up
/// (`self_check::MAX_MEAN_DIFFERENCE`, `MAX_SHARE_OVER_2`), not to the sky's one step.
#[test]
fn the_shipped_scene_renders_the_same_on_gpu_and_cpu_within_the_self_check_goals() {
    use thinfilm_render::self_check::{display_differences, MAX_MEAN_DIFFERENCE, MAX_SHARE_OVER_2};
    let (scene, s) = (Scene::builtin(), settings(320, 180, 2, FilmMethod::Lut, Aov::Beauty));
    let diffs = display_differences(&render_gpu(&scene, &s, 1.5), &render_on_cpu(&scene, &s, 1.5));
    let mean = diffs.iter().sum::<f32>() / diffs.len() as f32;
    let over_2 = diffs.iter().filter(|&&d| d > 2.0 / 255.0).count();
    eprintln!(
        "GPU vs CPU (shipped scene, city): mean display difference {:.4}/255, {over_2} of {} pixels over 2/255",
        mean * 255.0,
        diffs.len()
    );
    assert!(mean <= MAX_MEAN_DIFFERENCE, "mean display difference {}/255", mean * 255.0);
    assert!(over_2 as f32 <= MAX_SHARE_OVER_2 * diffs.len() as f32, "{over_2} pixels over 2/255");
}

#[test]
fn three_thousand_bubbles_render_the_same_on_gpu_and_cpu() {
    let scene = in_the_sky(Scene::bubble_layer(3000));
    let s = settings(320, 180, 2, FilmMethod::Lut, Aov::Beauty);
    assert_gpu_matches_cpu(&scene, &s, 0.5, "3000 bubbles");
    // The hierarchy loses no bubble: as many pixels meet a film on both paths, and many do.
    let thickness = Settings { aov: Aov::Thickness, ..s };
    let hits = |f: &Frame| f.pixels.iter().filter(|p| p[0] > 0.0).count();
    let (gpu, cpu) =
        (hits(&render_gpu(&scene, &thickness, 0.5)), hits(&render_on_cpu(&scene, &thickness, 0.5)));
    assert!(cpu > 320 * 180 / 8, "{cpu} pixels meet a film");
    assert!(gpu.abs_diff(cpu) <= cpu / 1000, "{gpu} pixels meet a film on the GPU, {cpu} on the CPU");
}

#[test]
fn gpu_lut_matches_the_cpu_spectral_reference() {
    let scene = Scene::builtin();
    let gpu = render_gpu(&scene, &settings(320, 180, 1, FilmMethod::Lut, Aov::Reflectance), 0.0);
    let cpu =
        render_on_cpu(&scene, &settings(320, 180, 1, FilmMethod::Spectral(None), Aov::Reflectance), 0.0);
    let spectrum = Spectrum::reference(Illuminant::D65);
    let to_d = |p: [f32; 3]| DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
    let mut errors: Vec<f64> = gpu
        .pixels
        .iter()
        .zip(&cpu.pixels)
        .filter(|(_, c)| **c != [0.0; 3])
        .map(|(g, c)| spectrum.delta_e(to_d(*g), to_d(*c)))
        .collect();
    assert!(errors.len() > 5000, "the bubbles cover {} pixels", errors.len());
    errors.sort_by(f64::total_cmp);
    let (p99, max) = (percentile(&errors, 0.99), percentile(&errors, 1.0));
    eprintln!(
        "GPU LUT vs CPU spectral, reflectance AOV over {} pixels: dE2000 p99 {p99:.3}, max {max:.3}",
        errors.len()
    );
    // The default LUT's own error against the 1 nm sum, measured at bake time (README, "LUT size
    // against error"): max 0.038 where cos >= 0.02 and below, against the goal of 0.05. The AOV is
    // f32 on both paths and the GPU's LUT sampler is the CPU's to 1e-6 (`shader_twins`), so the
    // frame must stay within the goal, and its p99 within the report's max (measured 0.019, max
    // 0.032).
    assert!(p99 <= 0.038 && max <= 0.05, "dE2000 p99 {p99:.3}, max {max:.3}");
}

/// Black films, drained to a few nanometres (0 to 8 nm): those under 3 nm take the thin-film limit
/// (bake/MODEL.md Eq. 25) on both paths, which only such a scene compiles into the shader.
#[test]
fn black_films_take_the_thin_film_limit_on_gpu_and_cpu() {
    let mut scene = Scene::builtin();
    for b in &mut scene.bubbles {
        (b.thickness_min_nm, b.thickness_max_nm) = (0.0, 8.0);
    }
    let s = settings(320, 180, 1, FilmMethod::Lut, Aov::Reflectance);
    let prepared = |scene: &Scene| thinfilm_render::prepare::Prepared::new(scene, &s).unwrap();
    assert!(prepared(&scene).thin_films && !prepared(&Scene::builtin()).thin_films);
    let thickness = render_on_cpu(&scene, &settings(320, 180, 1, FilmMethod::Lut, Aov::Thickness), 0.0);
    // The thickness AOV is d / 1000; 0 is also the background's, so films of exactly 0 go uncounted.
    let thin = thickness.pixels.iter().filter(|p| p[0] > 0.0 && p[0] < 0.003).count();
    assert!(thin >= 100, "{thin} pixels of films under 3 nm");
    let (gpu, cpu) = (render_gpu(&scene, &s, 0.0), render_on_cpu(&scene, &s, 0.0));
    let spectral =
        render_on_cpu(&scene, &settings(320, 180, 1, FilmMethod::Spectral(None), Aov::Reflectance), 0.0);
    let spectrum = Spectrum::reference(Illuminant::D65);
    let to_d = |p: [f32; 3]| DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
    // Over the films (not black to the last bit): these are dark, so compared as colours.
    let worst = |a: &Frame, b: &Frame| {
        a.pixels
            .iter()
            .zip(&b.pixels)
            .filter(|(_, c)| **c != [0.0; 3])
            .map(|(g, c)| spectrum.delta_e(to_d(*g), to_d(*c)))
            .fold(0.0, f64::max)
    };
    let (twins, truth) = (worst(&gpu, &cpu), worst(&gpu, &spectral));
    eprintln!("{thin} pixels under 3 nm; max dE2000 GPU against CPU {twins:.4}, GPU LUT against the spectral sum {truth:.3}");
    // The same sampler on both sides; what is left is the thickness noise, compiled differently
    // on each (measured 0.0056 with the limit and with it left out of both; 0.028 with it left
    // out of the shader alone).
    assert!(twins <= 0.01, "dE2000 {twins:.4}");
    // The default LUT's goal, 0.05 in every region (its report: 0.038), the thinnest films included.
    assert!(truth <= 0.05, "dE2000 {truth:.3}");
}

/// The built-in scene's films share one stack, so its LUT array holds one film: on GL that array
/// was once created as a plain 2D texture and read as zero, and no bubble reflected anything.
#[test]
fn a_scene_of_one_film_reflects_the_same_on_gpu_and_cpu() {
    let scene = Scene::builtin();
    let s = settings(320, 180, 1, FilmMethod::Lut, Aov::Reflectance);
    let prepared = thinfilm_render::prepare::Prepared::new(&scene, &s).unwrap();
    assert_eq!(prepared.luts.len(), 1, "the built-in bubbles share one film");
    let (gpu, cpu) = (render_gpu(&scene, &s, 0.0), render_on_cpu(&scene, &s, 0.0));
    let films = |f: &Frame| f.pixels.iter().filter(|p| **p != [0.0; 3]).count();
    let (gpu_films, cpu_films) = (films(&gpu), films(&cpu));
    let max = gpu
        .pixels
        .iter()
        .zip(&cpu.pixels)
        .flat_map(|(g, c)| g.iter().zip(c).map(|(a, b)| (a - b).abs()))
        .fold(0.0, f32::max);
    eprintln!("one-film reflectance AOV: {gpu_films} film pixels on the GPU, {cpu_films} on the CPU, max difference {max:.2e}");
    assert!(cpu_films > 5000, "the bubbles cover {cpu_films} pixels");
    assert!(
        gpu_films.abs_diff(cpu_films) <= cpu_films / 1000,
        "{gpu_films} film pixels on the GPU, {cpu_films} on the CPU"
    );
    // Both paths sample the same f32 LUT with the same bilinear code (`shader_twins` holds them
    // within 1e-6); what is left is the thickness noise, compiled differently on each side.
    assert!(max <= 2e-3, "reflectance differs by {max}");
}

#[test]
fn bubbles_vanish_in_a_uniform_environment() {
    let mut scene = with_env(Scene::builtin(), EnvSource::Color([0.5, 0.5, 0.5]));
    scene.bubbles.push(bubble(Vec3::new(-0.8, 0.0, 0.5), 0.9)); // overlapping the big one
    scene.bubbles.push(bubble(Vec3::new(0.0, 0.2, -3.0), 1.5)); // behind it
    let s = settings(160, 90, 2, FilmMethod::Lut, Aov::Beauty);
    for frame in [render_gpu(&scene, &s, 0.0), render_on_cpu(&scene, &s, 0.0)] {
        for p in &frame.pixels {
            for c in p {
                assert!((c - 0.5).abs() <= 0.5e-3, "{p:?}");
            }
        }
    }
}

/// An equirect environment, red above the horizon and blue below.
fn red_over_blue(dir: &std::path::Path) -> EnvSource {
    let path = dir.join("red_over_blue.hdr");
    let image = image::Rgb32FImage::from_fn(64, 32, |_, y| {
        image::Rgb(if y < 16 { [1.0, 0.0, 0.0] } else { [0.0, 0.0, 1.0] })
    });
    image::DynamicImage::ImageRgb32F(image).save(&path).unwrap();
    EnvSource::File { path, mapping: thinfilm_render::env::Mapping::Equirect }
}

#[test]
fn a_bubble_does_not_invert_what_is_behind_it() {
    let dir = tempfile::tempdir().unwrap();
    let scene = Scene {
        camera: Camera {
            position: Vec3::new(0.0, 0.0, 5.0),
            look_at: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_deg: 30.0,
        },
        bubbles: vec![bubble(Vec3::ZERO, 1.0)],
        ..with_env(Scene::builtin(), red_over_blue(dir.path()))
    };
    let s = settings(101, 101, 1, FilmMethod::Lut, Aov::Beauty);
    for frame in [render_gpu(&scene, &s, 0.0), render_on_cpu(&scene, &s, 0.0)] {
        let at = |x: u32, y: u32| frame.pixels[(y * frame.width + x) as usize];
        // Inside the bubble's disc, above and below its centre (a glass ball would swap these).
        let (above, below) = (at(50, 35), at(50, 65));
        assert!(above[0] > 0.8 && above[2] < 0.2, "above the centre: {above:?}");
        assert!(below[2] > 0.8 && below[0] < 0.2, "below the centre: {below:?}");
    }
}

#[test]
fn the_camera_can_be_inside_a_bubble() {
    let scene = Scene {
        camera: Camera {
            position: Vec3::new(0.1, 0.0, 0.0),
            look_at: Vec3::new(0.1, 0.0, -1.0),
            up: Vec3::Y,
            fov_y_deg: 60.0,
        },
        bubbles: vec![bubble(Vec3::ZERO, 2.0)],
        ..Scene::builtin()
    };
    let s = settings(64, 36, 1, FilmMethod::Lut, Aov::Thickness);
    let thickness = render_gpu(&scene, &s, 0.0);
    assert!(thickness.pixels.iter().all(|p| p[0] > 0.0), "every ray from inside crosses the film");
    // The noise runs in f32 on both sides; its instructions differ, the field does not.
    let cpu = render_on_cpu(&scene, &s, 0.0);
    let worst =
        thickness.pixels.iter().zip(&cpu.pixels).map(|(a, b)| (a[0] - b[0]).abs() / b[0]).fold(0.0, f32::max);
    assert!(worst < 1e-3, "thickness differs by {worst} (relative)");
    let beauty = settings(64, 36, 1, FilmMethod::Lut, Aov::Beauty);
    let frame = render_gpu(&scene, &beauty, 0.0);
    assert!(frame.pixels.iter().flatten().all(|c| c.is_finite() && *c >= 0.0));
}

#[test]
fn bubbles_behind_and_overlapping_others_are_seen_through_them() {
    let front = bubble(Vec3::new(0.0, 0.0, 0.0), 1.0);
    let base = Scene {
        camera: Camera {
            position: Vec3::new(0.0, 0.0, 6.0),
            look_at: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_deg: 30.0,
        },
        bubbles: vec![front],
        ..Scene::builtin()
    };
    let s = settings(96, 96, 1, FilmMethod::Lut, Aov::Beauty);
    let alone = render_gpu(&base, &s, 0.0);
    for other in [bubble(Vec3::new(0.0, 0.0, -3.0), 1.2), bubble(Vec3::new(0.5, 0.0, -0.5), 0.8)] {
        let scene = Scene { bubbles: vec![front, other], ..base.clone() };
        let both = render_gpu(&scene, &s, 0.0);
        let centre = |f: &Frame| f.pixels[(48 * 96 + 52) as usize];
        assert_ne!(centre(&both), centre(&alone), "the second bubble shows through the first");
        let thickness = settings(96, 96, 1, FilmMethod::Lut, Aov::Thickness);
        // The first film crossed at the centre is still the front bubble's.
        assert_eq!(centre(&render_gpu(&scene, &thickness, 0.0)), centre(&render_gpu(&base, &thickness, 0.0)));
    }
}

#[test]
fn rendering_is_deterministic() {
    let scene = Scene::builtin();
    let s = settings(128, 72, 2, FilmMethod::Lut, Aov::Beauty);
    assert!(render_gpu(&scene, &s, 2.0) == render_gpu(&scene, &s, 2.0), "GPU frames differ");
    assert!(render_on_cpu(&scene, &s, 2.0) == render_on_cpu(&scene, &s, 2.0), "CPU frames differ");
}

/// Renderers that take what an earlier one on the device built (as the render takes the start-up
/// self-check's pipeline and textures) draw exactly what renderers built anew draw, whether the
/// scene matches the earlier one's (all reused) or differs in its environment or film method (whose
/// textures or pipeline constants then differ and are built anew).
#[test]
fn a_renderer_reusing_what_another_built_draws_what_one_built_anew_draws() {
    use thinfilm_render::gpu::GpuRenderer;
    use thinfilm_render::prepare::Prepared;
    use thinfilm_render::reuse::Reuse;
    let gpu = thinfilm_tests::gpu();
    let s = settings(64, 36, 1, FilmMethod::Lut, Aov::Beauty);
    let rgb3 = Settings { film: FilmMethod::Rgb3, ..s.clone() };
    let mut reuse = Reuse::default();
    let mut reused_ms = Vec::new();
    for (scene, s) in [
        (Scene::builtin(), &s),
        (Scene::builtin(), &s),
        (in_the_sky(Scene::builtin()), &s),
        (Scene::builtin(), &rgb3),
    ] {
        let prepared = Prepared::new(&scene, s).unwrap();
        let reusing = GpuRenderer::reusing(gpu, &prepared, &mut reuse).unwrap().render(0.5).unwrap();
        let anew = GpuRenderer::new(gpu, &prepared).unwrap().render(0.5).unwrap();
        assert!(reusing == anew, "{:?} in {:?}: the frames differ", s.film, scene.environment.source);
        reused_ms.push(reuse.reused_ms());
    }
    assert_eq!(reused_ms[0], 0.0, "nothing to reuse at first");
    assert!(reused_ms[1] > 0.0, "the same scene again reuses what was built: {reused_ms:?}");
}

/// A uniform sky of 0.5 with a sun of 10^5 covering a few texels, as an EXR file.
fn sun_sky(dir: &std::path::Path) -> EnvSource {
    let path = dir.join("sun.hdr");
    let (w, h) = (256u32, 128u32);
    let image = image::Rgb32FImage::from_fn(w, h, |x, y| {
        let sun = (0..3).contains(&x) && (40..43).contains(&y);
        image::Rgb(if sun { [1e5, 1e5, 0.9e5] } else { [0.5, 0.5, 0.55] })
    });
    image::DynamicImage::ImageRgb32F(image).save(&path).unwrap();
    EnvSource::File { path, mapping: thinfilm_render::env::Mapping::Equirect }
}

#[test]
fn a_bright_sun_makes_no_nan_and_no_fireflies() {
    let dir = tempfile::tempdir().unwrap();
    // Distant bubbles, each a few pixels wide, under a 10^5 sun: their mirror image of the sun is
    // far smaller than a pixel, the case where point-sampled reflections sparkle.
    let mut scene = with_env(Scene::builtin(), sun_sky(dir.path()));
    scene.bubbles = (0..12)
        .map(|i| bubble(Vec3::new(-3.3 + 0.6 * i as f32, 0.5 * ((i * 7 % 5) as f32 - 2.0), -4.0), 0.3))
        .collect();
    let s = |samples, aov| settings(160, 90, samples, FilmMethod::Lut, aov);
    let one = render_gpu(&scene, &s(1, Aov::Beauty), 0.0);
    let many = render_gpu(&scene, &s(64, Aov::Beauty), 0.0);
    let covered = render_gpu(&scene, &s(1, Aov::Thickness), 0.0);
    assert!(one.pixels.iter().flatten().all(|c| c.is_finite()), "NaN or infinity in the frame");
    // A firefly is a pixel that one sample lights far above what its whole area averages to. The
    // sun (behind the camera) mirrored in a bubble this small is far smaller than a pixel, so a
    // point-sampled lookup would light a pixel by R * 10^5 when it hits the image and not at all
    // otherwise: hundreds of times the pixel's mean. Prefiltered lookups spread the sun over each
    // ray's footprint, widened by the film's curvature, so one sample sees about what the pixel's
    // area does (measured: within a factor 2.9 on llvmpipe). Compared inside the bubbles only
    // (pixels whose neighbours are all covered), as at silhouettes one sample may hit or miss.
    let inside = |x: usize, y: usize| {
        (y - 1..=y + 1).all(|j| (x - 1..=x + 1).all(|i| covered.pixels[j * 160 + i][0] > 0.0))
    };
    let luminance = |p: &[f32; 3]| 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
    let (mut worst, mut count, mut brightest) = (0.0f32, 0, 0.0f32);
    for y in 1..89 {
        for x in 1..159 {
            if inside(x, y) {
                let (a, b) = (luminance(&one.pixels[y * 160 + x]), luminance(&many.pixels[y * 160 + x]));
                worst = worst.max(a / b);
                brightest = brightest.max(b);
                count += 1;
            }
        }
    }
    eprintln!("sun of 1e5: {count} pixels inside bubbles, worst 1-sample / 64-sample {worst:.2}, brightest {brightest:.0}");
    assert!(count > 100 && worst < 4.0, "a pixel is {worst} times brighter with one sample than with 64");
}

#[test]
fn a_film_without_a_lut_on_hand_is_baked_at_start_up() {
    let mut scene = Scene::builtin();
    scene.bubbles[1].film_ior = 1.45;
    let prepared =
        thinfilm_render::prepare::Prepared::new(&scene, &settings(32, 18, 1, FilmMethod::Lut, Aov::Beauty))
            .unwrap();
    assert_eq!(prepared.luts.len(), 2, "one LUT per distinct film");
    assert_eq!(prepared.luts[0].spec.stack.eta_film, 1.33);
    assert_eq!(prepared.luts[1].spec.stack.eta_film, 1.45);
    assert_eq!(prepared.bubbles[1].film_layer, 1);
    assert_eq!(prepared.luts[1].spec.width, prepared.luts[0].spec.width, "all layers share a layout");
}

#[test]
fn films_baked_from_scratch_cover_only_the_scene_range_at_the_same_density() {
    let mut scene = Scene::builtin();
    for b in &mut scene.bubbles {
        (b.film_ior, b.thickness_min_nm, b.thickness_max_nm) = (1.45, 100.0, 600.0);
    }
    let prepared =
        thinfilm_render::prepare::Prepared::new(&scene, &settings(32, 18, 1, FilmMethod::Lut, Aov::Beauty))
            .unwrap();
    let builtin = thinfilm_bake::lut::LutSpec::soap_default();
    let spec = prepared.luts[0].spec;
    assert_eq!(spec.thickness_nm, (100.0, 600.0));
    // sqrt axis: (sqrt 600 - sqrt 100) / sqrt 2000 of the built-in's 1023 intervals.
    let intervals = ((builtin.width - 1) as f64 * (600f64.sqrt() - 10.0) / 2000f64.sqrt()).ceil() as usize;
    assert_eq!(spec.width, intervals + 1);
    assert_eq!(spec.height, builtin.height);
}

#[test]
fn every_film_method_renders_the_same_on_gpu_and_cpu() {
    let scene = Scene::builtin();
    for method in [FilmMethod::None, FilmMethod::Rgb3, FilmMethod::Spectral(Some(16)), FilmMethod::Belcour] {
        let s = settings(96, 54, 1, method, Aov::Reflectance);
        let (gpu, cpu) = (render_gpu(&scene, &s, 0.0), render_on_cpu(&scene, &s, 0.0));
        let worst = gpu
            .pixels
            .iter()
            .zip(&cpu.pixels)
            .map(|(a, b)| (Vec3::from(*a) - Vec3::from(*b)).abs().max_element())
            .fold(0.0, f32::max);
        // The GPU's f32 film against the CPU's f64 one (the AOV is stored as f32 on both).
        assert!(worst < 2e-3, "{}: reflectance differs by {worst}", method.name());
    }
    let none = render_on_cpu(&scene, &settings(96, 54, 1, FilmMethod::None, Aov::Thickness), 0.0);
    assert!(none.pixels.iter().all(|p| p[0] == 0.0), "no thickness field is evaluated for --film none");
}

#[test]
fn skipping_work_changes_no_pixel() {
    // The built-in three bubbles, and one alone (whose reflected rays test only its own shell).
    let mut single = in_the_sky(Scene::builtin());
    single.bubbles.truncate(1);
    for scene in [in_the_sky(Scene::builtin()), single] {
        let on = settings(96, 54, 2, FilmMethod::Lut, Aov::Beauty);
        let off = Settings {
            skips: Skips { tiles: false, bvh: false, reflections: false, env_levels: false },
            ..on.clone()
        };
        let prepared = thinfilm_render::prepare::Prepared::new(&scene, &on).unwrap();
        assert!(prepared.tiles.uncovered.len() > 20, "the scene leaves tiles to skip");
        // 54 rows over 40 degrees: a pixel spans about two texels of the 1024-wide sky.
        assert_eq!(prepared.env.first_level, 1, "the sky's finest level is not uploaded");
        assert_eq!(prepared.reflection_tests, scene.bubbles.len() > 1);
        assert_eq!(render_gpu(&scene, &on, 0.5).pixels, render_gpu(&scene, &off, 0.5).pixels);
        assert_eq!(render_on_cpu(&scene, &on, 0.5).pixels, render_on_cpu(&scene, &off, 0.5).pixels);
    }
}

#[test]
fn luts_baked_for_other_films_are_cached_between_runs() {
    let cache = tempfile::tempdir().unwrap();
    let mut scene = Scene::builtin();
    scene.bubbles[2].film_ior = 1.4;
    let s = thinfilm_render::prepare::Settings {
        lut_cache: Some(cache.path().join("luts")),
        ..settings(32, 18, 1, FilmMethod::Lut, Aov::Beauty)
    };
    let started = std::time::Instant::now();
    let first = thinfilm_render::prepare::Prepared::new(&scene, &s).unwrap();
    let cold = started.elapsed();
    let files: Vec<_> = std::fs::read_dir(cache.path().join("luts")).unwrap().collect();
    assert_eq!(files.len(), 1, "one LUT baked and kept");
    let started = std::time::Instant::now();
    let second = thinfilm_render::prepare::Prepared::new(&scene, &s).unwrap();
    let warm = started.elapsed();
    eprintln!("LUT cache: start-up {cold:?} cold, {warm:?} warm");
    assert!(second.luts == first.luts, "the cached LUT is the baked one");
    // A file that holds another spec is never used: it is baked over.
    let path = files[0].as_ref().unwrap().path();
    let other = thinfilm_bake::bake::bake(
        &thinfilm_bake::lut::LutSpec { width: 4, height: 4, ..first.luts[1].spec },
        &|_| {},
    );
    thinfilm_bake::lut_file::write_lut(&path, &other).unwrap();
    let third = thinfilm_render::prepare::Prepared::new(&scene, &s).unwrap();
    assert!(third.luts == first.luts);
}
