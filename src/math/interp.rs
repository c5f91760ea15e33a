//! Piecewise-linear interpolation on a sorted table, clamped outside its range.

/// Linear interpolation of (xs, ys) at x; xs strictly increasing; constant beyond the ends.
/// A NaN x gives NaN (it propagates to where the driver stops a non-finite state, instead of
/// turning into an index).
pub fn linear_clamped(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    debug_assert!(!xs.is_empty() && xs.len() == ys.len());
    if x.is_nan() {
        return f64::NAN;
    }
    let n = xs.len();
    if x <= xs[0] {
        return ys[0];
    }
    if x >= xs[n - 1] {
        return ys[n - 1];
    }
    let i = xs.partition_point(|&v| v <= x) - 1;
    let t = (x - xs[i]) / (xs[i + 1] - xs[i]);
    ys[i] + t * (ys[i + 1] - ys[i])
}

/// Slope of [`linear_clamped`] at x (0 outside the range; the right-hand slope at a knot).
pub fn linear_clamped_slope(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let n = xs.len();
    if x.is_nan() {
        return f64::NAN;
    }
    if n < 2 || x < xs[0] || x >= xs[n - 1] {
        return 0.0;
    }
    let i = xs.partition_point(|&v| v <= x) - 1;
    (ys[i + 1] - ys[i]) / (xs[i + 1] - xs[i])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_clamps() {
        let xs = [1.0, 2.0, 4.0];
        let ys = [10.0, 20.0, 0.0];
        assert_eq!(linear_clamped(&xs, &ys, 0.0), 10.0);
        assert_eq!(linear_clamped(&xs, &ys, 1.5), 15.0);
        assert_eq!(linear_clamped(&xs, &ys, 3.0), 10.0);
        assert_eq!(linear_clamped(&xs, &ys, 9.0), 0.0);
        assert_eq!(linear_clamped_slope(&xs, &ys, 3.0), -10.0);
        assert_eq!(linear_clamped_slope(&xs, &ys, 9.0), 0.0);
    }

    #[test]
    fn nan_propagates_instead_of_panicking() {
        let (xs, ys) = ([1.0, 2.0, 4.0], [10.0, 20.0, 0.0]);
        assert!(linear_clamped(&xs, &ys, f64::NAN).is_nan());
        assert!(linear_clamped_slope(&xs, &ys, f64::NAN).is_nan());
    }
}
