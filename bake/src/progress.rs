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
    let bar = ProgressBar::with_draw_target(Some(spec.height as u64), ProgressDrawTarget::hidden())
        .with_message(format!("baking a {}x{} LUT", spec.width, spec.height));
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} rows, {elapsed}").expect("valid template"),
    );
    let started = Instant::now();
    let shown = AtomicBool::new(false);
    let lut = bake::bake(spec, &|done| {
        if started.elapsed() >= SHOW_AFTER && !shown.swap(true, Ordering::Relaxed) {
            bar.set_draw_target(ProgressDrawTarget::stderr());
        }
        bar.set_position(done as u64);
    });
    bar.finish_and_clear();
    lut
}
