//! The `thinfilm-render` command line, run as a user runs it (on the software adapter in CI).

use std::path::Path;
use std::process::{Command, Output};

fn render(dir: &Path, args: &[&str], envs: &[(&str, &str)]) -> Output {
    let runtime = dir.join("xdg");
    std::fs::create_dir_all(&runtime).unwrap();
    Command::new(env!("CARGO_BIN_EXE_thinfilm-render"))
        .current_dir(dir)
        .args(args)
        .env("XDG_RUNTIME_DIR", &runtime)
        .envs(envs.iter().copied())
        .output()
        .unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[test]
fn with_no_arguments_it_renders_the_builtin_scene_to_bubbles_png() {
    let dir = tempfile::tempdir().unwrap();
    let out = render(dir.path(), &[], &[]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("wrote bubbles.png (1280x720"), "{}", text(&out.stdout));
    let image = image::open(dir.path().join("bubbles.png")).unwrap();
    assert_eq!((image.width(), image.height()), (1280, 720));
}

#[test]
fn without_an_adapter_gpu_fails_and_names_the_cpu_backend_while_auto_falls_back() {
    let dir = tempfile::tempdir().unwrap();
    // No Metal adapter exists on Linux: an instance limited to it finds nothing.
    let none = [("WGPU_BACKEND", "metal")];
    let args = ["--width", "64", "--height", "36", "--out", "a.png"];
    let out = render(dir.path(), &[&args[..], &["--backend", "gpu"]].concat(), &none);
    assert!(!out.status.success());
    assert!(text(&out.stderr).contains("use --backend cpu"), "{}", text(&out.stderr));
    assert!(!dir.path().join("a.png").exists());
    let out = render(dir.path(), &args, &none);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("rendering on the CPU"), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("CPU)"));
}

#[test]
fn bad_input_is_refused_before_any_output() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("scene.toml");
    let example =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/example.toml")).unwrap();
    std::fs::write(&scene, example.replace("radius = 0.6", "radius = -1.0")).unwrap();
    let out = render(dir.path(), &["--scene", "scene.toml", "--out", "x.png"], &[]);
    assert!(!out.status.success());
    assert!(text(&out.stderr).contains("scene.toml: bubble[1].radius: -1"), "{}", text(&out.stderr));
    std::fs::write(&scene, &example).unwrap();
    let out = render(dir.path(), &["--scene", "scene.toml", "--out", "scene.toml"], &[]);
    assert!(text(&out.stderr).contains("unsupported output extension"), "{}", text(&out.stderr));
    let out = render(dir.path(), &["--env", "sky.exr", "--out", "sky.exr"], &[]);
    assert!(text(&out.stderr).contains("is an input of this render"), "{}", text(&out.stderr));
    let out = render(dir.path(), &["--out", "missing-dir/x.png", "--width", "32", "--height", "18"], &[]);
    assert!(
        !out.status.success() && text(&out.stderr).contains("missing-dir/x.png"),
        "{}",
        text(&out.stderr)
    );
    let out = render(dir.path(), &["--samples", "0"], &[]);
    assert!(text(&out.stderr).contains("--samples 0: expected 1..="), "{}", text(&out.stderr));
    let out = render(dir.path(), &["--reflected-bounces", "0"], &[]);
    assert!(
        !out.status.success() && text(&out.stderr).contains("--reflected-bounces"),
        "{}",
        text(&out.stderr)
    );
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names.len(), 2, "only the scene and the runtime dir remain: {names:?}");
}

#[test]
fn an_animation_slice_renders_the_same_frames_as_the_whole_sequence() {
    let dir = tempfile::tempdir().unwrap();
    let base = ["--width", "48", "--height", "27", "--samples", "1", "--fps", "4"];
    let out = render(dir.path(), &[&base[..], &["--frames", "3", "--out", "all.exr"]].concat(), &[]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let out = render(dir.path(), &[&base[..], &["--frames", "2..3", "--out", "slice.exr"]].concat(), &[]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    for i in 0..3 {
        assert!(dir.path().join(format!("all_{i:04}.exr")).exists());
    }
    assert!(!dir.path().join("slice_0001.exr").exists());
    let all = std::fs::read(dir.path().join("all_0002.exr")).unwrap();
    assert!(all == std::fs::read(dir.path().join("slice_0002.exr")).unwrap(), "frame 2 differs");
    assert!(all != std::fs::read(dir.path().join("all_0001.exr")).unwrap(), "frames move with time");
}

/// The benchmark line's value of `key`.
fn bench_value(stdout: &str, key: &str) -> f64 {
    let line = stdout.lines().find(|l| l.starts_with("bench ")).expect("a bench line");
    let field = line.split(' ').find_map(|f| f.strip_prefix(&format!("{key}="))).expect("the key");
    field.parse().unwrap()
}

#[test]
fn a_ten_thousand_frame_animation_keeps_memory_flat() {
    let dir = tempfile::tempdir().unwrap();
    let args = ["--bench", "--frames", "10000", "--width", "16", "--height", "9", "--samples", "1"];
    let out = render(dir.path(), &args, &[]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert_eq!(bench_value(&stdout, "frames"), 10000.0);
    let (warm, end) = (bench_value(&stdout, "warm_rss_mib"), bench_value(&stdout, "rss_mib"));
    eprintln!("resident memory: {warm} MiB after 1,000 frames, {end} MiB after 10,000");
    // A leak of 1,152 bytes a frame (one 16x9 half-float readback), put in to check this test,
    // added 4.9 MiB over the last 9,000 frames; without it the growth was 0.3 MiB.
    assert!(end - warm < 4.0, "resident memory {warm} MiB after 1,000 frames, {end} MiB after 10,000");
}

#[test]
fn adapters_are_listed_and_picked_by_number_or_graphics_api() {
    let dir = tempfile::tempdir().unwrap();
    let out = render(dir.path(), &["--list-adapters"], &[]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let list = text(&out.stdout);
    let first = list.lines().next().and_then(|l| l.strip_prefix("0: ")).expect("adapter 0 listed");
    let first_name = first.split(", driver").next().unwrap();
    let args = ["--width", "32", "--height", "18", "--samples", "1", "--out", "a.png"];
    let out = render(dir.path(), &[&args[..], &["--backend", "gpu", "--adapter", "0"]].concat(), &[]);
    assert!(text(&out.stdout).contains(first_name), "{}\n{list}", text(&out.stdout));
    // CI installs Mesa's software adapters of both APIs; a named API is used whatever
    // WGPU_BACKEND says.
    for (backend, named) in [("vulkan", "(Vulkan, "), ("gl", "(Gl, ")] {
        let out = render(dir.path(), &[&args[..], &["--backend", backend]].concat(), &[]);
        assert!(out.status.success(), "{backend}: {}", text(&out.stderr));
        assert!(text(&out.stdout).contains(named), "{backend}: {}", text(&out.stdout));
    }
    let out = render(dir.path(), &[&args[..], &["--adapter", "99"]].concat(), &[]);
    assert!(!out.status.success());
    assert!(text(&out.stderr).contains("no adapter 99") && text(&out.stderr).contains("--list-adapters"));
    let out = render(dir.path(), &[&args[..], &["--backend", "opengl"]].concat(), &[]);
    assert!(text(&out.stderr).contains("vulkan, gl, metal or dx12"), "{}", text(&out.stderr));
}

#[test]
fn an_adapter_that_fails_the_self_check_is_refused_or_replaced_by_the_cpu() {
    let dir = tempfile::tempdir().unwrap();
    let args = ["--width", "32", "--height", "18", "--samples", "1", "--out", "a.png"];
    // An adapter whose every value is off by 0.02: the hook of `self_check::PERTURB_VAR`.
    let wrong = [("THINFILM_SELF_CHECK_PERTURB", "0.02")];
    let out = render(dir.path(), &[&args[..], &["--backend", "gpu"]].concat(), &wrong);
    let stderr = text(&out.stderr);
    assert!(!out.status.success(), "{stderr}");
    assert!(
        stderr.contains("fails the start-up self-check against the CPU path: mean display difference"),
        "{stderr}"
    );
    assert!(!dir.path().join("a.png").exists());
    let out = render(dir.path(), &args, &wrong);
    let stderr = text(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("fails the start-up self-check") && stderr.contains("rendering on the CPU"),
        "{stderr}"
    );
    assert!(text(&out.stdout).contains("CPU)"), "{}", text(&out.stdout));
    // The check can be turned off, and a right adapter passes it.
    let out = render(dir.path(), &[&args[..], &["--backend", "gpu", "--no-self-check"]].concat(), &wrong);
    assert!(out.status.success() && !text(&out.stdout).contains("CPU)"), "{}", text(&out.stderr));
    let out = render(dir.path(), &[&args[..], &["--bench", "--frames", "2"]].concat(), &[]);
    let stderr = text(&out.stderr);
    assert!(out.status.success() && !stderr.contains("fails"), "{stderr}");
    assert!(stderr.contains("self-check ") && !text(&out.stdout).contains("backend=cpu"), "{stderr}");
}

#[test]
fn a_lut_for_other_films_gets_a_notice_naming_both_and_primaries_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let oil = concat!(env!("CARGO_MANIFEST_DIR"), "/../luts/oil_on_water.exr");
    let small = ["--width", "32", "--height", "18", "--samples", "1", "--backend", "cpu"];
    let out = render(dir.path(), &[&small[..], &["--lut", oil, "--out", "a.exr"]].concat(), &[]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let notice: Vec<String> =
        text(&out.stderr).lines().filter(|l| l.contains("--lut")).map(str::to_string).collect();
    assert_eq!(notice.len(), 1, "{}", text(&out.stderr));
    assert!(notice[0].contains("is for the film n 1|1.5|1.33 over d 0..2000 nm"), "{}", notice[0]);
    assert!(notice[0].contains("the scene's films are n 1|1.33|1"), "{}", notice[0]);
    let out = render(
        dir.path(),
        &[&small[..], &["--lut", oil, "--primaries", "acescg", "--out", "b.exr"]].concat(),
        &[],
    );
    assert!(!out.status.success());
    assert!(text(&out.stderr).contains("the LUT is in rec709 primaries but this run renders in acescg"));
    assert!(!dir.path().join("b.exr").exists());
    let out = render(dir.path(), &[&small[..], &["--primaries", "p3"]].concat(), &[]);
    assert!(text(&out.stderr).contains("unknown primaries 'p3'"), "{}", text(&out.stderr));
}
