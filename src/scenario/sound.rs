//! The sound of an audio excitation, read when its scenario is loaded and checked against it.

use super::types::Scenario;
use super::validate::RuleViolation;
use crate::audio::SoundFiles;

/// Reads the sound of an audio excitation (from `sounds`: the scenario's folder, or a
/// recording's attachments) and checks it against the scenario: samples in the span, finite,
/// not silent, a rate of at least twice the band's upper edge, fades of at most half the span.
pub(super) fn load_sound(
    sounds: &SoundFiles,
    s: &Scenario,
) -> Result<crate::audio::Sound, RuleViolation> {
    use crate::audio::{Sound, WavError};
    let x = &s.excitation;
    let file = x
        .file
        .clone()
        .expect("validated: an audio excitation names its file");
    let shown = format!("\"{file}\"");
    let sound =
        Sound::load(sounds, &file, x.channel, x.start_s, x.duration_s, x.ramp_s).map_err(|e| {
            let key = match e {
                WavError::Channel { .. } => "excitation.channel",
                WavError::Span { .. } if x.duration_s.is_some() => "excitation.duration_s",
                WavError::Span { .. } => "excitation.start_s",
                _ => "excitation.file",
            };
            let value = match key {
                "excitation.channel" => x.channel.map_or(String::new(), |c| c.to_string()),
                "excitation.duration_s" => x.duration_s.map_or(String::new(), |d| d.to_string()),
                "excitation.start_s" => x.start_s.to_string(),
                _ => shown.clone(),
            };
            let allowed = match (&e, sounds) {
                (WavError::Missing, SoundFiles::Folder(folder)) => format!(
                    "an existing WAV file: {} does not exist",
                    folder.join(&file).display()
                ),
                (_, SoundFiles::Folder(folder)) => format!(
                    "a span of a readable sound ({}): {e}",
                    folder.join(&file).display()
                ),
                (_, SoundFiles::Attached(_)) => format!("a sound attached to the recording: {e}"),
            };
            RuleViolation::new(key, value, allowed)
        })?;
    let upper = s.analysis.band_hz[1];
    if sound.sample_rate_hz < 2.0 * upper {
        return Err(RuleViolation::new(
            "excitation.file",
            shown,
            format!(
                "a sample rate of at least 2 x analysis.band_hz[1] = {} Hz (the file has {} Hz): resample the sound, or lower analysis.band_hz",
                2.0 * upper,
                sound.sample_rate_hz
            ),
        ));
    }
    if 2.0 * x.ramp_s > sound.duration_s() {
        return Err(RuleViolation::new(
            "excitation.ramp_s",
            x.ramp_s,
            format!(
                "at most half the span, {} s (the span lasts {} s)",
                sound.duration_s() / 2.0,
                sound.duration_s()
            ),
        ));
    }
    Ok(sound)
}
