//! The time-domain driver: integrates a [`Hybrid`] system with an implicit diffsol method
//! (BDF, ESDIRK 3(4) or TR-BDF2), one integration segment per combination of contact modes, and
//! switches modes at located events.
//!
//! Per contact i the root function is lambda_i(t) while closed (a lift-off is lambda_i falling
//! through 0) and the gap g_i(t) while open (a re-contact is g_i falling through 0).
//! - Rigid re-contact: the impact law ([`crate::contact::impact_velocities`], restitution e)
//!   sets the velocities, then the LCP ([`crate::contact::lcp_force_n`]) decides whether
//!   contact holds. An impact slower than `zeno_velocity_m_per_s`, or sooner than
//!   `zeno_flight_s` after the previous one, is plastic, so accumulating impacts (Zeno) and
//!   chatter end in contact.
//! - Compliant re-contact: the compression takes the penetration; the force starts at 0.
//!
//! Events are located with diffsol's root finding. diffsol's roots fire in both directions, so
//! a root is kept only if its function is negative at the end of the step. When the reported
//! root is not genuine, or another contact's function also crossed in the same step, each
//! crossing is located on the step's interpolant ([`crate::math::root::illinois_crossing`],
//! 1e-12 s) and the earliest is taken. Samples are interpolated at fixed times. The driver
//! knows nothing of files: it hands samples and events to an [`Observer`], which can also
//! stop the run ([`Observer::keep_going`]).
use crate::contact;
use crate::math::root::illinois_crossing;
use crate::system::{ContactDef, Hybrid, Law, Mode, Modes, MAX_CONTACTS};
use diffsol::{
    NalgebraLU, NalgebraMat, NalgebraVec, OdeBuilder, OdeEquations, OdeSolverMethod,
    OdeSolverStopReason,
};

/// Implicit integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Variable-order BDF (diffsol `bdf`); restarts at order 1 after every mode switch.
    Bdf,
    /// ESDIRK 3(4) (diffsol `esdirk34`): one-step, so a mode switch costs no order.
    Esdirk34,
    /// TR-BDF2 (diffsol `tr_bdf2`), second order.
    TrBdf2,
}

impl Method {
    /// The name used in scenarios and metadata.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Bdf => "bdf",
            Self::Esdirk34 => "esdirk34",
            Self::TrBdf2 => "tr_bdf2",
        }
    }
}

/// One contact at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactSample {
    /// Contact name.
    pub name: &'static str,
    /// Mode.
    pub mode: Mode,
    /// Contact force lambda \[N\] (0 when open).
    pub lambda_n: f64,
    /// Gap g \[m\] (0 when closed).
    pub gap_m: f64,
}

/// One recorded instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<const N: usize> {
    /// Time \[s\].
    pub t_s: f64,
    /// State vector (layout in [`crate::system::state`] for the ear).
    pub x: [f64; N],
    /// External input (the actuator force F_e) \[N\].
    pub input_n: f64,
    /// Per contact (the first `n_contacts` entries are valid).
    pub contacts: [ContactSample; MAX_CONTACTS],
    /// Number of contacts.
    pub n_contacts: usize,
    /// Index k of a fixed-time sample (t = k sample_dt); `None` for a sample at an event.
    pub grid_index: Option<u64>,
}

impl<const N: usize> Sample<N> {
    /// The valid contact entries.
    pub fn contacts(&self) -> &[ContactSample] {
        &self.contacts[..self.n_contacts]
    }
}

/// Kinds of contact events.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// lambda fell through 0: the contact opens.
    LiftOff,
    /// The contact is closed (after an impact, a compliant touch, or at the start).
    Contact,
    /// A rigid gap closed with the bodies approaching (velocities jump).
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
    /// Velocities of the contact's bodies a and b before \[m/s\] (0 for ground).
    pub velocities_before_m_per_s: [f64; 2],
    /// Velocities after \[m/s\].
    pub velocities_after_m_per_s: [f64; 2],
}

/// Receives the trajectory.
pub trait Observer<const N: usize> {
    /// A sample at a fixed sampling time or at an event.
    fn sample(&mut self, s: &Sample<N>);
    /// An event.
    fn event(&mut self, e: &Event);
    /// Asked after every step; `false` stops the run with [`TransientError::Interrupted`].
    fn keep_going(&mut self) -> bool {
        true
    }
    /// The state at a breakpoint of the system ([`Hybrid::breakpoints_s`]), where the
    /// integration stops exactly (used for probes); not a recorded sample.
    fn breakpoint(&mut self, _s: &Sample<N>) {}
}

/// Keeps everything in memory (for tests and analyses).
#[derive(Debug, Clone)]
pub struct Capture<const N: usize> {
    /// Samples in time order.
    pub samples: Vec<Sample<N>>,
    /// Events in time order.
    pub events: Vec<Event>,
}

impl<const N: usize> Default for Capture<N> {
    fn default() -> Self {
        Self {
            samples: Vec::new(),
            events: Vec::new(),
        }
    }
}

impl<const N: usize> Observer<N> for Capture<N> {
    fn sample(&mut self, s: &Sample<N>) {
        self.samples.push(*s);
    }
    fn event(&mut self, e: &Event) {
        self.events.push(*e);
    }
}

/// Passes everything to several observers, in order.
pub struct Tee<'a, const N: usize>(pub Vec<&'a mut dyn Observer<N>>);

impl<const N: usize> Observer<N> for Tee<'_, N> {
    fn sample(&mut self, s: &Sample<N>) {
        for o in self.0.iter_mut() {
            o.sample(s);
        }
    }
    fn event(&mut self, e: &Event) {
        for o in self.0.iter_mut() {
            o.event(e);
        }
    }
    fn keep_going(&mut self) -> bool {
        self.0.iter_mut().all(|o| o.keep_going())
    }
    fn breakpoint(&mut self, s: &Sample<N>) {
        for o in self.0.iter_mut() {
            o.breakpoint(s);
        }
    }
}

/// Solver settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Integration method.
    pub method: Method,
    /// End time \[s\].
    pub t_end_s: f64,
    /// Sampling interval \[s\].
    pub sample_dt_s: f64,
    /// (m, t_s): before t_s only every m-th sample of the grid is taken (a dense grid only
    /// where an analysis needs it); (1, 0) samples the whole grid.
    pub sparse: (u64, f64),
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance of displacements \[m\] (the system scales it per state).
    pub atol_m: f64,
    /// Restitution coefficient e in \[0, 1\] of rigid contacts.
    pub restitution: f64,
    /// Impacts slower than this are plastic \[m/s\].
    pub zeno_velocity_m_per_s: f64,
    /// An impact sooner than this after the previous one on the same contact is plastic
    /// \[s\]: chatter under a force that keeps pushing the bodies together does not decay in
    /// speed, only in flight time.
    pub zeno_flight_s: f64,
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
    /// An observer asked to stop (e.g. Ctrl-C).
    #[error("interrupted at t = {t_s} s")]
    Interrupted {
        /// Time reached \[s\].
        t_s: f64,
    },
}

impl TransientError {
    /// The simulated time at which the run stopped \[s\].
    pub fn t_s(&self) -> f64 {
        match self {
            Self::Solver { t_s, .. } | Self::Interrupted { t_s } => *t_s,
        }
    }
}

/// Statistics of a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Stats {
    /// Accepted integrator steps.
    pub steps: usize,
    /// Integration segments (mode switches and input breakpoints + 1).
    pub segments: usize,
}

/// Time resolution of event location \[s\].
pub const EVENT_TIME_TOL_S: f64 = 1e-12;

/// A root function that has not yet been positive since a switch counts as crossed only below
/// -atol_m (a gap \[m\]) or -1000 atol_m (a force \[N\], the tolerance of q): the switch
/// leaves it at 0 and rounding can take it a hair below.
const UNARMED_FORCE_TOL_PER_ATOL: f64 = 1e3;

/// Root function of contact `i` in `modes`: lambda_i closed, g_i open.
fn root_value<const N: usize>(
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

fn sample_of<const N: usize>(
    sys: &dyn Hybrid<N>,
    modes: &Modes,
    t: f64,
    x: &[f64; N],
    grid_index: Option<u64>,
) -> Sample<N> {
    let defs = sys.contacts();
    let mut contacts = [ContactSample {
        name: "",
        mode: Mode::Separated,
        lambda_n: 0.0,
        gap_m: 0.0,
    }; MAX_CONTACTS];
    for (i, (c, d)) in contacts.iter_mut().zip(defs).enumerate() {
        c.name = d.name;
        c.mode = modes[i];
        match modes[i] {
            Mode::Contact => c.lambda_n = sys.contact_force_n(i, modes, t, x),
            Mode::Separated => c.gap_m = sys.gap_m(i, x),
        }
    }
    Sample {
        t_s: t,
        x: *x,
        input_n: sys.input_n(t),
        contacts,
        n_contacts: defs.len(),
        grid_index,
    }
}

fn velocities(def: &ContactDef, x: &[f64]) -> [f64; 2] {
    [x[def.a.velocity], def.b.map_or(0.0, |b| x[b.velocity])]
}

/// Integrates `sys` from `x0` in `modes0` at t = 0 to `settings.t_end_s`.
pub fn simulate<const N: usize>(
    sys: &dyn Hybrid<N>,
    x0: [f64; N],
    modes0: Modes,
    settings: &Settings,
    observer: &mut dyn Observer<N>,
) -> Result<Stats, TransientError> {
    let mut run = Run {
        sys,
        settings,
        observer,
        x: x0,
        t: 0.0,
        modes: modes0,
        k_sample: 0,
        stats: Stats::default(),
        last_impact_s: [f64::NEG_INFINITY; MAX_CONTACTS],
        active: Active {
            idx: (0..N).collect(),
            template: x0,
        },
    };
    for (i, def) in sys.contacts().iter().enumerate() {
        if modes0[i] == Mode::Contact {
            run.observer.event(&Event {
                t_s: 0.0,
                kind: EventKind::Contact,
                contact: def.name,
                velocities_before_m_per_s: velocities(def, &x0),
                velocities_after_m_per_s: velocities(def, &x0),
            });
        }
    }
    let mut breaks: Vec<f64> = sys
        .breakpoints_s()
        .into_iter()
        .filter(|&b| b > 0.0 && b < settings.t_end_s)
        .collect();
    breaks.sort_by(f64::total_cmp);
    let idx = sys.active_states();
    let n = idx.len();
    let atol_full = sys.atol(settings.atol_m);
    let atol: Vec<f64> = idx.iter().map(|&i| atol_full[i]).collect();
    let nc = sys.contacts().len();
    while run.t < settings.t_end_s {
        run.stats.segments += 1;
        run.active = Active {
            idx: idx.clone(),
            template: run.x,
        };
        let (t0, modes) = (run.t, run.modes);
        let x0 = run.active.compact(&run.x);
        let (act_f, act_j, act_r) = (run.active.clone(), run.active.clone(), run.active.clone());
        let stop = breaks
            .iter()
            .copied()
            .find(|&b| b > t0)
            .unwrap_or(settings.t_end_s);
        let mut problem = OdeBuilder::<NalgebraMat<f64>>::new()
            .t0(t0)
            .rtol(settings.rtol)
            .atol(atol.clone())
            .rhs_implicit(
                move |x: &[f64], _p: &[f64], t: f64, y: &mut [f64]| {
                    let full = act_f.expand(x);
                    let mut d = [0.0; N];
                    sys.rhs(&modes, t, &full, &mut d);
                    for (yi, &i) in y.iter_mut().zip(&act_f.idx) {
                        *yi = d[i];
                    }
                },
                move |x: &[f64], _p: &[f64], t: f64, v: &[f64], y: &mut [f64]| {
                    let j = sys.jacobian(&modes, t, &act_j.expand(x));
                    let a = &act_j.idx;
                    for (yi, &r) in y.iter_mut().zip(a) {
                        *yi = a.iter().zip(v).map(|(&c, vk)| j[(r, c)] * vk).sum();
                    }
                },
            )
            .init(
                move |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(&x0),
                n,
            )
            .root(
                move |x: &[f64], _p: &[f64], t: f64, y: &mut [f64]| {
                    let full = act_r.expand(x);
                    for (i, yi) in y.iter_mut().enumerate() {
                        *yi = root_value(sys, &modes, i, t, &full);
                    }
                },
                nc,
            )
            .build()
            .map_err(|e| solver_error(t0, e))?;
        problem.ode_options.max_number_timesteps = usize::MAX;
        let end = match settings.method {
            Method::Bdf => run.segment(problem.bdf::<NalgebraLU<f64>>(), stop)?,
            Method::Esdirk34 => run.segment(problem.esdirk34::<NalgebraLU<f64>>(), stop)?,
            Method::TrBdf2 => run.segment(problem.tr_bdf2::<NalgebraLU<f64>>(), stop)?,
        };
        match end {
            SegmentEnd::Root { i, t, x } => {
                run.x = x;
                run.t = t;
                run.switch(i);
                let s = sample_of(sys, &run.modes, run.t, &run.x, None);
                run.observer.sample(&s);
            }
            SegmentEnd::Stop { t, x } => {
                run.t = t;
                run.x = x;
                if t < settings.t_end_s {
                    let s = sample_of(sys, &run.modes, t, &x, None);
                    run.observer.breakpoint(&s);
                }
            }
        }
    }
    Ok(run.stats)
}

fn solver_error(t_s: f64, e: diffsol::DiffsolError) -> TransientError {
    TransientError::Solver {
        t_s,
        message: e.to_string(),
    }
}

enum SegmentEnd<const N: usize> {
    /// Contact `i` switches at t, state x.
    Root { i: usize, t: f64, x: [f64; N] },
    /// The stop time was reached.
    Stop { t: f64, x: [f64; N] },
}

struct Run<'s, 'o, const N: usize> {
    sys: &'s dyn Hybrid<N>,
    settings: &'s Settings,
    observer: &'o mut dyn Observer<N>,
    x: [f64; N],
    t: f64,
    modes: Modes,
    /// Sample k sits at k * sample_dt (no accumulated rounding).
    k_sample: u64,
    stats: Stats,
    /// Time of the last impact per contact \[s\].
    last_impact_s: [f64; MAX_CONTACTS],
    /// The integrated states of the current segment.
    active: Active<N>,
}

/// The integrated (active) states within the full state vector: the inactive ones keep the
/// values of `template`.
#[derive(Debug, Clone)]
struct Active<const N: usize> {
    idx: Vec<usize>,
    template: [f64; N],
}

impl<const N: usize> Active<N> {
    fn expand(&self, compact: &[f64]) -> [f64; N] {
        let mut x = self.template;
        for (&i, &v) in self.idx.iter().zip(compact) {
            x[i] = v;
        }
        x
    }
    fn compact(&self, full: &[f64]) -> Vec<f64> {
        self.idx.iter().map(|&i| full[i]).collect()
    }
    fn of(&self, v: &NalgebraVec<f64>) -> [f64; N] {
        self.expand(v.batch_as_slice(0))
    }
}

impl<const N: usize> Run<'_, '_, N> {
    fn sample_time(&self, k: u64) -> f64 {
        k as f64 * self.settings.sample_dt_s
    }

    /// Steps one segment until a genuine event or `stop`.
    fn segment<'a, Eqn, S>(
        &mut self,
        solver: Result<S, diffsol::DiffsolError>,
        stop: f64,
    ) -> Result<SegmentEnd<N>, TransientError>
    where
        Eqn: OdeEquations<T = f64, V = NalgebraVec<f64>> + 'a,
        S: OdeSolverMethod<'a, Eqn>,
    {
        let (sys, modes, seg_start) = (self.sys, self.modes, self.t);
        let nc = sys.contacts().len();
        let mut solver = solver.map_err(|e| solver_error(seg_start, e))?;
        solver
            .set_stop_time(stop)
            .map_err(|e| solver_error(seg_start, e))?;
        let mut t_prev = seg_start;
        let mut armed = [false; MAX_CONTACTS];
        let mut unarmed_tol = [0.0; MAX_CONTACTS];
        for i in 0..nc {
            armed[i] = root_value(sys, &modes, i, seg_start, &self.x) > 0.0;
            unarmed_tol[i] = match modes[i] {
                Mode::Contact => UNARMED_FORCE_TOL_PER_ATOL * self.settings.atol_m,
                Mode::Separated => self.settings.atol_m,
            };
        }
        loop {
            let reason = solver
                .step()
                .map_err(|e| solver_error(solver.state().t, e))?;
            self.stats.steps += 1;
            let t_step = solver.state().t;
            let end: [f64; N] = self.active.of(solver.state().y);
            let armed_before = armed;
            // A root function is armed once it has been positive at a step end (or at the
            // segment start); an armed function negative at the end of the step crossed in
            // it. An unarmed one (0 right after a switch) only counts once it is clearly
            // negative; its crossing is then searched after the first positive value inside
            // the step, or taken at the start of the step if there is none.
            let mut crossed: Vec<(usize, f64)> = Vec::new();
            for i in 0..nc {
                let v = root_value(sys, &modes, i, t_step, &end);
                if armed[i] && v < 0.0 {
                    crossed.push((i, t_prev));
                } else if !armed[i] && v < -unarmed_tol[i] {
                    let inside = (1..16)
                        .map(|j| t_prev + (t_step - t_prev) * j as f64 / 16.0)
                        .find(|&t| {
                            solver.interpolate(t).is_ok_and(|x| {
                                root_value(sys, &modes, i, t, &self.active.of(&x)) > 0.0
                            })
                        });
                    crossed.push((i, inside.unwrap_or(t_prev)));
                }
                armed[i] |= v > 0.0;
            }
            let root: Option<(usize, f64)> = match reason {
                OdeSolverStopReason::RootFound(tr, idx)
                    if tr > t_prev
                        && armed_before[idx]
                        && crossed.len() == 1
                        && crossed[0] == (idx, t_prev) =>
                {
                    Some((idx, tr))
                }
                _ => {
                    let mut best: Option<(usize, f64)> = None;
                    for &(i, from) in &crossed {
                        let tc = if from == t_prev && !armed_before[i] {
                            t_prev
                        } else {
                            illinois_crossing(
                                |t| match solver.interpolate(t) {
                                    Ok(x) => root_value(sys, &modes, i, t, &self.active.of(&x)),
                                    Err(_) => -1.0,
                                },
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
            };
            let t_out = root.map_or(t_step, |(_, tr)| tr);
            while self.sample_time(self.k_sample) <= t_out.min(self.settings.t_end_s) {
                let ts = self.sample_time(self.k_sample);
                let (every, until) = self.settings.sparse;
                if every > 1 && self.k_sample % every != 0 && ts < until {
                    self.k_sample += 1;
                    continue;
                }
                let xs = solver.interpolate(ts).map_err(|e| solver_error(ts, e))?;
                let s = sample_of(sys, &modes, ts, &self.active.of(&xs), Some(self.k_sample));
                self.observer.sample(&s);
                self.k_sample += 1;
            }
            if !self.observer.keep_going() {
                return Err(TransientError::Interrupted { t_s: t_out });
            }
            if let Some((i, tr)) = root {
                let xr = solver.interpolate(tr).map_err(|e| solver_error(tr, e))?;
                return Ok(SegmentEnd::Root {
                    i,
                    t: tr,
                    x: self.active.of(&xr),
                });
            }
            if matches!(reason, OdeSolverStopReason::TstopReached) || t_step >= stop {
                return Ok(SegmentEnd::Stop {
                    t: stop,
                    x: self.active.of(&solver
                        .interpolate(stop)
                        .map_err(|e| solver_error(stop, e))?),
                });
            }
            t_prev = t_step;
        }
    }

    /// Applies the event of contact `i` at the current time and state.
    fn switch(&mut self, i: usize) {
        let def = self.sys.contacts()[i];
        let (t, s) = (self.t, self.settings);
        let before = velocities(&def, &self.x);
        let emit = |o: &mut dyn Observer<N>, kind, before, after| {
            o.event(&Event {
                t_s: t,
                kind,
                contact: def.name,
                velocities_before_m_per_s: before,
                velocities_after_m_per_s: after,
            })
        };
        match (self.modes[i], def.law) {
            (Mode::Contact, _) => {
                emit(self.observer, EventKind::LiftOff, before, before);
                self.modes[i] = Mode::Separated;
            }
            (Mode::Separated, Law::Compliant) => {
                self.sys.close(i, &mut self.x);
                emit(self.observer, EventKind::Contact, before, before);
                self.modes[i] = Mode::Contact;
            }
            (Mode::Separated, Law::Rigid) => {
                // Approach speed; bodies already separating take no impulse.
                let approach = -def.relative_velocity(&self.x);
                let chatter = t - self.last_impact_s[i] < s.zeno_flight_s;
                self.last_impact_s[i] = t;
                let e = if approach < s.zeno_velocity_m_per_s || chatter {
                    0.0
                } else {
                    s.restitution
                };
                let va = self.x[def.a.velocity];
                match def.b {
                    _ if approach <= 0.0 => {}
                    Some(b) => {
                        let (va2, vb2) = contact::impact_velocities(
                            def.a.mass_kg,
                            va,
                            b.mass_kg,
                            self.x[b.velocity],
                            e,
                        );
                        self.x[def.a.velocity] = va2;
                        self.x[b.velocity] = vb2;
                    }
                    None => self.x[def.a.velocity] = -e * va,
                }
                self.sys.close(i, &mut self.x);
                let after = velocities(&def, &self.x);
                emit(self.observer, EventKind::Impact, before, after);
                // The LCP with the contact open: contact holds if the free relative
                // acceleration would open a negative gap.
                let mut dx = [0.0; N];
                self.sys.rhs(&self.modes, t, &self.x, &mut dx);
                let a_free = dx[def.a.velocity] - def.b.map_or(0.0, |b| dx[b.velocity]);
                let lam = contact::lcp_force_n(a_free, def.delassus_per_kg());
                if e == 0.0 && lam > 0.0 {
                    emit(self.observer, EventKind::Contact, after, after);
                    self.modes[i] = Mode::Contact;
                }
            }
        }
    }
}
