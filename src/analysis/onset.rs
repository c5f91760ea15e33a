//! The lift-off onset as the root of a continuous function of the amplitude: the smallest
//! contact force of a trial with the contact held, g(A) = min_t lambda(t; A).
//!
//! Until the first lift-off, a trial with the RWM contact held closed (a bilateral contact)
//! follows the unilateral one exactly, so the housing lifts off within the trial's duration
//! exactly when g(A) < 0: the onset is the root of g. Unlike the yes/no answer of a
//! unilateral trial, g carries how far an amplitude is from the onset, and it is nearly
//! linear in A (for the linearized ear g(A) = F_p - |G_F| A, whose root is F_e,ad; g(0) = F_p
//! without a trial). A safeguarded secant (Illinois) iteration from F_e,ad therefore closes a
//! bracket of relative width `tolerance` in about three trials where bisection from
//! \[0.97, 1.03\] F_e,ad takes about eight ([`solve`]).
//!
//! lambda is sampled `SAMPLES_PER_PERIOD` times a period and its minimum refined by the
//! parabola through the smallest sample and its neighbours (for a sinusoidal lambda of
//! amplitude a the vertex is off by about a (2 pi / 64)^4 / 24 = 4e-6 a).

use super::prepare::transient_settings;
use super::trial::TrialStop;
use crate::excitation::Excitation;
use crate::interrupt::Interrupt;
use crate::scenario::types::ExcitationSpec;
use crate::scenario::Case;
use crate::system::{state::N, ContactDef, Driven, Hybrid, Modes, TimeModel, RWM};
use crate::transient::{simulate, Event, Observer, Sample, Settings};
use nalgebra::SMatrix;

/// Samples of lambda per excitation period in a held trial.
pub const SAMPLES_PER_PERIOD: f64 = 64.0;

/// The ear with its RWM contact held closed: the driver sees a contact force that never
/// reaches 0, so it never opens it (the observer takes the true force from the state).
struct Held<'a>(Driven<'a>);

impl Hybrid<N> for Held<'_> {
    fn contacts(&self) -> &[ContactDef] {
        self.0.contacts()
    }
    fn rhs(&self, modes: &Modes, t: f64, x: &[f64], dx: &mut [f64]) {
        self.0.rhs(modes, t, x, dx)
    }
    fn jacobian(&self, modes: &Modes, t: f64, x: &[f64]) -> SMatrix<f64, N, N> {
        self.0.jacobian(modes, t, x)
    }
    fn contact_force_n(&self, i: usize, modes: &Modes, t: f64, x: &[f64]) -> f64 {
        if i == RWM {
            1.0
        } else {
            self.0.contact_force_n(i, modes, t, x)
        }
    }
    fn gap_m(&self, i: usize, x: &[f64]) -> f64 {
        self.0.gap_m(i, x)
    }
    fn close(&self, i: usize, x: &mut [f64; N]) {
        self.0.close(i, x)
    }
    fn atol(&self, atol_m: f64) -> [f64; N] {
        self.0.atol(atol_m)
    }
    fn input_n(&self, t: f64) -> f64 {
        self.0.input_n(t)
    }
    fn breakpoints_s(&self) -> Vec<f64> {
        self.0.breakpoints_s()
    }
    fn input_period_s(&self) -> Option<f64> {
        self.0.input_period_s()
    }
    fn active_states(&self) -> Vec<usize> {
        self.0.active_states()
    }
    fn invalid(&self, t: f64, x: &[f64; N]) -> Option<String> {
        self.0.invalid(t, x)
    }
}

/// A state of a held trial from which the unilateral ear may go on: time \[s\], state and
/// modes of the last grid sample whose true RWM contact force was positive.
#[derive(Debug, Clone, Copy)]
pub(super) struct Resume {
    /// Time \[s\].
    pub t_s: f64,
    /// State (layout in [`crate::system::state`]).
    pub x: [f64; N],
    /// Contact modes.
    pub modes: Modes,
}

/// What a held trial gives: g(A), and where the unilateral ear may continue it.
#[derive(Debug, Clone, Copy)]
pub(super) struct HeldTrial {
    /// g(A): the smallest RWM contact force \[N\].
    pub min_force_n: f64,
    /// The last grid sample with a positive RWM contact force (None: none was).
    pub resume: Option<Resume>,
}

/// The smallest RWM contact force of the samples, refined by a parabola.
struct MinForce<'a> {
    tm: &'a TimeModel,
    interrupt: Interrupt<'a>,
    /// The three samples around the smallest so far: (t, lambda) before, at and after it.
    around: [(f64, f64); 3],
    previous: (f64, f64),
    /// Whether the sample after the smallest is still to come.
    awaiting_next: bool,
    /// The last grid sample with lambda > 0.
    resume: Option<Resume>,
}

impl Observer<N> for MinForce<'_> {
    fn sample(&mut self, s: &Sample<N>) {
        let modes = [s.contacts[0].mode, s.contacts[1].mode];
        let l = self.tm.contact_force_n(RWM, &modes, s.t_s, &s.x, s.input_n);
        if l > 0.0 && s.grid_index.is_some() {
            self.resume = Some(Resume {
                t_s: s.t_s,
                x: s.x,
                modes,
            });
        }
        let here = (s.t_s, l);
        if self.awaiting_next {
            self.around[2] = here;
            self.awaiting_next = false;
        }
        if l < self.around[1].1 {
            self.around = [self.previous, here, here];
            self.awaiting_next = true;
        }
        self.previous = here;
    }
    fn event(&mut self, _e: &Event) {}
    fn keep_going(&mut self) -> bool {
        !self.interrupt.raised()
    }
}

impl MinForce<'_> {
    /// The minimum: the parabola's vertex through the three samples where they bracket it,
    /// else the smallest sample.
    fn value(&self) -> f64 {
        let [(t0, l0), (t1, l1), (t2, l2)] = self.around;
        let smallest = l1;
        if !(t0 < t1 && t1 < t2) {
            return smallest;
        }
        // Through (t0, l0), (t1, l1), (t2, l2): l(t) = l1 + b (t - t1) + c (t - t1)^2.
        let (h0, h2) = (t0 - t1, t2 - t1);
        let (d0, d2) = ((l0 - l1) / h0, (l2 - l1) / h2);
        let c = (d2 - d0) / (h2 - h0);
        let b = d0 - c * h0;
        if c <= 0.0 {
            return smallest;
        }
        (l1 - b * b / (4.0 * c)).min(smallest)
    }
}

/// g(A): the smallest RWM contact force \[N\] of a trial at amplitude `amplitude_n` with the
/// contact held (the scenario's sine, its ramp, then `analysis.liftoff_periods` periods; the
/// tolerances of the lift-off trials), and the trial's last state with the contact pressed
/// (to continue it unilaterally).
pub(super) fn held_trial(
    case: &Case,
    tm: &TimeModel,
    x: &ExcitationSpec,
    amplitude_n: f64,
    interrupt: Interrupt<'_>,
) -> Result<HeldTrial, TrialStop> {
    let a = &case.scenario.analysis;
    let base = transient_settings(&case.scenario.transient, x);
    let settings = Settings {
        rtol: a.liftoff_rtol,
        atol_m: a.liftoff_atol_m,
        sample_dt_s: 1.0 / (SAMPLES_PER_PERIOD * x.frequency_hz),
        ..base
    };
    let exc: Excitation = super::prepare::excitation_of(x, amplitude_n);
    let sys = Held(Driven::new(tm, &exc, &[]));
    let start = (0.0, tm.eq.preload_n);
    let mut obs = MinForce {
        tm,
        interrupt,
        around: [start; 3],
        previous: start,
        awaiting_next: false,
        resume: None,
    };
    let r = simulate(&sys, tm.initial, tm.initial_modes(), &settings, &mut obs);
    TrialStop::of(r, interrupt)?;
    Ok(HeldTrial {
        min_force_n: obs.value(),
        resume: obs.resume,
    })
}

/// A bracket (lo, hi) of the onset \[N\], or the last points when none was found.
pub type Found = Result<(f64, f64), (f64, f64)>;

/// Which end of the bracket an iteration replaced.
#[derive(Clone, Copy, PartialEq)]
enum Side {
    None,
    Low,
    High,
}

/// Solves g(A) = 0 for the onset by a safeguarded secant (Illinois) iteration: g(0) = `g0` > 0
/// is known without a trial, the first trial is at `guess`. Before a lifting amplitude is
/// found, the secant through the last two points extrapolates (at least `tolerance / 2`, at
/// most 1.5 times the last amplitude ahead); once bracketed, the Illinois step (the value of
/// an end kept twice is halved) is kept at least a quarter of the tolerance inside the
/// bracket, so that the bracket closes from both sides. Returns the bracket (lo, hi),
/// g(lo) >= 0 > g(hi), hi - lo <= `tolerance` hi, or the last points when 60 trials do not
/// bracket it.
pub fn solve<E>(
    g0: f64,
    guess: f64,
    tolerance: f64,
    mut g: impl FnMut(f64) -> Result<f64, E>,
) -> Result<Found, E> {
    let (mut lo, mut f_lo) = (0.0, g0);
    let mut hi: Option<(f64, f64)> = None; // (A, effective g)
    let mut previous = (0.0, g0);
    let mut side = Side::None;
    let mut a = guess;
    for _ in 0..60 {
        let ga = g(a)?;
        if ga >= 0.0 {
            previous = (lo, f_lo);
            (lo, f_lo) = (a, ga);
            if side == Side::Low {
                if let Some(h) = hi.as_mut() {
                    h.1 *= 0.5;
                }
            }
            side = Side::Low;
        } else {
            if side == Side::High {
                f_lo *= 0.5;
            }
            hi = Some((a, ga));
            side = Side::High;
        }
        a = match hi {
            Some((h, _)) if h - lo <= tolerance * h => return Ok(Ok((lo, h))),
            Some((h, f_h)) => {
                let delta = 0.25 * tolerance * h;
                let c = (lo * f_h - h * f_lo) / (f_h - f_lo);
                if h - lo <= 2.0 * delta || !c.is_finite() {
                    0.5 * (lo + h)
                } else {
                    c.clamp(lo + delta, h - delta)
                }
            }
            None => {
                let (p, f_p) = previous;
                let c = if f_p > f_lo {
                    lo + f_lo * (lo - p) / (f_p - f_lo)
                } else {
                    1.5 * lo
                };
                c.clamp(lo * (1.0 + 0.5 * tolerance), 1.5 * lo)
            }
        };
    }
    Ok(Err((lo, hi.map_or(a, |h| h.0))))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn count(g: impl Fn(f64) -> f64, guess: f64) -> ((f64, f64), usize) {
        let mut n = 0;
        let r = solve(g(0.0), guess, 1e-3, |a| {
            n += 1;
            Ok::<_, ()>(g(a))
        })
        .unwrap()
        .unwrap();
        (r, n)
    }

    #[test]
    fn a_nearly_linear_margin_is_bracketed_in_a_few_trials() {
        // The linear ear: g = F_p - |G_F| A, root A0; and the nonlinear corrections of a few
        // per cent that the time domain adds (a cubic term, an offset root).
        let a0 = 2.0e-3;
        type Margin = Box<dyn Fn(f64) -> f64>;
        let cases: [(&str, Margin, f64); 4] = [
            ("linear", Box::new(move |a| 1e-3 * (1.0 - a / a0)), a0),
            (
                "root 2 % above F_e,ad",
                Box::new(move |a| 1e-3 * (1.0 - a / (1.02 * a0))),
                a0,
            ),
            (
                "root 3 % below",
                Box::new(move |a| 1e-3 * (1.0 - a / (0.97 * a0))),
                a0,
            ),
            (
                "cubic",
                Box::new(move |a| 1e-3 * (1.0 - a / a0 - 0.05 * (a / a0).powi(3))),
                a0,
            ),
        ];
        for (name, g, guess) in cases {
            let ((lo, hi), n) = count(&g, guess);
            assert!(g(lo) >= 0.0 && g(hi) < 0.0, "{name}");
            assert!(hi - lo <= 1e-3 * hi, "{name}: [{lo}, {hi}]");
            assert!(n <= 4, "{name}: {n} trials");
        }
    }

    #[test]
    fn the_secant_needs_fewer_trials_than_the_bisection_it_replaces() {
        // The same margins as a yes/no answer, through the bisection from [0.97, 1.03] A0.
        let a0 = 2.0e-3;
        for shift in [0.98, 1.0, 1.015] {
            let g = move |a: f64| 1e-3 * (1.0 - a / (shift * a0));
            let (_, secant) = count(g, a0);
            let mut bisection = 0;
            super::super::liftoff::bracket_onset(a0, 1e-3, &mut |a| {
                bisection += 1;
                Ok::<_, ()>(g(a) < 0.0)
            })
            .unwrap()
            .unwrap();
            assert!(secant * 2 <= bisection, "{shift}: {secant} vs {bisection}");
        }
    }

    #[test]
    fn a_margin_that_jumps_is_still_bracketed() {
        // A discontinuous g (a sudden lift-off, e.g. from a subharmonic): the safeguards keep
        // the bracket closing.
        let g = |a: f64| if a < 2.345e-3 { 1e-3 } else { -5e-4 };
        let ((lo, hi), n) = count(g, 2e-3);
        assert!(lo < 2.345e-3 && hi >= 2.345e-3 && hi - lo <= 1e-3 * hi);
        assert!(n < 40, "{n}");
    }

    #[test]
    fn no_root_gives_the_last_points() {
        let r = solve(1.0, 1.0, 1e-3, |_| Ok::<_, ()>(1.0)).unwrap();
        assert!(r.is_err());
    }
}
