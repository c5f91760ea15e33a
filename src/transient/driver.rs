//! The segment loop: one integrator per combination of contact modes, stepped until an
//! event ([`super::locate`]) or a breakpoint (an input's corner, a probe), samples
//! interpolated at fixed times on the way, then the switch ([`super::switch`]) and the next
//! segment. Only the states the system uses ([`Hybrid::active_states`]) are integrated. Each
//! segment's method is resolved first ([`Segment`]): the explicit core on the stack
//! ([`super::rk`], Verner 6(5) or Tsitouras 5(4) on `SVector<f64, N>`) or one of diffsol's
//! BDF, ESDIRK 3(4) and TR-BDF2; both go through [`Stepper`].
use super::locate::Arming;
use super::method::{Choice, Explicit, Segment};
use super::rk::{tsit5::Tsit5Pair, vern6::Vern6Pair};
use super::stepper::{self, Active, Stepper};
use super::stiffness;
use super::switch::HybridState;
use super::ContactSample;
use super::{Event, EventKind, Observer, Sample, Settings, Stats, TransientError};
use crate::system::{Hybrid, Mode, Modes, MAX_CONTACTS};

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
    simulate_from(sys, 0.0, x0, modes0, settings, observer)
}

/// [`simulate`] from time `t0_s` \[s\] (0 <= t0_s < `settings.t_end_s`) instead of 0: the
/// continuation of an earlier run from one of its states, `x0` and `modes0` at `t0_s`. The
/// grid keeps its origin at t = 0 (sample k at k sample_dt): the first sample handed out is
/// the first grid time at or after `t0_s`, and breakpoints before `t0_s` are passed.
pub fn simulate_from<const N: usize>(
    sys: &dyn Hybrid<N>,
    t0_s: f64,
    x0: [f64; N],
    modes0: Modes,
    settings: &Settings,
    observer: &mut dyn Observer<N>,
) -> Result<Stats, TransientError> {
    let mut state = HybridState::new(x0, modes0);
    state.t = t0_s;
    let mut integration = Integration {
        sys,
        settings,
        observer,
        state,
        k_sample: first_sample_at_or_after(t0_s, settings.sample_dt_s),
        samples: 0,
        stats: Stats::default(),
        active: Active {
            idx: (0..N).collect(),
            template: x0,
        },
        stalled: false,
        rho: [None; 1 << MAX_CONTACTS],
    };
    for (i, def) in sys.contacts().iter().enumerate() {
        if modes0[i] == Mode::Contact {
            let v = super::switch::velocities(def, &x0);
            integration.observer.event(&Event {
                t_s: t0_s,
                kind: EventKind::Contact,
                contact: def.name,
                velocities_before_m_per_s: v,
                velocities_after_m_per_s: v,
            });
        }
    }
    let mut breaks: Vec<f64> = sys
        .breakpoints_s()
        .into_iter()
        .filter(|&b| b > t0_s && b < settings.t_end_s)
        .collect();
    breaks.sort_by(f64::total_cmp);
    let idx = sys.active_states();
    let atol = sys.atol(settings.atol_m);
    let mut stalled = 0usize;
    while integration.state.t < settings.t_end_s {
        let t_before = integration.state.t;
        let stop = breaks
            .iter()
            .copied()
            .find(|&b| b > t_before)
            .unwrap_or(settings.t_end_s);
        let end = integration.next_segment(stop, &idx, &atol)?;
        integration.finish_segment(end);
        // Progress guard: segments that end where they began (an event at the start of each)
        // would loop forever.
        stalled = if integration.state.t - t_before < MIN_SEGMENT_S {
            integration.stalled = true;
            stalled + 1
        } else {
            integration.stalled = false;
            0
        };
        if stalled >= MAX_STALLED_SEGMENTS {
            return Err(TransientError::Stalled {
                t_s: integration.state.t,
                segments: MAX_STALLED_SEGMENTS,
                min_s: MIN_SEGMENT_S,
            });
        }
    }
    Ok(integration.stats)
}

/// The index k of the first grid time k `dt_s` at or after `t0_s` (a time within a
/// rounding error of k dt counts as k dt).
fn first_sample_at_or_after(t0_s: f64, dt_s: f64) -> u64 {
    if t0_s <= 0.0 {
        return 0;
    }
    let k = (t0_s / dt_s).ceil();
    let k = if (k - 1.0) * dt_s >= t0_s * (1.0 - 1e-12) {
        k - 1.0
    } else {
        k
    };
    k.max(0.0) as u64
}

/// A segment shorter than this \[s\] makes no progress ([`MAX_STALLED_SEGMENTS`] in a row
/// stop the run).
pub const MIN_SEGMENT_S: f64 = 1e-13;
/// Segments in a row without progress that stop a run.
pub const MAX_STALLED_SEGMENTS: usize = 1000;

/// How a segment ended.
enum SegmentEnd<const N: usize> {
    /// Contact `i` switches at t, state x.
    Root { i: usize, t: f64, x: [f64; N] },
    /// The stop time was reached.
    Stop { t: f64, x: [f64; N] },
}

/// One integration in progress: the system, the hybrid state, the sampling grid and the
/// statistics.
struct Integration<'s, 'o, const N: usize> {
    sys: &'s dyn Hybrid<N>,
    settings: &'s Settings,
    observer: &'o mut dyn Observer<N>,
    /// Time, state, modes and impact memory at the start of the current segment.
    state: HybridState<N>,
    /// Sample k sits at k * sample_dt (no accumulated rounding).
    k_sample: u64,
    /// Samples handed to the observer (grid and events), against `settings.work`.
    samples: u64,
    stats: Stats,
    /// The integrated states of the current segment.
    active: Active<N>,
    /// Whether the last segment made no progress (it ended where it began).
    stalled: bool,
    /// Spectral radius of the active Jacobian \[1/s\] per combination of modes (bit i:
    /// contact i closed), taken at the first segment in it.
    rho: [Option<f64>; 1 << MAX_CONTACTS],
}

impl<const N: usize> Integration<'_, '_, N> {
    fn sample_time(&self, k: u64) -> f64 {
        k as f64 * self.settings.sample_dt_s
    }

    /// Integrates the next segment (the current modes, from the current state) up to an
    /// event or `stop`, by the method resolved for it.
    fn next_segment(
        &mut self,
        stop: f64,
        idx: &[usize],
        atol: &[f64; N],
    ) -> Result<SegmentEnd<N>, TransientError> {
        let (sys, rtol) = (self.sys, self.settings.rtol);
        let HybridState { t, x, modes, .. } = self.state;
        self.stats.segments += 1;
        self.active = Active {
            idx: idx.to_vec(),
            template: x,
        };
        match self.method_of_segment(stop, idx) {
            Segment::Explicit(Explicit::Tsit5) => {
                let mut rk =
                    stepper::on_stack::<Tsit5Pair, N, 7, 0>(sys, modes, (t, x), rtol, atol, idx);
                self.segment(&mut rk, stop)
            }
            Segment::Explicit(Explicit::Vern6) => {
                let mut rk =
                    stepper::on_stack::<Vern6Pair, N, 9, 1>(sys, modes, (t, x), rtol, atol, idx);
                self.segment(&mut rk, stop)
            }
            Segment::Implicit(method) => {
                let active = (t, self.active.clone());
                stepper::implicit(sys, modes, active, rtol, atol, method, stop, |s| {
                    self.segment(s, stop)
                })
            }
        }
    }

    /// The method of the segment from the current state to `stop`: the fixed one, or for a
    /// per-segment choice the explicit core where the segment is not stiff
    /// ([`super::stiffness`]).
    fn method_of_segment(&mut self, stop: f64, idx: &[usize]) -> Segment {
        let implicit = match self.settings.method.choice() {
            Choice::Fixed(segment) => return segment,
            Choice::PerSegment(implicit) => implicit,
        };
        let HybridState { t, x, modes, .. } = self.state;
        let key = modes
            .iter()
            .take(self.sys.contacts().len())
            .enumerate()
            .filter(|(_, m)| **m == Mode::Contact)
            .fold(0usize, |k, (i, _)| k | 1 << i);
        let rho = *self.rho[key].get_or_insert_with(|| {
            let j = self.sys.jacobian(&modes, t, &x);
            stiffness::spectral_radius(nalgebra::DMatrix::from_fn(idx.len(), idx.len(), |r, c| {
                j[(idx[r], idx[c])]
            }))
        });
        let h_imp = stiffness::implicit_step_s(
            self.sys.input_period_s(),
            self.settings.max_step_s,
            stop - t,
        );
        if stiffness::explicit_pays(rho, h_imp) {
            self.stats.explicit_segments += 1;
            Segment::Explicit(Explicit::for_run(
                self.settings.rtol,
                self.sys.input_smooth(),
            ))
        } else {
            Segment::Implicit(implicit)
        }
    }

    /// Takes the state where a segment ended: at an event, the switch, its events and a
    /// sample there; at a breakpoint before the end, the breakpoint's state to the observer.
    fn finish_segment(&mut self, end: SegmentEnd<N>) {
        match end {
            SegmentEnd::Root { i, t, x } => {
                self.state.x = x;
                self.state.t = t;
                let switched = self.state.switch(self.sys, self.settings, i);
                for e in switched.events() {
                    self.observer.event(e);
                }
                let HybridState { t, x, modes, .. } = self.state;
                let s = sample_of(self.sys, &modes, t, &x, None);
                self.observer.sample(&s);
                self.samples += 1;
            }
            SegmentEnd::Stop { t, x } => {
                self.state.t = t;
                self.state.x = x;
                if t < self.settings.t_end_s {
                    let s = sample_of(self.sys, &self.state.modes, t, &x, None);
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
    fn segment<S: Stepper<N> + ?Sized>(
        &mut self,
        stepper: &mut S,
        stop: f64,
    ) -> Result<SegmentEnd<N>, TransientError> {
        let (sys, modes, seg_start) = (self.sys, self.state.modes, self.state.t);
        if let Some(h_max) = self.settings.max_step_s {
            stepper.cap(h_max);
        }
        let mut t_prev = seg_start;
        let mut arming = Arming::new(sys, &modes, seg_start, &self.state.x, self.settings.atol_m);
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
            self.hand_out_samples(&*stepper, &modes, t_out)?;
            if let Some(e) = self.past_limit(t_out.min(self.settings.t_end_s)) {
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

    /// The grid samples up to `t_out` \[s\] within the last step, interpolated and handed to
    /// the observer (the sparse grid's skipped ones counted, not made).
    fn hand_out_samples<S: Stepper<N> + ?Sized>(
        &mut self,
        stepper: &S,
        modes: &Modes,
        t_out: f64,
    ) -> Result<(), TransientError> {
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
                let s = sample_of(self.sys, modes, ts, &xs, Some(self.k_sample));
                self.observer.sample(&s);
                self.samples += 1;
            }
            self.k_sample += 1;
        }
        Ok(())
    }
}
