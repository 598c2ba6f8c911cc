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
