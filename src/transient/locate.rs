//! Event location within an accepted step.
//!
//! Per contact i the root function is lambda_i(t) while closed (a lift-off is lambda_i falling
//! through 0) and the gap g_i(t) while open (a re-contact is g_i falling through 0). The
//! functions are evaluated once per accepted step, at its end; each crossing is located on the
//! step's interpolant ([`illinois_crossing`], [`EVENT_TIME_TOL_S`]) and the earliest is taken.
//! (diffsol's own root finding is not used: its roots fire in both directions, it evaluates
//! the functions a second time per step, and after a root the driver rejects it keeps the
//! start of that step as the start of the next bracket, which an explicit method's interpolant
//! no longer covers: diffsol 0.19 then panics.)
//!
//! A root function is armed once it has been positive at a step end (or at the segment
//! start); an armed function negative at the end of the step crossed in it.
//!
//! A graze, a function that dips below 0 and comes back within one step, is positive at both
//! ends. Where it can dip that far, the step's interior is searched too: when the smaller end
//! value m is below |v_end - v_start| + c h^2 / 2 (c the magnitude of the second divided
//! difference over the last three step ends, so that c h^2 / 8 bounds the dip below the chord
//! with a factor 4 to spare; on a segment's first step always), the interpolant is sampled at
//! 1/4, 1/2 and 3/4 of the step and at the vertex of the parabola through the smallest sample
//! and its neighbours. A negative value brackets the crossing, which is then located as any
//! other.
//!
//! An unarmed function (0 right after a switch) only counts once it is clearly negative: below
//! -atol_m for a gap, -1000 atol_m for a force (inside a step, by as much below its start
//! too). Negative at the step's end, its crossing is searched after the first positive value
//! inside the step (of 15 equally spaced), or taken at the step's start if there is none.
//! Positive at the end, it is sampled
//! at the same 15 times: a clearly negative value before any positive one is a crossing at the
//! step's start (the next impact of a chain, too short a hop to be sampled); after the first
//! positive value the rest of the step is searched as an armed graze (a slow bounce that opens
//! the gap and closes it again within one step).
//!
//! When the step's start is where the previous segment began too (a segment without
//! progress), a crossing taken at the start is taken at the step's first clearly negative
//! sample instead, or at its end if none is: the function never left 0 upwards, so the
//! switches were a graze (lambda or the gap touching 0), and ending the segment a little later
//! keeps the driver from switching back and forth without advancing. Proptest runs found each
//! of these cases leaving complementarity before (a gap of -0.79, -0.15 and -0.045 nm while
//! open, a layer's lambda of -0.12 uN in contact); they are tests in `tests/it/properties.rs`.
use crate::math::root::illinois_crossing;
use crate::system::{Hybrid, Mode, Modes, MAX_CONTACTS};

/// Time resolution of event location \[s\].
pub const EVENT_TIME_TOL_S: f64 = 1e-12;

/// A root function that has not yet been positive since a switch counts as crossed only below
/// -atol_m (a gap \[m\]) or -1000 atol_m (a force \[N\], the tolerance of q): the switch
/// leaves it at 0 and rounding can take it a hair below.
const UNARMED_FORCE_TOL_PER_ATOL: f64 = 1e3;

/// Root function of contact `i` in `modes`: lambda_i closed, g_i open.
pub fn root_value<const N: usize>(
    sys: &dyn Hybrid<N>,
    modes: &Modes,
    i: usize,
    t: f64,
    x: &[f64],
) -> f64 {
    match modes[i] {
        Mode::Contact => sys.contact_force_n(i, modes, t, x),
        Mode::Separated => sys.gap_m(i, x),
    }
}

/// The arming state of a segment's root functions.
pub struct Arming {
    /// The segment follows one that made no progress: an unarmed crossing without a positive
    /// value inside the first step is then taken at the step's end (see the module's doc).
    pub stalled: bool,
    armed: [bool; MAX_CONTACTS],
    unarmed_tol: [f64; MAX_CONTACTS],
    /// (t, value) at the last two step ends (or the segment start), newest last.
    history: [[Option<(f64, f64)>; 2]; MAX_CONTACTS],
}

impl Arming {
    /// At the start of a segment in `modes` at (t0, x0).
    pub fn new<const N: usize>(
        sys: &dyn Hybrid<N>,
        modes: &Modes,
        t0: f64,
        x0: &[f64],
        atol_m: f64,
    ) -> Self {
        let mut a = Self {
            stalled: false,
            armed: [false; MAX_CONTACTS],
            unarmed_tol: [0.0; MAX_CONTACTS],
            history: [[None; 2]; MAX_CONTACTS],
        };
        for i in 0..sys.contacts().len() {
            let v0 = root_value(sys, modes, i, t0, x0);
            a.armed[i] = v0 > 0.0;
            a.history[i] = [None, Some((t0, v0))];
            a.unarmed_tol[i] = match modes[i] {
                Mode::Contact => UNARMED_FORCE_TOL_PER_ATOL * atol_m,
                Mode::Separated => atol_m,
            };
        }
        a
    }

    /// The earliest genuine event (contact, time) in the step (t_prev, t_step], which ended in
    /// `end`; `at(t)` is the step's interpolant.
    pub fn event_in_step<const N: usize>(
        &mut self,
        sys: &dyn Hybrid<N>,
        modes: &Modes,
        (t_prev, t_step): (f64, f64),
        end: &[f64; N],
        at: impl Fn(f64) -> Option<[f64; N]>,
    ) -> Option<(usize, f64)> {
        let nc = sys.contacts().len();
        let value_at = |i: usize, t: f64| at(t).map(|x| root_value(sys, modes, i, t, &x));
        // (contact, bracket start, bracket end).
        let mut crossed: Vec<(usize, f64, f64)> = Vec::new();
        for i in 0..nc {
            let v = root_value(sys, modes, i, t_step, end);
            if self.armed[i] && v < 0.0 {
                crossed.push((i, t_prev, t_step));
            } else if !self.armed[i] && v < -self.unarmed_tol[i] {
                let span = (t_prev, t_step);
                let inside = first_inside(&value_at, i, span, |v| v > 0.0);
                match (inside, self.stalled) {
                    (Some((t, _)), _) => crossed.push((i, t, t_step)),
                    (None, false) => crossed.push((i, t_prev, t_prev)),
                    (None, true) => {
                        let dip = first_inside(&value_at, i, span, |v| self.clearly_below(i, v));
                        let t = dip.map_or(t_step, |d| d.0);
                        crossed.push((i, t, t));
                    }
                }
            } else if self.armed[i] && self.may_graze(i, t_step, v) {
                if let Some(t_neg) = graze(|t| value_at(i, t), t_prev, t_step) {
                    crossed.push((i, t_prev, t_neg));
                }
            } else if !self.armed[i] && v > 0.0 {
                // Unarmed and positive at the end: a clear dip first is a crossing at the start
                // (at the dip if the segment stalled), a rise first arms it for a graze search
                // over the rest of the step (the module's doc).
                let first = first_inside(&value_at, i, (t_prev, t_step), |v| {
                    v > 0.0 || self.clearly_below(i, v)
                });
                match first {
                    Some((t, vt)) if vt <= 0.0 => {
                        let t = if self.stalled { t } else { t_prev };
                        crossed.push((i, t, t));
                    }
                    Some((r, _)) => {
                        if let Some(t_neg) = graze(|t| value_at(i, t), r, t_step) {
                            crossed.push((i, r, t_neg));
                        }
                    }
                    None => {}
                }
            }
            self.armed[i] |= v > 0.0;
            self.history[i] = [self.history[i][1], Some((t_step, v))];
        }
        let mut best: Option<(usize, f64)> = None;
        for &(i, from, to) in &crossed {
            let tc = if from == to {
                to
            } else {
                illinois_crossing(
                    |t| value_at(i, t).unwrap_or(-1.0),
                    from,
                    to,
                    EVENT_TIME_TOL_S,
                )
            };
            if best.is_none_or(|(_, tb)| tc < tb) {
                best = Some((i, tc));
            }
        }
        best
    }

    /// Whether `v` is clearly below 0 for contact i's unarmed function: below its unarmed
    /// tolerance and by as much below its value at the step's start.
    fn clearly_below(&self, i: usize, v: f64) -> bool {
        let v0 = self.history[i][1].map_or(0.0, |h| h.1);
        let tol = self.unarmed_tol[i];
        v < -tol && v < v0 - tol
    }

    /// Whether contact i's function, `v` at `t_step`, may dip below 0 inside the step that
    /// started at its last history entry (see the module's doc).
    fn may_graze(&self, i: usize, t_step: f64, v: f64) -> bool {
        let [older, Some((t0, v0))] = self.history[i] else {
            return true;
        };
        let h = t_step - t0;
        let m = v.min(v0);
        let Some((tm, vm)) = older else {
            return true;
        };
        // Second divided difference over (tm, t0, t_step), times 2 (f'' = 2 f[a, b, c]).
        let c = 2.0 * ((v - v0) / h - (v0 - vm) / (t0 - tm)).abs() / (t_step - tm);
        m < (v - v0).abs() + c * h * h / 2.0
    }
}

/// The first of the 15 equally spaced times inside `(t_prev, t_step)` where contact i's root
/// function (`value_at`) meets `wanted`, and its value there.
fn first_inside(
    value_at: &impl Fn(usize, f64) -> Option<f64>,
    i: usize,
    (t_prev, t_step): (f64, f64),
    wanted: impl Fn(f64) -> bool,
) -> Option<(f64, f64)> {
    (1..16)
        .map(|j| t_prev + (t_step - t_prev) * j as f64 / 16.0)
        .find_map(|t| value_at(i, t).filter(|&v| wanted(v)).map(|v| (t, v)))
}

/// A time in (a, b) where `f` is negative, if the samples at 1/4, 1/2, 3/4 of the interval or
/// the vertex of the parabola through the smallest of them and its neighbours find one.
fn graze(f: impl Fn(f64) -> Option<f64>, a: f64, b: f64) -> Option<f64> {
    let h = b - a;
    let ts = [a + 0.25 * h, a + 0.5 * h, a + 0.75 * h];
    let mut vs = [0.0; 3];
    for (k, &t) in ts.iter().enumerate() {
        vs[k] = f(t)?;
        if vs[k] < 0.0 {
            return Some(t);
        }
    }
    // Parabola through the three samples (equally spaced by h/4): vertex offset from the
    // middle, -d/4 (v3 - v1) / (2 (v1 - 2 v2 + v3)) in units of h.
    let curv = vs[0] - 2.0 * vs[1] + vs[2];
    if curv <= 0.0 {
        return None;
    }
    let off = -0.25 * h * (vs[2] - vs[0]) / (2.0 * curv);
    let tv = (ts[1] + off).clamp(a + 1e-3 * h, b - 1e-3 * h);
    f(tv).filter(|&v| v < 0.0).map(|_| tv)
}
