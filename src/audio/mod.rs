//! Real sound through the implant: a WAV file's span as the excitation, the force
//! an ideally fitted audio processor would drive ([`equivalent`]), and what the nonlinear ear
//! does to it against its linearization ([`bands`]: distortion per third octave).
//!
//! The sound is read once, at validation ([`Sound::load`]); the time-domain force is a
//! natural cubic spline through its samples ([`crate::math::spline`]), so the integrator sees a
//! C2 forcing whatever its step.

pub mod bands;
pub mod equivalent;
pub mod spectrum;
pub mod synth;
pub mod wav;

use std::f64::consts::PI;
use std::path::PathBuf;
pub use wav::WavError;

/// Reference sound pressure of dB SPL \[Pa\].
pub const P_REF_PA: f64 = 20e-6;

/// Where the sound files a scenario names are read from.
#[derive(Debug, Clone, PartialEq)]
pub enum SoundFiles {
    /// From the file system, relative paths from this folder (the scenario's).
    Folder(PathBuf),
    /// Only from these files, by the name the scenario gives them (a recording's attachments,
    /// for `rwsim verify`): the name is a key, never opened; a name that is not among them is
    /// refused (and one that is absolute or leaves its folder says so), and nothing is read
    /// from the file system.
    Attached(std::collections::BTreeMap<String, std::sync::Arc<Vec<u8>>>),
}

/// A sound as the scenario selects it: one span of one channel (or the mean of the channels)
/// of a WAV file, at full scale 1.
#[derive(Debug, Clone, PartialEq)]
pub struct Sound {
    /// The file as the scenario names it.
    pub file: String,
    /// Where it was read from (relative paths are taken from the scenario's folder; for an
    /// attached sound, the attachment's name).
    pub path: PathBuf,
    /// The WAV file's bytes as read, for the recording to carry (so that its rerun needs no
    /// file outside it).
    pub file_bytes: std::sync::Arc<Vec<u8>>,
    /// The SHA-256 of [`Sound::file_bytes`], in lowercase hex.
    pub sha256: String,
    /// The span's samples, before the fades \[-\].
    pub samples: Vec<f64>,
    /// Sampling rate \[Hz\].
    pub sample_rate_hz: f64,
    /// Channel (1-based) or None for the mean of all channels.
    pub channel: Option<usize>,
    /// Channels in the file.
    pub channels: usize,
    /// The file's sample format.
    pub format: String,
    /// Start of the span in the file \[s\].
    pub start_s: f64,
    /// Fade-in and fade-out length \[s\].
    pub ramp_s: f64,
    /// RMS of the span before the fades \[-\] (> 0).
    pub rms: f64,
}

/// The name of the attachment that carries the sound file `file` in a recording:
/// `sound/` and the file's path with every component that would leave `sound/` encoded, so
/// that no reader that unpacks attachments as files writes outside a folder: `..` as `%2E%2E`,
/// a root as `%2F`, and `%` itself as `%25` (`../samples/a.wav` is
/// `sound/%2E%2E/samples/a.wav`).
pub fn attachment_name(file: &str) -> String {
    format!("sound/{}", attachment_key(file))
}

/// [`attachment_name`] without its `sound/`: the key of the sound among a recording's sounds
/// ([`attached`]).
fn attachment_key(file: &str) -> String {
    use std::path::Component;
    let parts: Vec<String> = std::path::Path::new(file)
        .components()
        .map(|c| match c {
            Component::ParentDir => "%2E%2E".to_string(),
            Component::RootDir | Component::Prefix(_) => "%2F".to_string(),
            Component::CurDir => ".".to_string(),
            Component::Normal(s) => s.to_string_lossy().replace('%', "%25"),
        })
        .collect();
    parts.join("/")
}

/// The sound `file` (as a scenario names it) among a recording's sounds, keyed by their
/// attachment names without `sound/`: under its encoded name ([`attachment_name`]), or under
/// the plain name that recordings made before the encoding carry.
pub fn attached<'a>(
    sounds: &'a std::collections::BTreeMap<String, std::sync::Arc<Vec<u8>>>,
    file: &str,
) -> Option<&'a std::sync::Arc<Vec<u8>>> {
    sounds
        .get(&attachment_key(file))
        .or_else(|| sounds.get(file))
}

/// SHA-256 of `bytes`, lowercase hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

impl Sound {
    /// Reads the span (`duration_s` None: to the end of the file) of `file` from `files`,
    /// checking what a run needs: samples, the span inside the file, finite values, a
    /// non-silent span, fades that fit.
    pub fn load(
        files: &SoundFiles,
        file: &str,
        channel: Option<usize>,
        start_s: f64,
        duration_s: Option<f64>,
        ramp_s: f64,
    ) -> Result<Self, WavError> {
        let (path, bytes) = match files {
            SoundFiles::Folder(folder) => {
                let path = folder.join(file);
                let bytes = std::sync::Arc::new(wav::read_file(&path)?);
                (path, bytes)
            }
            // The name is only a key into the attachments: nothing is opened, so no path can
            // reach outside the recording. One that is not attached is refused, and one that is
            // absolute or leaves the folder says so.
            SoundFiles::Attached(attached) => {
                let bytes = match self::attached(attached, file) {
                    Some(b) => b.clone(),
                    None => {
                        crate::files::inside_folder(file).map_err(WavError::Outside)?;
                        return Err(WavError::NotAttached);
                    }
                };
                (PathBuf::from(attachment_name(file)), bytes)
            }
        };
        let span = wav::read_span_bytes(&bytes, channel, start_s, duration_s)?;
        let n = span.samples.len() as f64;
        let rms = (span.samples.iter().map(|v| v * v).sum::<f64>() / n).sqrt();
        if rms == 0.0 {
            return Err(WavError::NotWav(
                "the span is silent (all samples 0)".into(),
            ));
        }
        Ok(Self {
            file: file.to_string(),
            path,
            sha256: sha256_hex(&bytes),
            file_bytes: bytes,
            samples: span.samples,
            sample_rate_hz: span.sample_rate_hz,
            channel,
            channels: span.channels,
            format: span.format,
            start_s,
            ramp_s,
            rms,
        })
    }

    /// The span's length, samples / rate \[s\].
    pub fn duration_s(&self) -> f64 {
        self.samples.len() as f64 / self.sample_rate_hz
    }

    /// The time of the last sample, (n - 1) / rate: where a run of this sound ends \[s\].
    pub fn t_end_s(&self) -> f64 {
        (self.samples.len() - 1) as f64 / self.sample_rate_hz
    }

    /// The fade window at sample k (see [`fade`]).
    pub fn fade(&self, k: usize) -> f64 {
        fade(k as f64 / self.sample_rate_hz, self.t_end_s(), self.ramp_s)
    }

    /// The samples with the fades applied \[-\].
    pub fn faded(&self) -> Vec<f64> {
        self.samples
            .iter()
            .enumerate()
            .map(|(k, v)| v * self.fade(k))
            .collect()
    }

    /// The channel as text: "1", "2", ... or "mean".
    pub fn channel_text(&self) -> String {
        self.channel.map_or("mean".into(), |c| c.to_string())
    }
}

/// The fade window of a span of length T with ramps T_r: w = sin^2(pi t / (2 T_r)) for
/// t < T_r, sin^2(pi (T - t) / (2 T_r)) for t > T - T_r, 1 between (T_r = 0: no fade).
pub fn fade(t_s: f64, end_s: f64, ramp_s: f64) -> f64 {
    if ramp_s <= 0.0 {
        return 1.0;
    }
    let edge = t_s.min(end_s - t_s).max(0.0);
    if edge >= ramp_s {
        1.0
    } else {
        (PI * edge / (2.0 * ramp_s)).sin().powi(2)
    }
}

/// The RMS sound pressure of a level \[Pa\]: p = 20 uPa 10^(L / 20).
pub fn rms_pressure_pa(level_db_spl: f64) -> f64 {
    P_REF_PA * 10f64.powf(level_db_spl / 20.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fade_rises_and_falls_as_sin_squared() {
        assert_eq!(fade(0.0, 1.0, 0.1), 0.0);
        assert_eq!(fade(1.0, 1.0, 0.1), 0.0);
        assert!((fade(0.05, 1.0, 0.1) - 0.5).abs() < 1e-12);
        assert!((fade(0.95, 1.0, 0.1) - 0.5).abs() < 1e-12);
        assert_eq!(fade(0.5, 1.0, 0.1), 1.0);
        assert_eq!(fade(0.0, 1.0, 0.0), 1.0);
        // 94 dB SPL is 1 Pa RMS.
        assert!((rms_pressure_pa(93.979_400_086_720_37) - 1.0).abs() < 1e-12);
    }
}
