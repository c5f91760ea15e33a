//! The segment loop: one integrator per combination of contact modes, stepped until an
//! event ([`super::locate`]) or a breakpoint (an input's corner, a probe), samples
//! interpolated at fixed times on the way, then the switch ([`super::switch`]) and the next
//! segment. Only the states the system uses ([`Hybrid::active_states`]) are integrated. The
//! explicit segments run on the stack ([`super::rk`], Tsitouras 5(4) on `SVector<f64, N>`),
//! the implicit ones on diffsol's BDF, ESDIRK 3(4) or TR-BDF2 (and `tsit45_diffsol`, diffsol's
//! own Tsitouras 5(4), for comparison); both go through [`Stepper`].
use super::locate::Arming;
use super::rk::Tsit5;
use super::stiffness;
use super::ContactSample;
use super::{Event, EventKind, Method, Observer, Sample, Settings, Stats, TransientError};
use crate::system::{ContactDef, Hybrid, Mode, Modes, MAX_CONTACTS};
use diffsol::{
    NalgebraLU, NalgebraMat, NalgebraVec, OdeBuilder, OdeEquations, OdeSolverMethod,
    OdeSolverStopReason,
};
use nalgebra::{SMatrix, SVector};

pub(super) fn sample_of<const N: usize>(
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

pub(super) fn velocities(def: &ContactDef, x: &[f64]) -> [f64; 2] {
    [x[def.a.velocity], def.b.map_or(0.0, |b| x[b.velocity])]
}

/// Integrates `sys` from `x0` in `modes0` at t = 0 to `settings.t_end_s`, handing every
/// sample and event to `observer`.
///
/// # Example
/// The built-in case drives the implanted ear with a sine of 1.1 F_e,ad: above the
/// frequency-domain limit F_e,ad = F_p / |G_F| (Eq. 24), so the housing lifts off the RWM.
/// An observer that only counts the lift-offs:
/// ```
/// use rwsim::transient::{simulate, Event, EventKind, Observer, Sample};
/// use rwsim::system::{state::N, Driven};
///
/// #[derive(Default)]
/// struct LiftOffs(usize);
/// impl Observer<N> for LiftOffs {
///     fn sample(&mut self, _s: &Sample<N>) {}
///     fn event(&mut self, e: &Event) {
///         self.0 += usize::from(e.kind == EventKind::LiftOff && e.contact == "rwm");
///     }
/// }
///
/// let set = rwsim::scenario::load_str("built-in", rwsim::DEFAULT_RUN_SCENARIO, &[])?;
/// let case = &set.cases[0];
/// let p = rwsim::analysis::prepare::prepare(case).expect("an equilibrium");
/// let settings =
///     rwsim::analysis::prepare::transient_settings(&case.scenario.transient, &case.scenario.excitation);
/// let sys = Driven::new(&p.tm, &p.excitation, &[]);
/// let mut count = LiftOffs::default();
/// let stats = simulate(&sys, p.tm.initial, p.tm.initial_modes(), &settings, &mut count)
///     .expect("integrated");
/// assert!(count.0 > 0 && stats.steps > 0);
/// # Ok::<(), rwsim::scenario::ScenarioError>(())
/// ```
pub fn simulate<const N: usize>(
    sys: &dyn Hybrid<N>,
    x0: [f64; N],
    modes0: Modes,
    settings: &Settings,
    observer: &mut dyn Observer<N>,
) -> Result<Stats, TransientError> {
    let mut integration = Integration {
        sys,
        settings,
        observer,
        x: x0,
        t: 0.0,
        modes: modes0,
        k_sample: 0,
        samples: 0,
        stats: Stats::default(),
        last_impact_s: [f64::NEG_INFINITY; MAX_CONTACTS],
        active: Active {
            idx: (0..N).collect(),
            template: x0,
        },
        stalled: false,
        method: settings.method,
        rho: [None; 1 << MAX_CONTACTS],
    };
    for (i, def) in sys.contacts().iter().enumerate() {
        if modes0[i] == Mode::Contact {
            integration.observer.event(&Event {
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
    let atol = sys.atol(settings.atol_m);
    let mut stalled = 0usize;
    while integration.t < settings.t_end_s {
        let stop = breaks
            .iter()
            .copied()
            .find(|&b| b > integration.t)
            .unwrap_or(settings.t_end_s);
        let t_before = integration.t;
        let end = integration.next_segment(stop, &idx, &atol)?;
        integration.finish_segment(end);
        // Progress guard: segments that end where they began (an event at the start of each)
        // would loop forever.
        stalled = if integration.t - t_before < MIN_SEGMENT_S {
            integration.stalled = true;
            stalled + 1
        } else {
            integration.stalled = false;
            0
        };
        if stalled >= MAX_STALLED_SEGMENTS {
            return Err(TransientError::Stalled {
                t_s: integration.t,
                segments: MAX_STALLED_SEGMENTS,
                min_s: MIN_SEGMENT_S,
            });
        }
    }
    Ok(integration.stats)
}

/// A segment shorter than this \[s\] makes no progress ([`MAX_STALLED_SEGMENTS`] in a row
/// stop the run).
pub const MIN_SEGMENT_S: f64 = 1e-13;
/// Segments in a row without progress that stop a run.
pub const MAX_STALLED_SEGMENTS: usize = 1000;

fn solver_error(t_s: f64, e: diffsol::DiffsolError) -> TransientError {
    TransientError::Solver { t_s, source: e }
}

enum SegmentEnd<const N: usize> {
    /// Contact `i` switches at t, state x.
    Root { i: usize, t: f64, x: [f64; N] },
    /// The stop time was reached.
    Stop { t: f64, x: [f64; N] },
}

/// One integration in progress: the system, the state and modes of the current segment, the
/// sampling grid and the statistics.
pub(super) struct Integration<'s, 'o, const N: usize> {
    pub(super) sys: &'s dyn Hybrid<N>,
    pub(super) settings: &'s Settings,
    pub(super) observer: &'o mut dyn Observer<N>,
    pub(super) x: [f64; N],
    pub(super) t: f64,
    pub(super) modes: Modes,
    /// Sample k sits at k * sample_dt (no accumulated rounding).
    pub(super) k_sample: u64,
    /// Samples handed to the observer (grid and events), against `settings.work`.
    samples: u64,
    pub(super) stats: Stats,
    /// Time of the last impact per contact \[s\].
    pub(super) last_impact_s: [f64; MAX_CONTACTS],
    /// The integrated states of the current segment.
    active: Active<N>,
    /// Whether the last segment made no progress (it ended where it began).
    stalled: bool,
    /// The method of the current segment (the per-segment choice resolved).
    method: Method,
    /// Spectral radius of the active Jacobian \[1/s\] per combination of modes (bit i:
    /// contact i closed), taken at the first segment in it.
    rho: [Option<f64>; 1 << MAX_CONTACTS],
}

/// A Jacobian with the time and the active state (its first n entries) it was built at.
type Built<const N: usize> = (f64, [f64; N], SMatrix<f64, N, N>);

/// The last Jacobian built.
#[derive(Default)]
struct JacobianCache<const N: usize> {
    last: std::cell::Cell<Option<Built<N>>>,
}

impl<const N: usize> JacobianCache<N> {
    /// The Jacobian at (t, x): the cached one if it was built there, else `build()`'s.
    fn at(
        &self,
        t: f64,
        x: &[f64],
        build: impl FnOnce() -> SMatrix<f64, N, N>,
    ) -> SMatrix<f64, N, N> {
        match self.last.get() {
            Some((tc, xc, j)) if tc == t && &xc[..x.len()] == x => j,
            _ => {
                let j = build();
                let mut xc = [0.0; N];
                xc[..x.len()].copy_from_slice(x);
                self.last.set(Some((t, xc, j)));
                j
            }
        }
    }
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

impl<const N: usize> Integration<'_, '_, N> {
    fn sample_time(&self, k: u64) -> f64 {
        k as f64 * self.settings.sample_dt_s
    }

    /// Builds the problem of the next segment (the current modes, from the current state)
    /// and integrates it up to an event or `stop`.
    fn next_segment(
        &mut self,
        stop: f64,
        idx: &[usize],
        atol: &[f64; N],
    ) -> Result<SegmentEnd<N>, TransientError> {
        let (sys, settings) = (self.sys, self.settings);
        self.stats.segments += 1;
        self.active = Active {
            idx: idx.to_vec(),
            template: self.x,
        };
        let (t0, modes) = (self.t, self.modes);
        self.method = self.method_of_segment(stop, idx);
        if self.method == Method::Tsit45 {
            let f = move |t: f64, y: &SVector<f64, N>, dy: &mut SVector<f64, N>| {
                sys.rhs(&modes, t, y.as_slice(), dy.as_mut_slice())
            };
            let rk = Tsit5::new(
                &f,
                t0,
                SVector::from(self.x),
                settings.rtol,
                SVector::from(*atol),
                idx,
            );
            return self.segment(&mut OnStack { rk, f }, stop);
        }
        let x0 = self.active.compact(&self.x);
        let (act_f, act_j) = (self.active.clone(), self.active.clone());
        let jac = JacobianCache::default();
        let n = idx.len();
        let mut problem = OdeBuilder::<NalgebraMat<f64>>::new()
            .t0(t0)
            .rtol(settings.rtol)
            .atol(self.active.compact(atol))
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
                    // diffsol assembles the Jacobian from products with unit (or coloured)
                    // vectors at one (t, x): it is built once for them all.
                    let j = jac.at(t, x, || sys.jacobian(&modes, t, &act_j.expand(x)));
                    let a = &act_j.idx;
                    for (yi, &r) in y.iter_mut().zip(a) {
                        *yi = a
                            .iter()
                            .zip(v)
                            .fold(0.0, |acc, (&c, vk)| acc + j[(r, c)] * vk);
                    }
                },
            )
            .init(
                move |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(&x0),
                n,
            )
            .build()
            .map_err(|e| solver_error(t0, e))?;
        problem.ode_options.max_number_timesteps = usize::MAX;
        let active = self.active.clone();
        let bdf = self.method == Method::Bdf;
        macro_rules! on {
            ($solver:expr) => {{
                let solver = $solver.map_err(|e| solver_error(t0, e))?;
                let mut s = Diffsol::new(solver, active, bdf, stop, t0)?;
                self.segment(&mut s, stop)
            }};
        }
        match self.method {
            Method::Bdf => on!(problem.bdf::<NalgebraLU<f64>>()),
            Method::Esdirk34 => on!(problem.esdirk34::<NalgebraLU<f64>>()),
            Method::TrBdf2 => on!(problem.tr_bdf2::<NalgebraLU<f64>>()),
            Method::DiffsolTsit45 => on!(problem.tsit45()),
            Method::Tsit45 | Method::AutoBdf | Method::AutoEsdirk34 => {
                unreachable!("the explicit core and the per-segment choice are resolved above")
            }
        }
    }

    /// The method of the segment from the current state to `stop`: the fixed one, or for a
    /// per-segment choice tsit45 where the segment is not stiff ([`super::stiffness`]).
    fn method_of_segment(&mut self, stop: f64, idx: &[usize]) -> Method {
        let Some(implicit) = self.settings.method.fallback() else {
            return self.settings.method;
        };
        let key = self
            .modes
            .iter()
            .take(self.sys.contacts().len())
            .enumerate()
            .filter(|(_, m)| **m == Mode::Contact)
            .fold(0usize, |k, (i, _)| k | 1 << i);
        let rho = *self.rho[key].get_or_insert_with(|| {
            let j = self.sys.jacobian(&self.modes, self.t, &self.x);
            stiffness::spectral_radius(nalgebra::DMatrix::from_fn(idx.len(), idx.len(), |r, c| {
                j[(idx[r], idx[c])]
            }))
        });
        let h_imp = stiffness::implicit_step_s(
            self.sys.input_period_s(),
            self.settings.max_step_s,
            stop - self.t,
        );
        if stiffness::explicit_pays(rho, h_imp) {
            self.stats.explicit_segments += 1;
            Method::Tsit45
        } else {
            implicit
        }
    }

    /// Takes the state where a segment ended: at an event, the switch and a sample there; at
    /// a breakpoint before the end, the breakpoint's state to the observer.
    fn finish_segment(&mut self, end: SegmentEnd<N>) {
        match end {
            SegmentEnd::Root { i, t, x } => {
                self.x = x;
                self.t = t;
                self.switch(i);
                let s = sample_of(self.sys, &self.modes, self.t, &self.x, None);
                self.observer.sample(&s);
                self.samples += 1;
            }
            SegmentEnd::Stop { t, x } => {
                self.t = t;
                self.x = x;
                if t < self.settings.t_end_s {
                    let s = sample_of(self.sys, &self.modes, t, &x, None);
                    self.observer.breakpoint(&s);
                }
            }
        }
    }

    /// The limit of `settings.work` that the steps or the samples so far have passed, as the
    /// error that stops the run at `t_s` \[s\].
    fn past_limit(&self, t_s: f64) -> Option<TransientError> {
        let w = self.settings.work;
        let (key, limit, what) = if self.stats.steps as u64 > w.max_steps {
            ("limits.max_steps", w.max_steps, "integrator steps taken")
        } else if self.samples > w.max_samples.saturating_mul(w.every) {
            ("limits.max_samples", w.max_samples, "recorded samples")
        } else {
            return None;
        };
        Some(TransientError::Limit {
            t_s,
            key,
            limit,
            what,
        })
    }

    /// Steps one segment until a genuine event or `stop`, handing out the samples on the way.
    fn segment(
        &mut self,
        stepper: &mut impl Stepper<N>,
        stop: f64,
    ) -> Result<SegmentEnd<N>, TransientError> {
        let (sys, modes, seg_start) = (self.sys, self.modes, self.t);
        if let Some(h_max) = self.settings.max_step_s {
            stepper.cap(h_max);
        }
        let mut t_prev = seg_start;
        let mut arming = Arming::new(sys, &modes, seg_start, &self.x, self.settings.atol_m);
        arming.stalled = self.stalled;
        loop {
            let reached = stepper.step(stop)?;
            self.stats.steps += 1;
            let t_step = stepper.t();
            self.stats.max_step_s = self.stats.max_step_s.max(t_step - t_prev);
            let end: [f64; N] = stepper.state();
            if let Some(message) = sys.invalid(t_step, &end) {
                return Err(TransientError::Invalid {
                    t_s: t_step,
                    message,
                });
            }
            let root = arming.event_in_step(sys, &modes, (t_prev, t_step), &end, |t| {
                stepper.interpolate(t).ok()
            });
            let t_out = root.map_or(t_step, |(_, tr)| tr);
            // The last grid time, k dt, can land a rounding error past t_end (0.12 / 1.25e-5
            // = 9600, 9600 x 1.25e-5 = 0.12000000000000001): it is taken at t_end.
            let t_end = self.settings.t_end_s;
            let limit = if t_out >= t_end {
                t_end + 1e-9 * self.settings.sample_dt_s
            } else {
                t_out
            };
            while self.sample_time(self.k_sample) <= limit {
                let ts = self.sample_time(self.k_sample).min(t_end);
                if !self.settings.sparse.skips(self.k_sample, ts) {
                    let xs = stepper.interpolate(ts)?;
                    let s = sample_of(sys, &modes, ts, &xs, Some(self.k_sample));
                    self.observer.sample(&s);
                    self.samples += 1;
                }
                self.k_sample += 1;
            }
            if let Some(e) = self.past_limit(t_out.min(t_end)) {
                return Err(e);
            }
            if !self.observer.keep_going() {
                return Err(TransientError::Interrupted { t_s: t_out });
            }
            if let Some((i, tr)) = root {
                return Ok(SegmentEnd::Root {
                    i,
                    t: tr,
                    x: stepper.interpolate(tr)?,
                });
            }
            if reached || t_step >= stop {
                return Ok(SegmentEnd::Stop {
                    t: stop,
                    x: stepper.interpolate(stop)?,
                });
            }
            // The cap on the next step (after this step's interpolation: diffsol's
            // interpolant is gone once the state is touched).
            if let Some(h_max) = self.settings.max_step_s {
                stepper.cap(h_max);
            }
            t_prev = t_step;
        }
    }
}

/// What the segment loop needs of an integrator: a step towards `stop`, the time and the full
/// state after it, the dense output within it, and a cap on the next step.
trait Stepper<const N: usize> {
    /// One accepted step; whether it reached `stop`.
    fn step(&mut self, stop: f64) -> Result<bool, TransientError>;
    /// Time after the last step \[s\].
    fn t(&self) -> f64;
    /// The full state after the last step.
    fn state(&self) -> [f64; N];
    /// The full state at `t` within the last step.
    fn interpolate(&self, t: f64) -> Result<[f64; N], TransientError>;
    /// Limits the next step to `h_max` \[s\] (one-step methods; BDF keeps its own).
    fn cap(&mut self, h_max: f64);
}

/// The explicit core on the stack and the right-hand side it steps.
struct OnStack<F, const N: usize> {
    rk: Tsit5<N>,
    f: F,
}

impl<F, const N: usize> Stepper<N> for OnStack<F, N>
where
    F: Fn(f64, &SVector<f64, N>, &mut SVector<f64, N>),
{
    fn step(&mut self, stop: f64) -> Result<bool, TransientError> {
        self.rk
            .step(&self.f, stop)
            .map_err(|e| TransientError::Explicit {
                t_s: self.rk.t,
                source: e,
            })?;
        Ok(self.rk.t >= stop)
    }
    fn t(&self) -> f64 {
        self.rk.t
    }
    fn state(&self) -> [f64; N] {
        self.rk.y.into()
    }
    fn interpolate(&self, t: f64) -> Result<[f64; N], TransientError> {
        Ok(self.rk.interpolate(t).into())
    }
    fn cap(&mut self, h_max: f64) {
        self.rk.h = self.rk.h.min(h_max);
    }
}

/// A diffsol solver of the active states.
struct Diffsol<'a, Eqn, S, const N: usize> {
    solver: S,
    active: Active<N>,
    /// BDF keeps its own step (a cap would restart its order).
    bdf: bool,
    _eqn: std::marker::PhantomData<&'a Eqn>,
}

impl<'a, Eqn, S, const N: usize> Diffsol<'a, Eqn, S, N>
where
    Eqn: OdeEquations<T = f64, V = NalgebraVec<f64>> + 'a,
    S: OdeSolverMethod<'a, Eqn>,
{
    fn new(
        mut solver: S,
        active: Active<N>,
        bdf: bool,
        stop: f64,
        t0: f64,
    ) -> Result<Self, TransientError> {
        solver
            .set_stop_time(stop)
            .map_err(|e| solver_error(t0, e))?;
        Ok(Self {
            solver,
            active,
            bdf,
            _eqn: std::marker::PhantomData,
        })
    }
}

impl<'a, Eqn, S, const N: usize> Stepper<N> for Diffsol<'a, Eqn, S, N>
where
    Eqn: OdeEquations<T = f64, V = NalgebraVec<f64>> + 'a,
    S: OdeSolverMethod<'a, Eqn>,
{
    fn step(&mut self, _stop: f64) -> Result<bool, TransientError> {
        let reason = self
            .solver
            .step()
            .map_err(|e| solver_error(self.solver.state().t, e))?;
        Ok(matches!(reason, OdeSolverStopReason::TstopReached))
    }
    fn t(&self) -> f64 {
        self.solver.state().t
    }
    fn state(&self) -> [f64; N] {
        self.active.of(self.solver.state().y)
    }
    fn interpolate(&self, t: f64) -> Result<[f64; N], TransientError> {
        let x = self.solver.interpolate(t).map_err(|e| solver_error(t, e))?;
        Ok(self.active.of(&x))
    }
    fn cap(&mut self, h_max: f64) {
        if !self.bdf && self.solver.state().h > h_max {
            *self.solver.state_mut().h = h_max;
        }
    }
}
