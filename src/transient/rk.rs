//! An explicit Runge-Kutta integrator on the stack: the Tsitouras 5(4) pair with its
//! continuous extension (Ch. Tsitouras, "Runge-Kutta pairs of order 5(4) satisfying only the
//! first column simplifying assumption", Computers & Mathematics with Applications 62 (2011)
//! 770-775; the coefficients as diffsol 0.19 and OrdinaryDiffEq's Tsit5 print them), on
//! `SVector<f64, N>`: no heap and no dynamic dispatch in a step.
//!
//! A step from (t, y) with h takes the stages k_i = f(t + c_i h, y + h sum_j a_ij k_j),
//! i = 1..7, y_new = y + h sum b_i k_i (order 5; the seventh stage is f(t + h, y_new), first
//! same as last), and the error estimate e = h sum d_i k_i (d = b - b_hat, b_hat of order 4).
//! The error norm is the RMS over the active states of e_i / (atol_i + rtol max(|y_i|,
//! |y_new,i|)); a step with norm <= 1 is accepted. The step size follows the PI controller of
//! Hairer & Wanner (Solving ODEs II, IV.2, Eq. 2.43c, as in DOPRI5):
//! h_new = h / clamp(err^(alpha) / err_prev^(beta) / 0.9, 1/5, 10) (at most 5 times larger, at
//! least 10 times smaller), alpha = 0.2 - 0.75 beta, beta = 0.04, err_prev >= 1e-4; after a
//! rejection h_new = h / clamp(err^(alpha) / 0.9, 1, 5), without growth. The first step
//! follows Hairer, Norsett & Wanner (Solving ODEs I, II.4).
//! The dense output on the last step is y(t + theta h) = y + h sum_i b_i(theta) k_i with the
//! quartic polynomials b_i(theta) of the pair (order 4).
//!
//! Written here rather than taken from a crate: `ode_solvers`' `Dopri5` and
//! `differential_equations` integrate a whole interval (dense output at fixed increments or
//! through callbacks), while the driver takes one step at a time and queries the interpolant at
//! any time inside it (graze sampling, event location, stops at breakpoints); and with
//! diffsol's tableau the core can be compared with diffsol's own `tsit45`.

use nalgebra::SVector;

/// c_i.
const C: [f64; 7] = [0.0, 0.161, 0.327, 0.9, 0.980_025_540_904_509_7, 1.0, 1.0];
/// a_ij below the diagonal (row i, the columns 0..i), the first column a_i0 = c_i - sum_j>0 a_ij.
const A: [[f64; 6]; 7] = {
    let mut a = [[0.0; 6]; 7];
    a[2][1] = 0.335_480_655_492_357;
    a[3][1] = -6.359_448_489_975_075;
    a[4][1] = -11.748_883_564_062_83;
    a[5][1] = -12.920_969_317_847_11;
    a[3][2] = 4.362_295_432_869_581;
    a[4][2] = 7.495_539_342_889_836;
    a[5][2] = 8.159_367_898_576_159;
    a[4][3] = -0.092_495_066_361_755_25;
    a[5][3] = -0.071_584_973_281_401;
    a[5][4] = -0.028_269_050_394_068_38;
    let mut i = 1;
    while i < 7 {
        let mut sum = 0.0;
        let mut j = 1;
        while j < i && j < 6 {
            sum += a[i][j];
            j += 1;
        }
        a[i][0] = C[i] - sum;
        i += 1;
    }
    // The seventh stage is taken at y_new: its row is b.
    let mut j = 0;
    while j < 6 {
        a[6][j] = B[j];
        j += 1;
    }
    a
};
/// b_i (order 5).
const B: [f64; 7] = [
    0.096_460_766_818_065_23,
    0.01,
    0.479_889_650_414_499_6,
    1.379_008_574_103_742,
    -3.290_069_515_436_081,
    2.324_710_524_099_774,
    0.0,
];
/// d_i = b_i - b_hat_i (the error estimate's weights).
const D: [f64; 7] = [
    -0.001_780_011_052_225_777,
    -0.000_816_434_459_656_746_9,
    0.007_880_878_010_261_995,
    -0.144_711_007_173_262_9,
    0.582_357_165_452_555_2,
    -0.458_082_105_929_186_97,
    0.015_151_515_151_515_152,
];
/// The dense output: b_i(theta) = sum_k P[i][k] theta^(k+1).
const P: [[f64; 4]; 7] = [
    [
        1.0,
        -2.763_706_197_274_83,
        2.913_255_461_821_91,
        -1.053_088_497_729_02,
    ],
    [0.0, 0.1317, -0.2234, 0.1017],
    [
        0.0,
        3.930_296_236_894_75,
        -5.941_033_872_131_5,
        2.490_627_285_651_25,
    ],
    [
        0.0,
        -12.411_077_166_933_7,
        30.338_188_630_282_3,
        -16.548_102_889_244_9,
    ],
    [
        0.0,
        37.509_313_416_511,
        -88.178_904_894_766_4,
        47.379_521_962_819_3,
    ],
    [
        0.0,
        -27.896_526_289_197_3,
        65.091_894_674_793_7,
        -34.870_657_861_496_6,
    ],
    [0.0, 1.5, -4.0, 2.5],
];

/// The PI controller's beta and its safety factor.
const BETA: f64 = 0.04;
/// The PI controller's alpha = 0.2 - 0.75 beta.
const ALPHA: f64 = 0.2 - 0.75 * BETA;
/// ln of the floor 1e-4 of err_prev.
const LN_ERR_FLOOR: f64 = -9.210_340_371_976_182;
const SAFETY: f64 = 0.9;

/// Why a step could not be taken.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RkError {
    /// The step size fell below what the time's precision resolves.
    #[error("step size {h:e} s too small at t = {t} s")]
    StepTooSmall {
        /// Time \[s\].
        t: f64,
        /// Step \[s\].
        h: f64,
    },
}

/// The integrator's state: the last accepted step, its stages and the controller's memory.
pub struct Tsit5<const N: usize> {
    /// Time of the current state \[s\].
    pub t: f64,
    /// The current state.
    pub y: SVector<f64, N>,
    /// The next step's size \[s\].
    pub h: f64,
    t_prev: f64,
    y_prev: SVector<f64, N>,
    k: [SVector<f64, N>; 7],
    /// 1/N_active for the active states, 0 for the others.
    weight: SVector<f64, N>,
    atol: SVector<f64, N>,
    rtol: f64,
    /// ln err_prev, err_prev >= 1e-4.
    ln_err_prev: f64,
    /// Rejected step trials so far (the driver counts the accepted steps).
    pub rejected: usize,
}

impl<const N: usize> Tsit5<N> {
    /// Starts at (t0, y0) with the tolerances; `active` lists the states the error norm
    /// counts (the others keep their values: their derivatives are taken as 0).
    pub fn new(
        f: &impl Fn(f64, &SVector<f64, N>, &mut SVector<f64, N>),
        t0: f64,
        y0: SVector<f64, N>,
        rtol: f64,
        atol: SVector<f64, N>,
        active: &[usize],
    ) -> Self {
        let mut weight = SVector::<f64, N>::zeros();
        for &i in active {
            weight[i] = 1.0 / active.len().max(1) as f64;
        }
        let mut s = Self {
            t: t0,
            y: y0,
            h: 0.0,
            t_prev: t0,
            y_prev: y0,
            k: [SVector::zeros(); 7],
            weight,
            atol,
            rtol,
            ln_err_prev: LN_ERR_FLOOR,
            rejected: 0,
        };
        s.eval(f, t0, &y0, 6);
        s.h = s.initial_step(f);
        s
    }

    /// f at (t, y) into stage `i`, the inactive states' derivatives zeroed.
    fn eval(
        &mut self,
        f: &impl Fn(f64, &SVector<f64, N>, &mut SVector<f64, N>),
        t: f64,
        y: &SVector<f64, N>,
        i: usize,
    ) {
        f(t, y, &mut self.k[i]);
        let w = self.weight;
        self.k[i].zip_apply(&w, |k, w| {
            if w == 0.0 {
                *k = 0.0
            }
        });
    }

    /// The weighted RMS norm of `v` with the scale of `y` and `y_new`.
    fn norm(&self, v: &SVector<f64, N>, y: &SVector<f64, N>, y_new: &SVector<f64, N>) -> f64 {
        let mut sum = 0.0;
        for i in 0..N {
            if self.weight[i] > 0.0 {
                let sc = self.atol[i] + self.rtol * y[i].abs().max(y_new[i].abs());
                sum += self.weight[i] * (v[i] / sc).powi(2);
            }
        }
        sum.sqrt()
    }

    /// Hairer, Norsett & Wanner's starting step (Solving ODEs I, II.4): h0 from the sizes of
    /// y0 and f0, then h1 from an estimate of the second derivative, h = min(100 h0, h1).
    fn initial_step(&mut self, f: &impl Fn(f64, &SVector<f64, N>, &mut SVector<f64, N>)) -> f64 {
        let (y0, f0) = (self.y, self.k[6]);
        let d0 = self.norm(&y0, &y0, &y0);
        let d1 = self.norm(&f0, &y0, &y0);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        let y1 = y0 + f0 * h0;
        let mut f1 = SVector::zeros();
        f(self.t + h0, &y1, &mut f1);
        let d2 = self.norm(&(f1 - f0), &y0, &y0) / h0;
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(0.2)
        };
        (100.0 * h0).min(h1)
    }

    /// One accepted step, not past `t_stop` (rejected trials are retried with a smaller step).
    pub fn step(
        &mut self,
        f: &impl Fn(f64, &SVector<f64, N>, &mut SVector<f64, N>),
        t_stop: f64,
    ) -> Result<(), RkError> {
        // First same as last: the last stage of the previous step is f(t, y).
        self.k[0] = self.k[6];
        let mut rejected_now = false;
        loop {
            let last = self.t + self.h >= t_stop;
            let h = if last { t_stop - self.t } else { self.h };
            if last && h <= 0.0 {
                // Already at the stop (a segment shorter than the time's resolution).
                (self.t_prev, self.y_prev, self.t) = (self.t, self.y, t_stop.max(self.t));
                self.k[6] = self.k[0];
                return Ok(());
            }
            // Only the controller's own step can become too small: a last step shortened to
            // reach the stop may be as short as it needs to be.
            if h.is_nan() || (!last && h <= 1e-14 * self.t.abs().max(1e-300)) {
                return Err(RkError::StepTooSmall { t: self.t, h });
            }
            let mut y_new = self.y;
            for i in 1..7 {
                let mut yi = self.y;
                for (a, k) in A[i].iter().zip(&self.k).take(i) {
                    yi.axpy(h * a, k, 1.0);
                }
                self.eval(f, self.t + C[i] * h, &yi, i);
                if i == 6 {
                    y_new = yi;
                }
            }
            let mut e = SVector::<f64, N>::zeros();
            for (d, k) in D.iter().zip(&self.k) {
                e.axpy(h * d, k, 1.0);
            }
            let err = self.norm(&e, &self.y, &y_new);
            if !err.is_finite() {
                // A stage left the finite numbers: a much smaller step.
                self.h = 0.2 * h;
                self.rejected += 1;
                rejected_now = true;
                continue;
            }
            // err^alpha / err_prev^beta as one exp of logarithms (one ln and one exp a step
            // instead of two pow).
            let ln_err = err.ln();
            if err <= 1.0 {
                let fac =
                    ((ALPHA * ln_err - BETA * self.ln_err_prev).exp() / SAFETY).clamp(0.2, 10.0);
                let grown = h / fac;
                self.ln_err_prev = ln_err.max(LN_ERR_FLOOR);
                self.t_prev = self.t;
                self.y_prev = self.y;
                self.t = if last { t_stop } else { self.t + h };
                self.y = y_new;
                // After a rejection the step does not grow; a last step shortened to reach
                // the stop keeps the controller's step for what follows.
                let proposal = if rejected_now { grown.min(h) } else { grown };
                self.h = if last { proposal.max(self.h) } else { proposal };
                return Ok(());
            }
            self.rejected += 1;
            rejected_now = true;
            self.h = h / ((ALPHA * ln_err).exp() / SAFETY).clamp(1.0, 5.0);
        }
    }

    /// The state at `t` within the last accepted step, by the pair's continuous extension
    /// (at its ends, the step's own states).
    pub fn interpolate(&self, t: f64) -> SVector<f64, N> {
        let h = self.t - self.t_prev;
        if h <= 0.0 || t >= self.t {
            return self.y;
        }
        if t <= self.t_prev {
            return self.y_prev;
        }
        let th = (t - self.t_prev) / h;
        let mut y = self.y_prev;
        for (p, k) in P.iter().zip(&self.k) {
            let b = th * (p[0] + th * (p[1] + th * (p[2] + th * p[3])));
            y.axpy(h * b, k, 1.0);
        }
        y
    }

    /// Start of the last accepted step \[s\].
    pub fn t_prev(&self) -> f64 {
        self.t_prev
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// y1' = y2, y2' = -y1 + cos(2 t): y1 = cos t + (sin t)/... the exact solution below.
    fn forced(t: f64, y: &Vector2<f64>, dy: &mut Vector2<f64>) {
        dy[0] = y[1];
        dy[1] = -y[0] + (2.0 * t).cos();
    }

    /// With y(0) = (1, 0): y1 = (4/3) cos t - (1/3) cos 2t, y2 its derivative.
    fn exact(t: f64) -> Vector2<f64> {
        Vector2::new(
            4.0 / 3.0 * t.cos() - (2.0 * t).cos() / 3.0,
            -4.0 / 3.0 * t.sin() + 2.0 / 3.0 * (2.0 * t).sin(),
        )
    }

    /// Fixed steps h to t = 2 (every step accepted: the tolerance is huge); the error at the
    /// end and the largest error of the dense output at the middle of each step.
    fn fixed(h: f64) -> (f64, f64) {
        let mut rk = Tsit5::new(
            &forced,
            0.0,
            Vector2::new(1.0, 0.0),
            1e10,
            Vector2::repeat(1e10),
            &[0, 1],
        );
        let mut dense: f64 = 0.0;
        while rk.t < 2.0 - 1e-12 {
            rk.h = h;
            rk.step(&forced, 2.0).unwrap();
            let tm = 0.5 * (rk.t_prev() + rk.t);
            dense = dense.max((rk.interpolate(tm) - exact(tm)).norm());
        }
        assert_eq!(rk.rejected, 0);
        ((rk.y - exact(2.0)).norm(), dense)
    }

    #[test]
    fn the_global_error_falls_with_the_fifth_power_of_the_step() {
        let hs = [0.1, 0.05, 0.025];
        let e: Vec<(f64, f64)> = hs.iter().map(|&h| fixed(h)).collect();
        for w in e.windows(2) {
            let slope = (w[0].0 / w[1].0).log2();
            assert!((slope - 5.0).abs() < 0.3, "order {slope}: {e:?}");
        }
    }

    #[test]
    fn the_dense_output_is_of_order_four_at_least() {
        // Its local error is O(h^5), the global error O(h^5): the mid-step error falls with
        // at least the fourth power.
        let e: Vec<(f64, f64)> = [0.1, 0.05, 0.025].iter().map(|&h| fixed(h)).collect();
        for w in e.windows(2) {
            let slope = (w[0].1 / w[1].1).log2();
            assert!(slope > 3.7, "dense order {slope}: {e:?}");
        }
    }

    #[test]
    fn a_step_too_large_is_rejected_and_the_tolerance_met() {
        // y' = -50 (y - cos t): a first step of 1 s is far too large; the controller rejects
        // and shrinks it, and the adaptive run meets its tolerance (the exact solution of the
        // linear equation with y(0) = 0).
        let f = |t: f64, y: &SVector<f64, 1>, dy: &mut SVector<f64, 1>| {
            dy[0] = -50.0 * (y[0] - t.cos())
        };
        let exact = |t: f64| {
            let k = 50.0f64;
            k * (k * t.cos() + t.sin() - k * (-k * t).exp()) / (k * k + 1.0)
        };
        let mut rk = Tsit5::new(
            &f,
            0.0,
            SVector::from([0.0]),
            1e-8,
            SVector::from([1e-10]),
            &[0],
        );
        rk.h = 1.0;
        let mut worst: f64 = 0.0;
        while rk.t < 3.0 {
            rk.step(&f, 3.0).unwrap();
            worst = worst.max((rk.y[0] - exact(rk.t)).abs());
        }
        assert!(rk.rejected >= 1, "{} rejected", rk.rejected);
        assert!(worst < 1e-7, "{worst}");
        assert_eq!(rk.t, 3.0);
    }

    #[test]
    fn a_stop_closer_than_the_times_resolution_is_reached() {
        // Segments between an event and a breakpoint can be a few ulps long.
        let f = |_t: f64, y: &SVector<f64, 1>, dy: &mut SVector<f64, 1>| dy[0] = -y[0];
        for gap in [0.0, 3e-17, 1e-15] {
            let t0 = 0.1;
            let mut rk = Tsit5::new(
                &f,
                t0,
                SVector::from([2.0]),
                1e-8,
                SVector::from([1e-12]),
                &[0],
            );
            let stop = t0 + gap;
            rk.step(&f, stop).unwrap();
            assert_eq!(rk.t, stop.max(t0));
            assert!((rk.y[0] - 2.0 * (-(stop - t0)).exp()).abs() < 1e-15);
            assert_eq!(rk.interpolate(stop)[0], rk.y[0]);
            // And the next step goes on from there.
            rk.step(&f, 1.0).unwrap();
            assert!(rk.t > stop);
        }
    }

    #[test]
    fn an_inactive_state_keeps_its_value() {
        let f = |_t: f64, y: &Vector2<f64>, dy: &mut Vector2<f64>| {
            dy[0] = -y[0];
            dy[1] = 1.0;
        };
        let mut rk = Tsit5::new(
            &f,
            0.0,
            Vector2::new(1.0, 7.0),
            1e-10,
            Vector2::repeat(1e-12),
            &[0],
        );
        while rk.t < 1.0 {
            rk.step(&f, 1.0).unwrap();
        }
        assert_eq!(rk.y[1], 7.0);
        assert!((rk.y[0] - (-1.0f64).exp()).abs() < 1e-9);
    }
}
