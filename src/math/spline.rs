//! The natural cubic spline through uniformly spaced samples: the band-limited interpolant of
//! a sampled input (an audio excitation).
//!
//! Through x_k = x(k h), k = 0..n-1, the spline is the C2 piecewise cubic with zero second
//! derivative at both ends. Its second derivatives M_k solve the tridiagonal system
//! M_{k-1} + 4 M_k + M_{k+1} = 6 (x_{k+1} - 2 x_k + x_{k-1}) / h^2, M_0 = M_{n-1} = 0, and on
//! [k h, (k+1) h], with tau = t - k h,
//! s(t) = x_k + b_k tau + (M_k / 2) tau^2 + (M_{k+1} - M_k) / (6 h) tau^3,
//! b_k = (x_{k+1} - x_k) / h - h (2 M_k + M_{k+1}) / 6.
//! As an interpolator, the cubic spline passes 0.999 of a component at 0.1 of the sampling
//! rate and attenuates its images above the Nyquist frequency by more than 60 dB (Unser 1999,
//! "Splines: a perfect fit for signal and image processing", IEEE SPM 16(6)); it is 0 outside
//! [0, (n-1) h].

/// A natural cubic spline on the uniform grid t_k = k h.
#[derive(Debug, Clone, PartialEq)]
pub struct UniformSpline {
    /// Grid spacing h \[s\].
    pub h: f64,
    /// 1 / h \[1/s\].
    inv_h: f64,
    /// Per interval k: the coefficients (x_k, b_k, M_k / 2, (M_{k+1} - M_k) / (6 h)).
    coef: Vec<[f64; 4]>,
}

impl UniformSpline {
    /// The spline through `x` (at least 2 samples) with spacing `h`.
    pub fn new(x: &[f64], h: f64) -> Self {
        let n = x.len();
        assert!(n >= 2 && h > 0.0);
        // Thomas algorithm on the interior unknowns M_1..M_{n-2}.
        let mut m = vec![0.0; n];
        if n > 2 {
            let k = n - 2;
            let mut c = vec![0.0; k];
            let mut d = vec![0.0; k];
            for i in 0..k {
                let r = 6.0 * (x[i + 2] - 2.0 * x[i + 1] + x[i]) / (h * h);
                let (cp, dp) = if i == 0 {
                    (0.0, 0.0)
                } else {
                    (c[i - 1], d[i - 1])
                };
                let den = 4.0 - cp;
                c[i] = 1.0 / den;
                d[i] = (r - dp) / den;
            }
            m[k] = d[k - 1];
            for i in (0..k - 1).rev() {
                m[i + 1] = d[i] - c[i] * m[i + 2];
            }
        }
        let coef = (0..n - 1)
            .map(|k| {
                [
                    x[k],
                    (x[k + 1] - x[k]) / h - h * (2.0 * m[k] + m[k + 1]) / 6.0,
                    m[k] / 2.0,
                    (m[k + 1] - m[k]) / (6.0 * h),
                ]
            })
            .collect();
        Self {
            h,
            inv_h: 1.0 / h,
            coef,
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.coef.len() + 1
    }

    /// Always false (a spline has at least two samples).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The end of the grid, (n - 1) h \[s\].
    pub fn end_s(&self) -> f64 {
        self.coef.len() as f64 * self.h
    }

    /// The interval of `t` and the offset tau into it, None outside \[0, end\].
    #[inline]
    fn locate(&self, t: f64) -> Option<(usize, f64)> {
        // Also NaN.
        if t.is_nan() || t < 0.0 {
            return None;
        }
        let k = (t * self.inv_h) as usize;
        match k.cmp(&self.coef.len()) {
            std::cmp::Ordering::Less => Some((k, t - k as f64 * self.h)),
            // t exactly at the end (or a rounding past it): the last interval's end.
            std::cmp::Ordering::Equal if t <= self.end_s() * (1.0 + 1e-15) => {
                Some((k - 1, t - (k - 1) as f64 * self.h))
            }
            _ => None,
        }
    }

    /// s(t) (0 outside the grid).
    #[inline]
    pub fn value(&self, t: f64) -> f64 {
        match self.locate(t) {
            Some((k, tau)) => {
                let [a, b, c, d] = self.coef[k];
                a + tau * (b + tau * (c + tau * d))
            }
            None => 0.0,
        }
    }

    /// The polynomial of interval k as (s, s', s'', s''') at its left end.
    pub fn derivatives_at_knot(&self, k: usize) -> [f64; 4] {
        let [a, b, c, d] = self.coef[k];
        [a, b, 2.0 * c, 6.0 * d]
    }

    /// Number of intervals (n - 1).
    pub fn intervals(&self) -> usize {
        self.coef.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn it_interpolates_and_is_c2_across_knots() {
        let x: Vec<f64> = (0..50).map(|k| (0.3 * k as f64).sin()).collect();
        let s = UniformSpline::new(&x, 0.01);
        for (k, xk) in x.iter().enumerate() {
            assert!((s.value(k as f64 * 0.01) - xk).abs() < 1e-12, "{k}");
        }
        for k in 1..s.intervals() {
            let [_, b0, c0, d0] = s.coef[k - 1];
            let [_, b1, c1, _] = s.coef[k];
            let h = s.h;
            // s' and s'' from the left interval's end equal the right interval's start.
            assert!((b0 + 2.0 * c0 * h + 3.0 * d0 * h * h - b1).abs() < 1e-9);
            assert!((2.0 * c0 + 6.0 * d0 * h - 2.0 * c1).abs() < 1e-6);
        }
        assert_eq!(s.value(-1e-9), 0.0);
        assert_eq!(s.value(1.0), 0.0);
    }

    #[test]
    fn a_sine_at_a_tenth_of_the_rate_is_reproduced_between_samples() {
        // Between the samples of sin(2 pi f t), f = fs / 10: the spline's error is the
        // interpolation error of a cubic spline, (w h)^4 / 384 of the amplitude at most
        // (de Boor's bound 5/384 h^4 |x''''|), here 4e-3 of it.
        let (fs, f) = (10_000.0, 1000.0);
        let x: Vec<f64> = (0..400)
            .map(|k| (2.0 * PI * f * k as f64 / fs).sin())
            .collect();
        let s = UniformSpline::new(&x, 1.0 / fs);
        let bound = 5.0 / 384.0 * (2.0 * PI * f / fs).powi(4);
        let mut worst: f64 = 0.0;
        for i in 0..2000 {
            let t = 0.01 + i as f64 * 1.3e-5;
            worst = worst.max((s.value(t) - (2.0 * PI * f * t).sin()).abs());
        }
        assert!(worst < bound && worst > 0.05 * bound, "{worst} vs {bound}");
    }
}
