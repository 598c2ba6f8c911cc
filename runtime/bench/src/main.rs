//! `thinfilm-bench`: measures run time against error for every film method and transport option
//! and writes bench.csv, bench.md and bench.png.

use anyhow::{Context, Result};
use clap::Parser;
use indicatif::ProgressBar;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::{Duration, Instant};
use thinfilm_bench::tables;
use thinfilm_render::gpu::Gpu;

#[derive(Parser)]
#[command(
    name = "thinfilm-bench",
    version,
    about = "Measure run time against error for every film method (GPU and CPU cost per evaluation, \
        GPU ms per frame, dE2000 against the spectral reference), the image error of every film method \
        and transport option against the ground truth on the image scenes, frame cost for 1 to 3000 \
        bubbles, and the gain of each skip; write bench.csv, bench.md and the plot bench.png"
)]
struct Args {
    /// Folder for bench.csv, bench.md and bench.png.
    #[arg(long, default_value = "docs")]
    out_dir: PathBuf,
}

fn main() -> Result<()> {
    let args = Args::parse();
    let gpu = Gpu::new()?;
    let adapter = gpu.describe();
    eprintln!("benchmark on {adapter} (tens of minutes on a software adapter)");
    // On a terminal a spinner shows the step under way; elsewhere (a log file, CI) each step is a
    // line of its own, so that a long run shows where it is.
    let started = Instant::now();
    let bar = std::io::stderr().is_terminal().then(|| {
        let bar = ProgressBar::new_spinner();
        bar.enable_steady_tick(Duration::from_millis(200));
        bar
    });
    let log = |m: &str| match &bar {
        Some(bar) => bar.set_message(m.to_string()),
        None => eprintln!("{:6.1} min  {m}", started.elapsed().as_secs_f64() / 60.0),
    };
    let report = thinfilm_bench::run(&gpu, &thinfilm_bench::bench_scene(), &log)?;
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    let markdown = tables::markdown(&report);
    let out_dir = &args.out_dir;
    std::fs::create_dir_all(out_dir).with_context(|| out_dir.display().to_string())?;
    for (name, text) in [("bench.csv", tables::csv(&report)), ("bench.md", markdown.clone())] {
        let path = out_dir.join(name);
        thinfilm_bake::atomic_file::write_atomically(&path, text.as_bytes())
            .with_context(|| path.display().to_string())?;
    }
    tables::plot(&report, &adapter, &out_dir.join("bench.png"))?;
    println!(
        "{markdown}\n(adapter: {adapter}; wrote bench.csv, bench.md and bench.png to {})",
        out_dir.display()
    );
    Ok(())
}
