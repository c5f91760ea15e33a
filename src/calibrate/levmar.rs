//! Levenberg-Marquardt for small dense least-squares problems min_x |r(x)|^2, with the
//! Jacobian by forward differences: each iteration solves
//! (J^T J + lambda diag(J^T J)) dx = -J^T r (Marquardt's scaling), accepts dx when the cost
//! falls (lambda / 3) and raises lambda (x 4) when it does not. It stops when the relative fall
//! of the cost or the relative step drops below 1e-12, or after `max_iterations`.

use nalgebra::{DMatrix, DVector};

/// Result of a minimization.
#[derive(Debug, Clone)]
pub struct Minimum {
    /// The parameters at the minimum.
    pub x: DVector<f64>,
    /// The cost |r|^2 there.
    pub cost: f64,
    /// Iterations taken.
    pub iterations: usize,
}

/// The step 1e-6 max(1, |x|) for coordinates of order one (the free coordinates of a fit).
pub fn absolute_step(x: f64) -> f64 {
    1e-6 * x.abs().max(1.0)
}

/// The step 1e-6 |x| for values of any scale (a key's value in its unit).
pub fn relative_step(x: f64) -> f64 {
    1e-6 * x.abs().max(1e-300)
}

/// The forward-difference Jacobian of `r` at `x` (r0 = r(x)), J_ki = (r_k(x + h_i e_i) -
/// r0_k) / h_i with h_i = step(x_i); None where r cannot be evaluated.
pub fn jacobian(
    r: &mut dyn FnMut(&DVector<f64>) -> Option<DVector<f64>>,
    x: &DVector<f64>,
    r0: &DVector<f64>,
    step: fn(f64) -> f64,
) -> Option<DMatrix<f64>> {
    let mut j = DMatrix::zeros(r0.len(), x.len());
    for i in 0..x.len() {
        let h = step(x[i]);
        let mut xp = x.clone();
        xp[i] += h;
        let rp = r(&xp)?;
        j.set_column(i, &((rp - r0) / h));
    }
    Some(j)
}

/// Minimizes |r(x)|^2 from `x0`; `r` returns None where it cannot be evaluated (treated as
/// an infinite cost). None when r cannot be evaluated at x0.
pub fn minimize(
    r: &mut dyn FnMut(&DVector<f64>) -> Option<DVector<f64>>,
    x0: DVector<f64>,
    max_iterations: usize,
) -> Option<Minimum> {
    let mut x = x0;
    let mut res = r(&x)?;
    let mut cost = res.norm_squared();
    let mut lambda = 1e-3;
    let mut it = 0;
    while it < max_iterations {
        it += 1;
        let Some(j) = jacobian(r, &x, &res, absolute_step) else {
            break;
        };
        let jtj = j.transpose() * &j;
        let g = j.transpose() * &res;
        let mut improved = false;
        for _ in 0..30 {
            let mut a = jtj.clone();
            for k in 0..a.nrows() {
                a[(k, k)] += lambda * jtj[(k, k)].max(1e-12);
            }
            let Some(dx) = a.lu().solve(&(-&g)) else {
                lambda *= 4.0;
                continue;
            };
            let xn = &x + &dx;
            match r(&xn) {
                Some(rn) if rn.norm_squared() < cost => {
                    let cn = rn.norm_squared();
                    let fall = (cost - cn) / cost.max(1e-300);
                    let step = dx.norm() / x.norm().max(1e-12);
                    x = xn;
                    res = rn;
                    cost = cn;
                    lambda = (lambda / 3.0).max(1e-12);
                    improved = true;
                    if fall < 1e-12 || step < 1e-12 {
                        return Some(Minimum {
                            x,
                            cost,
                            iterations: it,
                        });
                    }
                    break;
                }
                _ => lambda *= 4.0,
            }
        }
        if !improved {
            break;
        }
    }
    Some(Minimum {
        x,
        cost,
        iterations: it,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rosenbrock_goes_to_its_minimum() {
        // r = (10 (y - x^2), 1 - x): the minimum is (1, 1), cost 0.
        let mut r = |p: &DVector<f64>| {
            Some(DVector::from_vec(vec![
                10.0 * (p[1] - p[0] * p[0]),
                1.0 - p[0],
            ]))
        };
        let m = minimize(&mut r, DVector::from_vec(vec![-1.2, 1.0]), 200).unwrap();
        assert!(
            (m.x[0] - 1.0).abs() < 1e-6 && (m.x[1] - 1.0).abs() < 1e-6,
            "{:?}",
            m.x
        );
        assert!(m.cost < 1e-12);
    }

    #[test]
    fn an_exponential_fit_gives_its_parameters_back() {
        // y = a exp(-b t) at t = 0..2, a = 2, b = 1.5.
        let t: Vec<f64> = (0..21).map(|i| i as f64 * 0.1).collect();
        let y: Vec<f64> = t.iter().map(|t| 2.0 * (-1.5 * t).exp()).collect();
        let mut r = |p: &DVector<f64>| {
            Some(DVector::from_iterator(
                t.len(),
                t.iter().zip(&y).map(|(t, y)| p[0] * (-p[1] * t).exp() - y),
            ))
        };
        let m = minimize(&mut r, DVector::from_vec(vec![1.0, 0.5]), 200).unwrap();
        assert!((m.x[0] - 2.0).abs() < 1e-8 && (m.x[1] - 1.5).abs() < 1e-8);
    }
}
