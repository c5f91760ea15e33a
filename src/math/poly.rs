//! Polynomials in ascending powers, p(x) = a0 + a1 x + a2 x^2 + ..., and their least-squares fit.

use nalgebra::{DMatrix, DVector};

/// A polynomial with coefficients in ascending powers.
#[derive(Debug, Clone, PartialEq)]
pub struct Poly {
    /// Coefficients a0, a1, ... (units: those of the value divided by x^k).
    pub coeffs: Vec<f64>,
}

impl Poly {
    /// p(x) by Horner's rule.
    pub fn eval(&self, x: f64) -> f64 {
        self.coeffs.iter().rev().fold(0.0, |acc, &a| acc * x + a)
    }

    /// p'(x).
    pub fn eval_derivative(&self, x: f64) -> f64 {
        self.coeffs
            .iter()
            .enumerate()
            .skip(1)
            .rev()
            .fold(0.0, |acc, (k, &a)| acc * x + k as f64 * a)
    }

    /// The antiderivative P with P(0) = 0: P(x) = sum a_k x^(k+1) / (k+1).
    pub fn integral(&self) -> Poly {
        let mut c = vec![0.0];
        c.extend(
            self.coeffs
                .iter()
                .enumerate()
                .map(|(k, &a)| a / (k as f64 + 1.0)),
        );
        Poly { coeffs: c }
    }

    /// Least-squares fit of degree `degree` through the points (x_i, y_i).
    ///
    /// Minimizes sum (p(x_i) - y_i)^2 through an SVD of the Vandermonde matrix, with x scaled by
    /// max |x_i| for conditioning. Returns `None` when there are fewer points than coefficients
    /// or the points do not determine the polynomial (repeated abscissae).
    pub fn fit(xs: &[f64], ys: &[f64], degree: usize) -> Option<Poly> {
        let n = xs.len();
        if n != ys.len() || n < degree + 1 {
            return None;
        }
        let scale = xs.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        if scale <= 0.0 || !scale.is_finite() {
            return None;
        }
        let v = DMatrix::from_fn(n, degree + 1, |i, k| (xs[i] / scale).powi(k as i32));
        let b = DVector::from_column_slice(ys);
        let svd = v.svd(true, true);
        let smax = svd.singular_values.max();
        if svd.singular_values.min() <= 1e-12 * smax {
            return None;
        }
        let a = svd.solve(&b, 0.0).ok()?;
        let coeffs = (0..=degree).map(|k| a[k] / scale.powi(k as i32)).collect();
        Some(Poly { coeffs })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_recovers_an_exact_cubic() {
        let p = Poly {
            coeffs: vec![17.0, -2.0e5, 3.0e10, 1.0e14],
        };
        let xs: Vec<f64> = (1..=6).map(|k| k as f64 * 19.2e-6).collect();
        let ys: Vec<f64> = xs.iter().map(|&x| p.eval(x)).collect();
        let q = Poly::fit(&xs, &ys, 3).unwrap();
        for (a, b) in p.coeffs.iter().zip(&q.coeffs) {
            assert!((a - b).abs() <= 1e-6 * a.abs(), "{a} vs {b}");
        }
    }

    #[test]
    fn integral_and_derivative_are_consistent() {
        let p = Poly {
            coeffs: vec![1.0, 2.0, 3.0],
        };
        let big = p.integral();
        assert_eq!(big.coeffs, vec![0.0, 1.0, 1.0, 1.0]);
        assert_eq!(big.eval_derivative(2.0), p.eval(2.0));
    }

    #[test]
    fn fit_refuses_too_few_points() {
        assert!(Poly::fit(&[1.0, 2.0], &[1.0, 2.0], 3).is_none());
        assert!(Poly::fit(&[1.0, 1.0, 1.0, 1.0], &[1.0, 2.0, 3.0, 4.0], 3).is_none());
    }
}
