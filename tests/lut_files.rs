//! The LUT file: reproducible bytes, round trips, and a clear error for each kind of bad file.

use exr::prelude::*;
use std::path::Path;
use thinfilm_bake::bake;
use thinfilm_bake::lut::{Lut, LutSpec, Precision};
use thinfilm_bake::lut_file::{header_text, read_lut, write_lut, ATTRIBUTE, CHANNELS};
use thinfilm_bake::{FilmStack, Polarised, Primaries};
use thinfilm_tests::repo_path;

#[test]
fn committed_luts_are_reproduced_byte_for_byte() {
    // The commands in luts/README.md, run through the library.
    let soap = LutSpec::soap_default();
    let oil = LutSpec { stack: FilmStack::OIL_ON_WATER, ..soap };
    let dir = tempfile::tempdir().unwrap();
    for (file, spec) in [("luts/soap.exr", soap), ("luts/oil_on_water.exr", oil)] {
        let fresh = dir.path().join("fresh.exr");
        write_lut(&fresh, &bake::bake(&spec, &|_| {})).unwrap();
        let committed = std::fs::read(repo_path(file)).unwrap();
        assert!(std::fs::read(&fresh).unwrap() == committed, "{file} differs from a fresh bake");
    }
}

fn small_lut(precision: Precision) -> Lut {
    bake::bake(&LutSpec { width: 33, height: 9, precision, ..LutSpec::soap_default() }, &|_| {})
}

#[test]
fn round_trip_keeps_every_texel_and_parameter() {
    let dir = tempfile::tempdir().unwrap();
    for precision in [Precision::Half, Precision::Float] {
        let lut = small_lut(precision);
        let path = dir.path().join("lut.exr");
        write_lut(&path, &lut).unwrap();
        assert_eq!(read_lut(&path).unwrap(), lut, "{precision:?}");
    }
}

#[test]
fn a_lut_of_an_earlier_version_is_refused_and_other_primaries_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let lut = small_lut(Precision::Half);
    // Versions 1 and 2 hold the mean of s and p only, which cannot be split again; version 3
    // integrated the spectrum in boxes.
    for (version, reason) in
        [(1, "holds the mean of s and p only"), (2, "holds the mean of s and p only"), (3, "in boxes")]
    {
        let old = header_text(&lut.spec).replace("version = 4", &format!("version = {version}"));
        let path = dir.path().join(format!("v{version}.exr"));
        write_exr(&path, (lut.spec.width, lut.spec.height), half_planes(&lut), Some(&old));
        let message = error_for(&path);
        assert!(message.contains(reason) && message.contains("bake it again"), "{message}");
    }
    let path = dir.path().join("aces.exr");
    let aces = bake::bake(&LutSpec { primaries: Primaries::AcesCg, ..lut.spec }, &|_| {});
    assert!(header_text(&aces.spec).contains("primaries = acescg\n"));
    assert_ne!(aces.texels, lut.texels);
    write_lut(&path, &aces).unwrap();
    assert_eq!(read_lut(&path).unwrap(), aces);
}

/// Writes an EXR with the given channels (name, values as f32 or f16) and header text.
fn write_exr(path: &Path, size: (usize, usize), channels: Vec<(&str, FlatSamples)>, header: Option<&str>) {
    let mut attributes = LayerAttributes::named("test");
    if let Some(h) = header {
        attributes.other.insert(Text::from(ATTRIBUTE), AttributeValue::Text(Text::from(h)));
    }
    let list = channels.into_iter().map(|(n, s)| AnyChannel::new(n, s)).collect();
    let image =
        Image::from_layer(Layer::new(size, attributes, Encoding::UNCOMPRESSED, AnyChannels::sort(list)));
    image.write().to_file(path).unwrap();
}

fn half_planes(lut: &Lut) -> Vec<(&'static str, FlatSamples)> {
    CHANNELS
        .iter()
        .enumerate()
        .map(|(c, n)| {
            let value = |t: &Polarised<[f32; 3]>| if c < 3 { t.s[c] } else { t.p[c - 3] };
            (*n, FlatSamples::F16(lut.texels.iter().map(|t| f16::from_f32(value(t))).collect()))
        })
        .collect()
}

/// The error message for a file, which must name the file.
fn error_for(path: &Path) -> String {
    let message = read_lut(path).expect_err("a bad LUT must be rejected").to_string();
    assert!(message.contains(&path.display().to_string()), "message does not name the file: {message}");
    message
}

#[test]
fn malformed_luts_are_rejected_with_their_reason() {
    let dir = tempfile::tempdir().unwrap();
    let lut = small_lut(Precision::Half);
    let size = (lut.spec.width, lut.spec.height);
    let good = header_text(&lut.spec);
    let path = dir.path().join("bad.exr");
    let case =
        |channels: Vec<(&str, FlatSamples)>, header: Option<&str>, size: (usize, usize), want: &str| {
            write_exr(&path, size, channels, header);
            let message = error_for(&path);
            assert!(message.contains(want), "expected '{want}' in: {message}");
        };
    case(half_planes(&lut), None, size, "header attribute 'thinfilm' is missing");
    case(half_planes(&lut), Some(&good.replace("n_film = 1.33\n", "")), size, "'n_film': missing");
    case(half_planes(&lut), Some(&format!("{good}colour = blue\n")), size, "'colour': unknown key");
    case(half_planes(&lut), Some(&format!("{good}n_film = 1.5\n")), size, "'n_film': appears twice");
    case(
        half_planes(&lut),
        Some(&good.replace("version = 4", "version = 7")),
        size,
        "7 is not a version this reader knows",
    );
    case(
        half_planes(&lut),
        Some(&good.replace("primaries = rec709", "primaries = p3")),
        size,
        "unknown primaries 'p3'",
    );
    case(half_planes(&lut), Some(&good.replace("primaries = rec709\n", "")), size, "'primaries': missing");
    case(
        half_planes(&lut),
        Some(&good.replace("incoherent_tail = false", "incoherent_tail = maybe")),
        size,
        "'maybe' is not true or false",
    );
    case(
        half_planes(&lut),
        Some(&good.replace("thickness_max_nm = 2000", "thickness_max_nm = -5")),
        size,
        "is not below",
    );
    case(
        half_planes(&lut),
        Some(&good.replace("n_outer = 1", "n_outer = 0")),
        size,
        "not a positive refractive index",
    );
    case(
        half_planes(&lut),
        Some(&good.replace("cos_axis = sqrt", "cos_axis = log")),
        size,
        "unknown axis mapping 'log'",
    );
    case(
        half_planes(&lut),
        Some(&good.replace("precision = half", "precision = float")),
        size,
        "header says float but channel",
    );
    case(
        half_planes(&lut),
        Some(&good.replace("n_inner = 1", "n_inner = banana")),
        size,
        "'banana' is not a number",
    );
    case(
        half_planes(&lut),
        Some(&good.replace("cos_samples = 9", "cos_samples = 100000")),
        size,
        "100000 is outside 2..=16384",
    );
    let mut planes = half_planes(&lut);
    planes.remove(1);
    case(planes, Some(&good), size, "channel s.G is missing");
    let mut planes = half_planes(&lut);
    planes.push(("A", FlatSamples::F16(vec![f16::ONE; size.0 * size.1])));
    case(planes, Some(&good), size, "unexpected channel A");
    let mut with_nan = lut.clone();
    with_nan.texels[40].p[2] = f32::NAN;
    case(half_planes(&with_nan), Some(&good), size, "texel (7, 1) channel p.B is NaN");
    let wider = (size.0 + 1, size.1);
    let planes =
        CHANNELS.iter().map(|n| (*n, FlatSamples::F16(vec![f16::ZERO; wider.0 * wider.1]))).collect();
    case(planes, Some(&good), wider, "header says 33x9 samples but the image is 34x9");
}

#[test]
fn unreadable_files_are_errors_not_panics() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.exr");
    assert!(error_for(&missing).contains("No such file"));
    let path = dir.path().join("broken.exr");
    std::fs::write(&path, b"").unwrap();
    assert!(error_for(&path).contains("not a readable OpenEXR image"));
    let good = dir.path().join("good.exr");
    write_lut(&good, &small_lut(Precision::Half)).unwrap();
    let bytes = std::fs::read(&good).unwrap();
    for cut in [4, 20, bytes.len() / 2, bytes.len() - 1] {
        std::fs::write(&path, &bytes[..cut]).unwrap();
        error_for(&path);
    }
}

#[test]
fn failed_writes_leave_nothing_behind() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("no-such-dir").join("lut.exr");
    assert!(write_lut(&target, &small_lut(Precision::Half)).is_err());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
