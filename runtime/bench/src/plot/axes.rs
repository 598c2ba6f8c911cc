//! Log axes: their range around the data, their ticks and tick labels.

use std::ops::Range;

/// A log axis range in decades, padded around the data, at least `min_span` decades wide.
pub(super) fn log_range(
    values: impl Iterator<Item = f64>,
    pad_lo: f64,
    pad_hi: f64,
    min_span: f64,
) -> Range<f64> {
    let (mut lo, mut hi) =
        values.map(f64::log10).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    lo -= pad_lo;
    hi += pad_hi;
    if hi - lo < min_span {
        let grow = (min_span - (hi - lo)) / 2.0;
        lo -= grow;
        hi += grow;
    }
    lo..hi
}

/// Bold (labelled) and light tick values for a log axis over `decades` (log10 bounds): labels at
/// the decades, plus at 2 and 5 times them when the axis spans under two and a half decades (so
/// that a few hundred to a few thousand ms still gets labels between its decades).
pub(super) fn log_ticks(decades: &Range<f64>) -> (Vec<f64>, Vec<f64>) {
    let few = decades.end - decades.start < 2.5;
    let (lo, hi) = (10f64.powf(decades.start), 10f64.powf(decades.end));
    let (mut bold, mut light) = (Vec::new(), Vec::new());
    for k in decades.start.floor() as i32..=decades.end.ceil() as i32 {
        for m in 1..10 {
            let v = f64::from(m) * 10f64.powi(k);
            if v < lo || v > hi {
                continue;
            }
            if m == 1 || (few && (m == 2 || m == 5)) {
                bold.push(v);
            } else {
                light.push(v);
            }
        }
    }
    (bold, light)
}

/// "1000", "10", "1", "0.1", "0.02": as many decimals as the tick needs and no more.
pub(super) fn tick_label(v: &f64) -> String {
    if *v >= 1.0 {
        format!("{v:.0}")
    } else {
        let decimals = (-v.log10() - 1e-9).ceil().max(0.0) as usize;
        format!("{v:.decimals$}")
    }
}
