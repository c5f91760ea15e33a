//! Event location within an accepted step.
//!
//! Per contact i the root function is lambda_i(t) while closed (a lift-off is lambda_i falling
//! through 0) and the gap g_i(t) while open (a re-contact is g_i falling through 0). diffsol's
//! roots fire in both directions, so a root is kept only if its function is negative at the
//! end of the step. When the reported root is not genuine, or another contact's function also
//! crossed in the same step, each crossing is located on the step's interpolant
//! ([`illinois_crossing`], [`EVENT_TIME_TOL_S`]) and the earliest is taken.
//!
//! A root function is armed once it has been positive at a step end (or at the segment
//! start); an armed function negative at the end of the step crossed in it. An unarmed one (0
//! right after a switch) only counts once it is clearly negative; its crossing is then
//! searched after the first positive value inside the step, or taken at the start of the step
//! if there is none.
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
    armed: [bool; MAX_CONTACTS],
    unarmed_tol: [f64; MAX_CONTACTS],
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
            armed: [false; MAX_CONTACTS],
            unarmed_tol: [0.0; MAX_CONTACTS],
        };
        for i in 0..sys.contacts().len() {
            a.armed[i] = root_value(sys, modes, i, t0, x0) > 0.0;
            a.unarmed_tol[i] = match modes[i] {
                Mode::Contact => UNARMED_FORCE_TOL_PER_ATOL * atol_m,
                Mode::Separated => atol_m,
            };
        }
        a
    }

    /// The earliest genuine event (contact, time) in the step (t_prev, t_step], which ended in
    /// `end`; `solver_root` is diffsol's root, if it reported one; `at(t)` is the step's
    /// interpolant.
    pub fn event_in_step<const N: usize>(
        &mut self,
        sys: &dyn Hybrid<N>,
        modes: &Modes,
        solver_root: Option<(f64, usize)>,
        (t_prev, t_step): (f64, f64),
        end: &[f64; N],
        at: impl Fn(f64) -> Option<[f64; N]>,
    ) -> Option<(usize, f64)> {
        let nc = sys.contacts().len();
        let armed_before = self.armed;
        let value_at = |i: usize, t: f64| at(t).map(|x| root_value(sys, modes, i, t, &x));
        let mut crossed: Vec<(usize, f64)> = Vec::new();
        for i in 0..nc {
            let v = root_value(sys, modes, i, t_step, end);
            if self.armed[i] && v < 0.0 {
                crossed.push((i, t_prev));
            } else if !self.armed[i] && v < -self.unarmed_tol[i] {
                let inside = (1..16)
                    .map(|j| t_prev + (t_step - t_prev) * j as f64 / 16.0)
                    .find(|&t| value_at(i, t).is_some_and(|v| v > 0.0));
                crossed.push((i, inside.unwrap_or(t_prev)));
            }
            self.armed[i] |= v > 0.0;
        }
        if let Some((tr, idx)) = solver_root {
            if tr > t_prev && armed_before[idx] && crossed.len() == 1 && crossed[0] == (idx, t_prev)
            {
                return Some((idx, tr));
            }
        }
        let mut best: Option<(usize, f64)> = None;
        for &(i, from) in &crossed {
            let tc = if from == t_prev && !armed_before[i] {
                t_prev
            } else {
                illinois_crossing(
                    |t| value_at(i, t).unwrap_or(-1.0),
                    from,
                    t_step,
                    EVENT_TIME_TOL_S,
                )
            };
            if best.is_none_or(|(_, tb)| tc < tb) {
                best = Some((i, tc));
            }
        }
        best
    }
}
