//! The linearized ear stepped exactly through a piecewise-cubic input: the linear reference of
//! an audio run, by a method independent of the integrator.
//!
//! About a state x0 (with x0' = r0, zero at an equilibrium), dx = x - x0 obeys
//! dx' = A dx + b u + r0 ([`super::state_space::StateSpace`]). On a knot interval of length h
//! the input is the cubic u(s) = u0 + u1 s + u2 s^2/2 + u3 s^3/6 (u_m its derivatives at the
//! left knot: the spline of [`crate::math::spline`]). With the augmented system
//! z = [dx, w0, w1, w2, w3, 1], w0' = w1, w1' = w2, w2' = w3, w3' = 0, dx' = A dx + b w0 + r0
//! (Van Loan 1978, "Computing integrals involving the matrix exponential"), exp(M h) gives
//!
//! dx(h) = Phi dx(0) + sum_m Gamma_m u_m + Psi r0,
//!
//! exact for the cubic (only rounding and the matrix exponential's error remain). Outputs at the
//! knots: y_s = dx_cf / i_h, v_s = dx_v,cf / i_h, lambda = lambda0 + g dx + g_e u.

use super::state_space::StateSpace;
use crate::math::spline::UniformSpline;
use crate::system::state::{CF, N, V_CF};
use nalgebra::{DMatrix, SMatrix, SVector};

/// The stepping matrices of one knot interval.
#[derive(Debug, Clone)]
pub struct Discrete {
    phi: SMatrix<f64, N, N>,
    /// Gamma_0..Gamma_3 and Psi r0 as columns.
    gam: SMatrix<f64, N, 5>,
    g: SVector<f64, N>,
    g_e: f64,
    i_h: f64,
    lambda0: f64,
}

/// The linear response at the knots.
#[derive(Debug, Clone, Default)]
pub struct Trace {
    /// Stapes displacement from the equilibrium \[m\].
    pub y_s_m: Vec<f64>,
    /// Stapes velocity \[m/s\].
    pub v_s_m_per_s: Vec<f64>,
    /// RWM contact force \[N\] (a negative value is where the linear model would pull).
    pub lambda_n: Vec<f64>,
}

impl Discrete {
    /// The matrices of `ss` (with drift `r0` = x0') for intervals of `h` \[s\].
    pub fn new(ss: &StateSpace, r0: &SVector<f64, N>, h: f64) -> Self {
        let (a, b, g, g_e, i_h) = ss.parts();
        let m = N + 5;
        let mut big = DMatrix::<f64>::zeros(m, m);
        for i in 0..N {
            for j in 0..N {
                big[(i, j)] = a[(i, j)] * h;
            }
            big[(i, N)] = b[i] * h;
            big[(i, N + 4)] = r0[i] * h;
        }
        for k in 0..3 {
            big[(N + k, N + k + 1)] = h;
        }
        let e = big.exp();
        Self {
            phi: SMatrix::from_fn(|i, j| e[(i, j)]),
            gam: SMatrix::from_fn(|i, j| e[(i, N + j)]),
            g: *g,
            g_e,
            i_h,
            lambda0: ss.contact_force_n,
        }
    }

    /// The response at every knot of `u` (times `scale`) from rest at x0.
    pub fn respond(&self, u: &UniformSpline, scale: f64) -> Trace {
        let n = u.len();
        let mut out = Trace {
            y_s_m: Vec::with_capacity(n),
            v_s_m_per_s: Vec::with_capacity(n),
            lambda_n: Vec::with_capacity(n),
        };
        let mut dx = SVector::<f64, N>::zeros();
        for k in 0..n {
            let uk = scale * u.value(k as f64 * u.h);
            out.y_s_m.push(dx[CF] / self.i_h);
            out.v_s_m_per_s.push(dx[V_CF] / self.i_h);
            out.lambda_n
                .push(self.lambda0 + self.g.dot(&dx) + self.g_e * uk);
            if k + 1 < n {
                let d = u.derivatives_at_knot(k);
                let w = SVector::<f64, 5>::new(
                    scale * d[0],
                    scale * d[1],
                    scale * d[2],
                    scale * d[3],
                    1.0,
                );
                dx = self.phi * dx + self.gam * w;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{validate, Scenario};
    use crate::system::{Mode, TimeModel};
    use std::f64::consts::PI;

    #[test]
    fn a_sampled_sine_settles_to_the_frequency_response() {
        // Second method: the steady amplitude of y_s under F = sin(2 pi f t) equals
        // |y_s / F_e| of the Schur-form response, within the spline's interpolation error
        // (5/384 (w h)^4, 2e-6 at 1 kHz and 44.1 kHz).
        let m = validate(&Scenario::default()).unwrap().model;
        let eq = crate::statics::equilibrium(&m, 1e-3).unwrap();
        let tm = TimeModel::new(&m, &eq);
        let ss = StateSpace::about(&tm, 0.0, &tm.initial, 0.0, Mode::Separated);
        let fs = 44_100.0;
        let d = Discrete::new(&ss, &SVector::zeros(), 1.0 / fs);
        for f in [300.0, 1000.0, 3000.0] {
            let n = (0.3 * fs) as usize;
            let x: Vec<f64> = (0..n)
                .map(|k| (2.0 * PI * f * k as f64 / fs).sin())
                .collect();
            let tr = d.respond(&UniformSpline::new(&x, 1.0 / fs), 1e-3);
            let r = ss.respond(f).unwrap();
            // The last 0.1 s: amplitudes by projection on sin and cos.
            let k0 = n - (0.1 * fs) as usize;
            let amplitude = |v: &[f64]| {
                let mean = v[k0..].iter().sum::<f64>() / (n - k0) as f64;
                let (mut c, mut s) = (0.0, 0.0);
                for (k, vk) in v.iter().enumerate().skip(k0) {
                    let w = 2.0 * PI * f * k as f64 / fs;
                    c += (vk - mean) * w.cos();
                    s += (vk - mean) * w.sin();
                }
                (2.0 * (c * c + s * s).sqrt() / (n - k0) as f64, mean)
            };
            let (amp, _) = amplitude(&tr.y_s_m);
            let want = 1e-3 * r.y_s.unwrap().norm();
            assert!((amp / want - 1.0).abs() < 1e-3, "{f} Hz: {amp} vs {want}");
            // The contact force swings by |G_F| F around the preload.
            let (amp, mean) = amplitude(&tr.lambda_n);
            let g_f = r.f_dyn.unwrap().norm() * 1e-3;
            assert!((amp / g_f - 1.0).abs() < 1e-3, "{f} Hz: {amp} vs {g_f}");
            assert!((mean / 1e-3 - 1.0).abs() < 1e-3);
        }
    }
}
