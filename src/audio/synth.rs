//! Synthetic sounds to try the audio excitation on (`examples/make_sounds.rs` writes them to
//! `samples/sounds/`; the bench and the tests make theirs here). All are deterministic (a
//! seeded generator) and labelled as synthetic in their files' metadata.
//!
//! - [`speech_shaped_noise`]: Gaussian noise with the long-term average speech spectrum of
//!   ANSI S3.5-1997, Table 3 ("standard speech spectrum level", normal vocal effort): the
//!   spectrum levels [`LTASS_SPECTRUM_LEVEL_DB`] in dB re 20 uPa per Hz at the third-octave
//!   centres 160 Hz - 8 kHz (overall 62.35 dB SPL). Between the centres the level is
//!   interpolated linearly in log frequency; below 160 Hz and above 8 kHz it falls by 12 dB per
//!   octave.
//! - [`tones_and_chord`]: 250 Hz - 4 kHz tones one after another, then a C major chord.
//! - [`clicks_and_drum`]: a click train, then two drum-like hits (a damped low tone with a
//!   noise burst).

use super::spectrum::{irfft, rfft};
use std::f64::consts::PI;

/// Third-octave centres of the LTASS table \[Hz\].
pub const LTASS_CENTRES_HZ: [f64; 18] = [
    160.0, 200.0, 250.0, 315.0, 400.0, 500.0, 630.0, 800.0, 1000.0, 1250.0, 1600.0, 2000.0, 2500.0,
    3150.0, 4000.0, 5000.0, 6300.0, 8000.0,
];

/// ANSI S3.5-1997 Table 3, standard speech spectrum level for normal vocal effort
/// \[dB re 20 uPa / sqrt(Hz)\] at [`LTASS_CENTRES_HZ`].
pub const LTASS_SPECTRUM_LEVEL_DB: [f64; 18] = [
    32.41, 34.48, 34.75, 33.98, 34.59, 34.27, 32.06, 28.30, 25.01, 23.00, 20.15, 17.32, 13.18,
    11.55, 9.33, 5.31, 2.59, 1.13,
];

/// The LTASS spectrum level at `f` \[dB re 20 uPa / sqrt(Hz)\] (see the module's doc).
pub fn ltass_level_db(f: f64) -> f64 {
    let (c, l) = (&LTASS_CENTRES_HZ, &LTASS_SPECTRUM_LEVEL_DB);
    if f <= c[0] {
        return l[0] - 12.0 * (c[0] / f.max(1.0)).log2();
    }
    if f >= c[17] {
        return l[17] - 12.0 * (f / c[17]).log2();
    }
    let i = c.partition_point(|&x| x <= f) - 1;
    let x = (f / c[i]).log2() / (c[i + 1] / c[i]).log2();
    l[i] + x * (l[i + 1] - l[i])
}

/// A seeded generator (SplitMix64) of uniform and normal numbers.
pub struct Rng(u64);

impl Rng {
    /// A generator with `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    /// Uniform in (0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    /// Standard normal (Box-Muller).
    pub fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * PI * v).cos()
    }
}

/// Scales `x` to RMS `rms`.
fn to_rms(mut x: Vec<f64>, rms: f64) -> Vec<f64> {
    let r = (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
    x.iter_mut().for_each(|v| *v *= rms / r);
    x
}

/// `seconds` of speech-shaped noise at `fs`, RMS `rms` (full scale 1).
pub fn speech_shaped_noise(fs: f64, seconds: f64, rms: f64, seed: u64) -> Vec<f64> {
    let n = (fs * seconds).round() as usize;
    let mut rng = Rng::new(seed);
    let white: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
    let mut s = rfft(&white, n);
    for (j, c) in s.iter_mut().enumerate() {
        let f = j as f64 * fs / n as f64;
        *c *= if j == 0 {
            0.0
        } else {
            10f64.powf(ltass_level_db(f) / 20.0)
        };
    }
    to_rms(irfft(&s, n), rms)
}

/// A tone of `seconds` at `f`, amplitude `a`, with 10 ms sin^2 ramps.
fn tone(fs: f64, f: &[f64], a: f64, seconds: f64) -> Vec<f64> {
    let n = (fs * seconds).round() as usize;
    (0..n)
        .map(|k| {
            let t = k as f64 / fs;
            let w = super::fade(t, seconds, 0.01);
            w * a * f.iter().map(|f| (2.0 * PI * f * t).sin()).sum::<f64>() / f.len() as f64
        })
        .collect()
}

/// Tones at 250, 500, 1000, 2000 and 4000 Hz (0.4 s each, peak 0.5), then a C major chord
/// (C4 E4 G4 C5, 261.63 329.63 392.00 523.25 Hz, 1 s, peak of each 0.125).
pub fn tones_and_chord(fs: f64) -> Vec<f64> {
    let mut x = Vec::new();
    for f in [250.0, 500.0, 1000.0, 2000.0, 4000.0] {
        x.extend(tone(fs, &[f], 0.5, 0.4));
    }
    x.extend(tone(fs, &[261.63, 329.63, 392.00, 523.25], 0.5, 1.0));
    x
}

/// Five clicks 100 ms apart (single samples of 0.9), then two drum-like hits 250 ms apart:
/// 0.6 exp(-t / 40 ms) sin(2 pi 120 Hz t) plus 0.2 exp(-t / 8 ms) times noise. 1 s in all.
pub fn clicks_and_drum(fs: f64, seed: u64) -> Vec<f64> {
    let n = fs.round() as usize;
    let mut x = vec![0.0; n];
    for c in 0..5 {
        x[((0.05 + 0.1 * c as f64) * fs) as usize] = 0.9;
    }
    let mut rng = Rng::new(seed);
    for start in [0.55, 0.8] {
        let k0 = (start * fs) as usize;
        for (i, v) in x[k0..].iter_mut().enumerate() {
            let t = i as f64 / fs;
            *v += 0.6 * (-t / 0.04).exp() * (2.0 * PI * 120.0 * t).sin()
                + 0.2 * (-t / 0.008).exp() * rng.normal().clamp(-3.0, 3.0) / 3.0;
        }
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::audio::bands::{mean_squares, third_octaves};

    #[test]
    fn speech_shaped_noise_has_the_ansi_band_levels() {
        // Band level = spectrum level + 10 log10(bandwidth): relative to the 18 bands' sum,
        // the noise's third-octave levels match the table's within 1 dB (a 4 s noise: the
        // narrowest band has about 150 degrees of freedom, 0.4 dB of scatter).
        let fs = 22_050.0;
        let x = speech_shaped_noise(fs, 4.0, 0.1, 7);
        // The exact centres 158.5 Hz - 7.94 kHz (nominal 160 Hz - 8 kHz).
        let bands = third_octaves([150.0, 8500.0]);
        assert_eq!(bands.len(), 18);
        let ranges: Vec<[f64; 2]> = bands.iter().map(|b| [b.lo_hz, b.hi_hz]).collect();
        let ms = mean_squares(&x, fs, &ranges);
        let table: Vec<f64> = bands
            .iter()
            .zip(LTASS_SPECTRUM_LEVEL_DB)
            .map(|(b, s)| s + 10.0 * (b.hi_hz - b.lo_hz).log10())
            .collect();
        let sum_db = |v: &[f64]| 10.0 * v.iter().map(|l| 10f64.powf(l / 10.0)).sum::<f64>().log10();
        let measured: Vec<f64> = ms.iter().map(|m| 10.0 * m.log10()).collect();
        let (t0, m0) = (sum_db(&table), sum_db(&measured));
        // The table's bands sum to its overall level, 62.35 dB SPL (within the rounding).
        assert!((t0 - 62.35).abs() < 0.3, "{t0}");
        for (i, (t, m)) in table.iter().zip(&measured).enumerate() {
            assert!(
                ((m - m0) - (t - t0)).abs() < 1.0,
                "band {i}: {} vs {}",
                m - m0,
                t - t0
            );
        }
        let rms = (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
        assert!((rms - 0.1).abs() < 1e-12);
    }
}
