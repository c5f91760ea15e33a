//! The middle step of the time-domain jobs: one integration watched by the job's own observer
//! and by what the user asked for (the MCAP recording, a progress bar, Ctrl-C). The recording
//! is always finished: with the job's summary after a run that completed (the job does that,
//! once it has summarized), with an `interrupted` or `error` event and a short summary here
//! otherwise, so a failed or interrupted run leaves a valid recording of everything simulated.

use crate::interrupt::Interrupt;
use crate::record::{
    progress::Progress, summary::Summary, Attachment, McapRecorder, RecordOptions, SceneOptions,
};
use crate::scenario::{Case, ScenarioSet};
use crate::system::{state::N, Driven};
use crate::transient::TransientError;
use crate::transient::{simulate, Event, Method, Observer, Sample, Settings, Stats, Tee};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// How a run is watched from outside.
#[derive(Default, Clone, Copy)]
pub struct RunOptions<'a> {
    /// When set, the run stops at the next step, leaving a finished recording.
    pub interrupt: Interrupt<'a>,
    /// Show progress bars (after a second of wall time, on a terminal), grouped here.
    pub progress: Option<&'a indicatif::MultiProgress>,
    /// Audio runs: write the stapes velocity (nonlinear and linear) as a float WAV here
    /// (with several cases, the case's label appended).
    pub wav_out: Option<&'a Path>,
    /// Whether the run is the scenario's only case (then `wav_out` is the file itself).
    pub single_case: bool,
}

/// Stops the run when the interrupt is raised.
struct InterruptOn<'a>(Interrupt<'a>);

impl<const M: usize> Observer<M> for InterruptOn<'_> {
    fn sample(&mut self, _s: &Sample<M>) {}
    fn event(&mut self, _e: &Event) {}
    fn keep_going(&mut self) -> bool {
        !self.0.raised()
    }
}

/// A recording to write.
pub struct Recording<'a> {
    /// The file.
    pub path: &'a Path,
    /// The scenario's text (attached to the recording).
    pub scenario_text: &'a str,
    /// The other files the recording carries ([`attachments`]).
    pub attachments: Vec<Attachment>,
    /// Metadata ([`metadata`]).
    pub metadata: BTreeMap<String, String>,
    /// Record every m-th grid sample (the driver samples m times as densely for an analysis).
    pub record_every: u64,
    /// Start time and `/scene` ([`record_options`]).
    pub options: RecordOptions,
}

/// The recording options of `case` (its `[recording]` table) for a run sampled every
/// `settings.sample_dt_s` of which every `record_every`-th sample is recorded: `/scene` frames
/// are recorded samples, as close to the wanted rate as the recording allows.
pub fn record_options(case: &Case, settings: &Settings, record_every: u64) -> RecordOptions {
    let r = &case.scenario.recording;
    let scene = r.scene.then(|| {
        let rate = r.scene_rate_for_hz(&case.scenario.excitation);
        let record_every = record_every.max(1);
        let grid = ((1.0 / rate) / settings.sample_dt_s).round().max(1.0) as u64;
        SceneOptions {
            every: grid.div_ceil(record_every) * record_every,
            exaggeration: r.scene_exaggeration,
        }
    });
    RecordOptions {
        start_ns: r.start_time_unix_s.saturating_mul(1_000_000_000),
        scene,
        encoding: match r.encoding {
            crate::scenario::types::RecordingEncoding::Protobuf => {
                crate::record::Encoding::Protobuf
            }
            crate::scenario::types::RecordingEncoding::Json => crate::record::Encoding::Json,
        },
        compression: match r.compression {
            crate::scenario::types::RecordingCompression::Zstd => crate::record::Compression::Zstd,
            crate::scenario::types::RecordingCompression::None => crate::record::Compression::None,
        },
    }
}

/// The metadata every recording of a case carries: the rwsim version and the git revision it
/// was built from, the platform, the solver and its tolerances, the case, the scenario file
/// and the `--set` arguments (a JSON list; with the attached scenario text they rerun the
/// case, [`super::verify`]), plus the job's `extra` entries.
pub fn metadata(
    set: &ScenarioSet,
    case: &Case,
    method: Method,
    extra: &[(&str, String)],
) -> BTreeMap<String, String> {
    let t = &case.scenario.transient;
    [
        ("rwsim_version", env!("CARGO_PKG_VERSION").to_string()),
        ("git_revision", env!("RWSIM_GIT_REVISION").to_string()),
        (
            "platform",
            format!("{}-{}", std::env::consts::ARCH, std::env::consts::OS),
        ),
        (
            "set_args",
            serde_json::to_string(&set.overrides).expect("strings encode"),
        ),
        ("solver", method.solver_text().to_string()),
        ("rtol", t.rtol.to_string()),
        ("atol_m", t.atol_m.to_string()),
        ("case", case.label.clone()),
        ("scenario_file", set.file.clone()),
        (
            "start_time_unix_s",
            case.scenario.recording.start_time_unix_s.to_string(),
        ),
    ]
    .into_iter()
    .chain(case.validated.sound.iter().flat_map(|s| {
        [
            ("sound_file", s.file.clone()),
            ("sound_sha256", s.sha256.clone()),
        ]
    }))
    .chain(extra.iter().cloned())
    .map(|(k, v)| (k.to_string(), v))
    .collect()
}

/// The files a recording of `case` carries besides its scenario: the WAV file of an audio
/// excitation, whole, as `sound/<excitation.file>` (its SHA-256 is in the metadata,
/// `sound_sha256`).
pub fn attachments(case: &Case) -> Vec<Attachment> {
    case.validated
        .sound
        .iter()
        .map(|s| Attachment {
            name: crate::audio::attachment_name(&s.file),
            media_type: "audio/wav".into(),
            data: s.file_bytes.clone(),
        })
        .collect()
}

/// A file a case writes: its recording, or its `--wav-out` sound.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CaseFile {
    /// The MCAP recording (`run.mcap` where no name is given).
    Recording,
    /// The stapes velocity WAV of an audio run (`stapes.wav` where no name is given).
    Wav,
}

/// The path of a case's file: `out` itself for a single case, else `out`'s stem, the case's
/// label as a slug ([`crate::scenario::load::label_slug`]) and the file's extension
/// (`<stem>-<slug>.mcap`).
pub fn case_file(out: &Path, label: &str, single: bool, file: CaseFile) -> PathBuf {
    if single {
        return out.to_path_buf();
    }
    let (default_stem, ext) = match file {
        CaseFile::Recording => ("run", "mcap"),
        CaseFile::Wav => ("stapes", "wav"),
    };
    let slug = crate::scenario::load::label_slug(label);
    let stem = out
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or(default_stem);
    out.with_file_name(format!("{stem}-{slug}.{ext}"))
}

/// How a watched run ended early.
#[derive(Debug, thiserror::Error)]
pub enum WatchError {
    /// Stopped by the user (Ctrl-C) at `t_s`; the recording is finished up to there.
    #[error("interrupted at t = {t_s} s")]
    Interrupted {
        /// Simulated time reached \[s\].
        t_s: f64,
    },
    /// The recording's path was refused (not a recording, a link, being written by another
    /// process): bad input, nothing was run.
    #[error("{0}")]
    Refused(String),
    /// The recording could not be created, or the integration failed (the message says
    /// where the recording of everything up to the failure was kept).
    #[error("{0}")]
    Failed(String),
}

/// The message of a run stopped by `e`, its recording (if any) finished with an error event
/// and a failed summary at the time reached, and the message saying where the recording of
/// everything `upto` was kept.
fn stopped(
    recorder: Option<McapRecorder>,
    path: Option<&str>,
    e: &TransientError,
    upto: &str,
) -> String {
    let (msg, t_s) = (e.to_string(), e.t_s());
    match (recorder, path) {
        (Some(mut r), Some(path)) => {
            r.error(t_s, &msg);
            let _ = r.finish(t_s, Summary::failed(t_s, &msg));
            format!("{msg} (recording of everything {upto} kept in {path})")
        }
        _ => msg,
    }
}

/// A run that completed: its statistics and the recorder, open for the job's summary.
pub struct Watched {
    /// Steps and segments.
    pub stats: Stats,
    /// The recorder, if the run was recorded; finish it with the summary.
    pub recorder: Option<McapRecorder>,
}

/// Integrates `sys` from its model's initial state and modes to `settings.t_end_s`, handing
/// the trajectory to `job`, to the recording (if any), to a progress bar and to the Ctrl-C
/// flag, as `options` say.
pub fn simulate_watched(
    sys: &Driven<'_>,
    settings: &Settings,
    label: &str,
    recording: Option<Recording<'_>>,
    job: &mut dyn Observer<N>,
    options: RunOptions<'_>,
) -> Result<Watched, WatchError> {
    let tm = sys.tm;
    let path = recording.as_ref().map(|r| r.path.display().to_string());
    let mut recorder = match recording {
        Some(r) => Some(
            McapRecorder::create(
                r.path,
                tm,
                (r.scenario_text, &r.attachments),
                r.metadata,
                r.record_every,
                r.options,
            )
            .map_err(|e| match e.refused {
                true => WatchError::Refused(e.to_string()),
                false => WatchError::Failed(e.to_string()),
            })?,
        ),
        None => None,
    };
    let mut progress = options
        .progress
        .map(|m| Progress::new(label, settings.t_end_s, Some(m)));
    let mut stop = Some(InterruptOn(options.interrupt));
    let mut observers: Vec<&mut dyn Observer<N>> = Vec::new();
    if let Some(r) = recorder.as_mut() {
        observers.push(r);
    }
    observers.push(job);
    if let Some(p) = progress.as_mut() {
        observers.push(p);
    }
    if let Some(s) = stop.as_mut() {
        observers.push(s);
    }
    let result = simulate(
        sys,
        tm.initial,
        tm.initial_modes(),
        settings,
        &mut Tee(observers),
    );
    if let Some(p) = &progress {
        p.finish();
    }
    if let (Ok(_), Some(r)) = (&result, recorder.as_mut()) {
        r.ended();
    }
    match result {
        Ok(stats) => Ok(Watched { stats, recorder }),
        Err(TransientError::Interrupted { t_s }) => {
            if let Some(mut r) = recorder {
                r.interrupted(t_s);
                r.finish(t_s, Summary::interrupted(t_s))
                    .map_err(|e| WatchError::Failed(e.to_string()))?;
            }
            Err(WatchError::Interrupted { t_s })
        }
        // A limit of the case's `[limits]`: the user's bound, refused as bad input (exit 2)
        // like the estimate before the start; the recording holds the run up to there.
        Err(e @ TransientError::Limit { .. }) => Err(WatchError::Refused(stopped(
            recorder,
            path.as_deref(),
            &e,
            "up to there",
        ))),
        Err(e) => Err(WatchError::Failed(stopped(
            recorder,
            path.as_deref(),
            &e,
            "up to the failure",
        ))),
    }
}
