//! Long holds (`rwsim creep`): the preload set up as the scenario says (typically applied
//! quickly, then the infeed held), integrated over minutes to hours with the excitation off or
//! on. The integration stops exactly at probe times (breakpoints of the system), where the job
//! reports the contact force, the RWM position and, from the linearization about the current
//! state ([`crate::linear::state_space`]), the first resonance of G_act, F_e,ad = lambda/|G_F|
//! and L_eq,max at the chosen frequencies; optionally a sine burst from the probe's state
//! detects lift-off directly.
//!
//! Holds integrate with large steps: the method "auto" takes ESDIRK 3(4) for excitation "none"
//! where a segment is stiff (L-stable; BDF's higher orders are held back by the lightly damped
//! modes), the explicit core (vern65 at the default rtol) in segments short enough for it
//! ([`crate::transient::stiffness`]); a burst takes the explicit core or BDF.

use super::case_error::{CaseError, CaseErrorKind, FailedIn};
use super::prepare::{check_work, method_of, prepare, transient_settings, Prepared};
use super::watch::{
    case_file, metadata, simulate_watched, CaseFile, Recording, RunOptions, WatchError,
};
use crate::excitation::{Excitation, RampedSine};
use crate::linear::{level, peaks, state_space::StateSpace};
use crate::scenario::{Case, ScenarioSet};
use crate::system::{state::N, Driven, Mode, Modes, TimeModel, RWM, WALL};
use crate::transient::{simulate, Event, EventKind, Observer, Sample, Settings};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// One probe (the `--json` contract).
#[derive(Debug, Clone, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Probe {
    /// Time \[s\].
    pub t_s: f64,
    /// RWM contact force \[N\] (0 if lifted off).
    pub contact_force_n: f64,
    /// Absolute RWM (fluid) displacement y_cf \[m\].
    pub y_cf_m: f64,
    /// First resonance of G_act about the current state \[Hz\] (null if lifted off or none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub f1_hz: Option<f64>,
    /// F_e,ad = lambda / |G_F| per frequency \[N\].
    pub fe_ad_n: BTreeMap<String, f64>,
    /// L_eq,max per frequency \[dB SPL\].
    pub l_eq_max_db: BTreeMap<String, f64>,
    /// Whether the burst lifted off (null without a burst).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lift_off: Option<bool>,
}

/// One case (the `--json` contract).
#[derive(Debug, Clone, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct CreepCase {
    /// Position of the case in the scenario (for merging shards).
    pub index: usize,
    /// Label.
    pub label: String,
    /// Preload F_p \[N\].
    pub preload_n: f64,
    /// Suspension stiffness \[N/m\].
    pub c_su_n_per_m: f64,
    /// The probe frequencies \[Hz\] in the scenario's order (`creep.frequencies_hz`); the
    /// keys of each probe's `fe_ad_n` and `l_eq_max_db` are these numbers as text.
    pub frequencies_hz: Vec<f64>,
    /// The probes in time order.
    pub probes: Vec<Probe>,
    /// Contact force at t = 0 \[N\].
    pub contact_force_start_n: f64,
    /// Contact force at the end \[N\].
    pub contact_force_end_n: f64,
    /// 100 (1 - end / start) \[%\].
    pub drop_percent: f64,
    /// Simulated duration \[s\].
    pub t_end_s: f64,
    /// Accepted integrator steps (the hold, without bursts).
    pub steps: usize,
    /// Integration method.
    pub method: String,
    /// Recording path, if one was written.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recording: Option<String>,
}

/// Collects the states at the probe times (and at t = 0 and the end).
struct Probes {
    at: Vec<Sample<N>>,
    last: Option<Sample<N>>,
    first: Option<Sample<N>>,
}

impl Observer<N> for Probes {
    fn sample(&mut self, s: &Sample<N>) {
        self.first.get_or_insert(*s);
        self.last = Some(*s);
    }
    fn event(&mut self, _e: &Event) {}
    fn breakpoint(&mut self, s: &Sample<N>) {
        self.at.push(*s);
    }
}

impl Probes {
    /// The states at the probe times: t = 0 is the initial state (no breakpoint), a time at
    /// or past the end the last state, the others the breakpoints.
    fn states_at(&self, times: &[f64], duration_s: f64) -> Vec<Sample<N>> {
        let mut states = Vec::new();
        for &tp in times {
            if tp == 0.0 {
                states.extend(self.first);
            } else if let Some(s) = self.at.iter().find(|s| s.t_s == tp) {
                states.push(*s);
            } else if tp >= duration_s {
                states.extend(self.last);
            }
        }
        states
    }
}

/// The probe times of a hold of `duration_s`: the scenario's list, or t = 0 and `count` times
/// log-spaced from duration/1000 to the duration.
pub fn probe_times_s(case: &Case, duration_s: f64) -> Vec<f64> {
    let c = &case.scenario.creep;
    if let Some(ts) = &c.probe_times_s {
        return ts.iter().copied().filter(|&t| t <= duration_s).collect();
    }
    let n = c.probes.max(1);
    let mut ts = vec![0.0];
    for k in 0..n {
        let e = if n == 1 {
            0.0
        } else {
            -3.0 * (1.0 - k as f64 / (n - 1) as f64)
        };
        ts.push(duration_s * 10f64.powf(e));
    }
    ts
}

/// Lift-off of a sine burst from state `x` (time restarts at 0 for the burst).
fn burst_lifts_off(
    tm: &TimeModel,
    x: &[f64; N],
    modes: Modes,
    exc: RampedSine,
    periods: f64,
    case: &Case,
) -> Result<bool, String> {
    struct Lift(bool);
    impl Observer<N> for Lift {
        fn sample(&mut self, _s: &Sample<N>) {}
        fn event(&mut self, e: &Event) {
            self.0 |= e.kind == EventKind::LiftOff && e.contact == "rwm";
        }
        fn keep_going(&mut self) -> bool {
            !self.0
        }
    }
    let exc = Excitation::Sine(exc);
    let sys = Driven::new(tm, &exc, &[]);
    let t = &case.scenario.transient;
    let f = match exc {
        Excitation::Sine(s) => s.frequency_hz,
        _ => unreachable!("a sine burst"),
    };
    // The burst is a sine, whatever the hold's excitation: the method a sine run would take.
    let burst = crate::scenario::types::ExcitationSpec {
        kind: crate::scenario::types::ExcitationKind::Sine,
        ..case.scenario.excitation.clone()
    };
    let settings = Settings {
        method: method_of(t, &burst),
        t_end_s: (case.scenario.excitation.ramp_periods + periods) / f,
        sample_dt_s: 1.0 / (4.0 * f),
        ..transient_settings(t, &case.scenario.excitation)
    };
    let mut o = Lift(false);
    match simulate(&sys, *x, modes, &settings, &mut o) {
        Ok(_) | Err(crate::transient::TransientError::Interrupted { .. }) => Ok(o.0),
        Err(e) => Err(e.to_string()),
    }
}

/// Runs one case; records to `out` if given: prepare, simulate the hold with the probes as
/// breakpoints, evaluate each probe.
pub fn run_case(
    set: &ScenarioSet,
    case: &Case,
    out: Option<&Path>,
    options: RunOptions<'_>,
) -> Result<CreepCase, CaseError> {
    let label = case.label.as_str();
    let settings = hold_settings(case);
    check_work(&set.file, case, settings.t_end_s / settings.sample_dt_s)
        .map_err(|m| CaseError::new(label, CaseErrorKind::Refused(m.to_string())))?;
    let prepared = prepare(case).map_err(|e| CaseError::new(label, e.into()))?;
    let (tm, exc) = (&prepared.tm, &prepared.excitation);
    let duration = settings.t_end_s;
    let times = probe_times_s(case, duration);
    let (probes, watched) = hold(set, case, &prepared, &settings, &times, out, options)?;
    let (first, last) = (
        probes.first.expect("a sample at t = 0"),
        probes.last.expect("a last sample"),
    );
    let states = probes.states_at(&times, duration);
    let burst_amp = burst_amplitude_n(case, tm, exc);
    let ysn = super::freq::yardstick_m(&case.validated, &case.scenario.creep.frequencies_hz);
    let out_probes = states
        .iter()
        .map(|s| probe(case, tm, s, &ysn, burst_amp))
        .collect::<Result<Vec<_>, _>>()
        .failed_in(label)?;
    let start = first.contacts[RWM].lambda_n;
    let end = last.contacts[RWM].lambda_n;
    let result = CreepCase {
        index: case.index,
        label: case.label.clone(),
        preload_n: tm.eq.preload_n,
        c_su_n_per_m: case.validated.model.suspension.c_su_n_per_m,
        frequencies_hz: case.scenario.creep.frequencies_hz.clone(),
        probes: out_probes,
        contact_force_start_n: start,
        contact_force_end_n: end,
        drop_percent: 100.0 * (1.0 - end / start),
        t_end_s: duration,
        steps: watched.stats.steps,
        method: settings.method.as_str().to_string(),
        recording: out.map(|p| p.display().to_string()),
    };
    if let Some(r) = watched.recorder {
        r.finish(
            duration,
            crate::record::summary::Summary::of("rwsim.CreepSummary", &result),
        )
        .failed_in(label)?;
    }
    Ok(result)
}

/// Integrates the hold with the probes observing, stopping exactly at the probe times, and its
/// recording at `out` where given.
fn hold(
    set: &ScenarioSet,
    case: &Case,
    prepared: &Prepared,
    settings: &Settings,
    times: &[f64],
    out: Option<&Path>,
    options: RunOptions<'_>,
) -> Result<(Probes, super::watch::Watched), CaseError> {
    // The probe times are breakpoints: the integration stops exactly there.
    let sys = Driven::new(&prepared.tm, &prepared.excitation, times);
    let mut probes = Probes {
        at: Vec::new(),
        last: None,
        first: None,
    };
    let recording = out.map(|path| Recording {
        path,
        scenario_text: &set.text,
        attachments: super::watch::attachments(case),
        metadata: metadata(set, case, settings.method, &[("job", "creep".to_string())]),
        record_every: 1,
        options: super::watch::record_options(case, settings, 1),
    });
    let watched = simulate_watched(&sys, settings, &case.label, recording, &mut probes, options)
        .map_err(|e| {
            let kind = match e {
                WatchError::Interrupted { t_s } => CaseErrorKind::Interrupted {
                    t_s: Some(t_s),
                    recording: None,
                },
                WatchError::Refused(m) => CaseErrorKind::Refused(m),
                WatchError::Failed(m) => CaseErrorKind::Failed(m),
            };
            CaseError::new(&case.label, kind)
        })?;
    Ok((probes, watched))
}

/// The settings of a hold: the run's, but a long hold records about 2000 samples unless the
/// scenario sets a rate.
fn hold_settings(case: &Case) -> Settings {
    let t = &case.scenario.transient;
    let base = transient_settings(t, &case.scenario.excitation);
    Settings {
        sample_dt_s: if t.sample_rate_hz.is_some() {
            base.sample_dt_s
        } else {
            base.sample_dt_s.max(base.t_end_s / 2000.0)
        },
        work: super::prepare::work_limits(case, 1),
        ..base
    }
}

/// The burst's amplitude \[N\], if the case asks for bursts: its fraction of F_e,ad about the
/// initial state, at the first creep frequency.
fn burst_amplitude_n(case: &Case, tm: &TimeModel, exc: &Excitation) -> Option<f64> {
    case.scenario
        .creep
        .burst_fraction_of_initial_fe_ad
        .and_then(|k| {
            let f = case.scenario.creep.frequencies_hz[0];
            let ss = StateSpace::about(tm, 0.0, &tm.initial, exc.force_n(0.0), Mode::Separated);
            ss.respond(f)
                .and_then(|r| r.f_dyn)
                .map(|g| k * level::admissible_force_n(ss.contact_force_n, g.norm()))
        })
}

/// One probe from the state `s`: the contact force and RWM position, and while in contact the
/// first resonance, F_e,ad and L_eq,max of the linearization about `s`; with a burst of
/// `burst_amp` \[N\], whether it lifts off from `s`; `ysn` is y_s,n at the creep frequencies.
/// The first resonance of |G_act| = `mag(f)` between 50 Hz and 5 kHz: the first local maximum
/// on 100 log-spaced points (evaluated up to the point after it), then refined on 41 points
/// between its neighbours (a parabola in log-log through the finest three). At most 141
/// evaluations where a uniform grid of the same resolution would need 2000; a test checks it
/// against a 4000-point sweep.
pub fn first_resonance_hz(mag: impl Fn(f64) -> f64) -> Option<f64> {
    // The coarse grid is the same for every probe: computed once.
    static COARSE: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    let coarse = COARSE.get_or_init(|| {
        (0..100)
            .map(|i| 50.0 * (100.0f64).powf(i as f64 / 99.0))
            .collect()
    });
    let mut m: Vec<f64> = Vec::with_capacity(coarse.len());
    let mut k = None;
    for &f in coarse {
        m.push(mag(f));
        let i = m.len() - 1;
        if i >= 2 && m[i - 1] > m[i - 2] && m[i - 1] >= m[i] {
            k = Some(i - 1);
            break;
        }
    }
    let k = k?;
    let (a, b) = (coarse[k - 1], coarse[k + 1]);
    let fine: Vec<f64> = (0..41).map(|i| a * (b / a).powf(i as f64 / 40.0)).collect();
    let mf: Vec<f64> = fine.iter().map(|&f| mag(f)).collect();
    peaks::resonances_hz(&fine, &mf).first().copied()
}

fn probe(
    case: &Case,
    tm: &TimeModel,
    s: &Sample<N>,
    ysn: &[f64],
    burst_amp: Option<f64>,
) -> Result<Probe, String> {
    let creep = &case.scenario.creep;
    let c = s.contacts[RWM];
    let wall_mode = s.contacts.get(WALL).map_or(Mode::Separated, |w| w.mode);
    let mut probe = Probe {
        t_s: s.t_s,
        contact_force_n: c.lambda_n,
        y_cf_m: tm.absolute(&s.x)[1],
        f1_hz: None,
        fe_ad_n: BTreeMap::new(),
        l_eq_max_db: BTreeMap::new(),
        lift_off: None,
    };
    if c.mode == Mode::Contact && c.lambda_n > 0.0 {
        let ss = StateSpace::about(tm, s.t_s, &s.x, s.input_n, wall_mode);
        probe.f1_hz =
            first_resonance_hz(|f| ss.respond(f).and_then(|r| r.y_h).map_or(0.0, |v| v.norm()));
        for (f, yn) in creep.frequencies_hz.iter().zip(ysn) {
            if let Some(r) = ss.respond(*f) {
                let (g_f, ys) = (r.f_dyn.expect("set").norm(), r.y_s.expect("set").norm());
                probe
                    .fe_ad_n
                    .insert(f.to_string(), level::admissible_force_n(c.lambda_n, g_f));
                probe.l_eq_max_db.insert(
                    f.to_string(),
                    level::lift_off_limit_db(c.lambda_n, ys, g_f, *yn),
                );
            }
        }
    }
    if let Some(a) = burst_amp {
        let burst = RampedSine {
            amplitude_n: a,
            frequency_hz: creep.frequencies_hz[0],
            ramp_periods: case.scenario.excitation.ramp_periods,
        };
        let modes: Modes = [c.mode, wall_mode];
        probe.lift_off = Some(burst_lifts_off(
            tm,
            &s.x,
            modes,
            burst,
            creep.burst_periods,
            case,
        )?);
    }
    Ok(probe)
}

/// Every case of `set` in parallel; recordings to `out` (with the case label appended when
/// `several`).
pub fn run(
    set: &ScenarioSet,
    out: Option<&Path>,
    several: bool,
    options: RunOptions<'_>,
) -> Vec<Result<CreepCase, CaseError>> {
    let single = !several;
    super::parallel::parallel_map(&set.cases, |case| {
        let path = out.map(|o| case_file(o, &case.label, single, CaseFile::Recording));
        run_case(set, case, path.as_deref(), options)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn probes_spread_logarithmically_over_the_hold() {
        let set = crate::scenario::load_str("c", "", &[]).unwrap();
        let ts = probe_times_s(&set.cases[0], 3600.0);
        assert_eq!(ts.len(), 13);
        assert_eq!(ts[0], 0.0);
        assert!((ts[1] - 3.6).abs() < 1e-9 && (ts[12] - 3600.0).abs() < 1e-9);
        let r = ts[2] / ts[1];
        assert!(ts[2..]
            .windows(2)
            .all(|w| (w[1] / w[0] / r - 1.0).abs() < 1e-9));
    }

    #[test]
    fn the_refined_first_resonance_agrees_with_a_dense_sweep() {
        // |G_act| of the implanted ear at 1 to 50 mN (the paper's preloads): the first peak
        // from 141 evaluations against a 4000-point sweep refined by the same parabola.
        use crate::linear::LinearModel;
        for fp in [1e-3, 2e-3, 5e-3, 10e-3, 20e-3, 50e-3] {
            let set = crate::scenario::load_str("c", &format!("preload_n = {fp}"), &[]).unwrap();
            let model = &set.cases[0].validated.model;
            let eq = crate::statics::equilibrium(model, fp).unwrap();
            let lin = LinearModel::implanted(model, &eq);
            let mag = |f: f64| lin.respond(f).and_then(|r| r.y_h).map_or(0.0, |v| v.norm());
            let dense: Vec<f64> = (0..4000)
                .map(|i| 50.0 * (100.0f64).powf(i as f64 / 3999.0))
                .collect();
            let m: Vec<f64> = dense.iter().map(|&f| mag(f)).collect();
            let want = peaks::resonances_hz(&dense, &m)[0];
            let got = first_resonance_hz(mag).unwrap();
            assert!(
                (got / want - 1.0).abs() < 2e-4,
                "{fp} N: {got} vs {want} Hz"
            );
        }
    }
}
