//! The time-domain job (`rwsim run`): per case [`prepare`], one integration watched by the
//! [`RunTally`] observer and the MCAP recorder ([`simulate_watched`]), and [`summarize`]: the
//! run's result, with the distortion over the window of a sine run.

use super::audio::AudioWatch;
use super::case_error::CaseErrorKind::{Failed, Interrupted, Refused, Unsupported};
use super::case_error::{CaseError, FailedIn};
use super::distortion::{densely_in, distortion_plan, Window};
use super::prepare::{check_work, prepare, transient_settings, Prepared};
use super::watch::{case_file, CaseFile, RunOptions};
use super::watch::{metadata, record_options, simulate_watched, Recording, WatchError};
use crate::model::Configuration;
use crate::scenario::types::ExcitationKind;
use crate::scenario::{Case, ScenarioSet};
use crate::system::{state::N, Driven, Mode, RWM};
use crate::transient::{Event, EventKind, Observer, Sample, Settings, Stats, Tee};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// One event in the JSON summary.
#[derive(Debug, Clone, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct EventSummary {
    /// Time \[s\].
    pub t_s: f64,
    /// lift_off, contact or impact.
    pub kind: EventKind,
    /// Contact name.
    pub contact: String,
}

/// Result of one case (the `--json` contract).
#[derive(Debug, Clone, Serialize, serde::Deserialize, schemars::JsonSchema)]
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
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_lift_off_s: Option<f64>,
    /// Number of lift-offs.
    pub lift_off_count: usize,
    /// The events, the first 10 000 of them ([`EVENTS_LISTED`]; all are in the recording).
    pub events: Vec<EventSummary>,
    /// Events of the run.
    pub event_count: usize,
    /// Events left out of `events` (the recording has them), absent when none.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub events_omitted: usize,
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
    /// Segments integrated with the explicit core, vern65 or tsit45 (method auto_bdf or
    /// auto_esdirk34 picks it per segment where the segment is not stiff; 0 for a fixed method).
    pub explicit_segments: usize,
    /// Integration method: bdf, esdirk34, tr_bdf2, tsit45, vern65, or auto_bdf / auto_esdirk34
    /// (the explicit core where a segment is not stiff, else BDF / ESDIRK 3(4)).
    pub method: String,
    /// Closures of the niche-wall stop (hammering).
    pub wall_contacts: usize,
    /// Recording path.
    pub recording: String,
    /// Excitation waveform: sine, chirp, step, none or audio.
    pub excitation: String,
    /// Excitation frequency \[Hz\] (chirp: start; audio: the scenario's frequency_hz, where
    /// fe_ad_n is taken).
    pub frequency_hz: f64,
    /// Excitation amplitude \[N\] (audio: the peak force).
    pub amplitude_n: f64,
    /// F_e,ad at the excitation frequency \[N\].
    pub fe_ad_n: f64,
    /// THD of the stapes displacement y_s over harmonics 2-10 \[%\] (sine runs with a window).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thd_percent: Option<f64>,
    /// THD of the RWM contact force \[%\] (absent where the force has no fundamental in the
    /// window: the housing off the membrane throughout it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thd_contact_force_percent: Option<f64>,
    /// Harmonics 2-10 of y_s relative to the fundamental \[dB\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub harmonics_db: Option<Vec<f64>>,
    /// y_s at f/2 and f/3 relative to the fundamental \[dB\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub subharmonic_db: Option<super::distortion::Subharmonics>,
    /// Period of the settled response: "T", "2T", "3T" or "none" (not periodic within 3T).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub periodicity: Option<String>,
    /// The distortion window \[s\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub distortion_window_s: Option<[f64; 2]>,
    /// An audio run's lift-offs, flight and distortion against the linearized ear.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub audio: Option<super::audio::AudioReport>,
}

/// At most this many events are listed in the result (`--json`, `/summary`): memory stays
/// flat in the run's length, and the recording holds every event.
pub const EVENTS_LISTED: usize = 10_000;

fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// One sample of the distortion window.
#[derive(Debug, Clone, Copy)]
struct WindowSample {
    /// Time \[s\].
    t_s: f64,
    /// Stapes displacement from its equilibrium \[m\].
    y_s_m: f64,
    /// RWM contact force \[N\].
    contact_force_n: f64,
}

/// Tallies what the run's result needs, in memory bounded by [`EVENTS_LISTED`] and the
/// distortion window, whatever the run's length.
#[derive(Default)]
struct RunTally {
    min_lambda: f64,
    max_gap: f64,
    first_lambda: Option<f64>,
    last: Option<Sample<N>>,
    /// The first [`EVENTS_LISTED`] events.
    events: Vec<Event>,
    event_count: usize,
    lift_offs: usize,
    first_lift_off_s: Option<f64>,
    wall_contacts: usize,
    window: Option<Window>,
    /// The samples of the window.
    window_samples: Vec<WindowSample>,
    /// The incus-stapes lever ratio, for y_s from the state \[-\].
    i_h: f64,
}

impl RunTally {
    fn new(case: &Case, window: Option<Window>) -> Self {
        Self {
            min_lambda: f64::INFINITY,
            window,
            i_h: case.validated.model.ear.chain.i_h,
            ..Default::default()
        }
    }
}

impl Observer<N> for RunTally {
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
                self.window_samples.push(WindowSample {
                    t_s: s.t_s,
                    y_s_m: s.x[crate::system::state::CF] / self.i_h,
                    contact_force_n: c.lambda_n,
                });
            }
        }
    }
    fn event(&mut self, e: &Event) {
        self.event_count += 1;
        if e.kind == EventKind::LiftOff && e.contact == "rwm" {
            self.lift_offs += 1;
            self.first_lift_off_s.get_or_insert(e.t_s);
        }
        if e.kind == EventKind::Contact && e.contact == "niche_wall" {
            self.wall_contacts += 1;
        }
        if self.events.len() < EVENTS_LISTED {
            self.events.push(*e);
        }
    }
}

/// Runs one case and records it to `out`.
pub fn run_case(set: &ScenarioSet, case: &Case, out: &Path) -> Result<RunCase, CaseError> {
    run_case_with(set, case, out, RunOptions::default())
}

/// Runs several cases in parallel ([`super::parallel::parallel_map`]), each recorded to its
/// own path; results in case order.
pub fn run_cases(
    set: &ScenarioSet,
    paths: &[PathBuf],
    options: RunOptions<'_>,
) -> Vec<Result<RunCase, CaseError>> {
    let jobs: Vec<(&Case, &PathBuf)> = set.cases.iter().zip(paths).collect();
    super::parallel::parallel_map(&jobs, |(case, path)| {
        run_case_with(set, case, path, options)
    })
}

/// Runs one case and records it to `out`, watched as `options` says: its sampling, the work
/// checked, prepare, integrate with the [`RunTally`] observer and the recording, summarize (an
/// audio run's report and `--wav-out` too), finish the recording.
pub fn run_case_with(
    set: &ScenarioSet,
    case: &Case,
    out: &Path,
    options: RunOptions<'_>,
) -> Result<RunCase, CaseError> {
    let label = case.label.as_str();
    if case.validated.model.configuration != Configuration::Implanted {
        return Err(CaseError::new(
            label,
            Unsupported("the time domain needs configuration = \"implanted\"".into()),
        ));
    }
    let sampling = Sampling::of(case);
    check_work(&set.file, case, sampling.recorded_samples())
        .map_err(|e| CaseError::new(label, Refused(e.to_string())))?;
    let prepared = prepare(case).map_err(|e| CaseError::new(label, e.into()))?;
    let settings = Settings {
        work: super::prepare::work_limits(case, sampling.every),
        ..sampling.settings()
    };
    let sound = case.validated.sound.as_deref();
    let mut tally = RunTally::new(case, sampling.window);
    let mut audio_watch =
        sound.map(|s| AudioWatch::new(case.validated.model.ear.chain.i_h, s.samples.len()));
    // An audio run's linear reference depends on the drive alone: it is computed on another
    // thread while the nonlinear run integrates (a few ms per second of sound, which would
    // otherwise follow the integration).
    let (watched, linear) = std::thread::scope(|s| {
        // `prepared.audio` is there exactly when the case plays a sound.
        let linear = prepared
            .audio
            .as_ref()
            .map(|drive| s.spawn(|| super::audio::linear_reference(drive, &drive.force)));
        let watched = integrate(
            set,
            case,
            &prepared,
            &settings,
            (out, sampling.every),
            (&mut tally, audio_watch.as_mut()),
            options,
        );
        let linear = linear.map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)));
        (watched, linear)
    });
    let watched = watched?;
    let mut result = summarize(case, &prepared, &settings, &watched.stats, &tally, out);
    let mut wav_error = None;
    if let (Some(sound), Some(drive), Some(watch), Some(linear)) =
        (sound, &prepared.audio, &audio_watch, &linear)
    {
        let mut report = super::audio::report::report(
            case,
            sound,
            (drive, linear),
            watch,
            &watched.stats,
            settings.t_end_s,
            sampling.every,
        );
        if let Some(wav) = options.wav_out {
            // Reported after the recording is finished, which it must be either way.
            wav_error = write_wav(set, case, sound, &mut report, wav, options.single_case)
                .failed_in(label)
                .err();
        }
        result.audio = Some(report.0);
    }
    if let Some(rec) = watched.recorder {
        rec.finish(
            settings.t_end_s,
            crate::record::summary::Summary::of("rwsim.RunSummary", &result),
        )
        .failed_in(label)?;
    }
    wav_error.map_or(Ok(result), Err)
}

/// How a run is sampled: a sine's settings made dense over its distortion window, an audio
/// run at the sound's rate (its analyses), recorded every `every`-th sample.
struct Sampling {
    /// The settings before the window's densification.
    base: Settings,
    /// Samples per recorded sample (the oversampling of the window, or of the sound).
    every: u64,
    /// The distortion window of a sine run.
    window: Option<Window>,
    /// Whether the run plays a sound.
    audio: bool,
}

impl Sampling {
    fn of(case: &Case) -> Self {
        let (excitation, transient) = (&case.scenario.excitation, &case.scenario.transient);
        match case.validated.sound.as_deref() {
            Some(sound) => {
                let fs = sound.sample_rate_hz;
                let every = (fs / transient.sample_rate_for_hz(excitation))
                    .round()
                    .max(1.0) as u64;
                let base = Settings {
                    t_end_s: sound.t_end_s(),
                    sample_dt_s: 1.0 / fs,
                    max_step_s: Some(1.0 / fs),
                    ..transient_settings(transient, excitation)
                };
                Self {
                    base,
                    every,
                    window: None,
                    audio: true,
                }
            }
            None => {
                let (every, window) = distortion_plan(transient, excitation);
                Self {
                    base: transient_settings(transient, excitation),
                    every,
                    window,
                    audio: false,
                }
            }
        }
    }

    /// The samples the recording will hold.
    fn recorded_samples(&self) -> f64 {
        if self.audio {
            self.base.t_end_s / (self.base.sample_dt_s * self.every as f64)
        } else {
            self.base.t_end_s / self.base.sample_dt_s
        }
    }

    /// The integration's settings.
    fn settings(&self) -> Settings {
        if self.audio {
            self.base
        } else {
            densely_in(self.base, self.every, self.window)
        }
    }
}

/// The recording of a run: its scenario, attachments and metadata.
fn recording<'a>(
    set: &'a ScenarioSet,
    case: &Case,
    settings: &Settings,
    out: &'a Path,
    every: u64,
) -> Recording<'a> {
    let preload_setup = case.scenario.transient.preload_setup.as_str().to_string();
    Recording {
        path: out,
        scenario_text: &set.text,
        attachments: super::watch::attachments(case),
        metadata: metadata(
            set,
            case,
            settings.method,
            &[
                ("job", "run".to_string()),
                ("preload_setup", preload_setup),
                (
                    "calibration",
                    "Heckeler & Eiber 2017 reference calibration (docs/MODEL.md)".to_string(),
                ),
            ],
        ),
        record_every: every,
        options: record_options(case, settings, every),
    }
}

/// Integrates the case with its tally (and an audio run's watch) observing and its recording
/// at `out` (recorded every `every`-th sample).
fn integrate(
    set: &ScenarioSet,
    case: &Case,
    prepared: &Prepared,
    settings: &Settings,
    (out, every): (&Path, u64),
    (tally, audio): (&mut RunTally, Option<&mut AudioWatch>),
    options: RunOptions<'_>,
) -> Result<super::watch::Watched, CaseError> {
    let label = &case.label;
    let sys = Driven::new(&prepared.tm, &prepared.excitation, &[]);
    let mut tee;
    let observer: &mut dyn Observer<N> = match audio {
        Some(a) => {
            tee = Tee(vec![tally, a]);
            &mut tee
        }
        None => tally,
    };
    let rec = recording(set, case, settings, out, every);
    simulate_watched(&sys, settings, label, Some(rec), observer, options).map_err(|e| {
        let kind = match e {
            WatchError::Interrupted { t_s } => Interrupted {
                t_s: Some(t_s),
                recording: Some(out.display().to_string()),
            },
            WatchError::Refused(message) => Refused(message),
            WatchError::Failed(message) => Failed(message),
        };
        CaseError::new(label, kind)
    })
}

/// Writes the `--wav-out` file of an audio run and notes it in `report`; the error names the
/// file.
fn write_wav(
    set: &ScenarioSet,
    case: &Case,
    sound: &crate::audio::Sound,
    report: &mut (super::audio::AudioReport, Vec<f64>, Vec<f64>),
    wav: &Path,
    single: bool,
) -> Result<(), String> {
    let path = case_file(wav, &case.label, single, CaseFile::Wav);
    let (report, nonlinear, linear) = report;
    super::audio::report::write_velocity_wav(
        &path,
        sound.sample_rate_hz,
        nonlinear,
        linear,
        &case.label,
        &set.file,
    )
    .map_err(|e| format!("{}: {e}", path.display()))?;
    report.wav_out = Some(path.display().to_string());
    Ok(())
}

/// The result of a completed run from what its [`RunTally`] observer collected.
fn summarize(
    case: &Case,
    prepared: &Prepared,
    settings: &Settings,
    stats: &Stats,
    summary: &RunTally,
    out: &Path,
) -> RunCase {
    let x = &case.scenario.excitation;
    let last = summary.last.expect("at least one sample");
    let distortion = summary
        .window
        .filter(|w| summary.window_samples.len() as u64 == w.k_end - w.k_start);
    let analysed = distortion.map(|w| {
        let ts: Vec<f64> = summary.window_samples.iter().map(|s| s.t_s).collect();
        let ys: Vec<f64> = summary.window_samples.iter().map(|s| s.y_s_m).collect();
        let fc: Vec<f64> = summary
            .window_samples
            .iter()
            .map(|s| s.contact_force_n)
            .collect();
        (
            super::distortion::analyse(&ts, &ys, w.frequency_hz, w.per_period),
            super::distortion::analyse(&ts, &fc, w.frequency_hz, w.per_period),
            [ts[0], *ts.last().expect("samples")],
        )
    });
    RunCase {
        index: case.index,
        label: case.label.clone(),
        t_end_s: settings.t_end_s,
        lift_off: summary.lift_offs > 0,
        first_lift_off_s: summary.first_lift_off_s,
        lift_off_count: summary.lift_offs,
        events: summary
            .events
            .iter()
            .map(|e| EventSummary {
                t_s: e.t_s,
                kind: e.kind,
                contact: e.contact.to_string(),
            })
            .collect(),
        event_count: summary.event_count,
        events_omitted: summary.event_count - summary.events.len(),
        min_contact_force_n: summary.min_lambda,
        max_gap_m: summary.max_gap,
        contact_force_start_n: summary.first_lambda.unwrap_or(0.0),
        contact_force_end_n: last.contacts[RWM].lambda_n,
        wall_contacts: summary.wall_contacts,
        segments: stats.segments,
        explicit_segments: stats.explicit_segments,
        method: settings.method.as_str().to_string(),
        steps: stats.steps,
        recording: out.display().to_string(),
        excitation: match x.kind {
            ExcitationKind::Sine => "sine",
            ExcitationKind::Chirp => "chirp",
            ExcitationKind::Step => "step",
            ExcitationKind::None => "none",
            ExcitationKind::Audio => "audio",
        }
        .to_string(),
        frequency_hz: x.frequency_hz,
        amplitude_n: prepared.amplitude_n,
        fe_ad_n: prepared.fe_ad_n,
        thd_percent: analysed.as_ref().and_then(|a| a.0.thd()),
        thd_contact_force_percent: analysed.as_ref().and_then(|a| a.1.thd()),
        harmonics_db: analysed.as_ref().map(|a| a.0.harmonics_db.clone()),
        subharmonic_db: analysed.as_ref().map(|a| a.0.subharmonic_db),
        periodicity: analysed.as_ref().map(|a| match a.0.period_multiple {
            Some(1) => "T".to_string(),
            Some(m) => format!("{m}T"),
            None => "none".to_string(),
        }),
        distortion_window_s: analysed.as_ref().map(|a| a.2),
        audio: None,
    }
}
