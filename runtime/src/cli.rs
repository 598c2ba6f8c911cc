//! Command-line interface of `thinfilm-render`.

use anyhow::{bail, Context, Result};
use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::time::Instant;
use thinfilm_bake::measure::{elapsed_ms, percentile};
use thinfilm_bake::Primaries;
use thinfilm_render::adapter::{self, Backend};
use thinfilm_render::env::{EnvSource, Mapping};
use thinfilm_render::film::FilmMethod;
use thinfilm_render::frame::{Aov, Output};
use thinfilm_render::gpu::Gpu;
use thinfilm_render::metadata::{frame_settings, Inputs};
use thinfilm_render::prepare::{Prepared, Settings, MAX_IMAGE_SIDE};
use thinfilm_render::render::Renderer;
use thinfilm_render::reuse::Reuse;
use thinfilm_render::scene::Scene;
use thinfilm_render::self_check;
use thinfilm_render::trace::{Transport, MAX_REFLECTED_BOUNCES};

#[derive(Parser)]
#[command(
    name = "thinfilm-render",
    version,
    about = "Render soap bubbles with physically based thin-film interference",
    long_about = "Renders bubbles as thin spherical soap films: each film crossing reflects the \
        environment with the film's interference colour (from a baked LUT or the direct spectral \
        sum) and lets the rest through unbent. Runs headless on any GPU through wgpu, or on the CPU.\n\n\
        With no options it renders the built-in scene (three bubbles in Poly Haven's CC0 city HDRI, \
        built into the binary) to bubbles.png at 1280x720.",
    allow_negative_numbers = true
)]
struct Args {
    /// Scene file (TOML, see runtime/scenes/example.toml); default: the built-in scene.
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Environment: city (the built-in scene's CC0 HDRI), sky (procedural), color:R,G,B (uniform
    /// radiance), or an .exr/.hdr image. Overrides the scene's.
    #[arg(long, value_name = "SPEC")]
    env: Option<String>,
    /// How an --env image maps to directions: equirect (lat-long) or angular (light probe).
    #[arg(long, default_value = "equirect")]
    env_mapping: String,
    /// Primaries of environment files: rec709 (the default: .exr and .hdr maps are read as linear
    /// Rec.709) or acescg, rec2020. They are converted once, at load, into --primaries.
    #[arg(long, default_value = "rec709")]
    env_primaries: Primaries,
    /// RGB space the light is transported and written in: rec709, rec2020 or acescg. Films are
    /// coloured in it (a --lut must be baked in it), the EXR names it in `chromaticities`, and PNG
    /// output is converted from it to sRGB with a gamut mapping. In acescg no soap-film colour has
    /// a negative channel, so beauty EXRs hold no negative radiance (README, "Primaries and outputs").
    #[arg(long, default_value = "rec709")]
    primaries: Primaries,
    /// Output image: .png (exposed, gamut-mapped to sRGB, tone-mapped) or .exr (linear half float,
    /// in --primaries, with the settings in its `thinfilm` header attribute). With
    /// --frames, the frame number is added before the extension.
    #[arg(long, default_value = "bubbles.png")]
    out: PathBuf,
    /// Image width in pixels.
    #[arg(long, default_value_t = 1280)]
    width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 720)]
    height: u32,
    /// Samples per pixel (supersampling).
    #[arg(long, default_value_t = 4)]
    samples: u32,
    /// Exposure in stops, for PNG output.
    #[arg(long, default_value_t = 0.0)]
    exposure: f32,
    /// Scene time in seconds (the film flows and drains with time).
    #[arg(long, default_value_t = 0.0)]
    time: f32,
    /// Render an animation: N frames, or the slice START..END of a sequence (END excluded).
    #[arg(long, value_parser = parse_frames)]
    frames: Option<(u32, u32)>,
    /// Frames per second of the animation.
    #[arg(long, default_value_t = 24.0)]
    fps: f32,
    /// auto (GPU when there is one), gpu (any GPU, or fail), cpu, or one graphics API: vulkan, gl,
    /// metal or dx12.
    #[arg(long, default_value = "auto")]
    backend: Backend,
    /// Render on adapter N of those --list-adapters numbers (for a machine with several GPUs).
    #[arg(long, value_name = "N")]
    adapter: Option<usize>,
    /// Skip the start-up self-check (a tiny fixed scene rendered on the GPU and the CPU and
    /// compared; on llvmpipe about 0.1 s, most of it building pipelines and textures the render
    /// then reuses), and trust the adapter.
    #[arg(long)]
    no_self_check: bool,
    /// List the GPU adapters wgpu sees (those --backend allows), numbered for --adapter, and exit.
    #[arg(long)]
    list_adapters: bool,
    /// Film colour: lut (the baked table), spectral (direct 1 nm spectral sum per pixel: the
    /// reference; with --backend cpu the beauty is the ground truth, spectral and polarised
    /// through every bounce, runtime/TRANSPORT.md), spectral:N (N wavelength bins), rgb3 (Airy at
    /// three wavelengths as R, G, B),
    /// belcour (Belcour & Barla 2017's analytic integration, under equal-energy light), or none
    /// (a constant colour and no thickness field: the cost floor).
    #[arg(long, default_value = "lut")]
    film: FilmMethod,
    /// LUT file for the films it matches; other films get a LUT baked at start-up, kept in
    /// $THINFILM_CACHE_DIR (default ~/.cache/thinfilm) for the next run.
    #[arg(long)]
    lut: Option<PathBuf>,
    /// What to write: beauty, thickness (micrometres) or reflectance (first film's RGB factor).
    #[arg(long, default_value = "beauty")]
    aov: Aov,
    /// Real-time path: average s and p light at every film crossing instead of carrying them
    /// apart (the first real-time model; for comparison and timing).
    #[arg(long)]
    unpolarised: bool,
    /// Real-time path: drop the diagonal linear polarisation that light gains where its plane of
    /// incidence turns between bubbles, instead of carrying it to the next film (for comparison
    /// and timing; runtime/MODEL.md Eq. M2).
    #[arg(long)]
    no_diagonal: bool,
    /// Real-time path: how many times a reflected ray is reflected again at the first film it
    /// meets (inside a bubble: its internal bounces) before what is left goes on as the rest of
    /// its chord series; 1 is the first real-time model (runtime/MODEL.md §10).
    #[arg(long, value_name = "N", default_value_t = Transport::DEFAULT.reflected_bounces,
        value_parser = clap::value_parser!(u32).range(1..=MAX_REFLECTED_BOUNCES as i64))]
    reflected_bounces: u32,
    /// Real-time path: after the last of those bounces, send what is left inside a bubble out
    /// whole in its last direction, instead of around the mean exit of the rest of its internal
    /// bounces (the first real-time model; runtime/MODEL.md Eq. M5).
    #[arg(long)]
    no_chord_rest: bool,
    /// Real-time path: read the reflections of the films that light crosses on its way on from
    /// a followed bounce (into another bubble) from the environment, instead of following them
    /// as rays of their own (up to 4 a camera ray); faster where bubbles overlap, further from
    /// the truth there (runtime/MODEL.md Eq. M6).
    #[arg(long)]
    no_onward_reflections: bool,
    /// Real-time path, with the LUT: take the colour of light that has crossed several films as
    /// the product of their colours alone, without the correction by the films' mean
    /// reflectances over four bands of the spectrum (baked at start-up beside the LUT for films
    /// up to 2 um, about 0.1 s); about 8% faster a frame on the built-in scene, further from the
    /// ground truth over films of a few hundred nm (runtime/MODEL.md Eq. M7-M9)
    #[arg(long)]
    no_spectral_bands: bool,
    /// Benchmark: render the frames (--frames, default 100) without writing images, then print
    /// start-up times and one line of key=value results (median and p95 ms per frame, resident
    /// memory after the first tenth of the frames and at the end, ...).
    #[arg(long)]
    bench: bool,
}

fn parse_frames(s: &str) -> Result<(u32, u32), String> {
    let number = |t: &str| t.trim().parse::<u32>().map_err(|_| format!("'{t}' is not a frame number"));
    let (start, end) = match s.split_once("..") {
        Some((a, b)) => (number(a)?, number(b)?),
        None => (0, number(s)?),
    };
    if end <= start {
        return Err(format!("'{s}': expected N > 0 or START..END with START < END"));
    }
    Ok((start, end))
}

/// `out` for frame `i`: `bubbles.png` becomes `bubbles_0007.png`.
fn frame_path(out: &Path, i: u32) -> PathBuf {
    let stem = out.file_stem().and_then(|s| s.to_str()).unwrap_or("frame");
    let ext = out.extension().and_then(|s| s.to_str()).unwrap_or("png");
    out.with_file_name(format!("{stem}_{i:04}.{ext}"))
}

pub fn run() -> Result<()> {
    let args = Args::parse();
    if args.adapter.is_some() && args.backend == Backend::Cpu {
        bail!("--adapter picks a GPU adapter; --backend cpu renders on none");
    }
    if args.list_adapters {
        println!("{}", adapter::list(args.backend));
        return Ok(());
    }
    let scene = scene_of(&args)?;
    check(&args, &scene)?;
    let settings = Settings {
        lut: args.lut.clone(),
        lut_cache: lut_cache_dir(),
        primaries: args.primaries,
        env_primaries: args.env_primaries,
        transport: Transport {
            polarised: !args.unpolarised,
            diagonal: !args.no_diagonal,
            reflected_bounces: args.reflected_bounces,
            chord_rest: !args.no_chord_rest,
            onward_reflections: !args.no_onward_reflections,
            bands: !args.no_spectral_bands,
        },
        ..Settings::new(args.width, args.height, args.samples, args.film, args.aov)
    };
    let started = Instant::now();
    let mut reuse = Reuse::default();
    let (gpu, self_check) = match open_device(&args)? {
        Some(gpu) if !args.no_self_check => self_checked(gpu, args.backend, &mut reuse)?,
        gpu => (gpu, None),
    };
    let self_check_ms = self_check.as_ref().map_or(0.0, |c| c.ms);
    if let Some(gpu) = &gpu {
        gpu.check_image_size(settings.width, settings.height)?;
    }
    let device_ms = elapsed_ms(started) - self_check_ms;
    let max_texture_side = gpu.as_ref().map_or(MAX_IMAGE_SIDE, Gpu::max_texture_side);
    let prepared = Prepared::with_texture_limit(&scene, &settings, max_texture_side)?;
    let scene_ms = elapsed_ms(started) - device_ms - self_check_ms;
    let mut renderer = Renderer::new(gpu.as_ref(), &prepared, &mut reuse)?;
    let reused_ms = reuse.reused_ms();
    // What the check built and the render does not use is freed.
    drop(reuse);
    let pipeline_ms = elapsed_ms(started) - device_ms - self_check_ms - scene_ms;
    let device = gpu.as_ref().map_or_else(|| "CPU".to_string(), Gpu::describe);
    if args.bench {
        eprintln!(
            "startup: device {device_ms:.1} ms, self-check {}, scene {scene_ms:.1} ms (environment \
             prefilter, LUTs), pipeline and uploads {pipeline_ms:.1} ms",
            self_check.map_or_else(
                || "off".to_string(),
                |c| format!("{:.1} ms ({c}; {reused_ms:.1} ms of it built what the render reuses)", c.ms)
            )
        );
        let backend = gpu.as_ref().map_or_else(|| "cpu".to_string(), |g| g.info.backend.to_string());
        let device = format!("backend={backend} adapter=\"{device}\"");
        return bench(&args, &settings, &mut renderer, &prepared, &device);
    }
    let inputs = inputs_of(&args, &scene);
    match args.frames {
        None => still(&args, &inputs, &mut renderer, &prepared, &device),
        Some(range) => animation(&args, &inputs, range, &mut renderer, &prepared, &device),
    }
}

/// Where the scene and its environment came from, for the EXR header.
fn inputs_of(args: &Args, scene: &Scene) -> Inputs {
    let environment = match &scene.environment.source {
        EnvSource::City => "city".to_string(),
        EnvSource::Sky => "sky".to_string(),
        EnvSource::Color([r, g, b]) => format!("color:{r},{g},{b}"),
        EnvSource::File { path, mapping } => {
            format!("{} ({mapping:?}, {})", path.display(), args.env_primaries).to_lowercase()
        }
    };
    let scene = args.scene.as_ref().map_or_else(|| "builtin".to_string(), |p| p.display().to_string());
    Inputs { scene, environment }
}

/// How frame at `time` is written.
fn write_frame(
    args: &Args,
    inputs: &Inputs,
    prepared: &Prepared,
    frame: &thinfilm_render::frame::Frame,
    path: &Path,
    time: f32,
) -> Result<()> {
    let settings = frame_settings(inputs, prepared, time);
    let output =
        Output { exposure_ev: args.exposure, aov: args.aov, primaries: args.primaries, settings: &settings };
    Ok(frame.write(path, &output)?)
}

/// The scene file or the built-in scene, with `--env` in place of its environment.
fn scene_of(args: &Args) -> Result<Scene> {
    let mut scene = match &args.scene {
        Some(path) => Scene::load(path)?,
        None => Scene::builtin(),
    };
    if let Some(spec) = &args.env {
        let mapping: Mapping = args.env_mapping.parse()?;
        scene.environment.source = match spec.parse::<EnvSource>()? {
            EnvSource::File { path, .. } => EnvSource::File { path, mapping },
            other => other,
        };
    }
    Ok(scene)
}

/// Refuses what the command line gets wrong before any work starts.
fn check(args: &Args, scene: &Scene) -> Result<()> {
    thinfilm_render::frame::Format::of(&args.out)?;
    if !args.bench {
        refuse_overwriting_inputs(args, scene)?;
    }
    if !(args.fps.is_finite() && args.fps > 0.0) {
        bail!("--fps {}: expected a positive number of frames per second", args.fps);
    }
    for (flag, value) in [("--time", args.time), ("--exposure", args.exposure)] {
        if !value.is_finite() {
            bail!("{flag} {value}: expected a finite number");
        }
    }
    Ok(())
}

/// The GPU `--backend` and `--adapter` ask for, if any: `auto` falls back to the CPU with a
/// notice.
fn open_device(args: &Args) -> Result<Option<Gpu>> {
    Ok(match args.backend {
        Backend::Cpu => None,
        // An adapter asked for by number is there or an error, whatever the backend.
        Backend::Auto if args.adapter.is_none() => match adapter::open(args.backend, None) {
            Ok(gpu) => Some(gpu),
            Err(e) => {
                eprintln!("thinfilm-render: {e}; rendering on the CPU");
                None
            }
        },
        _ => Some(adapter::open(args.backend, args.adapter)?),
    })
}

/// `gpu` if it passes the start-up self-check, and what the check measured. Where it fails, `auto`
/// renders on the CPU with a notice; a backend that asked for a GPU fails with the message.
fn self_checked(
    gpu: Gpu,
    backend: Backend,
    reuse: &mut Reuse,
) -> Result<(Option<Gpu>, Option<self_check::SelfCheck>)> {
    match self_check::run(&gpu, reuse) {
        Ok(check) => Ok((Some(gpu), Some(check))),
        Err(e) if backend == Backend::Auto => {
            eprintln!("thinfilm-render: {e}; rendering on the CPU");
            let check = match e {
                self_check::SelfCheckError::Mismatch { check, .. } => Some(check),
                _ => None,
            };
            Ok((None, check))
        }
        Err(e) => bail!("{e} (--backend cpu renders on the CPU; --no-self-check on this adapter regardless)"),
    }
}

/// `--bench`: the frames rendered and timed, not written, and one line of key=value results.
fn bench(
    args: &Args,
    settings: &Settings,
    renderer: &mut Renderer,
    prepared: &Prepared,
    device: &str,
) -> Result<()> {
    let (start, end) = args.frames.unwrap_or((0, 100));
    let mut times = Vec::with_capacity((end - start) as usize);
    // Memory after the first tenth of the frames, from the same process: start-up memory
    // differs between processes (a cold driver shader cache adds 24 MiB), so only growth
    // within one run shows a leak.
    let mut warm_rss = memory_mib("VmRSS:");
    for i in start..end {
        let t = Instant::now();
        renderer.render(prepared, args.time + i as f32 / args.fps)?;
        times.push(elapsed_ms(t));
        if i + 1 == start + (end - start).div_ceil(10) {
            warm_rss = memory_mib("VmRSS:");
        }
    }
    times.sort_by(f64::total_cmp);
    println!(
        "bench median_ms={:.3} p95_ms={:.3} frames={} {device} width={} height={} \
         samples={} film={} warm_rss_mib={} rss_mib={} peak_rss_mib={}",
        percentile(&times, 0.5),
        percentile(&times, 0.95),
        times.len(),
        settings.width,
        settings.height,
        settings.samples,
        settings.film.name(),
        warm_rss,
        memory_mib("VmRSS:"),
        memory_mib("VmHWM:")
    );
    Ok(())
}

/// One frame at `--time`, written to `--out`.
fn still(
    args: &Args,
    inputs: &Inputs,
    renderer: &mut Renderer,
    prepared: &Prepared,
    device: &str,
) -> Result<()> {
    let frame = renderer.render(prepared, args.time)?;
    write_frame(args, inputs, prepared, &frame, &args.out, args.time)?;
    println!(
        "wrote {} ({}x{}, {}, {})",
        args.out.display(),
        frame.width,
        frame.height,
        args.aov.name(),
        device
    );
    Ok(())
}

/// Frames `start..end` of the sequence at `--fps`, each written to its numbered file.
fn animation(
    args: &Args,
    inputs: &Inputs,
    (start, end): (u32, u32),
    renderer: &mut Renderer,
    prepared: &Prepared,
    device: &str,
) -> Result<()> {
    let bar = ProgressBar::new((end - start) as u64);
    bar.set_style(
        ProgressStyle::with_template("rendering [{bar:40}] {pos}/{len} frames, {eta} left")
            .expect("valid template"),
    );
    for i in start..end {
        let time = args.time + i as f32 / args.fps;
        let frame = renderer.render(prepared, time)?;
        write_frame(args, inputs, prepared, &frame, &frame_path(&args.out, i), time)?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    println!(
        "wrote frames {start}..{end} as {} .. {} ({device})",
        frame_path(&args.out, start).display(),
        frame_path(&args.out, end - 1).display()
    );
    Ok(())
}

/// Where LUTs baked for films without one are kept: `$THINFILM_CACHE_DIR`, else the user's cache
/// folder (`$XDG_CACHE_HOME/thinfilm` or `~/.cache/thinfilm`).
fn lut_cache_dir() -> Option<PathBuf> {
    let var = |name| std::env::var_os(name).filter(|v| !v.is_empty()).map(PathBuf::from);
    var("THINFILM_CACHE_DIR")
        .or_else(|| var("XDG_CACHE_HOME").map(|d| d.join("thinfilm")))
        .or_else(|| var("HOME").map(|d| d.join(".cache").join("thinfilm")))
}

/// Resident memory of this process now (`VmRSS:`) or at its peak (`VmHWM:`) in MiB, as Linux
/// reports it; "n/a" elsewhere.
fn memory_mib(field: &str) -> String {
    let kib = std::fs::read_to_string("/proc/self/status").ok().and_then(|status| {
        let line = status.lines().find(|l| l.starts_with(field))?;
        line.split_whitespace().nth(1)?.parse::<f64>().ok()
    });
    kib.map_or_else(|| "n/a".to_string(), |k| format!("{:.1}", k / 1024.0))
}

/// An output path that names an input would destroy it: refused before any work.
fn refuse_overwriting_inputs(args: &Args, scene: &Scene) -> Result<()> {
    let mut inputs: Vec<&Path> = Vec::new();
    inputs.extend(args.scene.as_deref());
    inputs.extend(args.lut.as_deref());
    if let EnvSource::File { path, .. } = &scene.environment.source {
        inputs.push(path);
    }
    let outputs: Vec<PathBuf> = match args.frames {
        None => vec![args.out.clone()],
        Some((start, end)) => vec![frame_path(&args.out, start), frame_path(&args.out, end - 1)],
    };
    for out in &outputs {
        let out_abs = std::path::absolute(out).with_context(|| out.display().to_string())?;
        for input in &inputs {
            let same = match (std::fs::canonicalize(input), std::fs::canonicalize(out)) {
                (Ok(a), Ok(b)) => a == b,
                _ => std::path::absolute(input).ok().as_ref() == Some(&out_abs),
            };
            if same {
                bail!(
                    "--out {} is an input of this render ({}); refusing to overwrite it",
                    out.display(),
                    input.display()
                );
            }
        }
    }
    Ok(())
}
