//! Command-line interface of `thinfilm-bake`.

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand};
use std::io::{BufRead, Write};
use std::path::PathBuf;
use std::time::Instant;
use thinfilm_bake::accuracy::{self, Accuracy};
use thinfilm_bake::belcour::belcour_rgb;
use thinfilm_bake::lut::{Axis, Lut, LutSpec, Precision};
use thinfilm_bake::method::{FilmMethod, CONSTANT_REFLECTANCE};
use thinfilm_bake::progress::{bake_with_progress, with_progress};
use thinfilm_bake::{bake, lut_file, sizing, FilmStack, Illuminant, Primaries, Spectrum, WavelengthGrid};

#[derive(Parser)]
#[command(
    name = "thinfilm-bake",
    version,
    about = "Bake thin-film interference colours into an EXR lookup table",
    long_about = "Tabulates the reflectance of a thin film (multiple-beam Airy sum, s and p \
        polarisation, integrated against the CIE 1931 observer under an illuminant, in linear \
        Rec.709, Rec.2020 or ACEScg RGB) over film thickness and cos(theta), writes it as an OpenEXR LUT, and reports \
        the LUT's error against the direct 1 nm spectral sum as CIEDE2000.\n\n\
        With no options it writes the default soap-film LUT to thinfilm_lut.exr.",
    args_conflicts_with_subcommands = true,
    allow_negative_numbers = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    bake: BakeArgs,
}

#[derive(Subcommand)]
enum Command {
    /// Read lines "d_nm cos_theta" on standard input, print "r g b" (linear, in --primaries) for each.
    #[command(allow_negative_numbers = true)]
    Eval(EvalArgs),
    /// Bake every size from 128x32 to 2048x512, half and float, and print the table of file size
    /// against error (mean / p99 / max dE2000) as markdown.
    Sizes(SizesArgs),
    /// Time the bake against the plain 1 nm point sum (Eq. 5 per wavelength, s and p, at each
    /// texel) at several sizes, interleaved, and print the table as markdown.
    BakeTimes(BakeTimesArgs),
}

#[derive(Args)]
struct BakeTimesArgs {
    /// Rounds of every size and method, taking turns; each figure is the fastest round.
    #[arg(long, default_value_t = 3)]
    rounds: usize,
    /// Time the same point sum in numpy as well, in the same turns (bake/benches/point_sum.py;
    /// needs python3 with numpy).
    #[arg(long)]
    numpy: bool,
}

#[derive(Args)]
struct SizesArgs {
    /// Random points for each error measurement (plus the domain edges).
    #[arg(long, default_value_t = 100_000)]
    points: usize,
    /// Seed of the error measurement's points.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

/// The film and the spectral sum.
#[derive(Args, Clone)]
struct Physics {
    /// Refractive index of the film.
    #[arg(long, default_value_t = 1.33)]
    film_ior: f64,
    /// Refractive index of the medium the light comes from.
    #[arg(long, default_value_t = 1.0)]
    outer_ior: f64,
    /// Refractive index of the medium behind the film.
    #[arg(long, default_value_t = 1.0)]
    inner_ior: f64,
    /// Illuminant: d65, e (equal energy) or a (incandescent).
    #[arg(long, default_value = "d65")]
    illuminant: Illuminant,
    /// Wavelength step of the spectral sum, in nm (360-830 nm).
    #[arg(long, default_value_t = 1.0)]
    step: f64,
    /// RGB space of the colours: rec709, rec2020 or acescg (AP1, ~D60 white). A perfect reflector
    /// is (1, 1, 1) in each: other whites than D65 are reached by Bradford adaptation.
    #[arg(long, default_value = "rec709")]
    primaries: Primaries,
}

impl Physics {
    fn stack(&self) -> Result<FilmStack> {
        for (name, n) in
            [("--film-ior", self.film_ior), ("--outer-ior", self.outer_ior), ("--inner-ior", self.inner_ior)]
        {
            if !(n.is_finite() && n > 0.0) {
                bail!("{name} {n}: expected a positive refractive index");
            }
        }
        Ok(FilmStack { eta_outer: self.outer_ior, eta_film: self.film_ior, eta_inner: self.inner_ior })
    }

    fn step(&self) -> Result<f64> {
        if !(self.step > 0.0 && self.step <= 470.0) {
            bail!("--step {}: expected a wavelength step in nm, above 0 and at most 470", self.step);
        }
        Ok(self.step)
    }
}

#[derive(Args)]
struct BakeArgs {
    /// Output EXR file.
    #[arg(long, default_value = "thinfilm_lut.exr")]
    out: PathBuf,
    /// Film thickness range in nm, as MIN..MAX.
    #[arg(long, default_value = "0..2000", value_parser = parse_range)]
    thickness: (f64, f64),
    /// Table size as WxH: W thickness samples by H cos(theta) samples.
    #[arg(long, default_value = "1024x256", value_parser = parse_size, conflicts_with = "max_error")]
    size: (usize, usize),
    /// Texel precision in the file: half or float.
    #[arg(long, default_value = "half")]
    precision: Precision,
    /// Sample spacing along thickness and cos(theta), as D,C with each linear or sqrt.
    #[arg(long, default_value = "sqrt,sqrt", value_parser = parse_axes)]
    axes: (Axis, Axis),
    /// Pick the smallest size whose measured max dE2000 (cos >= 0.02) is at most DE.
    #[arg(long, value_name = "DE")]
    max_error: Option<f64>,
    /// Random points for the error measurement (plus the domain edges).
    #[arg(long, default_value_t = 100_000)]
    points: usize,
    /// Seed of the error measurement's points.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    physics: Physics,
}

#[derive(Args)]
struct EvalArgs {
    /// Sample this LUT exactly as the renderer does, instead of the direct spectral sum.
    #[arg(long)]
    lut: Option<PathBuf>,
    /// How to colour the film: spectral (the direct sum at --step), spectral:N (N wavelength
    /// bins), rgb3 (Airy at three wavelengths as R, G, B), belcour (Belcour & Barla's analytic
    /// integration; always under illuminant E, and --step does not apply), none (a constant), or
    /// lut (needs --lut).
    #[arg(long)]
    film: Option<FilmMethod>,
    #[command(flatten)]
    physics: Physics,
}

fn parse_range(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s.split_once("..").ok_or_else(|| format!("'{s}': expected MIN..MAX in nm, e.g. 0..2000"))?;
    let num = |t: &str| t.trim().parse::<f64>().map_err(|_| format!("'{t}' is not a number"));
    let (a, b) = (num(a)?, num(b)?);
    if !(a.is_finite() && b.is_finite() && 0.0 <= a && a < b) {
        return Err(format!("'{s}': expected 0 <= MIN < MAX"));
    }
    Ok((a, b))
}

fn parse_size(s: &str) -> Result<(usize, usize), String> {
    let (w, h) = s.split_once('x').ok_or_else(|| format!("'{s}': expected WxH, e.g. 640x192"))?;
    let num = |t: &str| t.parse::<usize>().map_err(|_| format!("'{t}' is not a whole number"));
    let (w, h) = (num(w)?, num(h)?);
    let max = lut_file::MAX_SAMPLES;
    if !(2..=max).contains(&w) || !(2..=max).contains(&h) {
        return Err(format!("'{s}': each side must be 2..={max}"));
    }
    Ok((w, h))
}

fn parse_axes(s: &str) -> Result<(Axis, Axis), String> {
    let (d, c) = s.split_once(',').ok_or_else(|| format!("'{s}': expected D,C, e.g. sqrt,sqrt"))?;
    Ok((d.parse()?, c.parse()?))
}

pub fn run() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Some(Command::Eval(args)) => eval(&args),
        Some(Command::Sizes(args)) => sizes(&args),
        Some(Command::BakeTimes(args)) => bake_times(&args),
        None => bake_command(&cli.bake),
    }
}

fn bake_command(args: &BakeArgs) -> Result<()> {
    let asked = LutSpec {
        width: args.size.0,
        height: args.size.1,
        thickness_nm: args.thickness,
        thickness_axis: args.axes.0,
        cos_range: (0.0, 1.0),
        cos_axis: args.axes.1,
        stack: args.physics.stack()?,
        illuminant: args.physics.illuminant,
        step_nm: args.physics.step()?,
        precision: args.precision,
        primaries: args.physics.primaries,
        incoherent_tail: false,
    };
    let (thickness_nm, incoherent_tail) = sizing::coherent_range(&asked, asked.thickness_nm, &[asked.stack]);
    if incoherent_tail {
        eprintln!(
            "films past {:.0} nm stay within dE2000 {} of the incoherent sum at every angle: the table \
             stops there, and its last column holds that sum for thicker films",
            thickness_nm.1,
            thinfilm_bake::coherence::INCOHERENT_DE
        );
    }
    let base = LutSpec { thickness_nm, incoherent_tail, ..asked };
    let (lut, error) = match args.max_error {
        None => {
            let (lut, transform) =
                with_progress(&base, |progress| bake::bake_with_transform(&base, progress));
            let points = accuracy::test_points(&base, args.points, args.seed);
            let reference = Spectrum::reference(base.illuminant);
            // The file is compressed on one core while the report measures on the others.
            let (written, error) = rayon::join(
                || lut_file::write_lut(&args.out, &lut),
                // The bake's own transform serves the report when the bake's spectrum is the reference.
                || {
                    if base.step_nm == 1.0 {
                        accuracy::measure_with(&lut, &reference, &transform, &points)
                    } else {
                        accuracy::measure(&lut, &reference, &points)
                    }
                },
            );
            written?;
            (lut, error)
        }
        Some(de) if de > 0.0 => {
            let on_trial = |t: &sizing::Trial| {
                eprintln!(
                    "{}x{}: baked in {:.2} s, max dE2000 {:.4} (cos >= {})",
                    t.lut.spec.width,
                    t.lut.spec.height,
                    t.bake_time.as_secs_f64(),
                    t.error.main.max,
                    accuracy::GRAZING_COS
                );
            };
            let t =
                sizing::smallest_meeting(&base, de, args.points, args.seed, &bake_with_progress, &on_trial);
            if t.error.main.max > de {
                bail!(
                    "no size up to {}x{} reaches max dE2000 {de}; nothing written",
                    t.lut.spec.width,
                    t.lut.spec.height
                );
            }
            lut_file::write_lut(&args.out, &t.lut)?;
            (t.lut, t.error)
        }
        Some(de) => bail!("--max-error {de}: expected a positive dE2000"),
    };
    report(&args.out, &lut, &error)
}

fn report(path: &std::path::Path, lut: &Lut, error: &Accuracy) -> Result<()> {
    let bytes = std::fs::metadata(path).with_context(|| format!("{}", path.display()))?.len();
    println!("wrote {} ({} bytes): {}", path.display(), bytes, lut.spec);
    println!("error against the direct 1 nm spectral sum, sampled as the renderer samples:");
    println!("  cos >= {}: {}", accuracy::GRAZING_COS, error.main);
    println!("  cos <  {}: {}", accuracy::GRAZING_COS, error.grazing);
    println!("  s and p light apart (the larger of the two at each point):");
    println!("  cos >= {}: {}", accuracy::GRAZING_COS, error.main_s_or_p);
    println!("  cos <  {}: {}", accuracy::GRAZING_COS, error.grazing_s_or_p);
    Ok(())
}

fn eval(args: &EvalArgs) -> Result<()> {
    let method =
        args.film.unwrap_or(if args.lut.is_some() { FilmMethod::Lut } else { FilmMethod::Spectral(None) });
    let lut = match (method, &args.lut) {
        (FilmMethod::Lut, Some(path)) => Some(lut_file::read_lut(path)?),
        (FilmMethod::Lut, None) => bail!("--film lut needs --lut FILE"),
        (_, Some(_)) => bail!("--lut is only read with --film lut"),
        _ => None,
    };
    let stack = args.physics.stack()?;
    let primaries = args.physics.primaries;
    if let Some(lut) = lut.as_ref().filter(|l| l.spec.primaries != primaries) {
        bail!(
            "--lut {} holds {} colours, not --primaries {primaries}; bake one with --primaries {primaries}",
            args.lut.as_ref().expect("a LUT was read").display(),
            lut.spec.primaries
        );
    }
    if method == FilmMethod::Belcour && primaries != Primaries::Rec709 {
        bail!("--film belcour is Rec.709 only (its shader twin converts to Rec.709); use --primaries rec709");
    }
    let spectrum = match method {
        FilmMethod::Spectral(None) => {
            Some(Spectrum::new(args.physics.illuminant, WavelengthGrid::Step(args.physics.step()?)))
        }
        other => other.spectrum(args.physics.illuminant),
    }
    .map(|s| s.in_primaries(primaries));
    let stdin = std::io::stdin();
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for (n, line) in stdin.lock().lines().enumerate() {
        let line = line.context("reading standard input")?;
        let fields: Vec<&str> = line.split_whitespace().collect();
        let parsed = match fields[..] {
            [d, c] => d.parse::<f64>().ok().zip(c.parse::<f64>().ok()),
            _ => None,
        };
        let Some((d_nm, cos_theta)) =
            parsed.filter(|&(d, c)| d.is_finite() && d >= 0.0 && (0.0..=1.0).contains(&c))
        else {
            bail!("standard input line {}: '{line}': expected 'd_nm cos_theta' with d_nm >= 0 and cos_theta in [0, 1]", n + 1);
        };
        let rgb = match (&lut, &spectrum) {
            (Some(lut), _) => lut.sample_unpolarised(d_nm as f32, cos_theta as f32).map(f64::from),
            (None, Some(spectrum)) => spectrum.film_rgb(&stack, d_nm, cos_theta).to_array(),
            (None, None) if method == FilmMethod::Belcour => belcour_rgb(&stack, d_nm, cos_theta).to_array(),
            (None, None) => [CONSTANT_REFLECTANCE as f64; 3],
        };
        writeln!(out, "{} {} {}", rgb[0], rgb[1], rgb[2])?;
    }
    Ok(())
}

fn sizes(args: &SizesArgs) -> Result<()> {
    let dir = tempfile::tempdir().context("creating a temporary directory")?;
    let reference = Spectrum::reference(Illuminant::D65);
    println!("| size | precision | file | bake | cos >= 0.02: mean | p99 | max | cos < 0.02: max |");
    println!("|---|---|---|---|---|---|---|---|");
    for &(width, height) in &sizing::SIZE_LADDER {
        for precision in [Precision::Half, Precision::Float] {
            let spec = LutSpec { width, height, precision, ..LutSpec::soap_default() };
            let started = Instant::now();
            let lut = bake::bake(&spec, &|_| {});
            let baked_in = started.elapsed().as_secs_f64();
            let path = dir.path().join("lut.exr");
            lut_file::write_lut(&path, &lut)?;
            let bytes = std::fs::metadata(&path)?.len();
            let e =
                accuracy::measure(&lut, &reference, &accuracy::test_points(&spec, args.points, args.seed));
            println!(
                "| {width}x{height} | {} | {:.0} KiB | {baked_in:.2} s | {:.4} | {:.4} | {:.4} | {:.4} |",
                precision.name(),
                bytes as f64 / 1024.0,
                e.main.mean,
                e.main.p99,
                e.main.max,
                e.grazing.max
            );
        }
    }
    Ok(())
}

fn bake_times(args: &BakeTimesArgs) -> Result<()> {
    if args.rounds == 0 {
        bail!("--rounds 0: expected at least one round");
    }
    let specs: Vec<LutSpec> = [(256, 64), (512, 128), (1024, 256), (2048, 512)]
        .iter()
        .map(|&(width, height)| LutSpec { width, height, ..LutSpec::soap_default() })
        .collect();
    let mut best = vec![[f64::INFINITY; 3]; specs.len()];
    let time = |f: &dyn Fn()| {
        let started = Instant::now();
        f();
        started.elapsed().as_secs_f64()
    };
    // Rounds take turns over sizes and methods, so that a burst of other work slows all alike.
    for _ in 0..args.rounds {
        for (spec, best) in specs.iter().zip(best.iter_mut()) {
            best[0] = best[0].min(time(&|| drop(std::hint::black_box(bake::bake_point_sum(spec)))));
            best[1] = best[1].min(time(&|| drop(std::hint::black_box(bake::bake(spec, &|_| {})))));
            if args.numpy {
                best[2] = best[2].min(numpy_point_sum_seconds(spec)?);
            }
        }
    }
    if args.numpy {
        println!(
            "| size | plain 1 nm point sum | numpy point sum | bake (transform) | speed-up | over numpy |"
        );
        println!("|---|---|---|---|---|---|");
    } else {
        println!("| size | plain 1 nm point sum | bake (transform) | speed-up |");
        println!("|---|---|---|---|");
    }
    for (spec, [plain, fast, numpy]) in specs.iter().zip(best) {
        let size = format!("{}x{}", spec.width, spec.height);
        if args.numpy {
            println!(
                "| {size} | {plain:.3} s | {numpy:.3} s | {fast:.3} s | {:.1}x | {:.1}x |",
                plain / fast,
                numpy / fast
            );
        } else {
            println!("| {size} | {plain:.3} s | {fast:.3} s | {:.1}x |", plain / fast);
        }
    }
    Ok(())
}

/// The seconds bake/benches/point_sum.py reports for its numpy point sum over `spec`'s grid (the
/// default soap LUT's, resized), its interpreter's start-up not counted.
fn numpy_point_sum_seconds(spec: &LutSpec) -> Result<f64> {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/point_sum.py");
    let output = std::process::Command::new("python3")
        .arg(script)
        .args([spec.width.to_string(), spec.height.to_string()])
        .output()
        .with_context(|| format!("--numpy: running python3 {script} (it needs python3 with numpy)"))?;
    let stdout = String::from_utf8_lossy(&output.stdout);
    if !output.status.success() {
        bail!(
            "--numpy: python3 {script} failed ({}; it needs python3 with numpy): {}",
            output.status,
            String::from_utf8_lossy(&output.stderr).trim()
        );
    }
    stdout.lines().next().and_then(|l| l.trim().parse().ok()).with_context(|| {
        format!("--numpy: python3 {script} printed {stdout:?}, expected its seconds on the first line")
    })
}
