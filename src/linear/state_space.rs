//! Linearization of the nonlinear time-domain system about its current state (not the initial
//! equilibrium): x' = A x + b F_e, lambda = g x + g_e F_e, with A the analytic Jacobian
//! ([`crate::system::TimeModel::jacobian`]) in the current contact modes, b = d(x')/dF_e, and g,
//! g_e the gradient of the RWM contact force by central differences. The harmonic response
//! (j w I - A) X = b then gives G_act = X_h, y_s / F_e = X_cf / i_h and G_F = g X + g_e.
//!
//! Unlike [`super::LinearModel`], which uses the RWM's dynamic limit s (c1 + c2) (Eq. 10), this
//! keeps the Maxwell branch as a state, i.e. the Kelvin law of Eq. 8 at every frequency; above a
//! few Hz (w tau >> 1) the two agree, which the tests check at the relaxed equilibrium.

use super::Response;
use crate::system::{state::*, Mode, Modes, TimeModel, RWM};
use nalgebra::{Complex, SMatrix, SVector};

/// The linearized system about one state.
#[derive(Debug, Clone)]
pub struct StateSpace {
    a: SMatrix<f64, N, N>,
    b: SVector<f64, N>,
    g: SVector<f64, N>,
    g_e: f64,
    i_h: f64,
    /// Contact force lambda at the state \[N\].
    pub contact_force_n: f64,
}

/// Step of the central differences per state: displacements and compressions \[m\],
/// velocities \[m/s\], the branch force \[N\].
fn fd_step(i: usize) -> f64 {
    match i {
        V_MI | V_CF | V_H | V_SM => 1e-6,
        Q => 1e-9,
        _ => 1e-11,
    }
}

impl StateSpace {
    /// The linearization of `tm` about state `x` at time `t_s` with the RWM in contact and
    /// actuator force `fe_n` (the wall, if any, in `wall_mode`).
    pub fn about(tm: &TimeModel, t_s: f64, x: &[f64; N], fe_n: f64, wall_mode: Mode) -> Self {
        let modes: Modes = [Mode::Contact, wall_mode];
        let a = tm.jacobian(&modes, t_s, x);
        let (mut d1, mut d0) = ([0.0; N], [0.0; N]);
        tm.rhs(&modes, t_s, x, 1.0, &mut d1);
        tm.rhs(&modes, t_s, x, 0.0, &mut d0);
        let b = SVector::<f64, N>::from_fn(|i, _| d1[i] - d0[i]);
        let lam = |x: &[f64; N], fe: f64| tm.contact_force_n(RWM, &modes, t_s, x, fe);
        let g = SVector::<f64, N>::from_fn(|k, _| {
            let h = fd_step(k);
            let (mut xp, mut xm) = (*x, *x);
            xp[k] += h;
            xm[k] -= h;
            (lam(&xp, fe_n) - lam(&xm, fe_n)) / (2.0 * h)
        });
        let he = 1e-6;
        let g_e = (lam(x, fe_n + he) - lam(x, fe_n - he)) / (2.0 * he);
        Self {
            a,
            b,
            g,
            g_e,
            i_h: tm.model.ear.i_h,
            contact_force_n: lam(x, fe_n),
        }
    }

    /// G_act, y_s / F_e and G_F at `f_hz` (`None` if j w I - A is singular).
    pub fn respond(&self, f_hz: f64) -> Option<Response> {
        let w = 2.0 * std::f64::consts::PI * f_hz;
        let m = SMatrix::<Complex<f64>, N, N>::from_fn(|i, j| {
            let d = if i == j {
                Complex::new(0.0, w)
            } else {
                Complex::new(0.0, 0.0)
            };
            d - Complex::new(self.a[(i, j)], 0.0)
        });
        let b = self.b.map(|v| Complex::new(v, 0.0));
        let xs = m.lu().solve(&b)?;
        let f_dyn = (0..N).fold(Complex::new(self.g_e, 0.0), |acc, k| {
            acc + xs[k] * self.g[k]
        });
        Some(Response {
            y_h: Some(xs[H]),
            y_s: Some(xs[CF] / self.i_h),
            f_dyn: Some(f_dyn),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::LinearModel;
    use crate::scenario::{validate, Scenario};

    #[test]
    fn at_the_relaxed_equilibrium_it_matches_the_frequency_domain_model() {
        let m = validate(&Scenario::default()).unwrap().model;
        for fp in [1e-3, 20e-3] {
            let eq = crate::statics::equilibrium(&m, fp).unwrap();
            let tm = TimeModel::new(&m, &eq);
            let ss = StateSpace::about(&tm, 0.0, &tm.initial, 0.0, Mode::Separated);
            assert!((ss.contact_force_n / fp - 1.0).abs() < 1e-9);
            let lin = LinearModel::implanted(&m, &eq);
            for f in [300.0, 1000.0, 3000.0] {
                let (a, b) = (ss.respond(f).unwrap(), lin.respond(f).unwrap());
                // The Kelvin branch against its dynamic limit: relative 1/(w tau) ~ 1e-3 at 300 Hz.
                for (x, y, what) in [
                    (a.y_h, b.y_h, "G_act"),
                    (a.y_s, b.y_s, "y_s/F_e"),
                    (a.f_dyn, b.f_dyn, "G_F"),
                ] {
                    let (x, y) = (x.unwrap(), y.unwrap());
                    assert!(
                        (x - y).norm() / y.norm() < 3e-3,
                        "{fp} N, {f} Hz, {what}: {x} vs {y}"
                    );
                }
            }
        }
    }
}
