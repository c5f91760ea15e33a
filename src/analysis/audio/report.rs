//! What an audio run reports: lift-off count, flight time and its share of the span, the
//! largest gap and the times of the first and the worst lift-off (the flight with the largest
//! gap), the linear model's smallest contact force, and the distortion of the stapes
//! displacement against the linearized ear under the same force ([`crate::audio::bands`]).
//! The samples are those of the run's grid, one per sample of the sound.

use super::drive::Drive;
use crate::audio::bands::{self, Distortion};
use crate::audio::equivalent::FilterReport;
use crate::audio::{wav, Sound};
use crate::linear::discrete::Trace;
use crate::scenario::types::AudioDrive;
use crate::scenario::Case;
use crate::system::{state::*, Mode, RWM};
use crate::transient::{Event, EventKind, Observer, Sample, Stats};
use serde::Serialize;
use std::path::Path;

/// One flight of the housing off the RWM.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Flight {
    start_s: f64,
    end_s: Option<f64>,
    max_gap_m: f64,
}

/// Collects what the report needs, one value per grid sample.
#[derive(Debug, Default)]
pub struct AudioWatch {
    i_h: f64,
    y_s: Vec<f64>,
    v_s: Vec<f64>,
    in_flight: Vec<bool>,
    flights: Vec<Flight>,
}

impl AudioWatch {
    /// A watch for an ear with hydraulic ratio `i_h` and `n` samples.
    pub fn new(i_h: f64, n: usize) -> Self {
        Self {
            i_h,
            y_s: Vec::with_capacity(n),
            v_s: Vec::with_capacity(n),
            in_flight: Vec::with_capacity(n),
            flights: Vec::new(),
        }
    }
}

impl Observer<N> for AudioWatch {
    fn sample(&mut self, s: &Sample<N>) {
        let c = &s.contacts[RWM];
        if c.mode == Mode::Separated {
            if let Some(f) = self.flights.last_mut().filter(|f| f.end_s.is_none()) {
                f.max_gap_m = f.max_gap_m.max(c.gap_m);
            }
        }
        if s.grid_index.is_some() {
            self.y_s.push(s.x[CF] / self.i_h);
            self.v_s.push(s.x[V_CF] / self.i_h);
            self.in_flight.push(c.mode == Mode::Separated);
        }
    }
    fn event(&mut self, e: &Event) {
        if e.contact != "rwm" {
            return;
        }
        match e.kind {
            EventKind::LiftOff => self.flights.push(Flight {
                start_s: e.t_s,
                end_s: None,
                max_gap_m: 0.0,
            }),
            EventKind::Contact => {
                if let Some(f) = self.flights.last_mut().filter(|f| f.end_s.is_none()) {
                    f.end_s = Some(e.t_s);
                }
            }
            EventKind::Impact => {}
        }
    }
}

/// The audio part of a run's result.
#[derive(Debug, Clone, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct AudioReport {
    /// The sound file as the scenario names it.
    pub file: String,
    /// Its channel ("1", "2", ...) or "mean".
    pub channel: String,
    /// The sound's sampling rate, also the run's analysis grid \[Hz\].
    pub sample_rate_hz: f64,
    /// Start of the span in the file \[s\].
    pub start_s: f64,
    /// Length of the span \[s\].
    pub duration_s: f64,
    /// Fade-in and fade-out \[s\].
    pub ramp_s: f64,
    /// "equivalent", "force" or "voltage".
    pub drive: String,
    /// The sound's level at the ear, RMS of the span \[dB SPL\] (drive "equivalent").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub level_db_spl: Option<f64>,
    /// Peak actuator force \[N\].
    pub peak_force_n: f64,
    /// RMS actuator force over the span \[N\].
    pub rms_force_n: f64,
    /// The equivalent drive's filter and its error against the model.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub filter: Option<FilterReport>,
    /// Lift-offs of the housing from the RWM.
    pub lift_off_count: usize,
    /// Total time off the RWM \[s\].
    pub flight_time_s: f64,
    /// Flight time over the span's length \[-\].
    pub flight_fraction: f64,
    /// Largest gap \[m\].
    pub max_gap_m: f64,
    /// First lift-off \[s\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_lift_off_s: Option<f64>,
    /// Lift-off of the flight with the largest gap \[s\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub worst_lift_off_s: Option<f64>,
    /// Smallest contact force of the linearized ear under the same force \[N\] (negative:
    /// the linear model predicts lift-off).
    pub linear_min_contact_force_n: f64,
    /// Distortion of the stapes displacement against the linearized ear.
    pub distortion: Distortion,
    /// Rate of the recording's `/state` \[Hz\] (every m-th sample of the sound's rate).
    pub recording_rate_hz: f64,
    /// The longest integrator step \[s\] (against the sound's sample interval).
    pub longest_step_s: f64,
    /// The stapes-velocity WAV (`--wav-out`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wav_out: Option<String>,
}

/// The report of a completed audio run, and the stapes velocities (nonlinear, linear) \[m/s\];
/// `lin` is the drive's linear reference ([`super::drive::linear_reference`]), computed by the
/// caller (beside the integration).
pub fn report(
    case: &Case,
    sound: &Sound,
    (drive, lin): (&Drive, &Trace),
    watch: &AudioWatch,
    stats: &Stats,
    t_end_s: f64,
    record_every: u64,
) -> (AudioReport, Vec<f64>, Vec<f64>) {
    let fs = sound.sample_rate_hz;
    let n = watch.y_s.len().min(lin.y_s_m.len());
    let distortion = bands::distortion(
        &watch.y_s[..n],
        &lin.y_s_m[..n],
        &watch.in_flight[..n],
        fs,
        case.validated.band_hz,
    );
    let flight_time_s: f64 = watch
        .flights
        .iter()
        .map(|f| f.end_s.unwrap_or(t_end_s) - f.start_s)
        .sum();
    let worst = watch
        .flights
        .iter()
        .max_by(|a, b| a.max_gap_m.total_cmp(&b.max_gap_m));
    let force = &drive.force;
    let rms_force_n = {
        let w = &force.waveform;
        let sum: f64 = (0..w.len()).map(|k| w.value(k as f64 * w.h).powi(2)).sum();
        force.scale * (sum / w.len() as f64).sqrt()
    };
    let x = &case.scenario.excitation;
    let r = AudioReport {
        file: sound.file.clone(),
        channel: sound.channel_text(),
        sample_rate_hz: fs,
        start_s: sound.start_s,
        duration_s: sound.duration_s(),
        ramp_s: sound.ramp_s,
        drive: match x.drive {
            AudioDrive::Equivalent => "equivalent",
            AudioDrive::Force => "force",
            AudioDrive::Voltage => "voltage",
        }
        .to_string(),
        level_db_spl: drive.level_db_spl,
        peak_force_n: force.scale * force.peak,
        rms_force_n,
        filter: drive.filter.clone(),
        lift_off_count: watch.flights.len(),
        flight_time_s,
        flight_fraction: flight_time_s / sound.duration_s(),
        max_gap_m: worst.map_or(0.0, |f| f.max_gap_m),
        first_lift_off_s: watch.flights.first().map(|f| f.start_s),
        worst_lift_off_s: worst.map(|f| f.start_s),
        linear_min_contact_force_n: lin.lambda_n.iter().copied().fold(f64::INFINITY, f64::min),
        distortion,
        recording_rate_hz: fs / record_every as f64,
        longest_step_s: stats.max_step_s,
        wav_out: None,
    };
    (r, watch.v_s[..n].to_vec(), lin.v_s_m_per_s[..n].to_vec())
}

/// Writes the stapes velocities as a 2-channel float WAV at `fs` (channel 1 nonlinear,
/// channel 2 linear), both divided by one scale (the larger peak over 0.9), and a JSON file
/// beside it (`FILE.json`) with the scale and what the channels hold. Returns the scale
/// \[m/s per full scale\].
pub fn write_velocity_wav(
    path: &Path,
    fs: f64,
    nonlinear: &[f64],
    linear: &[f64],
    case_label: &str,
    scenario_file: &str,
) -> std::io::Result<f64> {
    let peak = nonlinear
        .iter()
        .chain(linear)
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let scale = if peak > 0.0 { peak / 0.9 } else { 1.0 };
    let to32 = |v: &[f64]| -> Vec<f32> { v.iter().map(|x| (x / scale) as f32).collect() };
    let (a, b) = (to32(nonlinear), to32(linear));
    let comment = format!(
        "rwsim stapes velocity, case {case_label} of {scenario_file}: channel 1 nonlinear, channel 2 linearized ear; 1.0 full scale = {scale:e} m/s"
    );
    wav::write_float(
        path,
        fs.round() as u32,
        &[&a, &b],
        "stapes velocity",
        &comment,
    )?;
    let side = serde_json::json!({
        "file": path.display().to_string(),
        "what": "stapes velocity v_s (deviation from the preloaded equilibrium)",
        "channels": ["nonlinear (rwsim time-domain engine)", "linearized ear under the same force"],
        "unit": "m/s",
        "scale_m_per_s_per_full_scale": scale,
        "sample_rate_hz": fs,
        "case": case_label,
        "scenario_file": scenario_file,
    });
    let mut json_path = path.as_os_str().to_owned();
    json_path.push(".json");
    crate::files::write_atomic_bytes(
        &std::path::PathBuf::from(json_path),
        (serde_json::to_string_pretty(&side).expect("json") + "\n").as_bytes(),
    )
    .map_err(|e| std::io::Error::other(e.to_string()))?;
    Ok(scale)
}
