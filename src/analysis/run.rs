//! The time-domain job (`rwsim run`): per case the preloaded equilibrium, the excitation
//! amplitude (from N, V, L_eq or a fraction of F_e,ad), one integration with the MCAP recorder
//! and a summary observer, and the run's result.

use crate::excitation::{Chirp, Excitation, RampedSine};
use crate::linear::{level, LinearModel};
use crate::model::Configuration;
use crate::record::McapRecorder;
use crate::scenario::types::{ExcitationKind, ExcitationSpec, MethodSpec, TransientSpec};
use crate::scenario::{Case, ScenarioSet};
use crate::statics;
use crate::system::{state::N, Driven, Mode, TimeModel, RWM};
use crate::transient::Method;
use crate::transient::{simulate, Event, EventKind, Observer, Sample, Settings, Tee};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// Errors of a run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The case cannot run in the time domain (yet).
    #[error("case \"{label}\": {message}")]
    Unsupported {
        /// Case label.
        label: String,
        /// Why.
        message: String,
    },
    /// Stopped by the user (Ctrl-C); the recording holds everything up to `t_s`.
    #[error("case \"{label}\": interrupted at t = {t_s} s (recording of everything up to there kept in {recording})")]
    Interrupted {
        /// Case label.
        label: String,
        /// Simulated time reached \[s\].
        t_s: f64,
        /// Recording path.
        recording: String,
    },
    /// Statics, integration or recording failed.
    #[error("case \"{label}\": {message}")]
    Failed {
        /// Case label.
        label: String,
        /// What failed.
        message: String,
    },
}

/// One event in the JSON summary.
#[derive(Debug, Clone, Serialize)]
pub struct EventSummary {
    /// Time \[s\].
    pub t_s: f64,
    /// lift_off, contact or impact.
    pub kind: EventKind,
    /// Contact name.
    pub contact: &'static str,
}

/// Result of one case (the `--json` contract).
#[derive(Debug, Clone, Serialize)]
pub struct RunCase {
    /// Position of the case in the scenario (for merging shards).
    pub index: usize,
    /// Label.
    pub label: String,
    /// Simulated end time \[s\].
    pub t_end_s: f64,
    /// Whether the housing lifted off the RWM.
    pub lift_off: bool,
    /// First lift-off \[s\].
    pub first_lift_off_s: Option<f64>,
    /// Number of lift-offs.
    pub lift_off_count: usize,
    /// All events.
    pub events: Vec<EventSummary>,
    /// Smallest contact force while in contact \[N\].
    pub min_contact_force_n: f64,
    /// Largest gap \[m\].
    pub max_gap_m: f64,
    /// Contact force at the start \[N\].
    pub contact_force_start_n: f64,
    /// Contact force at the end (0 if separated) \[N\].
    pub contact_force_end_n: f64,
    /// Accepted integrator steps.
    pub steps: usize,
    /// Integration segments (mode switches + 1).
    pub segments: usize,
    /// Integration method.
    pub method: &'static str,
    /// Closures of the niche-wall stop (hammering).
    pub wall_contacts: usize,
    /// Recording path.
    pub recording: String,
    /// Excitation waveform: sine, chirp, step or none.
    pub excitation: &'static str,
    /// Excitation frequency \[Hz\] (chirp: start).
    pub frequency_hz: f64,
    /// Excitation amplitude \[N\].
    pub amplitude_n: f64,
    /// F_e,ad at the excitation frequency \[N\].
    pub fe_ad_n: f64,
    /// THD of the stapes displacement y_s over harmonics 2-10 \[%\] (sine runs with a window).
    pub thd_percent: Option<f64>,
    /// THD of the RWM contact force \[%\].
    pub thd_contact_force_percent: Option<f64>,
    /// Harmonics 2-10 of y_s relative to the fundamental \[dB\].
    pub harmonics_db: Option<Vec<f64>>,
    /// y_s at f/2 and f/3 relative to the fundamental \[dB\].
    pub subharmonic_db: Option<super::distortion::Subharmonics>,
    /// Period of the settled response: "T", "2T", "3T" or "none" (not periodic within 3T).
    pub periodicity: Option<String>,
    /// The distortion window \[s\].
    pub distortion_window_s: Option<[f64; 2]>,
}

/// The distortion window of a sine run: grid samples k in \[k_start, k_end).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    /// Excitation frequency \[Hz\].
    pub frequency_hz: f64,
    /// Grid samples per period.
    pub per_period: usize,
    /// First grid index.
    pub k_start: u64,
    /// One past the last grid index.
    pub k_end: u64,
}

/// How densely a run samples for its distortion analysis and which samples form the window:
/// for a sine with at least `SETTLE_PERIODS + DISTORTION_PERIODS` periods after the ramp, the
/// recording's `samples_per_period` times the smallest integer m that reaches
/// `MIN_SAMPLES_PER_PERIOD` (the recording keeps every m-th sample). Returns (m, window).
pub fn distortion_plan(t: &TransientSpec, x: &ExcitationSpec) -> (u64, Option<Window>) {
    use super::distortion::{DISTORTION_PERIODS, MIN_SAMPLES_PER_PERIOD, SETTLE_PERIODS};
    let spp = t.samples_per_period;
    let usable = x.kind == ExcitationKind::Sine
        && t.sample_rate_hz.is_none()
        && spp.fract() == 0.0
        && spp >= 1.0;
    if !usable {
        return (1, None);
    }
    let m = (MIN_SAMPLES_PER_PERIOD as f64 / spp).ceil().max(1.0) as u64;
    let per_period = spp as usize * m as usize;
    let total_periods = duration_s(x) * x.frequency_hz;
    let whole = total_periods.floor();
    let start = whole - DISTORTION_PERIODS as f64;
    if start < x.ramp_periods + SETTLE_PERIODS {
        return (m, None);
    }
    let k_end = whole as u64 * per_period as u64;
    (
        m,
        Some(Window {
            frequency_hz: x.frequency_hz,
            per_period,
            k_start: k_end - (DISTORTION_PERIODS * per_period) as u64,
            k_end,
        }),
    )
}

/// `base` sampled `oversample` times as densely inside the distortion window and as before
/// outside it (the driver skips the extra samples there).
pub fn densely_in(base: Settings, oversample: u64, window: Option<Window>) -> Settings {
    let fine_dt = base.sample_dt_s / oversample as f64;
    Settings {
        sample_dt_s: fine_dt,
        sparse: (
            oversample,
            window.map_or(f64::INFINITY, |w| w.k_start as f64 * fine_dt),
        ),
        ..base
    }
}

/// Tracks what the summary needs.
#[derive(Default)]
struct Summary {
    min_lambda: f64,
    max_gap: f64,
    first_lambda: Option<f64>,
    last: Option<Sample<N>>,
    events: Vec<Event>,
    window: Option<Window>,
    /// (t \[s\], y_s deviation \[m\], contact force \[N\]) over the window.
    window_samples: Vec<(f64, f64, f64)>,
    i_h: f64,
}

impl Observer<N> for Summary {
    fn sample(&mut self, s: &Sample<N>) {
        let c = &s.contacts[RWM];
        if c.mode == Mode::Contact {
            self.min_lambda = self.min_lambda.min(c.lambda_n);
            self.first_lambda.get_or_insert(c.lambda_n);
        }
        self.max_gap = self.max_gap.max(c.gap_m);
        self.last = Some(*s);
        if let (Some(w), Some(k)) = (self.window, s.grid_index) {
            if k >= w.k_start && k < w.k_end {
                self.window_samples.push((
                    s.t_s,
                    s.x[crate::system::state::CF] / self.i_h,
                    c.lambda_n,
                ));
            }
        }
    }
    fn event(&mut self, e: &Event) {
        self.events.push(*e);
    }
}

/// Recording path of a case: `out` for a single case, else `out`'s stem plus the label.
pub fn recording_path(out: &Path, label: &str, single: bool) -> PathBuf {
    if single {
        return out.to_path_buf();
    }
    let slug: String = label
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    let stem = out.file_stem().and_then(|s| s.to_str()).unwrap_or("run");
    out.with_file_name(format!("{stem}-{slug}.mcap"))
}

/// Simulated duration \[s\]: `duration_s`, or for a sine without it (ramp + periods) / f.
pub fn duration_s(x: &ExcitationSpec) -> f64 {
    match (x.kind, x.duration_s) {
        (_, Some(d)) => d,
        (ExcitationKind::Sine, None) => (x.ramp_periods + x.periods) / x.frequency_hz,
        // Validation requires a duration for the other kinds; one period as a last resort.
        (_, None) => 1.0 / x.frequency_hz,
    }
}

/// Driver settings of a run: the integrator and contact keys of `[transient]`, and the duration
/// and sampling rate that `[excitation]` implies (`samples_per_period` of the highest
/// frequency, unless `sample_rate_hz` is given).
pub fn transient_settings(t: &TransientSpec, x: &ExcitationSpec) -> Settings {
    let f_max = match x.kind {
        ExcitationKind::Chirp => x.frequency_hz.max(x.chirp_end_hz),
        _ => x.frequency_hz,
    };
    let rate = t.sample_rate_hz.unwrap_or(t.samples_per_period * f_max);
    Settings {
        method: method_of(t, x),
        t_end_s: duration_s(x),
        sample_dt_s: 1.0 / rate,
        rtol: t.rtol,
        atol_m: t.atol_m,
        restitution: t.restitution,
        zeno_velocity_m_per_s: t.zeno_velocity_m_per_s,
        zeno_flight_s: t.zeno_flight_s,
        sparse: (1, 0.0),
    }
}

/// The integration method: as given, or for "auto" BDF for oscillating excitations and
/// ESDIRK 3(4) for holds (see [`MethodSpec::Auto`]).
pub fn method_of(t: &TransientSpec, x: &ExcitationSpec) -> Method {
    match (t.method, x.kind) {
        (MethodSpec::Bdf, _) => Method::Bdf,
        (MethodSpec::Esdirk34, _) => Method::Esdirk34,
        (MethodSpec::TrBdf2, _) => Method::TrBdf2,
        (MethodSpec::Auto, ExcitationKind::Sine | ExcitationKind::Chirp) => Method::Bdf,
        (MethodSpec::Auto, ExcitationKind::Step | ExcitationKind::None) => Method::Esdirk34,
    }
}

/// The excitation of `[excitation]` with amplitude A \[N\].
pub fn excitation_of(x: &ExcitationSpec, amplitude_n: f64) -> Excitation {
    match x.kind {
        ExcitationKind::Sine => Excitation::Sine(RampedSine {
            amplitude_n,
            frequency_hz: x.frequency_hz,
            ramp_periods: x.ramp_periods,
        }),
        ExcitationKind::Chirp => Excitation::Chirp(Chirp {
            amplitude_n,
            start_hz: x.frequency_hz,
            end_hz: x.chirp_end_hz,
            sweep_s: duration_s(x),
            ramp_s: x.ramp_periods / x.frequency_hz,
        }),
        ExcitationKind::Step => Excitation::Step {
            amplitude_n,
            time_s: x.step_time_s,
        },
        ExcitationKind::None => Excitation::None,
    }
}

/// Integrates the ear `tm` under `exc` from its initial state (the RWM closed, the wall open).
pub fn simulate_ear(
    tm: &TimeModel,
    exc: &Excitation,
    settings: &Settings,
    observer: &mut dyn Observer<N>,
) -> Result<crate::transient::Stats, crate::transient::TransientError> {
    let sys = Driven {
        model: tm,
        excitation: exc,
        stops_s: &[],
    };
    simulate(&sys, tm.initial, tm.initial_modes(), settings, observer)
}

/// How a run is watched from outside.
#[derive(Default, Clone, Copy)]
pub struct RunOptions<'a> {
    /// When set, the run stops at the next step, leaving a finished recording.
    pub interrupt: Option<&'a AtomicBool>,
    /// Show progress bars (after a second of wall time, on a terminal), grouped here.
    pub progress: Option<&'a indicatif::MultiProgress>,
}

/// Stops the run when the flag is set.
struct InterruptOn<'a>(&'a AtomicBool);

impl<const M: usize> Observer<M> for InterruptOn<'_> {
    fn sample(&mut self, _s: &Sample<M>) {}
    fn event(&mut self, _e: &Event) {}
    fn keep_going(&mut self) -> bool {
        !self.0.load(Ordering::Relaxed)
    }
}

/// The excitation amplitude A \[N\] that `[excitation]` asks for (in N, in V, as L_eq or as a
/// fraction of F_e,ad at `frequency_hz`; 0 for kind "none"), and F_e,ad = F_p / |G_F| there.
pub fn amplitude_of(
    model: &crate::model::Model,
    eq: &statics::Equilibrium,
    x: &ExcitationSpec,
) -> Result<(f64, f64), String> {
    let f = x.frequency_hz;
    let r = LinearModel::implanted(model, eq)
        .respond(f)
        .ok_or_else(|| format!("singular dynamics at {f} Hz"))?;
    let fe_ad = level::admissible_force_n(eq.preload_n, r.f_dyn.expect("implanted").norm());
    let a = if x.kind == ExcitationKind::None {
        0.0
    } else if let Some(a) = x.amplitude_n {
        a
    } else if let Some(v) = x.amplitude_v {
        v * model.actuator.k_uf_n_per_v
    } else if let Some(l) = x.amplitude_l_eq_db {
        let ysn = crate::analysis::freq::normal_stapes_amplitude_m(&[f])[0];
        level::force_for_level_n(l, r.y_s.expect("implanted").norm(), ysn)
    } else {
        x.amplitude_fraction_of_fe_ad.unwrap_or(1.1) * fe_ad
    };
    Ok((a, fe_ad))
}

/// A case ready to integrate: the set-up every time-domain job starts with.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The relaxed equilibrium under the case's preload.
    pub eq: statics::Equilibrium,
    /// The time model with the case's preload set-up.
    pub tm: TimeModel,
    /// The case's excitation at its amplitude.
    pub excitation: Excitation,
    /// Its amplitude A \[N\].
    pub amplitude_n: f64,
    /// F_e,ad = F_p / |G_F| at `excitation.frequency_hz` \[N\].
    pub fe_ad_n: f64,
}

/// The equilibrium, time model, excitation and F_e,ad of an implanted case.
pub fn prepare(case: &Case) -> Result<Prepared, String> {
    let model = &case.validated.model;
    if model.configuration != Configuration::Implanted {
        return Err("the time domain needs configuration = \"implanted\"".into());
    }
    let fp = model.preload_n.expect("implanted has a preload");
    let eq = statics::equilibrium(model, fp).map_err(|e| e.to_string())?;
    let x = &case.scenario.excitation;
    let (amplitude_n, fe_ad_n) = amplitude_of(model, &eq, x)?;
    let tm = TimeModel::with_setup(model, &eq, case.scenario.transient.preload_setup)
        .map_err(|e| format!("quick preload set-up: {e}"))?;
    Ok(Prepared {
        eq,
        tm,
        excitation: excitation_of(x, amplitude_n),
        amplitude_n,
        fe_ad_n,
    })
}

/// Runs one case and records it to `out`.
pub fn run_case(set: &ScenarioSet, case: &Case, out: &Path) -> Result<RunCase, RunError> {
    run_case_with(set, case, out, RunOptions::default())
}

/// Runs several cases in parallel ([`super::parallel::parallel_map`]), each recorded to its
/// own path; results in case order.
pub fn run_cases(
    set: &ScenarioSet,
    paths: &[PathBuf],
    options: RunOptions<'_>,
) -> Vec<Result<RunCase, RunError>> {
    let jobs: Vec<(&Case, &PathBuf)> = set.cases.iter().zip(paths).collect();
    super::parallel::parallel_map(&jobs, |(case, path)| {
        run_case_with(set, case, path, options)
    })
}

/// Runs one case and records it to `out`, watched as `options` says.
pub fn run_case_with(
    set: &ScenarioSet,
    case: &Case,
    out: &Path,
    options: RunOptions<'_>,
) -> Result<RunCase, RunError> {
    let label = case.label.clone();
    let model = &case.validated.model;
    let unsupported = |m: &str| RunError::Unsupported {
        label: label.clone(),
        message: m.to_string(),
    };
    let failed = |m: String| RunError::Failed {
        label: label.clone(),
        message: m,
    };
    if model.configuration != Configuration::Implanted {
        return Err(unsupported(
            "the time domain needs configuration = \"implanted\"",
        ));
    }
    let Prepared {
        tm,
        excitation: exc,
        amplitude_n,
        fe_ad_n: fe_ad,
        ..
    } = prepare(case).map_err(failed)?;
    let x = &case.scenario.excitation;
    let f = x.frequency_hz;
    let t = &case.scenario.transient;
    let (oversample, window) = distortion_plan(t, x);
    let settings = densely_in(transient_settings(t, x), oversample, window);
    let meta: BTreeMap<String, String> = [
        ("rwsim_version", env!("CARGO_PKG_VERSION").to_string()),
        ("solver", format!("diffsol {}", settings.method.as_str())),
        (
            "preload_setup",
            format!("{:?}", t.preload_setup).to_lowercase(),
        ),
        ("rtol", t.rtol.to_string()),
        ("atol_m", t.atol_m.to_string()),
        (
            "calibration",
            "Heckeler & Eiber 2017 reference calibration (SPEC sections 1-5)".to_string(),
        ),
        ("case", label.clone()),
        ("scenario_file", set.file.clone()),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    let mut rec = McapRecorder::create(out, &tm, &set.text, meta, oversample)
        .map_err(|e| failed(e.to_string()))?;
    let mut summary = Summary {
        min_lambda: f64::INFINITY,
        window,
        i_h: model.ear.i_h,
        ..Default::default()
    };
    let mut progress = options
        .progress
        .map(|m| crate::report::progress::Progress::new(&label, settings.t_end_s, Some(m)));
    let mut stop = options.interrupt.map(InterruptOn);
    let mut observers: Vec<&mut dyn Observer<N>> = vec![&mut rec, &mut summary];
    if let Some(p) = progress.as_mut() {
        observers.push(p);
    }
    if let Some(s) = stop.as_mut() {
        observers.push(s);
    }
    let result = simulate_ear(&tm, &exc, &settings, &mut Tee(observers));
    if let Some(p) = &progress {
        p.finish();
    }
    let stats = match result {
        Ok(s) => s,
        Err(crate::transient::TransientError::Interrupted { t_s }) => {
            rec.interrupted(t_s);
            rec.finish(t_s, &serde_json::json!({"interrupted": true, "t_s": t_s}))
                .map_err(|e| failed(e.to_string()))?;
            return Err(RunError::Interrupted {
                label,
                t_s,
                recording: out.display().to_string(),
            });
        }
        Err(e) => {
            let msg = e.to_string();
            let t_fail = e.t_s();
            rec.error(t_fail, &msg);
            let _ = rec.finish(t_fail, &serde_json::json!({"error": msg, "t_s": t_fail}));
            return Err(failed(format!(
                "{msg} (recording of everything up to the failure kept in {})",
                out.display()
            )));
        }
    };
    let lifts: Vec<f64> = summary
        .events
        .iter()
        .filter(|e| e.kind == EventKind::LiftOff && e.contact == "rwm")
        .map(|e| e.t_s)
        .collect();
    let last = summary.last.expect("at least one sample");
    let distortion = window.filter(|w| summary.window_samples.len() as u64 == w.k_end - w.k_start);
    let analysed = distortion.map(|w| {
        let ts: Vec<f64> = summary.window_samples.iter().map(|s| s.0).collect();
        let ys: Vec<f64> = summary.window_samples.iter().map(|s| s.1).collect();
        let fc: Vec<f64> = summary.window_samples.iter().map(|s| s.2).collect();
        (
            super::distortion::analyse(&ts, &ys, w.frequency_hz, w.per_period),
            super::distortion::analyse(&ts, &fc, w.frequency_hz, w.per_period),
            [ts[0], *ts.last().expect("samples")],
        )
    });
    let out_case = RunCase {
        index: case.index,
        label: label.clone(),
        t_end_s: settings.t_end_s,
        lift_off: !lifts.is_empty(),
        first_lift_off_s: lifts.first().copied(),
        lift_off_count: lifts.len(),
        events: summary
            .events
            .iter()
            .map(|e| EventSummary {
                t_s: e.t_s,
                kind: e.kind,
                contact: e.contact,
            })
            .collect(),
        min_contact_force_n: summary.min_lambda,
        max_gap_m: summary.max_gap,
        contact_force_start_n: summary.first_lambda.unwrap_or(0.0),
        contact_force_end_n: last.contacts[RWM].lambda_n,
        wall_contacts: summary
            .events
            .iter()
            .filter(|e| e.kind == EventKind::Contact && e.contact == "niche_wall")
            .count(),
        segments: stats.segments,
        method: settings.method.as_str(),
        steps: stats.steps,
        recording: out.display().to_string(),
        excitation: match x.kind {
            ExcitationKind::Sine => "sine",
            ExcitationKind::Chirp => "chirp",
            ExcitationKind::Step => "step",
            ExcitationKind::None => "none",
        },
        frequency_hz: f,
        amplitude_n,
        fe_ad_n: fe_ad,
        thd_percent: analysed.as_ref().map(|a| a.0.thd_percent),
        thd_contact_force_percent: analysed.as_ref().map(|a| a.1.thd_percent),
        harmonics_db: analysed.as_ref().map(|a| a.0.harmonics_db.clone()),
        subharmonic_db: analysed.as_ref().map(|a| a.0.subharmonic_db),
        periodicity: analysed.as_ref().map(|a| match a.0.period_multiple {
            Some(1) => "T".to_string(),
            Some(m) => format!("{m}T"),
            None => "none".to_string(),
        }),
        distortion_window_s: analysed.as_ref().map(|a| a.2),
    };
    rec.finish(
        settings.t_end_s,
        &serde_json::to_value(&out_case).expect("summary encodes"),
    )
    .map_err(|e| failed(e.to_string()))?;
    Ok(out_case)
}
