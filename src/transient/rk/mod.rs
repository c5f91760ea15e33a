//! An explicit Runge-Kutta integrator on the stack, generic over its embedded pair
//! ([`pair::Pair`]): the Tsitouras 5(4) pair ([`tsit5`]) and Verner's 6(5) pair ([`vern6`]),
//! each with its continuous extension, on `SVector<f64, N>`: no heap and no dynamic dispatch
//! in a step.
//!
//! A step from (t, y) with h takes the stages k_i = f(t + c_i h, y + h sum_j a_ij k_j),
//! i = 1..S, y_new = y + h sum b_i k_i (order p: 5 or 6; the last stage is f(t + h, y_new),
//! first same as last), and the error estimate e = h sum d_i k_i (d = b - b_hat, b_hat of
//! order q = p - 1). The error norm ([`ErrorNorm`]) is the RMS over the active states of
//! e_i / (atol_i + rtol max(|y_i|, |y_new,i|)); a step with norm <= 1 is accepted. The step
//! size follows the PI controller ([`controller`]) with the exponent of order q. The first
//! step follows Hairer, Norsett & Wanner (Solving ODEs I, II.4). The dense output on the last
//! step is y(t + theta h) = y + h sum_i b_i(theta) k_i with the pair's polynomials b_i(theta)
//! (order 4 for Tsitouras' pair from its own stages; order 5 for Verner's, over one extra
//! stage computed the first time a step is interpolated, and kept until the next step).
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
pub mod pair;
pub mod tsit5;
pub mod vern6;

use controller::PiController;
use nalgebra::SVector;
use pair::Pair;
use std::cell::Cell;
use std::marker::PhantomData;

/// The Tsitouras 5(4) integrator.
pub type Tsit5<const N: usize> = Erk<tsit5::Tsit5Pair, N, 7, 0>;
/// Verner's 6(5) integrator.
pub type Vern6<const N: usize> = Erk<vern6::Vern6Pair, N, 9, 1>;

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

/// The last accepted step: its ends, the next step's size and the S stages it took.
#[derive(Debug, Clone, Copy)]
pub struct RkState<const N: usize, const S: usize> {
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
    /// Its stages k_1..k_S (k_S = f(t, y), the next step's first).
    k: [SVector<f64, N>; S],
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
    /// Evaluations of f, the dense output's extra stages included.
    pub evaluations: usize,
}

/// The integrator of the pair `P` (S stages a step, E more for its dense output): its
/// state, its tolerances, its controller and its counts.
pub struct Erk<P, const N: usize, const S: usize, const E: usize> {
    state: RkState<N, S>,
    /// The dense output's extra stages of the last step, once computed.
    extra: Cell<Option<[SVector<f64, N>; E]>>,
    norm: ErrorNorm<N>,
    controller: PiController,
    stats: Cell<RkStats>,
    _pair: PhantomData<P>,
}

impl<P: Pair<S, E>, const N: usize, const S: usize, const E: usize> Erk<P, N, S, E> {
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
                k: [SVector::zeros(); S],
            },
            extra: Cell::new(None),
            norm,
            controller: PiController::new(P::ERROR_ORDER),
            stats: Cell::new(RkStats::default()),
            _pair: PhantomData,
        };
        let mut k = SVector::zeros();
        s.eval(f, t0, &y0, &mut k);
        s.state.k[S - 1] = k;
        s.state.h = s.initial_step(f);
        s
    }

    /// The last accepted step.
    pub fn state(&self) -> &RkState<N, S> {
        &self.state
    }

    /// What was counted so far.
    pub fn stats(&self) -> RkStats {
        self.stats.get()
    }

    /// Limits the next step to `h_max` \[s\].
    pub fn cap(&mut self, h_max: f64) {
        self.state.h = self.state.h.min(h_max);
    }

    /// Sets the next step's size to `h` \[s\] (fixed-step studies).
    pub fn set_step(&mut self, h: f64) {
        self.state.h = h;
    }

    /// f at (t, y) into `k`, the inactive states' derivatives zeroed, counted in `stats`
    /// (an associated function, so `k` may be one of the state's own stages).
    fn eval_into(
        (norm, stats): (&ErrorNorm<N>, &Cell<RkStats>),
        f: &impl Fn(f64, &SVector<f64, N>, &mut SVector<f64, N>),
        t: f64,
        y: &SVector<f64, N>,
        k: &mut SVector<f64, N>,
    ) {
        let mut st = stats.get();
        st.evaluations += 1;
        stats.set(st);
        f(t, y, k);
        for (j, kj) in k.iter_mut().enumerate() {
            if !norm.counts(j) {
                *kj = 0.0
            }
        }
    }

    /// [`Self::eval_into`] with this integrator's norm and counts.
    fn eval(
        &self,
        f: &impl Fn(f64, &SVector<f64, N>, &mut SVector<f64, N>),
        t: f64,
        y: &SVector<f64, N>,
        k: &mut SVector<f64, N>,
    ) {
        Self::eval_into((&self.norm, &self.stats), f, t, y, k);
    }

    /// Hairer, Norsett & Wanner's starting step (Solving ODEs I, II.4): h0 from the sizes of
    /// y0 and f0, then h1 from an estimate of the second derivative, h = min(100 h0, h1).
    fn initial_step(&mut self, f: &impl Fn(f64, &SVector<f64, N>, &mut SVector<f64, N>)) -> f64 {
        let (y0, f0) = (self.state.y, self.state.k[S - 1]);
        let d0 = self.norm.of(&y0, &y0, &y0);
        let d1 = self.norm.of(&f0, &y0, &y0);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        let y1 = y0 + f0 * h0;
        let mut f1 = SVector::zeros();
        self.eval(f, self.state.t + h0, &y1, &mut f1);
        let d2 = self.norm.of(&(f1 - f0), &y0, &y0) / h0;
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(1.0 / f64::from(P::ERROR_ORDER + 1))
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
                self.count_rejection();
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
        self.state.k[0] = self.state.k[S - 1];
    }

    fn count_rejection(&self) {
        let mut stats = self.stats.get();
        stats.rejected += 1;
        self.stats.set(stats);
    }

    /// Already at the stop (a segment shorter than the time's resolution): a step of length
    /// 0 to `t_stop`.
    fn stay_at(&mut self, t_stop: f64) {
        let s = &mut self.state;
        (s.t_prev, s.y_prev, s.t) = (s.t, s.y, t_stop.max(s.t));
        s.k[S - 1] = s.k[0];
        self.extra.set(None);
    }

    /// The stages 2..S of a step of `h` from the current state; y_new (the last stage's
    /// argument).
    fn do_stages(
        &mut self,
        f: &impl Fn(f64, &SVector<f64, N>, &mut SVector<f64, N>),
        h: f64,
    ) -> SVector<f64, N> {
        let t = self.state.t;
        let mut y_new = self.state.y;
        for i in 1..S {
            let ha = P::A[i].map(|a| h * a);
            let yi = combine(&self.state.y, [(&ha[..i], &self.state.k[..i]), (&[], &[])]);
            let counted = (&self.norm, &self.stats);
            Self::eval_into(counted, f, t + P::C[i] * h, &yi, &mut self.state.k[i]);
            if i == S - 1 {
                y_new = yi;
            }
        }
        y_new
    }

    /// The error estimate's norm ||h sum d_i k_i|| of a step of `h` to `y_new`.
    fn error_norm(&self, h: f64, y_new: &SVector<f64, N>) -> f64 {
        let hd = P::D.map(|d| h * d);
        let e = combine(&SVector::zeros(), [(&hd, &self.state.k), (&[], &[])]);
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
        self.extra.set(None);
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
        self.count_rejection();
        self.state.h = self.controller.rejected(h, ln_err);
    }

    /// The state at `t` within the last accepted step, by the pair's continuous extension
    /// (at its ends, the step's own states). A pair with extra stages evaluates them with `f`
    /// the first time a step is interpolated.
    pub fn interpolate(
        &self,
        f: &impl Fn(f64, &SVector<f64, N>, &mut SVector<f64, N>),
        t: f64,
    ) -> SVector<f64, N> {
        let s = &self.state;
        let h = s.t - s.t_prev;
        if h <= 0.0 || t >= s.t {
            return s.y;
        }
        if t <= s.t_prev {
            return s.y_prev;
        }
        let (b, be) = P::dense((t - s.t_prev) / h);
        let (hb, hbe) = (b.map(|w| h * w), be.map(|w| h * w));
        if E > 0 {
            combine(&s.y_prev, [(&hb, &s.k), (&hbe, &self.extra_stages(f))])
        } else {
            combine(&s.y_prev, [(&hb, &s.k), (&[], &[])])
        }
    }

    /// The dense output's extra stages of the last step: computed once, then kept until the
    /// next step.
    fn extra_stages(
        &self,
        f: &impl Fn(f64, &SVector<f64, N>, &mut SVector<f64, N>),
    ) -> [SVector<f64, N>; E] {
        if let Some(ke) = self.extra.get() {
            return ke;
        }
        let s = &self.state;
        let h = s.t - s.t_prev;
        let mut ke = [SVector::zeros(); E];
        for e in 0..E {
            let (on_step, on_extra) = &P::AE[e];
            let (ha, hae) = (on_step.map(|a| h * a), on_extra.map(|a| h * a));
            let ye = combine(&s.y_prev, [(&ha, &s.k), (&hae[..e], &ke[..e])]);
            self.eval(f, s.t_prev + P::CE[e] * h, &ye, &mut ke[e]);
        }
        self.extra.set(Some(ke));
        ke
    }
}

/// y + sum_j c_j k_j over both parts (c, k), the zero coefficients skipped, in the order of
/// the terms.
#[inline(always)]
fn combine<const N: usize>(
    y: &SVector<f64, N>,
    parts: [(&[f64], &[SVector<f64, N>]); 2],
) -> SVector<f64, N> {
    let mut out = *y;
    for (c, k) in parts {
        for (cj, kj) in c.iter().zip(k) {
            if *cj != 0.0 {
                out.axpy(*cj, kj, 1.0);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests;
