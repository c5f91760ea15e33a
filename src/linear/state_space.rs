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
    schur: Option<Schur>,
}

/// The real Schur form A = Q T Q^T (T quasi-upper-triangular, 1x1 and 2x2 blocks on its
/// diagonal), computed once per state: then (j w I - A) x = b is (j w I - T) y = Q^T b with
/// x = Q y, solved by back substitution in O(n^2) per frequency instead of an O(n^3) complex LU.
/// Only the rows of Q that the responses need are kept.
#[derive(Debug, Clone)]
struct Schur {
    t: SMatrix<f64, N, N>,
    /// Q^T b.
    c: SVector<f64, N>,
    /// Row H of Q (x_h = q_h y), row CF, and g^T Q (g^T x = gq y).
    q_h: SVector<f64, N>,
    q_cf: SVector<f64, N>,
    gq: SVector<f64, N>,
}

impl Schur {
    /// The Schur form of `a`, if its QR iteration converges to blocks of at most 2x2.
    fn of(a: &SMatrix<f64, N, N>, b: &SVector<f64, N>, g: &SVector<f64, N>) -> Option<Self> {
        // Balanced first (Parlett-Reinsch): A = D B D^-1, so that the stiff and the slow parts
        // of A (1e8 against 1 1/s^2) do not cost the slow modes their accuracy.
        let mut bal = *a;
        let d = nalgebra::linalg::balancing::balance_parlett_reinsch(&mut bal);
        let s = nalgebra::Schur::try_new(bal, 1e-15, 100 * N)?;
        let (q, t) = s.unpack();
        // x = D Q y: the rows of D Q, and g^T D Q; the right-hand side Q^T D^-1 b.
        let q = SMatrix::<f64, N, N>::from_fn(|i, j| d[i] * q[(i, j)]);
        let b = SVector::<f64, N>::from_fn(|i, _| b[i] / d[i]);
        let q_t_unscaled = SMatrix::<f64, N, N>::from_fn(|i, j| q[(j, i)] / d[j]);
        if !t.iter().all(|v| v.is_finite()) {
            return None;
        }
        // No two successive non-zero subdiagonals: every block is 1x1 or 2x2.
        if (1..N - 1).any(|i| t[(i, i - 1)] != 0.0 && t[(i + 1, i)] != 0.0) {
            return None;
        }
        Some(Self {
            t,
            c: q_t_unscaled * b,
            q_h: q.row(H).transpose(),
            q_cf: q.row(CF).transpose(),
            gq: (g.transpose() * q).transpose(),
        })
    }

    /// y of (j w I - T) y = c by back substitution over the diagonal blocks.
    fn solve(&self, w: f64) -> Option<SVector<Complex<f64>, N>> {
        let t = &self.t;
        let jw = Complex::new(0.0, w);
        let mut y = SVector::<Complex<f64>, N>::zeros();
        // rhs_i = c_i + sum_{k > block} T_ik y_k (the sign of -T moved over).
        let rhs = |i: usize, from: usize, y: &SVector<Complex<f64>, N>| {
            (from..N).fold(Complex::new(self.c[i], 0.0), |acc, k| {
                acc + y[k] * t[(i, k)]
            })
        };
        let mut i = N;
        while i > 0 {
            if i >= 2 && t[(i - 1, i - 2)] != 0.0 {
                // The 2x2 block of rows i-2, i-1.
                let (p, r) = (i - 2, i - 1);
                let (b1, b2) = (rhs(p, i, &y), rhs(r, i, &y));
                let (a11, a12) = (jw - t[(p, p)], Complex::new(-t[(p, r)], 0.0));
                let (a21, a22) = (Complex::new(-t[(r, p)], 0.0), jw - t[(r, r)]);
                let det = a11 * a22 - a12 * a21;
                if det == Complex::ZERO {
                    return None;
                }
                y[p] = (b1 * a22 - a12 * b2) / det;
                y[r] = (a11 * b2 - a21 * b1) / det;
                i -= 2;
            } else {
                let r = i - 1;
                let d = jw - t[(r, r)];
                if d == Complex::ZERO {
                    return None;
                }
                y[r] = rhs(r, i, &y) / d;
                i -= 1;
            }
        }
        Some(y)
    }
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
            schur: Schur::of(&a, &b, &g),
            a,
            b,
            g,
            g_e,
            i_h: tm.model.ear.chain.i_h,
            contact_force_n: lam(x, fe_n),
        }
    }

    /// G_act, y_s / F_e and G_F at `f_hz` (`None` if j w I - A is singular): by the Schur
    /// form where it exists, else by a complex LU ([`Self::respond_lu`]).
    pub fn respond(&self, f_hz: f64) -> Option<Response> {
        let Some(s) = &self.schur else {
            return self.respond_lu(f_hz);
        };
        let y = s.solve(2.0 * std::f64::consts::PI * f_hz)?;
        let dot =
            |q: &SVector<f64, N>| (0..N).fold(Complex::new(0.0, 0.0), |acc, k| acc + y[k] * q[k]);
        Some(Response {
            y_h: Some(dot(&s.q_h)),
            y_s: Some(dot(&s.q_cf) / self.i_h),
            f_dyn: Some(dot(&s.gq) + self.g_e),
        })
    }

    /// The matrices of x' = A x + b F_e, lambda = g x + g_e F_e, and i_h.
    pub fn parts(
        &self,
    ) -> (
        &SMatrix<f64, N, N>,
        &SVector<f64, N>,
        &SVector<f64, N>,
        f64,
        f64,
    ) {
        (&self.a, &self.b, &self.g, self.g_e, self.i_h)
    }

    /// As [`Self::respond`], by a complex LU of j w I - A.
    pub fn respond_lu(&self, f_hz: f64) -> Option<Response> {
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
    fn the_schur_solve_equals_the_complex_lu_and_is_used() {
        let m = validate(&Scenario::default()).unwrap().model;
        for fp in [1e-3, 10e-3, 50e-3] {
            let eq = crate::statics::equilibrium(&m, fp).unwrap();
            let tm = TimeModel::new(&m, &eq);
            let ss = StateSpace::about(&tm, 0.0, &tm.initial, 0.0, Mode::Separated);
            assert!(ss.schur.is_some(), "{fp} N: the Schur form exists");
            let mut worst = 0.0f64;
            for i in 0..200 {
                let f = 10.0 * 2000f64.powf(i as f64 / 199.0);
                let (a, b) = (ss.respond(f).unwrap(), ss.respond_lu(f).unwrap());
                for (x, y) in [(a.y_h, b.y_h), (a.y_s, b.y_s), (a.f_dyn, b.f_dyn)] {
                    let (x, y) = (x.unwrap(), y.unwrap());
                    worst = worst.max((x - y).norm() / y.norm());
                }
            }
            eprintln!("{fp}: worst {worst:e}");
            assert!(worst < 1e-6, "{fp} N: {worst}");
        }
    }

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
