//! The time-domain driver: integrates the nonlinear system ([`crate::system`]) with diffsol's
//! BDF, one integration segment per contact mode, and switches modes at located events.
//!
//! - In contact, the root function is lambda(t); a lift-off is lambda falling through 0.
//! - Separated, the root function is the gap g(t) = y_cf - y_h; a re-contact is g falling
//!   through 0 while the bodies approach. The impact law ([`crate::contact::impact_velocities`],
//!   restitution e) sets the velocities after it, and the LCP ([`crate::contact::lcp_force_n`])
//!   decides whether contact holds. An impact slower than `zeno_velocity_m_per_s` is taken as
//!   plastic, so accumulating impacts end in contact.
//!
//! diffsol's roots fire in both directions; each is kept only if the root function has the
//! sign of a genuine crossing at the end of the step. Samples are interpolated at fixed times;
//! the driver knows nothing of files: it hands samples and events to [`Observer`]s.
pub mod excitation;

use crate::contact;
use crate::system::{state::*, Mode, TimeModel};
use diffsol::{NalgebraLU, NalgebraMat, OdeBuilder, OdeSolverMethod, OdeSolverStopReason};
use excitation::RampedSine;

/// One recorded instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time \[s\].
    pub t_s: f64,
    /// Contact mode.
    pub mode: Mode,
    /// State vector (layout in [`crate::system::state`]).
    pub x: [f64; N],
    /// Actuator force F_e \[N\].
    pub fe_n: f64,
    /// Contact force lambda \[N\] (0 when separated).
    pub contact_force_n: f64,
    /// Gap g \[m\] (0 in contact).
    pub gap_m: f64,
}

/// Kinds of contact events.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// lambda fell through 0: the housing leaves the membrane.
    LiftOff,
    /// Contact established (after an impact, or at the start).
    Contact,
    /// The gap closed with the bodies approaching.
    Impact,
}

/// A located event.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Event {
    /// Time \[s\].
    pub t_s: f64,
    /// What happened.
    pub kind: EventKind,
    /// Which contact.
    pub contact: &'static str,
    /// Fluid and housing velocities before \[m/s\].
    pub velocities_before_m_per_s: [f64; 2],
    /// Fluid and housing velocities after \[m/s\].
    pub velocities_after_m_per_s: [f64; 2],
}

/// Receives the trajectory.
pub trait Observer {
    /// A sample at a fixed sampling time or at an event.
    fn sample(&mut self, s: &Sample);
    /// An event.
    fn event(&mut self, e: &Event);
}

/// Keeps everything in memory (for tests and analyses).
#[derive(Debug, Default, Clone)]
pub struct Capture {
    /// Samples in time order.
    pub samples: Vec<Sample>,
    /// Events in time order.
    pub events: Vec<Event>,
}

impl Observer for Capture {
    fn sample(&mut self, s: &Sample) {
        self.samples.push(*s);
    }
    fn event(&mut self, e: &Event) {
        self.events.push(*e);
    }
}

/// Solver settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// End time \[s\].
    pub t_end_s: f64,
    /// Sampling interval \[s\].
    pub sample_dt_s: f64,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance of displacements \[m\]; velocities get it times 2 pi 10 kHz, q times
    /// 1000 N/m.
    pub atol_m: f64,
    /// Restitution coefficient e in \[0, 1\].
    pub restitution: f64,
    /// Impacts slower than this are plastic \[m/s\].
    pub zeno_velocity_m_per_s: f64,
}

/// What went wrong in a run.
#[derive(Debug, thiserror::Error)]
pub enum TransientError {
    /// The integrator failed.
    #[error("integrator failed at t = {t_s} s: {message}")]
    Solver {
        /// Time of failure \[s\].
        t_s: f64,
        /// diffsol's message.
        message: String,
    },
}

/// Statistics of a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Stats {
    /// Accepted integrator steps.
    pub steps: usize,
    /// Integration segments (mode switches + 1).
    pub segments: usize,
}

fn lambda_of(tm: &TimeModel, x: &[f64], fe: f64) -> f64 {
    tm.contact_force_n(&tm.free_forces(x, fe))
}

/// Integrates from the preloaded equilibrium at rest, in contact, under `exc`.
pub fn simulate(
    tm: &TimeModel,
    exc: &RampedSine,
    settings: &Settings,
    observer: &mut dyn Observer,
) -> Result<Stats, TransientError> {
    let mut x = [0.0; N];
    let mut t = 0.0;
    let mut mode = Mode::Contact;
    let mut stats = Stats::default();
    // Sample k sits at k * sample_dt (no accumulated rounding).
    let mut k_sample: u64 = 0;
    let sample_time = |k: u64| k as f64 * settings.sample_dt_s;
    let sample = |t: f64, mode: Mode, x: &[f64; N]| -> Sample {
        let fe = exc.force_n(t);
        let (lam, gap) = match mode {
            Mode::Contact => (lambda_of(tm, x, fe), 0.0),
            Mode::Separated => (0.0, tm.gap_m(x)),
        };
        Sample {
            t_s: t,
            mode,
            x: *x,
            fe_n: fe,
            contact_force_n: lam,
            gap_m: gap,
        }
    };
    observer.event(&Event {
        t_s: 0.0,
        kind: EventKind::Contact,
        contact: "rwm",
        velocities_before_m_per_s: [0.0; 2],
        velocities_after_m_per_s: [0.0; 2],
    });
    let atol: Vec<f64> = (0..N)
        .map(|i| match i {
            Q => settings.atol_m * 1e3,
            V_MI | V_CF | V_H | V_SM => settings.atol_m * 2.0 * std::f64::consts::PI * 1e4,
            _ => settings.atol_m,
        })
        .collect();
    while t < settings.t_end_s {
        stats.segments += 1;
        let x0 = x;
        let mut problem = OdeBuilder::<NalgebraMat<f64>>::new()
            .t0(t)
            .rtol(settings.rtol)
            .atol(atol.clone())
            .rhs_implicit(
                move |x: &[f64], _p: &[f64], t: f64, y: &mut [f64]| {
                    tm.rhs(mode, x, exc.force_n(t), y)
                },
                move |x: &[f64], _p: &[f64], _t: f64, v: &[f64], y: &mut [f64]| {
                    let j = tm.jacobian(mode, x);
                    for i in 0..N {
                        y[i] = (0..N).map(|k| j[(i, k)] * v[k]).sum();
                    }
                },
            )
            .init(
                move |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(&x0),
                N,
            )
            .root(
                move |x: &[f64], _p: &[f64], t: f64, y: &mut [f64]| {
                    y[0] = match mode {
                        Mode::Contact => lambda_of(tm, x, exc.force_n(t)),
                        Mode::Separated => tm.gap_m(x),
                    }
                },
                1,
            )
            .build()
            .map_err(|e| TransientError::Solver {
                t_s: t,
                message: e.to_string(),
            })?;
        problem.ode_options.max_number_timesteps = usize::MAX;
        let err = |t: f64| {
            move |e: diffsol::DiffsolError| TransientError::Solver {
                t_s: t,
                message: e.to_string(),
            }
        };
        let mut solver = problem.bdf::<NalgebraLU<f64>>().map_err(err(t))?;
        solver.set_stop_time(settings.t_end_s).map_err(err(t))?;
        let seg_start = t;
        loop {
            let reason = match solver.step() {
                Ok(r) => r,
                Err(e) => return Err(err(solver.state().t)(e)),
            };
            stats.steps += 1;
            let t_step = solver.state().t;
            // A root, kept only if genuine: the root function at the end of the step has passed
            // below zero (and, for a re-contact, the bodies approach at the root).
            let root: Option<(f64, [f64; N])> = match reason {
                OdeSolverStopReason::RootFound(tr, _) if tr > seg_start => {
                    let end: [f64; N] = solver
                        .state()
                        .y
                        .batch_as_slice(0)
                        .try_into()
                        .expect("N states");
                    let xr: [f64; N] = solver
                        .interpolate(tr)
                        .map_err(err(tr))?
                        .batch_as_slice(0)
                        .try_into()
                        .expect("N states");
                    let genuine = match mode {
                        Mode::Contact => lambda_of(tm, &end, exc.force_n(t_step)) < 0.0,
                        Mode::Separated => tm.gap_m(&end) < 0.0 && xr[V_CF] - xr[V_H] < 0.0,
                    };
                    genuine.then_some((tr, xr))
                }
                _ => None,
            };
            let t_out = root.map_or(t_step, |(tr, _)| tr);
            while sample_time(k_sample) <= t_out.min(settings.t_end_s) {
                let ts = sample_time(k_sample);
                let xs = solver.interpolate(ts).map_err(err(ts))?;
                let xs: [f64; N] = xs.batch_as_slice(0).try_into().expect("N states");
                observer.sample(&sample(ts, mode, &xs));
                k_sample += 1;
            }
            if let Some((tr, xr)) = root {
                x = xr;
                t = tr;
                mode = switch(tm, exc, settings, mode, t, &mut x, observer);
                let s = sample(t, mode, &x);
                observer.sample(&s);
                break;
            }
            if matches!(reason, OdeSolverStopReason::TstopReached) || t_step >= settings.t_end_s {
                t = settings.t_end_s;
                break;
            }
        }
    }
    Ok(stats)
}

/// Applies the event at time t in `mode` to the state and returns the new mode.
fn switch(
    tm: &TimeModel,
    exc: &RampedSine,
    settings: &Settings,
    mode: Mode,
    t: f64,
    x: &mut [f64; N],
    observer: &mut dyn Observer,
) -> Mode {
    let before = [x[V_CF], x[V_H]];
    match mode {
        Mode::Contact => {
            observer.event(&Event {
                t_s: t,
                kind: EventKind::LiftOff,
                contact: "rwm",
                velocities_before_m_per_s: before,
                velocities_after_m_per_s: before,
            });
            Mode::Separated
        }
        Mode::Separated => {
            let (m_cf, m_h) = (tm.fluid_mass_kg(), tm.model.actuator.m_h_kg);
            let approach = (x[V_CF] - x[V_H]).abs();
            let e = if approach < settings.zeno_velocity_m_per_s {
                0.0
            } else {
                settings.restitution
            };
            let (vcf, vh) = contact::impact_velocities(m_cf, x[V_CF], m_h, x[V_H], e);
            x[V_CF] = vcf;
            x[V_H] = vh;
            // Close the gap exactly (rigid contact).
            x[H] = x[CF] + (tm.eq.y_cf_m - tm.eq.y_h_m);
            let after = [x[V_CF], x[V_H]];
            observer.event(&Event {
                t_s: t,
                kind: EventKind::Impact,
                contact: "rwm",
                velocities_before_m_per_s: before,
                velocities_after_m_per_s: after,
            });
            let f = tm.free_forces(x, exc.force_n(t));
            let a_free = f.cf_n / m_cf - f.h_n / m_h;
            let lam = contact::lcp_force_n(a_free, 1.0 / m_cf + 1.0 / m_h);
            if e == 0.0 && lam > 0.0 {
                observer.event(&Event {
                    t_s: t,
                    kind: EventKind::Contact,
                    contact: "rwm",
                    velocities_before_m_per_s: after,
                    velocities_after_m_per_s: after,
                });
                Mode::Contact
            } else {
                Mode::Separated
            }
        }
    }
}
