//! The LUT accuracy goals, measured against the direct 1 nm spectral sum at 100,000 seeded random
//! points plus the domain edges, with the LUT read exactly as the renderer's shader reads it.

use thinfilm_bake::accuracy::{measure, test_points, Accuracy};
use thinfilm_bake::lut::{Lut, LutSpec};
use thinfilm_bake::lut_file::{read_lut, write_lut};
use thinfilm_bake::{bake, Spectrum};
use thinfilm_tests::repo_path;

const POINTS: usize = 100_000;
const SEED: u64 = 2026;

fn accuracy_of(lut: &Lut) -> Accuracy {
    let reference = Spectrum::reference(lut.spec.illuminant);
    measure(lut, &reference, &test_points(&lut.spec, POINTS, SEED))
}

fn check_committed(file: &str) {
    let path = repo_path(file);
    let bytes = std::fs::metadata(&path).unwrap().len();
    assert!(bytes <= 2 << 20, "{file} is {bytes} bytes, over 2 MiB");
    let lut = read_lut(&path).unwrap();
    let error = accuracy_of(&lut);
    assert!(error.main.count >= POINTS, "{error:?}");
    assert!(error.main.max <= 0.1, "{file}, cos >= 0.02: {} at {:?}", error.main, error.main.worst);
    assert!(error.grazing.max <= 1.0, "{file}, cos < 0.02: {} at {:?}", error.grazing, error.grazing.worst);
    // The renderer reads s and p apart: each is held to the same goals.
    let (main, grazing) = (error.main_s_or_p, error.grazing_s_or_p);
    assert!(main.max <= 0.1, "{file}, s or p, cos >= 0.02: {main} at {:?}", main.worst);
    assert!(grazing.max <= 1.0, "{file}, s or p, cos < 0.02: {grazing} at {:?}", grazing.worst);
}

#[test]
fn soap_lut_meets_its_accuracy_goals() {
    check_committed("luts/soap.exr");
}

#[test]
fn oil_on_water_lut_meets_its_accuracy_goals() {
    check_committed("luts/oil_on_water.exr");
}

#[test]
fn a_256_kib_lut_reaches_half_a_unit_of_de2000() {
    let spec = LutSpec { width: 512, height: 64, ..LutSpec::soap_default() };
    let lut = bake::bake(&spec, &|_| {});
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("small.exr");
    write_lut(&path, &lut).unwrap();
    let bytes = std::fs::metadata(&path).unwrap().len();
    assert!(bytes <= 256 << 10, "{bytes} bytes");
    let error = accuracy_of(&read_lut(&path).unwrap());
    assert!(error.main.max <= 0.5, "cos >= 0.02: {}", error.main);
}

#[test]
fn an_acescg_lut_meets_the_same_goals_back_in_xyz() {
    // measure() takes the reference sum in the LUT's primaries and compares in CIELAB, that is
    // after converting both back to XYZ.
    let spec = LutSpec { primaries: thinfilm_bake::Primaries::AcesCg, ..LutSpec::soap_default() };
    let error = accuracy_of(&bake::bake(&spec, &|_| {}));
    let rec709 = accuracy_of(&read_lut(&repo_path("luts/soap.exr")).unwrap());
    println!("acescg: {} / grazing {}; rec709: {}", error.main, error.grazing, rec709.main);
    assert!(error.main.count >= POINTS, "{error:?}");
    assert!(error.main.max <= 0.1, "cos >= 0.02: {} at {:?}", error.main, error.main.worst);
    assert!(error.grazing.max <= 1.0, "cos < 0.02: {} at {:?}", error.grazing, error.grazing.worst);
}

/// A table for films to 1 mm stops at the stack's coherence limit and hands thicker films the
/// incoherent sum (MODEL.md Eq. 24): read as the renderer reads it, at 10 um (within the table),
/// 100 um and 1 mm (beyond it), its colours are the direct sum's within the LUT goals' 0.05, for s
/// and p light at angles from normal to near grazing incidence.
#[test]
fn a_table_for_films_to_a_millimetre_meets_the_goals_at_10_um_100_um_and_1_mm() {
    use thinfilm_bake::sizing::{coherent_range, for_range};
    use thinfilm_bake::FilmStack;
    for stack in [FilmStack::SOAP_BUBBLE, FilmStack::OIL_ON_WATER] {
        let base = LutSpec { height: 64, stack, ..LutSpec::soap_default() };
        let ((min, max), incoherent_tail) = coherent_range(&base, (0.0, 1e6), &[stack]);
        assert!(incoherent_tail && min == 0.0 && (1e4..6e4).contains(&max), "{stack:?}: {max}");
        let lut = bake::bake(&LutSpec { incoherent_tail, ..for_range(&base, (min, max)) }, &|_| {});
        let reference = Spectrum::reference(base.illuminant);
        let mut worst = [0.0f64; 3];
        for (k, d_nm) in [1e4, 1e5, 1e6].into_iter().enumerate() {
            for cos in [1.0, 0.7, 0.4, 0.2, 0.1, 0.05, 0.02] {
                let want = reference.film_rgb_polarised_at(&stack.at(cos), d_nm);
                let got = lut.sample(d_nm as f32, cos as f32);
                for (got, want) in [(got.s, want.s), (got.p, want.p)] {
                    let got = glam::DVec3::from_array(got.map(f64::from));
                    worst[k] = worst[k].max(reference.delta_e(got, want));
                }
            }
        }
        eprintln!(
            "{stack:?}: table to {max:.0} nm ({} samples), worst dE2000 {:.4} at 10 um, {:.4} at 100 um, \
             {:.4} at 1 mm",
            lut.spec.width, worst[0], worst[1], worst[2]
        );
        assert!(worst.iter().all(|&w| w <= 0.05), "{stack:?}: {worst:?}");
        // Beyond the table the sampler returns its last column, the incoherent sum, as it is.
        for cos in [1.0f32, 0.3] {
            let limit = thinfilm_bake::coherence::incoherent(&stack, cos as f64);
            let far = lut.sample(1e7, cos);
            assert_eq!(far, lut.sample(max as f32 * 1.5, cos));
            assert!((far.s[1] as f64 - limit.s).abs() < 1e-3 * limit.s.max(1e-3), "{far:?} {limit:?}");
        }
    }
}

/// Random points rarely land in the corner d, cos -> 0, where a film between like media has a
/// colour that hangs on d / cos: a grid there, denser towards grazing incidence, 0 nm and cos 0
/// included.
fn thin_films_at_grazing_incidence() -> Vec<thinfilm_bake::accuracy::Point> {
    let n = 160;
    (0..=n)
        .flat_map(|i| {
            (0..=n).map(move |j| thinfilm_bake::accuracy::Point {
                d_nm: 10.0 * i as f32 / n as f32,
                cos_theta: 0.02 * (j as f32 / n as f32).powi(3),
            })
        })
        .collect()
}

#[test]
fn the_default_lut_is_within_0_05_everywhere_the_thinnest_films_at_grazing_incidence_included() {
    let lut = read_lut(&repo_path("luts/soap.exr")).unwrap();
    assert_eq!(lut.spec, LutSpec::soap_default(), "luts/soap.exr is the default table");
    let error = accuracy_of(&lut);
    assert!(error.main.max <= 0.05, "cos >= 0.02: {} at {:?}", error.main, error.main.worst);
    assert!(error.grazing.max <= 0.05, "cos < 0.02: {} at {:?}", error.grazing, error.grazing.worst);
    let corner = thin_films_at_grazing_incidence();
    let reference = Spectrum::reference(lut.spec.illuminant);
    let with_limit = measure(&lut, &reference, &corner).grazing;
    let table_alone = measure(&Lut { thin_film: None, ..lut.clone() }, &reference, &corner).grazing;
    eprintln!("d 0-10 nm, cos 0-0.02: with the thin-film limit {with_limit}, the table alone {table_alone}");
    assert!(with_limit.max <= 0.05, "{with_limit} at {:?}", with_limit.worst);
    assert!(table_alone.max > 1.0, "the grid reaches the corner the table misses: {table_alone}");
}

#[test]
fn oil_on_water_needs_no_thin_film_limit() {
    // Between unlike media a vanishing film leaves the water's own reflectance, which rises to 1
    // at grazing incidence whatever the film: no corner for the table to miss.
    let lut = read_lut(&repo_path("luts/oil_on_water.exr")).unwrap();
    assert!(lut.thin_film.is_none());
    let error = measure(&lut, &Spectrum::reference(lut.spec.illuminant), &thin_films_at_grazing_incidence());
    eprintln!("oil on water, d 0-10 nm, cos 0-0.02: {}", error.grazing);
    assert!(error.grazing.max <= 0.05, "{}", error.grazing);
}
