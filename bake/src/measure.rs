//! How the project summarises what it measures: one percentile rule and one clock reading, so that
//! every p99 and every millisecond it reports means the same.

use std::time::Instant;

/// The nearest-rank percentile of `sorted` (ascending): the smallest value with at least a
/// fraction `q` of the values at or below it. `q` = 0.5 is the median, 1 the maximum.
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    assert!(!sorted.is_empty(), "a percentile of no values");
    let n = sorted.len();
    sorted[((n as f64 * q).ceil() as usize).clamp(1, n) - 1]
}

/// Milliseconds since `since`.
pub fn elapsed_ms(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(percentile(&v, 0.99), 99.0);
        assert_eq!(percentile(&v, 0.5), 50.0);
        assert_eq!(percentile(&v, 1.0), 100.0);
        assert_eq!(percentile(&v, 0.0), 1.0);
        assert_eq!(percentile(&[3.0, 7.0], 0.95), 7.0);
    }
}
