//! An explicit Runge-Kutta integrator on the stack: the Tsitouras 5(4) pair ([`tableau`]) with
//! its continuous extension, on `SVector<f64, N>`: no heap and no dynamic dispatch in a step.
//!
//! A step from (t, y) with h takes the stages k_i = f(t + c_i h, y + h sum_j a_ij k_j),
//! i = 1..7, y_new = y + h sum b_i k_i (order 5; the seventh stage is f(t + h, y_new), first
//! same as last), and the error estimate e = h sum d_i k_i (d = b - b_hat, b_hat of order 4).
//! The error norm ([`ErrorNorm`]) is the RMS over the active states of
//! e_i / (atol_i + rtol max(|y_i|, |y_new,i|)); a step with norm <= 1 is accepted. The step
//! size follows the PI controller ([`controller`]). The first step follows Hairer, Norsett &
//! Wanner (Solving ODEs I, II.4). The dense output on the last step is
//! y(t + theta h) = y + h sum_i b_i(theta) k_i with the quartic polynomials b_i(theta) of the
//! pair (order 4).
//!
//! The types say what they hold: [`RkState`] the last accepted step and its stages,
//! [`ErrorNorm`] the tolerances, [`controller::PiController`] the controller's memory,
//! [`RkStats`] the counts. A step goes through the phases diffsol's `ExplicitRk::step` names:
//! `start_step` (first same as last), `do_stages`, `error_norm`, then `step_accepted` or
//! `error_test_fail`.
//!
//! Written here rather than taken from a crate: `ode_solvers`' `Dopri5` and
//! `differential_equations` integrate a whole interval (dense output at fixed increments or
//! through callbacks), while the driver takes one step at a time and queries the interpolant at
//! any time inside it (graze sampling, event location, stops at breakpoints).

pub mod controller;
mod tableau;

use controller::PiController;
use nalgebra::SVector;
use tableau::{A, C, D, P};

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

/// The last accepted step: its ends, the next step's size and the stages it took.
#[derive(Debug, Clone, Copy)]
pub struct RkState<const N: usize> {
    /// Time of the current state \[s\].
    pub t: f64,
    /// The current state.
    pub y: SVector<f64, N>,
    /// The next step's size \[s\].
    pub h: f64,
    /// Start of the last accepted step \[s\].
    pub t_prev: f64,
    /// The state at its start.
    pub y_prev: SVector<f64, N>,
    /// Its stages k_1..k_7 (k_7 = f(t, y), the next step's first).
    k: [SVector<f64, N>; 7],
}

/// The tolerances and the states they count: the weighted RMS norm
/// ||v|| = sqrt(sum_i w_i (v_i / (atol_i + rtol max(|y_i|, |y_new,i|)))^2), w_i = 1/N_active
/// for the active states, 0 for the others.
#[derive(Debug, Clone, Copy)]
pub struct ErrorNorm<const N: usize> {
    /// 1/N_active for the active states, 0 for the others.
    weight: SVector<f64, N>,
    /// Absolute tolerances, in each state's unit.
    atol: SVector<f64, N>,
    /// Relative tolerance \[-\].
    rtol: f64,
}

impl<const N: usize> ErrorNorm<N> {
    /// The norm of the states `active` with the tolerances `rtol` and `atol`.
    pub fn new(rtol: f64, atol: SVector<f64, N>, active: &[usize]) -> Self {
        let mut weight = SVector::<f64, N>::zeros();
        for &i in active {
            weight[i] = 1.0 / active.len().max(1) as f64;
        }
        Self { weight, atol, rtol }
    }

    /// Whether state `i` is integrated (the others keep their values).
    fn counts(&self, i: usize) -> bool {
        self.weight[i] > 0.0
    }

    /// ||v|| with the scale of `y` and `y_new`.
    fn of(&self, v: &SVector<f64, N>, y: &SVector<f64, N>, y_new: &SVector<f64, N>) -> f64 {
        let mut sum = 0.0;
        for i in 0..N {
            if self.counts(i) {
                let sc = self.atol[i] + self.rtol * y[i].abs().max(y_new[i].abs());
                sum += self.weight[i] * (v[i] / sc).powi(2);
            }
        }
        sum.sqrt()
    }
}

/// What the integrator counted (the driver counts the accepted steps itself).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RkStats {
    /// Rejected step trials.
    pub rejected: usize,
}

/// The Tsitouras 5(4) integrator: its state, its tolerances, its controller and its counts.
pub struct Tsit5<const N: usize> {
    state: RkState<N>,
    norm: ErrorNorm<N>,
    controller: PiController,
    stats: RkStats,
}

impl<const N: usize> Tsit5<N> {
    /// Starts at (t0, y0) with the tolerances of `norm` (the states it does not count keep
    /// their values: their derivatives are taken as 0).
    pub fn new(
        f: &impl Fn(f64, &SVector<f64, N>, &mut SVector<f64, N>),
        t0: f64,
        y0: SVector<f64, N>,
        norm: ErrorNorm<N>,
    ) -> Self {
        let mut s = Self {
            state: RkState {
                t: t0,
                y: y0,
                h: 0.0,
                t_prev: t0,
                y_prev: y0,
                k: [SVector::zeros(); 7],
            },
            norm,
            controller: PiController::default(),
            stats: RkStats::default(),
        };
        s.eval(f, t0, &y0, 6);
        s.state.h = s.initial_step(f);
        s
    }

    /// The last accepted step.
    pub fn state(&self) -> &RkState<N> {
        &self.state
    }

    /// What was counted so far.
    pub fn stats(&self) -> RkStats {
        self.stats
    }

    /// Limits the next step to `h_max` \[s\].
    pub fn cap(&mut self, h_max: f64) {
        self.state.h = self.state.h.min(h_max);
    }

    /// Sets the next step's size to `h` \[s\] (fixed-step studies).
    pub fn set_step(&mut self, h: f64) {
        self.state.h = h;
    }

    /// f at (t, y) into stage `i`, the inactive states' derivatives zeroed.
    fn eval(
        &mut self,
        f: &impl Fn(f64, &SVector<f64, N>, &mut SVector<f64, N>),
        t: f64,
        y: &SVector<f64, N>,
        i: usize,
    ) {
        let k = &mut self.state.k[i];
        f(t, y, k);
        for (j, kj) in k.iter_mut().enumerate() {
            if !self.norm.counts(j) {
                *kj = 0.0
            }
        }
    }

    /// Hairer, Norsett & Wanner's starting step (Solving ODEs I, II.4): h0 from the sizes of
    /// y0 and f0, then h1 from an estimate of the second derivative, h = min(100 h0, h1).
    fn initial_step(&mut self, f: &impl Fn(f64, &SVector<f64, N>, &mut SVector<f64, N>)) -> f64 {
        let (y0, f0) = (self.state.y, self.state.k[6]);
        let d0 = self.norm.of(&y0, &y0, &y0);
        let d1 = self.norm.of(&f0, &y0, &y0);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        let y1 = y0 + f0 * h0;
        let mut f1 = SVector::zeros();
        f(self.state.t + h0, &y1, &mut f1);
        let d2 = self.norm.of(&(f1 - f0), &y0, &y0) / h0;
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
        self.start_step();
        let mut rejected_now = false;
        loop {
            let s = &self.state;
            let last = s.t + s.h >= t_stop;
            let h = if last { t_stop - s.t } else { s.h };
            if last && h <= 0.0 {
                self.stay_at(t_stop);
                return Ok(());
            }
            // Only the controller's own step can become too small: a last step shortened to
            // reach the stop may be as short as it needs to be.
            if h.is_nan() || (!last && h <= 1e-14 * s.t.abs().max(1e-300)) {
                return Err(RkError::StepTooSmall { t: s.t, h });
            }
            let y_new = self.do_stages(f, h);
            let err = self.error_norm(h, &y_new);
            if !err.is_finite() {
                // A stage left the finite numbers: a much smaller step.
                self.state.h = 0.2 * h;
                self.stats.rejected += 1;
                rejected_now = true;
                continue;
            }
            let ln_err = err.ln();
            if err <= 1.0 {
                let t_new = if last { t_stop } else { self.state.t + h };
                self.step_accepted(h, ln_err, (t_new, y_new), last, rejected_now);
                return Ok(());
            }
            self.error_test_fail(h, ln_err);
            rejected_now = true;
        }
    }

    /// First same as last: the last stage of the previous step is f(t, y).
    fn start_step(&mut self) {
        self.state.k[0] = self.state.k[6];
    }

    /// Already at the stop (a segment shorter than the time's resolution): a step of length
    /// 0 to `t_stop`.
    fn stay_at(&mut self, t_stop: f64) {
        let s = &mut self.state;
        (s.t_prev, s.y_prev, s.t) = (s.t, s.y, t_stop.max(s.t));
        s.k[6] = s.k[0];
    }

    /// The stages 2..7 of a step of `h` from the current state; y_new (the seventh stage's
    /// argument).
    fn do_stages(
        &mut self,
        f: &impl Fn(f64, &SVector<f64, N>, &mut SVector<f64, N>),
        h: f64,
    ) -> SVector<f64, N> {
        let (t, y) = (self.state.t, self.state.y);
        let mut y_new = y;
        for i in 1..7 {
            let mut yi = y;
            for (a, k) in A[i].iter().zip(&self.state.k).take(i) {
                yi.axpy(h * a, k, 1.0);
            }
            self.eval(f, t + C[i] * h, &yi, i);
            if i == 6 {
                y_new = yi;
            }
        }
        y_new
    }

    /// The error estimate's norm ||h sum d_i k_i|| of a step of `h` to `y_new`.
    fn error_norm(&self, h: f64, y_new: &SVector<f64, N>) -> f64 {
        let mut e = SVector::<f64, N>::zeros();
        for (d, k) in D.iter().zip(&self.state.k) {
            e.axpy(h * d, k, 1.0);
        }
        self.norm.of(&e, &self.state.y, y_new)
    }

    /// Takes the step of `h` with error norm e^`ln_err` to `(t_new, y_new)`, and the next
    /// step's size: after a rejection it does not grow; a last step shortened to reach the stop
    /// keeps the controller's step for what follows.
    fn step_accepted(
        &mut self,
        h: f64,
        ln_err: f64,
        (t_new, y_new): (f64, SVector<f64, N>),
        last: bool,
        rejected_now: bool,
    ) {
        let grown = self.controller.accepted(h, ln_err);
        let s = &mut self.state;
        s.t_prev = s.t;
        s.y_prev = s.y;
        s.t = t_new;
        s.y = y_new;
        let proposal = if rejected_now { grown.min(h) } else { grown };
        s.h = if last { proposal.max(s.h) } else { proposal };
    }

    /// A rejected trial of `h` with error norm e^`ln_err` > 1: the smaller step to retry.
    fn error_test_fail(&mut self, h: f64, ln_err: f64) {
        self.stats.rejected += 1;
        self.state.h = self.controller.rejected(h, ln_err);
    }

    /// The state at `t` within the last accepted step, by the pair's continuous extension
    /// (at its ends, the step's own states).
    pub fn interpolate(&self, t: f64) -> SVector<f64, N> {
        let s = &self.state;
        let h = s.t - s.t_prev;
        if h <= 0.0 || t >= s.t {
            return s.y;
        }
        if t <= s.t_prev {
            return s.y_prev;
        }
        let th = (t - s.t_prev) / h;
        let mut y = s.y_prev;
        for (p, k) in P.iter().zip(&s.k) {
            let b = th * (p[0] + th * (p[1] + th * (p[2] + th * p[3])));
            y.axpy(h * b, k, 1.0);
        }
        y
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
            ErrorNorm::new(1e10, Vector2::repeat(1e10), &[0, 1]),
        );
        let mut dense: f64 = 0.0;
        while rk.state().t < 2.0 - 1e-12 {
            rk.set_step(h);
            rk.step(&forced, 2.0).unwrap();
            let tm = 0.5 * (rk.state().t_prev + rk.state().t);
            dense = dense.max((rk.interpolate(tm) - exact(tm)).norm());
        }
        assert_eq!(rk.stats().rejected, 0);
        ((rk.state().y - exact(2.0)).norm(), dense)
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
            ErrorNorm::new(1e-8, SVector::from([1e-10]), &[0]),
        );
        rk.set_step(1.0);
        let mut worst: f64 = 0.0;
        while rk.state().t < 3.0 {
            rk.step(&f, 3.0).unwrap();
            worst = worst.max((rk.state().y[0] - exact(rk.state().t)).abs());
        }
        assert!(rk.stats().rejected >= 1, "{} rejected", rk.stats().rejected);
        assert!(worst < 1e-7, "{worst}");
        assert_eq!(rk.state().t, 3.0);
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
                ErrorNorm::new(1e-8, SVector::from([1e-12]), &[0]),
            );
            let stop = t0 + gap;
            rk.step(&f, stop).unwrap();
            assert_eq!(rk.state().t, stop.max(t0));
            assert!((rk.state().y[0] - 2.0 * (-(stop - t0)).exp()).abs() < 1e-15);
            assert_eq!(rk.interpolate(stop)[0], rk.state().y[0]);
            // And the next step goes on from there.
            rk.step(&f, 1.0).unwrap();
            assert!(rk.state().t > stop);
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
            ErrorNorm::new(1e-10, Vector2::repeat(1e-12), &[0]),
        );
        while rk.state().t < 1.0 {
            rk.step(&f, 1.0).unwrap();
        }
        assert_eq!(rk.state().y[1], 7.0);
        assert!((rk.state().y[0] - (-1.0f64).exp()).abs() < 1e-9);
    }
}
