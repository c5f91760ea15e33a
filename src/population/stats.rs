//! Summary statistics of a population's results: percentiles by linear interpolation between
//! order statistics (the "type 7" of Hyndman & Fan 1996, numpy's default), and the share of
//! samples below a threshold.

/// The p-th percentile (0..=100) of sorted values: x_(h) with h = (n - 1) p / 100, linearly
/// interpolated.
pub fn percentile_sorted(sorted: &[f64], p: f64) -> f64 {
    let n = sorted.len();
    if n == 1 {
        return sorted[0];
    }
    let h = (n - 1) as f64 * p / 100.0;
    let (lo, frac) = (h.floor() as usize, h - h.floor());
    let hi = (lo + 1).min(n - 1);
    sorted[lo] + frac * (sorted[hi] - sorted[lo])
}

/// The percentiles at `ps` of `values` (any order; non-finite values are not expected).
pub fn percentiles(values: &[f64], ps: &[f64]) -> Vec<f64> {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    ps.iter().map(|&p| percentile_sorted(&v, p)).collect()
}

/// The share of `values` strictly below `threshold` (0..=1).
pub fn share_below(values: &[f64], threshold: f64) -> f64 {
    values.iter().filter(|&&v| v < threshold).count() as f64 / values.len().max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_match_numpys_default() {
        // numpy.percentile([1, 2, 3, 4, 10], [5, 25, 50, 75, 95]) = 1.2, 2, 3, 4, 8.8.
        let p = percentiles(&[10.0, 2.0, 4.0, 1.0, 3.0], &[5.0, 25.0, 50.0, 75.0, 95.0]);
        for (a, b) in p.iter().zip([1.2, 2.0, 3.0, 4.0, 8.8]) {
            assert!((a - b).abs() < 1e-12, "{p:?}");
        }
        assert_eq!(share_below(&[1.0, 2.0, 3.0, 4.0], 3.0), 0.5);
    }
}
