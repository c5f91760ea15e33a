//! Third-octave bands (IEC 61260-1, base 10: centres f_m = 1000 10^(m/10) Hz, edges
//! f_m 10^(+-1/20)) and the distortion of a sound measured in them.
//!
//! The mean square of x (n samples) in a band is (2 / n^2) sum_{j in band} |X_j|^2 over the
//! DFT bins f_j = j f_s / n in \[lo, hi) (Parseval, one-sided). The distortion of the
//! nonlinear response y against the linear one y_lin is d = y - y_lin, and
//! - the distortion-to-signal ratio in a band, DSR = 10 log10(ms_d / ms_lin);
//! - overall, the same over `analysis.band_hz`;
//! - the share during flight: of d band-passed to `analysis.band_hz`, the fraction of
//!   sum_k d_k^2 over the samples taken while the housing was off the RWM.

use super::spectrum::{band_pass, rfft};
use serde::Serialize;

/// A third-octave band.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Band {
    /// Exact centre 1000 10^(m/10) \[Hz\].
    pub centre_hz: f64,
    /// Lower edge \[Hz\].
    pub lo_hz: f64,
    /// Upper edge \[Hz\].
    pub hi_hz: f64,
}

impl Band {
    /// The nominal centre (IEC 61260 preferred numbers 1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5,
    /// 6.3, 8 times powers of ten) \[Hz\].
    pub fn nominal_hz(&self) -> f64 {
        const NOMINAL: [f64; 10] = [1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0];
        let m = (10.0 * (self.centre_hz / 1000.0).log10()).round() as i32;
        let i = m.rem_euclid(10);
        NOMINAL[i as usize] * 1000.0 * 10f64.powi((m - i) / 10)
    }
}

/// The bands whose centres lie within `band_hz`.
pub fn third_octaves(band_hz: [f64; 2]) -> Vec<Band> {
    let m0 = (10.0 * (band_hz[0] / 1000.0).log10() - 1e-9).ceil() as i32;
    let m1 = (10.0 * (band_hz[1] / 1000.0).log10() + 1e-9).floor() as i32;
    (m0..=m1)
        .map(|m| {
            let c = 1000.0 * 10f64.powf(m as f64 / 10.0);
            Band {
                centre_hz: c,
                lo_hz: c * 10f64.powf(-0.05),
                hi_hz: c * 10f64.powf(0.05),
            }
        })
        .collect()
}

/// Mean squares of `x` (sampled at `fs`) in `ranges` (\[lo, hi) in Hz each).
pub fn mean_squares(x: &[f64], fs: f64, ranges: &[[f64; 2]]) -> Vec<f64> {
    let n = x.len();
    let s = rfft(x, n);
    let df = fs / n as f64;
    ranges
        .iter()
        .map(|[lo, hi]| {
            let j0 = (lo / df).ceil() as usize;
            let j1 = ((hi / df).ceil() as usize).min(s.len());
            let sum: f64 = (j0..j1).map(|j| s[j].norm_sqr()).sum();
            2.0 * sum / (n as f64 * n as f64)
        })
        .collect()
}

/// The distortion in one band.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct BandDistortion {
    /// Nominal centre \[Hz\].
    pub centre_hz: f64,
    /// Level of the linear response in this band relative to the whole band_hz \[dB\].
    pub signal_db: f64,
    /// Distortion-to-signal ratio \[dB\]; absent where the signal is more than 60 dB below
    /// the whole band's (the ratio would measure nothing).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dsr_db: Option<f64>,
}

/// The distortion of a response.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Distortion {
    /// Distortion-to-signal ratio over band_hz \[dB\].
    pub dsr_db: f64,
    /// Per third octave.
    pub bands: Vec<BandDistortion>,
    /// Share of the band-passed distortion energy during flight \[-\] (0 to 1).
    pub share_in_flight: f64,
}

fn db(x: f64) -> f64 {
    10.0 * x.max(1e-300).log10()
}

/// The distortion of `nonlinear` against `linear` (same samples at `fs`), with `in_flight`
/// per sample.
pub fn distortion(
    nonlinear: &[f64],
    linear: &[f64],
    in_flight: &[bool],
    fs: f64,
    band_hz: [f64; 2],
) -> Distortion {
    let d: Vec<f64> = nonlinear.iter().zip(linear).map(|(a, b)| a - b).collect();
    let bands = third_octaves(band_hz);
    let mut ranges: Vec<[f64; 2]> = bands.iter().map(|b| [b.lo_hz, b.hi_hz]).collect();
    ranges.push(band_hz);
    let ms_d = mean_squares(&d, fs, &ranges);
    let ms_l = mean_squares(linear, fs, &ranges);
    let total = *ms_l.last().expect("the whole band");
    let per_band = bands
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let signal_db = db(ms_l[i] / total);
            BandDistortion {
                centre_hz: b.nominal_hz(),
                signal_db,
                dsr_db: (signal_db > -60.0).then(|| db(ms_d[i] / ms_l[i])),
            }
        })
        .collect();
    let dp = band_pass(&d, fs, band_hz);
    // Folds from +0 (an empty f64 sum is -0).
    let all = dp.iter().fold(0.0, |a, v| a + v * v);
    let flight = dp
        .iter()
        .zip(in_flight)
        .filter(|(_, f)| **f)
        .fold(0.0, |a, (v, _)| a + v * v);
    Distortion {
        dsr_db: db(*ms_d.last().expect("whole band") / total),
        bands: per_band,
        share_in_flight: if all > 0.0 { flight / all } else { 0.0 },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn bands_have_the_standard_centres_and_edges() {
        let b = third_octaves([100.0, 4000.0]);
        let nominal: Vec<f64> = b.iter().map(Band::nominal_hz).collect();
        assert_eq!(
            nominal,
            [
                100.0, 125.0, 160.0, 200.0, 250.0, 315.0, 400.0, 500.0, 630.0, 800.0, 1000.0,
                1250.0, 1600.0, 2000.0, 2500.0, 3150.0, 4000.0
            ]
        );
        // Adjacent bands share an edge; a band spans a tenth of a decade.
        for w in b.windows(2) {
            assert!((w[0].hi_hz - w[1].lo_hz).abs() < 1e-9);
        }
        assert!((b[10].hi_hz / b[10].lo_hz - 10f64.powf(0.1)).abs() < 1e-12);
    }

    #[test]
    fn a_tone_puts_its_mean_square_in_its_band_and_a_known_harmonic_gives_its_dsr() {
        let (fs, n) = (8000.0, 8000);
        let tone = |a: f64, f: f64| -> Vec<f64> {
            (0..n)
                .map(|k| a * (2.0 * PI * f * k as f64 / fs).sin())
                .collect()
        };
        let lin = tone(1.0, 500.0);
        let ms = mean_squares(&lin, fs, &[[446.0, 561.0], [100.0, 400.0]]);
        assert!((ms[0] - 0.5).abs() < 1e-12 && ms[1] < 1e-20);
        // y = lin + 0.01 sin(2 pi 1000 t): DSR = 20 log10(0.01) = -40 dB overall.
        let h = tone(0.01, 1000.0);
        let nl: Vec<f64> = lin.iter().zip(&h).map(|(a, b)| a + b).collect();
        let flight: Vec<bool> = (0..n).map(|k| k < n / 4).collect();
        let d = distortion(&nl, &lin, &flight, fs, [100.0, 2000.0]);
        assert!((d.dsr_db + 40.0).abs() < 1e-9, "{}", d.dsr_db);
        // A stationary distortion: a quarter of its energy in the first quarter.
        assert!((d.share_in_flight - 0.25).abs() < 1e-3);
        let b500 = d.bands.iter().find(|b| b.centre_hz == 500.0).unwrap();
        assert!(b500.signal_db.abs() < 1e-9 && b500.dsr_db.unwrap() < -200.0);
        // The 1 kHz band holds no linear signal: no DSR there.
        let b1k = d.bands.iter().find(|b| b.centre_hz == 1000.0).unwrap();
        assert!(b1k.dsr_db.is_none());
    }
}
