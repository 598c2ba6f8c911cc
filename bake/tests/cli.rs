//! The `thinfilm-bake` command line, run as a user runs it.

use std::io::Write;
use std::process::{Command, Output, Stdio};
use thinfilm_bake::lut_file::read_lut;
use thinfilm_bake::{FilmStack, Illuminant, Spectrum};

fn bake_tool(args: &[&str], stdin: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_thinfilm-bake"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // A run that fails before reading its input closes the pipe early: not an error here.
    let _ = child.stdin.take().unwrap().write_all(stdin.as_bytes());
    child.wait_with_output().unwrap()
}

fn numbers(out: &Output) -> Vec<Vec<f64>> {
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| l.split(' ').map(|v| v.parse().unwrap()).collect())
        .collect()
}

#[test]
fn eval_prints_the_direct_sum() {
    let out = bake_tool(&["eval", "--film-ior", "1.5", "--inner-ior", "1.33"], "0 1\n250 0.5\n1999.5 0.02\n");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let spectrum = Spectrum::reference(Illuminant::D65);
    for (row, (d, c)) in numbers(&out).iter().zip([(0.0, 1.0), (250.0, 0.5), (1999.5, 0.02)]) {
        let want = spectrum.film_rgb(&FilmStack::OIL_ON_WATER, d, c).to_array();
        assert_eq!(row[..], want[..]);
    }
}

#[test]
fn eval_with_a_lut_returns_what_the_renderer_samples() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("lut.exr");
    let path_str = path.to_str().unwrap();
    let out = bake_tool(&["--out", path_str, "--size", "64x16", "--points", "1000"], "");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("wrote") && stdout.contains("cos >= 0.02: mean"), "{stdout}");
    let lut = read_lut(&path).unwrap();
    let out = bake_tool(&["eval", "--lut", path_str], "12.5 0.25\n1000 0.9\n");
    for (row, (d, c)) in numbers(&out).iter().zip([(12.5f32, 0.25f32), (1000.0, 0.9)]) {
        assert_eq!(row[..], lut.sample_unpolarised(d, c).map(f64::from)[..]);
    }
}

#[test]
fn malformed_eval_input_names_the_line() {
    let out = bake_tool(&["eval"], "10 1\n20 0.5\n30 abc\n");
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("line 3: '30 abc'"), "{stderr}");
    let out = bake_tool(&["eval"], "10 1.5\n");
    assert!(String::from_utf8_lossy(&out.stderr).contains("line 1"));
}

#[test]
fn max_error_picks_the_smallest_size_that_meets_it() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("lut.exr");
    let out = bake_tool(&["--out", path.to_str().unwrap(), "--max-error", "2", "--points", "2000"], "");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let lut = read_lut(&path).unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    // Each size tried is reported; the one written is the first that met the goal.
    let last = stderr.lines().last().unwrap();
    assert!(last.starts_with(&format!("{}x{}:", lut.spec.width, lut.spec.height)), "{stderr}");
    assert!((lut.spec.width, lut.spec.height) < (640, 192), "a loose goal needs a small table: {stderr}");
}

#[test]
fn bad_flags_are_explained() {
    for (args, want) in [
        (vec!["--film-ior", "-1"], "--film-ior -1: expected a positive refractive index"),
        (vec!["--size", "10"], "expected WxH"),
        (vec!["--thickness", "50..10"], "expected 0 <= MIN < MAX"),
        (vec!["--illuminant", "f2"], "unknown illuminant 'f2'"),
        (vec!["--step", "0"], "--step 0: expected a wavelength step"),
    ] {
        let out = bake_tool(&args, "");
        assert!(!out.status.success());
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(want), "{args:?}: {stderr}");
    }
}

#[test]
fn eval_offers_every_film_method() {
    use thinfilm_bake::method::FilmMethod;
    for method in [FilmMethod::Spectral(Some(8)), FilmMethod::Rgb3] {
        let out = bake_tool(&["eval", "--film", &method.name()], "250 0.7\n");
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let want = method.spectrum(Illuminant::D65).unwrap().film_rgb(&FilmStack::SOAP_BUBBLE, 250.0, 0.7);
        assert_eq!(numbers(&out)[0][..], want.to_array()[..], "{}", method.name());
    }
    let out = bake_tool(
        &["eval", "--film", "belcour", "--film-ior", "1.5", "--inner-ior", "1.33"],
        "250 0.7\n0 1\n",
    );
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for (row, (d, c)) in numbers(&out).iter().zip([(250.0, 0.7), (0.0, 1.0)]) {
        let want = thinfilm_bake::belcour::belcour_rgb(&FilmStack::OIL_ON_WATER, d, c);
        assert_eq!(row[..], want.to_array()[..], "belcour at {d} nm, cos {c}");
    }
    let out = bake_tool(&["eval", "--film", "none"], "250 0.7\n");
    assert_eq!(numbers(&out)[0], vec![thinfilm_bake::method::CONSTANT_REFLECTANCE as f64; 3]);
    let out = bake_tool(&["eval", "--film", "lut"], "250 0.7\n");
    assert!(String::from_utf8_lossy(&out.stderr).contains("--film lut needs --lut FILE"));
    let out = bake_tool(&["eval", "--film", "spectral:2"], "");
    assert!(String::from_utf8_lossy(&out.stderr).contains("spectral:N takes N in 3..=4096"));
    let out = bake_tool(&["eval", "--film", "airy"], "");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("expected lut, spectral, spectral:N, rgb3, belcour or none"), "{stderr}");
}

#[test]
fn eval_in_acescg_is_the_same_colour_back_in_xyz_and_luts_must_match_the_primaries() {
    use thinfilm_bake::Primaries;
    let points = "0 1\n250 0.7\n600 0.3\n1500 0.05\n";
    let rec709 = bake_tool(&["eval"], points);
    let acescg = bake_tool(&["eval", "--primaries", "acescg"], points);
    assert!(acescg.status.success(), "{}", String::from_utf8_lossy(&acescg.stderr));
    let spectrum = Spectrum::reference(Illuminant::D65);
    let to_xyz_aces = spectrum.clone().in_primaries(Primaries::AcesCg).rgb_to_xyz;
    for (a, r) in numbers(&acescg).iter().zip(numbers(&rec709)) {
        let xyz_aces = to_xyz_aces * glam::DVec3::from_slice(a);
        let xyz_709 = spectrum.rgb_to_xyz * glam::DVec3::from_slice(&r);
        assert!((xyz_aces - xyz_709).abs().max_element() < 1e-12, "{xyz_aces} against {xyz_709}");
        assert!(a.iter().all(|&c| c >= 0.0), "{a:?}");
    }
    let soap = concat!(env!("CARGO_MANIFEST_DIR"), "/../luts/soap.exr");
    let out = bake_tool(&["eval", "--lut", soap, "--primaries", "acescg"], points);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("holds rec709 colours, not --primaries acescg"), "{stderr}");
    let out = bake_tool(&["eval", "--primaries", "p3"], points);
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown primaries 'p3'"));
    let out = bake_tool(&["eval", "--film", "belcour", "--primaries", "acescg"], points);
    assert!(String::from_utf8_lossy(&out.stderr).contains("--film belcour is Rec.709 only"));
}
