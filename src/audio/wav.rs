//! WAV files in and out (the `hound` crate): a sound read as the span of one channel, or of
//! the mean of its channels, at full scale 1; float WAVs written with their metadata.
//!
//! Integer PCM of b bits is read as x = s / 2^(b-1) (so full scale is 1); float PCM as is.
//! Metadata goes into a RIFF `LIST`/`INFO` chunk after the samples (readers that do not know
//! it skip it): `ICMT` (comment), `ISFT` (software), `INAM` (title).

use std::io::{Seek, Write};
use std::path::Path;

/// What is wrong with a sound file (each names what is allowed).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WavError {
    /// The file does not exist.
    #[error("the file does not exist")]
    Missing,
    /// A recording's rerun names a path outside the recording's folder.
    #[error("{0} and is not attached: a rerun reads only the sounds its recording carries, never a file outside it")]
    Outside(#[source] crate::files::OutsideFolder),
    /// A recording's rerun names a sound the recording does not carry.
    #[error("the recording does not carry this sound (recordings made before sounds were attached cannot be rerun)")]
    NotAttached,
    /// Not readable, or not a WAV that `hound` can read.
    #[error("not a readable WAV file (PCM 8/16/24/32-bit integer or 32-bit float): {0}")]
    NotWav(String),
    /// The file holds no samples.
    #[error("the file holds no samples")]
    NoSamples,
    /// The channel asked for does not exist.
    #[error("channel {channel} asked for, the file has {channels} (channels count from 1)")]
    Channel {
        /// The channel asked for (1-based).
        channel: usize,
        /// Channels in the file.
        channels: usize,
    },
    /// The span is not inside the file.
    #[error("the span {start_s} s + {duration_s} s ends outside the file, which lasts {file_s} s")]
    Span {
        /// Start \[s\].
        start_s: f64,
        /// Duration \[s\].
        duration_s: f64,
        /// The file's length \[s\].
        file_s: f64,
    },
    /// A sample is NaN or infinite.
    #[error("sample {frame} (t = {t_s} s) of channel {channel} is not finite ({value})")]
    NonFinite {
        /// Frame index from the file's start.
        frame: usize,
        /// Its time \[s\].
        t_s: f64,
        /// Channel (1-based).
        channel: usize,
        /// The value.
        value: f32,
    },
}

/// The samples of one span of a WAV file.
#[derive(Debug, Clone, PartialEq)]
pub struct WavSpan {
    /// Samples at full scale 1 \[-\].
    pub samples: Vec<f64>,
    /// Sampling rate \[Hz\].
    pub sample_rate_hz: f64,
    /// Channels in the file.
    pub channels: usize,
    /// The file's format, e.g. "16-bit PCM" or "32-bit float".
    pub format: String,
    /// The file's length \[s\].
    pub file_s: f64,
}

/// Reads `duration_s` (None: to the end) from `start_s` of `path`, channel `channel`
/// (1-based; None: the mean of all channels). Only a regular file is read (a FIFO is refused).
pub fn read_span(
    path: &Path,
    channel: Option<usize>,
    start_s: f64,
    duration_s: Option<f64>,
) -> Result<WavSpan, WavError> {
    let bytes = read_file(path)?;
    read_span_bytes(&bytes, channel, start_s, duration_s)
}

/// The bytes of the WAV file `path`: a regular file of at most
/// [`crate::files::MAX_BINARY_BYTES`]; a missing file says that it does not exist.
pub fn read_file(path: &Path) -> Result<Vec<u8>, WavError> {
    crate::files::read_input(path, crate::files::MAX_BINARY_BYTES).map_err(|e| {
        if e.message == "does not exist" {
            WavError::Missing
        } else {
            WavError::NotWav(e.message)
        }
    })
}

/// [`read_span`] of a WAV file's bytes. Every length the file claims is bounded by its size
/// before anything is allocated: a data chunk that claims more frames than the bytes hold is
/// refused.
pub fn read_span_bytes(
    bytes: &[u8],
    channel: Option<usize>,
    start_s: f64,
    duration_s: Option<f64>,
) -> Result<WavSpan, WavError> {
    let mut r = hound::WavReader::new(std::io::Cursor::new(bytes))
        .map_err(|e| WavError::NotWav(e.to_string()))?;
    let spec = r.spec();
    let (nch, fs) = (spec.channels as usize, spec.sample_rate as f64);
    let frames = r.duration() as usize;
    check_layout(&spec, frames, bytes.len(), channel)?;
    let file_s = frames as f64 / fs;
    let first = (start_s * fs).round() as usize;
    let count = match duration_s {
        Some(d) => (d * fs).round() as usize,
        None => frames.saturating_sub(first),
    };
    if first + count > frames || count < 2 {
        return Err(WavError::Span {
            start_s,
            duration_s: duration_s.unwrap_or(file_s - start_s),
            file_s,
        });
    }
    r.seek(first as u32)
        .map_err(|e| WavError::NotWav(e.to_string()))?;
    let (raw, format) = interleaved(&mut r, first, count)?;
    let samples = raw
        .chunks_exact(nch)
        .map(|f| match channel {
            Some(c) => f[c - 1],
            None => f.iter().sum::<f64>() / nch as f64,
        })
        .collect();
    Ok(WavSpan {
        samples,
        sample_rate_hz: fs,
        channels: nch,
        format,
        file_s,
    })
}

/// The header's claims checked against the file's size and the channel asked for: samples
/// there, no more frames than the bytes hold, the channel among the file's.
fn check_layout(
    spec: &hound::WavSpec,
    frames: usize,
    file_bytes: usize,
    channel: Option<usize>,
) -> Result<(), WavError> {
    let nch = spec.channels as usize;
    if frames == 0 || nch == 0 {
        return Err(WavError::NoSamples);
    }
    let frame_bytes = nch * (spec.bits_per_sample as usize).div_ceil(8);
    if frames.saturating_mul(frame_bytes) > file_bytes {
        return Err(WavError::NotWav(format!(
            "its data chunk claims {frames} frames of {frame_bytes} bytes, more than the file's {file_bytes} bytes hold"
        )));
    }
    match channel {
        Some(c) if c == 0 || c > nch => Err(WavError::Channel {
            channel: c,
            channels: nch,
        }),
        _ => Ok(()),
    }
}

/// `count` frames from frame `first` (the reader is there), all channels interleaved at full
/// scale 1, and the sample format's name; a NaN or infinite float sample is refused.
fn interleaved(
    r: &mut hound::WavReader<std::io::Cursor<&[u8]>>,
    first: usize,
    count: usize,
) -> Result<(Vec<f64>, String), WavError> {
    let spec = r.spec();
    let (nch, fs) = (spec.channels as usize, spec.sample_rate as f64);
    let bad = |e: hound::Error| WavError::NotWav(e.to_string());
    let mut raw = Vec::with_capacity(count * nch);
    let format = match spec.sample_format {
        hound::SampleFormat::Float => {
            for (i, s) in r.samples::<f32>().take(count * nch).enumerate() {
                let v = s.map_err(bad)?;
                if !v.is_finite() {
                    let frame = first + i / nch;
                    return Err(WavError::NonFinite {
                        frame,
                        t_s: frame as f64 / fs,
                        channel: i % nch + 1,
                        value: v,
                    });
                }
                raw.push(v as f64);
            }
            format!("{}-bit float", spec.bits_per_sample)
        }
        hound::SampleFormat::Int => {
            let full = 2f64.powi(spec.bits_per_sample as i32 - 1);
            for s in r.samples::<i32>().take(count * nch) {
                raw.push(s.map_err(bad)? as f64 / full);
            }
            format!("{}-bit PCM", spec.bits_per_sample)
        }
    };
    if raw.len() < count * nch {
        return Err(WavError::NotWav(format!(
            "the file is cut short: {} of {} samples",
            raw.len(),
            count * nch
        )));
    }
    Ok((raw, format))
}

/// Writes `channels` (equally long) as a 32-bit float WAV at `sample_rate_hz`, with
/// `title` and `comment` in its INFO chunk.
pub fn write_float(
    path: &Path,
    sample_rate_hz: u32,
    channels: &[&[f32]],
    title: &str,
    comment: &str,
) -> std::io::Result<()> {
    let spec = hound::WavSpec {
        channels: channels.len() as u16,
        sample_rate: sample_rate_hz,
        bits_per_sample: 32,
        sample_format: hound::SampleFormat::Float,
    };
    write_with(path, spec, title, comment, |w| {
        for k in 0..channels[0].len() {
            for c in channels {
                w.write_sample(c[k])?;
            }
        }
        Ok(())
    })
}

/// Writes `samples` (full scale 1: s = round(32768 x), clipped to the 16-bit range) as a mono
/// 16-bit PCM WAV, with `title` and `comment` in
/// its INFO chunk.
pub fn write_pcm16(
    path: &Path,
    sample_rate_hz: u32,
    samples: &[f64],
    title: &str,
    comment: &str,
) -> std::io::Result<()> {
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate: sample_rate_hz,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    write_with(path, spec, title, comment, |w| {
        for &s in samples {
            w.write_sample((s * 32768.0).round().clamp(-32768.0, 32767.0) as i16)?;
        }
        Ok(())
    })
}

fn write_with(
    path: &Path,
    spec: hound::WavSpec,
    title: &str,
    comment: &str,
    body: impl FnOnce(&mut hound::WavWriter<std::io::BufWriter<std::fs::File>>) -> hound::Result<()>,
) -> std::io::Result<()> {
    let io = |e: hound::Error| match e {
        hound::Error::IoError(e) => e,
        e => std::io::Error::other(e.to_string()),
    };
    crate::files::write_atomic(path, |tmp| {
        let mut w = hound::WavWriter::create(tmp, spec).map_err(io)?;
        body(&mut w).map_err(io)?;
        w.finalize().map_err(io)?;
        append_info(tmp, title, comment)
    })
    .map_err(|e| std::io::Error::other(e.message))
}

/// Appends a `LIST`/`INFO` chunk (INAM, ICMT, ISFT) to a finished WAV and updates the RIFF
/// size.
fn append_info(path: &Path, title: &str, comment: &str) -> std::io::Result<()> {
    let software = format!("rwsim {}", env!("CARGO_PKG_VERSION"));
    let mut info = b"INFO".to_vec();
    for (id, text) in [(b"INAM", title), (b"ICMT", comment), (b"ISFT", &software)] {
        let mut t = text.as_bytes().to_vec();
        t.push(0);
        let len = t.len() as u32;
        if t.len() % 2 == 1 {
            t.push(0);
        }
        info.extend_from_slice(id);
        info.extend_from_slice(&len.to_le_bytes());
        info.extend_from_slice(&t);
    }
    let mut f = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .open(path)?;
    let end = f.seek(std::io::SeekFrom::End(0))?;
    f.write_all(b"LIST")?;
    f.write_all(&(info.len() as u32).to_le_bytes())?;
    f.write_all(&info)?;
    let riff = (end + 8 + info.len() as u64 - 8) as u32;
    f.seek(std::io::SeekFrom::Start(4))?;
    f.write_all(&riff.to_le_bytes())?;
    Ok(())
}

/// The INFO comment (`ICMT`) of a WAV file written by [`write_float`] or [`write_pcm16`], if
/// any.
pub fn info_comment(path: &Path) -> Option<String> {
    let bytes = std::fs::read(path).ok()?;
    let at = bytes
        .windows(8)
        .position(|w| w == b"INFOINAM" || w == b"INFOICMT")?
        + 4;
    let mut i = at;
    while i + 8 <= bytes.len() {
        let id = &bytes[i..i + 4];
        let len = u32::from_le_bytes(bytes[i + 4..i + 8].try_into().ok()?) as usize;
        let text = bytes.get(i + 8..i + 8 + len)?;
        if id == b"ICMT" {
            return Some(
                String::from_utf8_lossy(text)
                    .trim_end_matches('\0')
                    .to_string(),
            );
        }
        i += 8 + len + len % 2;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("rwsim-wav-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d.join(name)
    }

    #[test]
    fn pcm_reads_back_at_full_scale_with_its_span_and_metadata() {
        let p = tmp("ramp.wav");
        let x: Vec<f64> = (0..1000).map(|k| (k as f64 / 1000.0) - 0.5).collect();
        write_pcm16(&p, 8000, &x, "ramp", "synthetic test").unwrap();
        let s = read_span(&p, None, 0.0, None).unwrap();
        assert_eq!(s.samples.len(), 1000);
        assert_eq!(s.format, "16-bit PCM");
        for (a, b) in s.samples.iter().zip(&x) {
            assert!((a - b).abs() <= 0.5 / 32768.0 + 1e-12);
        }
        // 25 ms from 50 ms: frames 400..600.
        let s = read_span(&p, Some(1), 0.05, Some(0.025)).unwrap();
        assert_eq!(s.samples.len(), 200);
        assert!((s.samples[0] - x[400]).abs() < 1e-4);
        assert_eq!(info_comment(&p).as_deref(), Some("synthetic test"));
        assert!(matches!(
            read_span(&p, None, 0.1, Some(0.1)),
            Err(WavError::Span { .. })
        ));
        assert!(matches!(
            read_span(&p, Some(2), 0.0, None),
            Err(WavError::Channel { channels: 1, .. })
        ));
    }

    #[test]
    fn channels_are_chosen_or_averaged_and_nan_is_refused() {
        let p = tmp("stereo.wav");
        let (l, r) = (vec![0.5f32; 100], vec![-0.25f32; 100]);
        write_float(&p, 1000, &[&l, &r], "stereo", "x").unwrap();
        assert_eq!(read_span(&p, Some(2), 0.0, None).unwrap().samples[7], -0.25);
        assert_eq!(read_span(&p, None, 0.0, None).unwrap().samples[7], 0.125);
        let mut bad = l.clone();
        bad[42] = f32::NAN;
        write_float(&p, 1000, &[&bad], "bad", "x").unwrap();
        assert!(matches!(
            read_span(&p, None, 0.0, None),
            Err(WavError::NonFinite { frame: 42, .. })
        ));
        std::fs::write(&p, b"not a wav at all").unwrap();
        assert!(matches!(
            read_span(&p, None, 0.0, None),
            Err(WavError::NotWav(_))
        ));
    }
}
