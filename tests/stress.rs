//! Numerical stress: property tests over the whole parameter space, and readers fed garbage.

use crate::physics::airy_transmittance;
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use thinfilm_bake::{FilmStack, Illuminant, Spectrum};

fn stack() -> impl Strategy<Value = FilmStack> {
    (1.0..3.0f64, 1.0..3.0f64, 1.0..3.0f64).prop_map(|(a, b, c)| FilmStack {
        eta_outer: a,
        eta_film: b,
        eta_inner: c,
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4000, ..ProptestConfig::default() })]

    #[test]
    fn reflectance_is_a_probability_and_energy_is_conserved(
        stack in stack(),
        d_nm in prop_oneof![0.0..1e6f64, 0.0..10.0f64, Just(0.0)],
        cos in prop_oneof![0.0..=1.0f64, 0.0..1e-6f64, Just(0.0), Just(1.0)],
        lambda in 360.0..830.0f64,
        bin in prop_oneof![Just(0.0), Just(1.0), Just(5.0), Just(58.75)],
    ) {
        let film = stack.at(cos);
        let r = film.reflectance(d_nm, lambda, bin);
        for v in [r.s, r.p] {
            prop_assert!(v.is_finite() && (0.0..=1.0).contains(&v), "{stack:?} d {d_nm} cos {cos}: {r:?}");
        }
        if bin == 0.0 && cos > 0.0 {
            let (t_s, t_p) = airy_transmittance(&stack, cos, d_nm, lambda);
            prop_assert!((r.s + t_s - 1.0).abs() < 1e-12 && (r.p + t_p - 1.0).abs() < 1e-12,
                "{stack:?} d {d_nm} cos {cos}: R {r:?} T ({t_s}, {t_p})");
        }
    }

    #[test]
    fn films_meet_light_at_any_grazing_angle(
        stack in stack(),
        d_nm in prop_oneof![0.0..1e6f64, 0.0..10.0f64],
        log_cos in -320.0..-6.0f64,
        lambda in 360.0..830.0f64,
        bin in prop_oneof![Just(0.0), Just(1.0), Just(5.0)],
    ) {
        // A ray that grazes a sphere can meet it at any cos, down to f64's subnormals.
        let cos = 10f64.powf(log_cos);
        let r = stack.at(cos).reflectance(d_nm, lambda, bin);
        for v in [r.s, r.p] {
            prop_assert!(v.is_finite() && (0.0..=1.0).contains(&v), "{stack:?} d {d_nm} cos {cos:e}: {r:?}");
        }
        let cross = stack.cross_terms_at(cos).at(d_nm, lambda, bin);
        prop_assert!(cross.iter().all(|c| c.is_finite()), "{stack:?} d {d_nm} cos {cos:e}: {cross:?}");
    }

    #[test]
    fn reflectance_is_continuous_at_the_edges_of_its_domain(
        stack in stack(),
        d_nm in 0.1..2000.0f64,
        cos in 0.0..=1.0f64,
        lambda in 360.0..830.0f64,
    ) {
        let at = |d: f64, c: f64| stack.at(c).reflectance(d, lambda, 1.0);
        let close = |a: thinfilm_bake::Polarised, b: thinfilm_bake::Polarised, tol: f64| {
            (a.s - b.s).abs() <= tol && (a.p - b.p).abs() <= tol
        };
        // d -> 0: the film fades into the bare interface.
        prop_assert!(close(at(1e-9, cos), at(0.0, cos), 1e-6), "d -> 0 at cos {cos}");
        // cos -> 1 (normal incidence).
        prop_assert!(close(at(d_nm, 1.0 - 1e-12), at(d_nm, 1.0), 1e-9), "cos -> 1 at d {d_nm}");
        // cos -> 0: every film with an interface reflects everything.
        if (stack.eta_film - stack.eta_outer).abs() > 0.05 {
            prop_assert!(close(at(d_nm, 1e-12), at(d_nm, 0.0), 1e-3), "cos -> 0 at d {d_nm}: {:?}", at(d_nm, 1e-12));
        }
        // The corner d = 0, cos = 0 is defined.
        let corner = at(0.0, 0.0);
        prop_assert!(corner.s.is_finite() && corner.p.is_finite());
    }

    #[test]
    fn lut_and_scene_readers_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..2048), text in ".{0,400}") {
        let _ = thinfilm_bake::lut_file::decode(&bytes);
        let _ = thinfilm_render::scene::Scene::parse(&text, std::path::Path::new("fuzz.toml"));
    }
}

/// The reader on every prefix and on bit flips of a real LUT file: an error or a LUT, never a panic.
#[test]
fn damaged_lut_files_are_errors() {
    let bytes = std::fs::read(thinfilm_tests::repo_path("luts/oil_on_water.exr")).unwrap();
    let mut rejected = 0;
    for cut in (0..bytes.len()).step_by(997) {
        rejected += thinfilm_bake::lut_file::decode(&bytes[..cut]).is_err() as usize;
    }
    assert!(rejected > 0);
    for i in (0..bytes.len()).step_by(1231) {
        let mut damaged = bytes.clone();
        damaged[i] ^= 0x5a;
        if let Ok(lut) = thinfilm_bake::lut_file::decode(&damaged) {
            assert!(lut.texels.iter().flat_map(|t| t.s.into_iter().chain(t.p)).all(|v| v.is_finite()));
        }
    }
}

#[test]
fn thick_films_show_no_false_colour() {
    // Without the bin average, a 1 nm sum at d = 10^5 nm samples fringes several radians apart and
    // returns colour noise of the fringes' full amplitude (up to ~0.1 in reflectance); with it each
    // bin keeps at most about 2 pi / W of a fringe (W = the bin's phase width, 5 to 500 rad here),
    // and the 471 bins' leftovers, at unrelated phases, largely cancel (MODEL.md Eq. 8).
    let spectrum = Spectrum::reference(Illuminant::D65);
    let mut worst = [0.0f64; 2];
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    for _ in 0..300 {
        let (stack, cos) = (stack(), 0.05..=1.0f64).new_tree(&mut runner).unwrap().current();
        let film = stack.at(cos);
        let Some((_, s, p)) = film.propagating() else { continue };
        let incoherent = 0.5 * (s.incoherent() + p.incoherent());
        for (k, d) in [1e5, 1e6].into_iter().enumerate() {
            let rgb = spectrum.film_rgb_at(&film, d);
            worst[k] = worst[k].max((rgb - glam::DVec3::splat(incoherent)).abs().max_element());
        }
    }
    eprintln!("thick films: worst |rgb - incoherent| {:.2e} at 1e5 nm, {:.2e} at 1e6 nm", worst[0], worst[1]);
    assert!(worst[0] < 1e-3 && worst[1] < 1e-3, "{worst:?}");
}

#[test]
fn an_environment_without_colour_channels_is_refused() {
    use exr::prelude::*;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("grey.exr");
    let channels =
        AnyChannels::sort(smallvec::smallvec![AnyChannel::new("Y", FlatSamples::F32(vec![0.5; 8 * 4]))]);
    Image::from_channels((8, 4), channels).write().to_file(&path).unwrap();
    let source = thinfilm_render::env::EnvSource::File {
        path: path.clone(),
        mapping: thinfilm_render::env::Mapping::Equirect,
    };
    let error = thinfilm_render::env::load(&source, &Default::default()).expect_err("refused").to_string();
    assert!(error.contains("grey.exr: no layer has R, G and B channels (channels found: Y)"), "{error}");
}

#[test]
fn a_lut_wider_than_the_device_allows_is_refused_before_it_is_baked() {
    use thinfilm_render::film::FilmMethod;
    use thinfilm_render::frame::Aov;
    use thinfilm_render::prepare::Prepared;
    let with_films_to = |max_nm: f32| {
        let mut scene = thinfilm_render::scene::Scene::builtin();
        for b in &mut scene.bubbles {
            b.film_ior = 1.45;
            b.thickness_max_nm = max_nm;
        }
        scene
    };
    let settings = thinfilm_tests::settings(16, 9, 1, FilmMethod::Lut, Aov::Beauty);
    // Films to 10 mm need a table only to the coherence limit (MODEL.md Eq. 24), at the built-in
    // LUT's density some 5,000 samples wide: a device of 2048 refuses it before anything is baked.
    let base = thinfilm_bake::lut::LutSpec::soap_default();
    let stack = thinfilm_bake::FilmStack { eta_film: 1.45, ..base.stack };
    let (range, _) = thinfilm_bake::sizing::coherent_range(&base, (20.0, 1e7), &[stack]);
    let width = thinfilm_bake::sizing::for_range(&base, range).width;
    let error = Prepared::with_texture_limit(&with_films_to(1e7), &settings, 2048)
        .err()
        .expect("refused")
        .to_string();
    assert!(
        error.contains(&format!("{width} samples wide"))
            && error.contains("limit of 2048")
            && error.contains("nothing was baked"),
        "{error}"
    );
    assert!((2048..16384).contains(&width), "{width}");
}
