//! A progress bar for bakes, in both binaries. It appears only once a bake has run for a second,
//! so that the many quick bakes print nothing.

use crate::bake;
use crate::lut::{Lut, LutSpec};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// How long a bake runs before its bar is drawn.
pub const SHOW_AFTER: Duration = Duration::from_secs(1);

/// `bake::bake`, with a bar on standard error (rows done) once it has taken SHOW_AFTER.
pub fn bake_with_progress(spec: &LutSpec) -> Lut {
    with_progress(spec, |progress| bake::bake(spec, progress))
}

/// Runs `bake`, a bake of `spec` that reports the rows done to the function it is given, with the
/// bar of `bake_with_progress`.
pub fn with_progress<T>(spec: &LutSpec, bake: impl FnOnce(&(dyn Fn(usize) + Sync)) -> T) -> T {
    let bar = ProgressBar::with_draw_target(Some(spec.height as u64), ProgressDrawTarget::hidden())
        .with_message(format!("baking a {}x{} LUT", spec.width, spec.height));
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} rows, {elapsed}").expect("valid template"),
    );
    let started = Instant::now();
    let shown = AtomicBool::new(false);
    let baked = bake(&|done| {
        if started.elapsed() >= SHOW_AFTER && !shown.swap(true, Ordering::Relaxed) {
            bar.set_draw_target(ProgressDrawTarget::stderr());
        }
        bar.set_position(done as u64);
    });
    bar.finish_and_clear();
    baked
}
