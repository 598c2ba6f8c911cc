//! Wide-gamut transport and what leaves the renderer: no negative radiance in ACEScg, EXR files
//! that name their chromaticities and carry their settings, byte for byte the same.

use exr::prelude::*;
use thinfilm_bake::Primaries;
use thinfilm_render::env::{EnvSource, Mapping};
use thinfilm_render::film::FilmMethod;
use thinfilm_render::frame::{Aov, Frame, Output};
use thinfilm_render::metadata::{frame_settings, Inputs, ATTRIBUTE};
use thinfilm_render::prepare::{Prepared, Settings};
use thinfilm_render::scene::Scene;
use thinfilm_tests::{render_gpu, repo_path, settings};

/// The built-in bubbles in the forest map: a sunlit HDRI (its sun peaks at 1010).
fn sunlit_scene() -> Scene {
    let mut scene = Scene::builtin();
    let path = repo_path("runtime/data/envmaps/forest_1024x512.exr");
    scene.environment.source = EnvSource::File { path, mapping: Mapping::Equirect };
    scene
}

fn in_primaries(primaries: Primaries) -> Settings {
    Settings { primaries, ..settings(320, 180, 2, FilmMethod::Lut, Aov::Beauty) }
}

fn negative_pixels(frame: &Frame) -> usize {
    frame.pixels.iter().filter(|p| p.iter().any(|&c| c < 0.0)).count()
}

#[test]
fn an_acescg_beauty_of_a_sunlit_hdri_has_no_negative_channel() {
    let scene = sunlit_scene();
    let rec709 = render_gpu(&scene, &in_primaries(Primaries::Rec709), 0.0);
    let acescg = render_gpu(&scene, &in_primaries(Primaries::AcesCg), 0.0);
    let worst = |f: &Frame| f.pixels.iter().flatten().copied().fold(0.0_f32, f32::min);
    println!(
        "negative pixels of 57,600: rec709 {} (down to {}), acescg {} (down to {})",
        negative_pixels(&rec709),
        worst(&rec709),
        negative_pixels(&acescg),
        worst(&acescg)
    );
    assert!(negative_pixels(&rec709) > 0, "the case must be one that Rec.709 gets wrong");
    assert_eq!(negative_pixels(&acescg), 0, "down to {}", worst(&acescg));
}

#[test]
fn every_exr_names_its_chromaticities_and_settings_byte_for_byte() {
    let scene = sunlit_scene();
    let dir = tempfile::tempdir().unwrap();
    for primaries in Primaries::ALL {
        let settings = Settings { primaries, ..settings(64, 36, 1, FilmMethod::Lut, Aov::Beauty) };
        let prepared = Prepared::new(&scene, &settings).unwrap();
        let inputs = Inputs { scene: "builtin".into(), environment: "forest".into() };
        let text = frame_settings(&inputs, &prepared, 0.5);
        let frame = render_gpu(&scene, &settings, 0.5);
        let output = Output { exposure_ev: 0.0, aov: Aov::Beauty, primaries, settings: &text };
        let (a, b) = (dir.path().join("a.exr"), dir.path().join("b.exr"));
        frame.write(&a, &output).unwrap();
        frame.write(&b, &output).unwrap();
        assert!(std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap(), "{primaries}: bytes differ");

        let image = read_all_flat_layers_from_file(&a).unwrap();
        let got = image.attributes.chromaticities.expect("a chromaticities attribute");
        let [r, g, bl] = primaries.primaries_xy();
        let white = primaries.white_xy();
        for (have, want) in [(got.red, r), (got.green, g), (got.blue, bl), (got.white, white)] {
            assert_eq!((have.x(), have.y()), (want[0] as f32, want[1] as f32), "{primaries}");
        }
        let header = match image.layer_data[0].attributes.other.get(&Text::from(ATTRIBUTE)) {
            Some(AttributeValue::Text(t)) => t.to_string(),
            other => panic!("{primaries}: no settings attribute: {other:?}"),
        };
        assert_eq!(header, text);
        for line in [
            format!("primaries = {primaries}\n"),
            "film = lut\n".into(),
            "samples = 1\n".into(),
            "time_s = 0.5\n".into(),
            "polarised = true\n".into(),
            "spectral_bands = true\n".into(),
            "scene = builtin\n".into(),
            format!("lut0.primaries = {primaries}\n"),
            "lut0.n_film = 1.33\n".into(),
            concat!("renderer = thinfilm-render ", env!("CARGO_PKG_VERSION"), "\n").into(),
        ] {
            assert!(header.contains(&line), "{primaries}: '{line}' missing from:\n{header}");
        }
    }
}

#[test]
fn a_lut_in_other_primaries_is_refused_naming_both() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rec709.exr");
    std::fs::copy(repo_path("luts/soap.exr"), &path).unwrap();
    let settings = Settings { lut: Some(path), ..in_primaries(Primaries::AcesCg) };
    let error = Prepared::new(&Scene::builtin(), &settings).err().expect("refused").to_string();
    assert!(
        error.contains("rec709.exr: the LUT is in rec709 primaries but this run renders in acescg"),
        "{error}"
    );
}

#[test]
fn soap_film_colours_are_never_negative_in_acescg_and_rec2020() {
    use thinfilm_bake::{FilmStack, Illuminant, Spectrum};
    // d = 0, 4, ..., 2000 nm by cos = 0, 0.01, ..., 1: the direct 1 nm sum.
    let grid: Vec<(f64, f64)> =
        (0..=500).flat_map(|i| (0..=100).map(move |j| (4.0 * i as f64, j as f64 / 100.0))).collect();
    let rec709 = Spectrum::reference(Illuminant::D65);
    for primaries in Primaries::ALL {
        let spectrum = rec709.clone().in_primaries(primaries);
        let colours: Vec<[f64; 3]> =
            grid.iter().map(|&(d, c)| spectrum.film_rgb(&FilmStack::SOAP_BUBBLE, d, c).to_array()).collect();
        let negative = colours.iter().filter(|rgb| rgb.iter().any(|&v| v < 0.0)).count();
        let above_one = grid.iter().zip(&colours).filter(|(_, rgb)| rgb.iter().any(|&v| v > 1.0));
        let steepest = above_one.clone().map(|((_, c), _)| *c).fold(0.0, f64::max);
        let brightest = colours.iter().flatten().copied().fold(0.0, f64::max);
        println!(
            "{primaries}: {negative} of {} colours with a negative channel; {} with a channel above 1 \
             (cos up to {steepest}, at most {brightest:.4})",
            grid.len(),
            above_one.count()
        );
        match primaries {
            Primaries::Rec709 => assert!(negative > 0, "Rec.709 must be the case that fails"),
            _ => assert_eq!(negative, 0, "{primaries}"),
        }
    }
}
