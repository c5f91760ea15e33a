//! The jobs' sections: the actuator excitation and the integrator of a time-domain run, the
//! probes of a creep hold.
use serde::{Deserialize, Serialize};

/// Waveform of the actuator force F_e(t).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ExcitationKind {
    /// F_e = A w(t) sin(2 pi f t), w a sin^2 ramp over `ramp_periods`.
    Sine,
    /// Linear chirp from `frequency_hz` to `chirp_end_hz` over `duration_s`, with the ramp.
    Chirp,
    /// F_e = A for t >= `step_time_s`, else 0.
    Step,
    /// No excitation (F_e = 0): a hold, e.g. for creep.
    None,
    /// A span of a WAV file (`file`), driven as `drive` says.
    Audio,
}

/// How a sound becomes the actuator force (`kind = "audio"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AudioDrive {
    /// The force that moves the implanted ear's stapes as the normal ear's would move for the
    /// sound at `level_db_spl` (an ideally fitted audio processor, [`crate::audio::equivalent`]).
    Equivalent,
    /// The waveform scaled to a peak of `amplitude_n`.
    Force,
    /// The waveform scaled to a peak of `amplitude_v`, times k_UF.
    Voltage,
}

/// Actuator excitation. The amplitude A is given by exactly one of `amplitude_n`,
/// `amplitude_v` (times k_UF), `amplitude_l_eq_db` (the force giving that equivalent level at
/// `frequency_hz`) or `amplitude_fraction_of_fe_ad` (times F_e,ad at `frequency_hz`); with none
/// given, 1.1 F_e,ad.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExcitationSpec {
    /// Waveform: "sine" (default), "chirp", "step" or "none".
    pub kind: ExcitationKind,
    /// Frequency f \[Hz\] (sine; chirp start; F_e,ad and L_eq of the amplitude refer to it).
    pub frequency_hz: f64,
    /// Chirp end frequency \[Hz\].
    pub chirp_end_hz: f64,
    /// Ramp length \[periods of `frequency_hz`\] (sine and chirp).
    pub ramp_periods: f64,
    /// Periods simulated after the ramp (sine: duration = (ramp_periods + periods) / f).
    pub periods: f64,
    /// Simulated duration \[s\]: required for chirp, step and none; for a sine it overrides
    /// the periods.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
    /// Time of the force step \[s\].
    pub step_time_s: f64,
    /// Amplitude \[N\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub amplitude_n: Option<f64>,
    /// Amplitude \[V\] (force = k_UF times this).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub amplitude_v: Option<f64>,
    /// Amplitude as an equivalent level at f \[dB SPL\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub amplitude_l_eq_db: Option<f64>,
    /// Amplitude as a fraction of F_e,ad at f \[-\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub amplitude_fraction_of_fe_ad: Option<f64>,
    /// Audio: the WAV file (relative paths from the scenario's folder).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// Audio: the channel, counted from 1; absent: the mean of all channels.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub channel: Option<usize>,
    /// Audio: start of the span in the file \[s\].
    pub start_s: f64,
    /// Audio: length of the sin^2 fade-in and fade-out \[s\].
    pub ramp_s: f64,
    /// Audio: level of the sound at the ear, the RMS of the span \[dB SPL\] (drive
    /// "equivalent").
    pub level_db_spl: f64,
    /// Audio: "equivalent" (default), "force" or "voltage".
    pub drive: AudioDrive,
}

impl Default for ExcitationSpec {
    fn default() -> Self {
        Self {
            kind: ExcitationKind::Sine,
            frequency_hz: 1000.0,
            chirp_end_hz: 4000.0,
            ramp_periods: 30.0,
            periods: 90.0,
            duration_s: None,
            step_time_s: 0.0,
            amplitude_n: None,
            amplitude_v: None,
            amplitude_l_eq_db: None,
            amplitude_fraction_of_fe_ad: None,
            file: None,
            channel: None,
            start_s: 0.0,
            ramp_s: 0.01,
            level_db_spl: 70.0,
            drive: AudioDrive::Equivalent,
        }
    }
}

impl ExcitationSpec {
    /// Simulated duration \[s\]: `duration_s`, or for a sine without it (ramp + periods) / f.
    /// (An audio run lasts its span, [`crate::audio::Sound::t_end_s`].)
    pub fn duration_s(&self) -> f64 {
        match (self.kind, self.duration_s) {
            (_, Some(d)) => d,
            (ExcitationKind::Sine, None) => (self.ramp_periods + self.periods) / self.frequency_hz,
            // Validation requires a duration for the other kinds; one period as a last resort.
            (_, None) => 1.0 / self.frequency_hz,
        }
    }
    /// The highest frequency of the waveform \[Hz\] (a chirp's larger end).
    pub fn highest_frequency_hz(&self) -> f64 {
        match self.kind {
            ExcitationKind::Chirp => self.frequency_hz.max(self.chirp_end_hz),
            _ => self.frequency_hz,
        }
    }
}

impl TransientSpec {
    /// The recording rate of a run of `x` \[Hz\]: `sample_rate_hz`, else
    /// `samples_per_period` of the excitation's highest frequency (audio:
    /// [`AUDIO_RECORDING_RATE_HZ`]).
    pub fn sample_rate_for_hz(&self, x: &ExcitationSpec) -> f64 {
        self.sample_rate_hz.unwrap_or(match x.kind {
            ExcitationKind::Audio => AUDIO_RECORDING_RATE_HZ,
            _ => self.samples_per_period * x.highest_frequency_hz(),
        })
    }
}

pub use crate::system::PreloadSetup;
pub use crate::transient::Method;

/// The integration method a scenario asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MethodSpec {
    /// Per segment: the explicit core where a segment is not stiff (vern65 for a smooth input
    /// at rtol <= 1e-7, else tsit45: `Explicit::for_run` in `transient/method.rs`), an implicit
    /// method where it is, decided from the spectral radius of the Jacobian against the step
    /// the implicit method would take ([`crate::transient::stiffness`]). The implicit one is
    /// BDF for oscillating excitations (sine, chirp: the default run takes a quarter of
    /// ESDIRK's time) and ESDIRK 3(4) for step, none and audio (a quasi-static hold takes about
    /// 200 times fewer steps: L-stable, no order limit from lightly damped modes). The ear is
    /// not stiff in contact or flight (|lambda|max = 1.6e4 1/s), so sine and audio runs go
    /// explicit, and long holds stay implicit (the steps, times and agreement it gives:
    /// docs/TIME_DOMAIN.md).
    Auto,
    /// BDF.
    Bdf,
    /// ESDIRK 3(4).
    Esdirk34,
    /// TR-BDF2.
    TrBdf2,
    /// Tsitouras 5(4), explicit (non-stiff runs only), on the stack.
    Tsit45,
    /// Verner 6(5), explicit (non-stiff runs only), on the stack.
    Vern65,
}

/// Integrator and contact settings of a time-domain run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TransientSpec {
    /// Integration method: "auto" (default: per segment the explicit core where it is not stiff,
    /// vern65 for a smooth input at rtol <= 1e-7, else tsit45; else bdf for sine and chirp,
    /// esdirk34 for step, none and audio), "bdf", "esdirk34", "tr_bdf2", "tsit45" or "vern65"
    /// (explicit).
    pub method: MethodSpec,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance of displacements \[m\] (velocities: times 2 pi 10 kHz; RWM branch: times 1000 N/m).
    pub atol_m: f64,
    /// Newton restitution coefficient e of the housing on the RWM (rigid contact), in \[0, 1\].
    pub restitution: f64,
    /// Impacts slower than this are plastic, ending impact accumulation \[m/s\].
    pub zeno_velocity_m_per_s: f64,
    /// Impacts sooner than this after the previous one are plastic, ending chatter \[s\].
    pub zeno_flight_s: f64,
    /// Samples per period of the excitation (of its highest frequency for a chirp).
    pub samples_per_period: f64,
    /// Sampling rate \[Hz\]; overrides `samples_per_period` (long holds want a low rate).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sample_rate_hz: Option<f64>,
    /// Preload set-up: "relaxed" (default) or "quick" (then the infeed is held and it creeps).
    pub preload_setup: PreloadSetup,
}

impl Default for TransientSpec {
    fn default() -> Self {
        Self {
            method: MethodSpec::Auto,
            rtol: 1e-8,
            atol_m: 1e-15,
            restitution: 0.0,
            zeno_velocity_m_per_s: 1e-7,
            zeno_flight_s: 1e-8,
            samples_per_period: 20.0,
            sample_rate_hz: None,
            preload_setup: PreloadSetup::Relaxed,
        }
    }
}

/// Probes of a long hold (`rwsim creep`): when to look, and at which frequencies to evaluate
/// the linearization about the current state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CreepSpec {
    /// Number of probes spread logarithmically from duration/1000 to the duration (plus one at
    /// t = 0), unless `probe_times_s` is given.
    pub probes: usize,
    /// Explicit probe times \[s\], increasing, within the duration.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub probe_times_s: Option<Vec<f64>>,
    /// Frequencies \[Hz\] of F_e,ad and L_eq,max at each probe.
    pub frequencies_hz: Vec<f64>,
    /// If given, a sine burst at the first frequency with this fraction of the F_e,ad at t = 0
    /// is run from each probe's state, to detect lift-off directly.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub burst_fraction_of_initial_fe_ad: Option<f64>,
    /// Periods of the burst after its ramp (the ramp is `excitation.ramp_periods`).
    pub burst_periods: f64,
}

impl Default for CreepSpec {
    fn default() -> Self {
        Self {
            probes: 12,
            probe_times_s: None,
            frequencies_hz: vec![500.0, 1000.0, 2000.0],
            burst_fraction_of_initial_fe_ad: None,
            burst_periods: 20.0,
        }
    }
}

/// Bounds on the work of one run: a run whose estimate exceeds them is refused before it
/// starts, with the estimate in the message. Raise them deliberately for a long run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LimitsSpec {
    /// Recorded samples of one run (duration x recording rate); about 250 bytes each in the
    /// recording.
    pub max_samples: u64,
    /// Integrator steps of one oscillating run, estimated at 250 per excitation period (the
    /// engine takes 110-250); any run stops at the step that passes it.
    pub max_steps: u64,
    /// `/scene` frames of one run (duration x frame rate, the frames taken from the recorded
    /// samples; their size and cost: docs/PERFORMANCE.md, "The viewer's channels").
    pub max_scene_frames: u64,
}

impl Default for LimitsSpec {
    fn default() -> Self {
        Self {
            max_samples: 10_000_000,
            max_steps: 200_000_000,
            max_scene_frames: 100_000,
        }
    }
}

/// What a recording holds beyond the trajectory, and its time axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RecordingSpec {
    /// Wall-clock time of t = 0 \[s since 1970-01-01 00:00 UTC, whole seconds\]: log_time is
    /// this plus the simulated time. 0 (the default, reproducible) makes log_time the simulated
    /// time, which viewers show as dates in January 1970.
    pub start_time_unix_s: u64,
    /// Adds the `/scene` channel (`foxglove.SceneUpdate`) that animates the chain in
    /// Foxglove's 3D panel.
    pub scene: bool,
    /// Frames of `/scene` per simulated second \[Hz\]; absent: 20 per excitation period for a
    /// sine or chirp (at its start frequency), 200 per second otherwise. Frames are taken from
    /// the recorded samples, so the rate is at most the recording's.
    pub scene_rate_hz: Option<f64>,
    /// Magnification of the displacements in `/scene` \[-\] (the bodies are drawn in
    /// millimetres, they move by nanometres to micrometres).
    pub scene_exaggeration: f64,
    /// The encoding of the dense channels (`/state`, `/contact`, `/excitation`, `/scene`):
    /// protobuf (the default) or JSON.
    pub encoding: RecordingEncoding,
    /// How the file's chunks are stored: zstd (the default) or uncompressed, which halves the
    /// writer thread's CPU for 2.2 times the bytes (docs/PERFORMANCE.md, "a sixth stop").
    pub compression: RecordingCompression,
}

/// How a recording's chunks are stored (`recording.compression`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RecordingCompression {
    /// zstd, MCAP's "zstd" chunks.
    #[default]
    Zstd,
    /// Uncompressed chunks.
    None,
}

impl RecordingCompression {
    /// Recording bytes per sample of `/state`, `/contact` and `/excitation`, an upper end of
    /// the default run's: zstd 215 bytes a sample (557 kB for 2 593 samples with its events),
    /// uncompressed 419 (1.09 MB).
    pub fn bytes_per_sample(self) -> f64 {
        match self {
            Self::Zstd => 250.0,
            Self::None => 450.0,
        }
    }
}

/// How a recording's dense channels are encoded (`recording.encoding`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RecordingEncoding {
    /// Protobuf, each channel with its FileDescriptorSet.
    #[default]
    Protobuf,
    /// JSON, each channel with its JSON schema.
    Json,
}

impl Default for RecordingSpec {
    fn default() -> Self {
        Self {
            start_time_unix_s: 0,
            scene: false,
            scene_rate_hz: None,
            scene_exaggeration: 1000.0,
            encoding: RecordingEncoding::Protobuf,
            compression: RecordingCompression::Zstd,
        }
    }
}

impl RecordingSpec {
    /// The frame rate of `/scene` for `excitation` \[Hz\] (see `scene_rate_hz`).
    pub fn scene_rate_for_hz(&self, excitation: &ExcitationSpec) -> f64 {
        self.scene_rate_hz.unwrap_or(match excitation.kind {
            ExcitationKind::Sine | ExcitationKind::Chirp => 20.0 * excitation.frequency_hz,
            ExcitationKind::Step | ExcitationKind::None | ExcitationKind::Audio => 200.0,
        })
    }
}

/// The recording rate of an audio run without `transient.sample_rate_hz` \[Hz\]: the run is
/// sampled at the sound's rate for its analyses, the recording thinned to about this.
pub const AUDIO_RECORDING_RATE_HZ: f64 = 4000.0;

/// Integrator steps per excitation period, the upper end measured (110-250).
pub const STEPS_PER_PERIOD: f64 = 250.0;
