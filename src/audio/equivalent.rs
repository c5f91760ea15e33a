//! The equivalent drive: the actuator force that moves the implanted ear's stapes as the
//! normal ear's stapes would move for a sound, i.e. what an ideally fitted audio processor
//! does. Per frequency
//!
//! H_eq(f) = F_e / p = (y_s,n / p) / (y_s / F_e)   \[N/Pa\],
//!
//! y_s,n / p the normal ear's transfer (the forward model with A_tm, Table 2: the yardstick of
//! L_eq, [`crate::analysis::freq::normal_stapes_per_pa`]), y_s / F_e the implanted ear's,
//! linearized at its preloaded equilibrium.
//!
//! It is realized as a causal FIR filter h of L taps designed by frequency sampling (L a power
//! of two, delay D = L/2 samples): H_j = W(f_j) H_eq(f_j) exp(-2 pi i j D / L) on the bins
//! f_j = j f_s / L, h = IDFT(H) times a Blackman window. W is 1 over `analysis.band_hz` and
//! falls to 0 over a third of an octave outside it (cos^2), so the filter passes the band and
//! nothing else. L resolves the lower band edge: the window's main lobe (3 bins each side) is a
//! quarter of the lower taper's width. The filter's error against H_eq over the band is
//! measured on 200 log-spaced frequencies and reported. The force is the filtered sound read
//! D samples ahead, so its time axis is the sound's (the processor's latency D / f_s is left
//! out: it changes neither lift-off nor distortion).

use super::spectrum::{convolve, fft_len, irfft};
use nalgebra::Complex;
use serde::Serialize;
use std::f64::consts::PI;

/// A designed filter.
#[derive(Debug, Clone, PartialEq)]
pub struct Fir {
    /// Taps h_0..h_{L-1} \[N/Pa\].
    pub taps: Vec<f64>,
    /// Delay D \[samples\].
    pub delay: usize,
}

/// How well the filter realizes H_eq (in the run's report).
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct FilterReport {
    /// Number of taps L.
    pub taps: usize,
    /// Its latency D / f_s \[s\] (left out of the force's time axis).
    pub latency_s: f64,
    /// The band it realizes H_eq over \[Hz\].
    pub band_hz: [f64; 2],
    /// Largest gain error |20 log10 |H_fir / H_eq|| over the band \[dB\].
    pub max_gain_error_db: f64,
    /// Largest phase error |arg(H_fir / H_eq)| over the band \[deg\].
    pub max_phase_error_deg: f64,
    /// Frequency of the largest gain error \[Hz\].
    pub worst_hz: f64,
}

/// The band weight W(f): 1 in \[lo, hi\], cos^2 down to 0 over a third of an octave outside.
pub fn band_weight(f: f64, band_hz: [f64; 2]) -> f64 {
    let [lo, hi] = band_hz;
    let taper = |x: f64| (PI / 2.0 * x.clamp(0.0, 1.0)).cos().powi(2);
    if f <= 0.0 {
        0.0
    } else if f < lo {
        // x = 0 at lo, 1 a third of an octave below.
        taper((lo / f).log2() * 3.0)
    } else if f > hi {
        taper((f / hi).log2() * 3.0)
    } else {
        1.0
    }
}

/// Taps of a filter at `fs` whose band starts at `lo_hz`: the smallest power of two whose
/// Blackman main lobe (6 f_s / L wide) is a quarter of the lower taper (lo (1 - 2^(-1/3))).
pub fn taps_for(fs: f64, lo_hz: f64) -> usize {
    let taper = lo_hz * (1.0 - 2f64.powf(-1.0 / 3.0));
    fft_len((4.0 * 6.0 * fs / taper).ceil() as usize).clamp(256, 1 << 22)
}

/// A transfer function evaluated at frequencies \[Hz\] (None where it does not exist).
pub type Target<'a> = dyn Fn(&[f64]) -> Vec<Option<Complex<f64>>> + 'a;

/// The target a filter is designed to has no value at a frequency (the ear's response is
/// singular there).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("the equivalent drive has no value at {f_hz} Hz")]
pub struct NoValueAt {
    /// The frequency \[Hz\].
    pub f_hz: f64,
}

/// Designs the FIR of `target` (H_eq in N/Pa) at `fs` over `band_hz`, and measures its error.
pub fn design(
    target: &Target<'_>,
    fs: f64,
    band_hz: [f64; 2],
) -> Result<(Fir, FilterReport), NoValueAt> {
    let len = taps_for(fs, band_hz[0]);
    let delay = len / 2;
    let bins = len / 2 + 1;
    let freqs: Vec<f64> = (0..bins).map(|j| j as f64 * fs / len as f64).collect();
    let used: Vec<usize> = (0..bins)
        .filter(|&j| band_weight(freqs[j], band_hz) > 0.0)
        .collect();
    let values = target(&used.iter().map(|&j| freqs[j]).collect::<Vec<_>>());
    let mut spec = vec![Complex::new(0.0, 0.0); bins];
    for (&j, v) in used.iter().zip(&values) {
        let v = v.ok_or(NoValueAt { f_hz: freqs[j] })?;
        // exp(-2 pi i j D / L) = (-1)^j for D = L / 2.
        let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
        spec[j] = v * band_weight(freqs[j], band_hz) * sign;
    }
    let mut taps = irfft(&spec, len);
    for (n, h) in taps.iter_mut().enumerate() {
        let x = 2.0 * PI * n as f64 / len as f64;
        *h *= 0.42 - 0.5 * x.cos() + 0.08 * (2.0 * x).cos();
    }
    let fir = Fir { taps, delay };
    let check: Vec<f64> = (0..200)
        .map(|i| band_hz[0] * (band_hz[1] / band_hz[0]).powf(i as f64 / 199.0))
        .collect();
    let wanted = target(&check);
    let got = fir.responses(&check, fs);
    let (mut gain, mut phase, mut worst) = (0.0f64, 0.0f64, check[0]);
    for ((&f, w), g) in check.iter().zip(wanted).zip(got) {
        let w = w.ok_or(NoValueAt { f_hz: f })?;
        let r = g / w;
        let g = (20.0 * r.norm().log10()).abs();
        if g > gain {
            gain = g;
            worst = f;
        }
        phase = phase.max(r.arg().abs().to_degrees());
    }
    let report = FilterReport {
        taps: len,
        latency_s: delay as f64 / fs,
        band_hz,
        max_gain_error_db: gain,
        max_phase_error_deg: phase,
        worst_hz: worst,
    };
    Ok((fir, report))
}

impl Fir {
    /// The filter's response at `f` with its delay removed: sum_n h_n exp(-i w (n - D) / f_s).
    pub fn response(&self, f: f64, fs: f64) -> Complex<f64> {
        self.responses(&[f], fs)[0]
    }

    /// [`Self::response`] at each of `freqs` \[Hz\], by blocks of B = 64 taps: with
    /// w = 2 pi f / f_s and n = b B + m,
    ///
    /// H(f) = sum_b exp(-i w (b B - D)) sum_m h_{bB+m} exp(-i w m),
    ///
    /// the inner sums from one table of exp(-i w m), m < B (each entry its own `sin_cos`),
    /// the block phasor exp(-i w (b B - D)) advanced by one rotation per block and made afresh
    /// every `REFRESH` (64) blocks. The inner sums are independent multiply-adds, `LANES`
    /// frequencies at a time over one pass of the taps; the phasor per tap of a plain rotation
    /// would be a chain of dependent complex multiplications five times as long. Each
    /// frequency takes the same operations in the same order as alone.
    pub fn responses(&self, freqs: &[f64], fs: f64) -> Vec<Complex<f64>> {
        const LANES: usize = 8;
        const B: usize = 64;
        // Blocks between two block phasors made afresh.
        const REFRESH: usize = 64;
        let zero = Complex::new(0.0, 0.0);
        let d = self.delay as f64;
        let mut out = Vec::with_capacity(freqs.len());
        // The table: per m, the real parts of the lanes, then their imaginary parts.
        let mut table = vec![[0.0f64; 2 * LANES]; B];
        for chunk in freqs.chunks(LANES) {
            let mut w = [0.0; LANES];
            for (l, &f) in chunk.iter().enumerate() {
                w[l] = 2.0 * PI * f / fs;
            }
            for (m, row) in table.iter_mut().enumerate() {
                for l in 0..LANES {
                    let (s, c) = (w[l] * m as f64).sin_cos();
                    (row[l], row[LANES + l]) = (c, -s);
                }
            }
            let phasor = |l: usize, b: usize| {
                let (s, c) = (w[l] * (d - (b * B) as f64)).sin_cos();
                Complex::new(c, s)
            };
            let step: [Complex<f64>; LANES] = std::array::from_fn(|l| {
                let (s, c) = (w[l] * B as f64).sin_cos();
                Complex::new(c, -s)
            });
            let (mut z, mut acc) = ([zero; LANES], [zero; LANES]);
            for (b, block) in self.taps.chunks(B).enumerate() {
                if b % REFRESH == 0 {
                    z = std::array::from_fn(|l| phasor(l, b));
                }
                let mut sum = [0.0f64; 2 * LANES];
                for (h, row) in block.iter().zip(&table) {
                    for k in 0..2 * LANES {
                        sum[k] += h * row[k];
                    }
                }
                for l in 0..LANES {
                    acc[l] += z[l] * Complex::new(sum[l], sum[LANES + l]);
                    z[l] *= step[l];
                }
            }
            out.extend_from_slice(&acc[..chunk.len()]);
        }
        out
    }

    /// y_k = sum_n h_n x_{k + D - n}, k = 0..x.len(): the filtered signal on x's time axis.
    pub fn apply(&self, x: &[f64]) -> Vec<f64> {
        let mut y = convolve(x, &self.taps);
        y.truncate(self.delay + x.len());
        y.drain(..self.delay);
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A smooth target with known values: a second-order section, 1 / (1 + i f/f0 Q^-1 - (f/f0)^2).
    fn resonance(fs: &[f64]) -> Vec<Option<Complex<f64>>> {
        fs.iter()
            .map(|&f| {
                let x = f / 1500.0;
                Some(Complex::new(1.0, 0.0) / Complex::new(1.0 - x * x, x / 2.0))
            })
            .collect()
    }

    /// The blocked sums against the direct sum sum_n h_n exp(-i w (n - D) / f_s) with each
    /// term's angle computed afresh, for 13 frequencies (a full pass of lanes and a partial
    /// one) over 9000 taps (141 blocks, the last one short: past two fresh phasors).
    #[test]
    fn the_responses_are_the_direct_sum() {
        let taps: Vec<f64> = (0..9000)
            .map(|n| ((n * 7919) % 1000) as f64 / 1000.0 - 0.5)
            .collect();
        let fir = Fir { taps, delay: 4500 };
        let fs = 44_100.0;
        let freqs: Vec<f64> = (0..13).map(|i| 20.0 + 1500.0 * i as f64).collect();
        for (&f, got) in freqs.iter().zip(fir.responses(&freqs, fs)) {
            let w = 2.0 * PI * f / fs;
            // Neumaier's compensated sums of the real and imaginary parts.
            let mut sums = [(0.0f64, 0.0f64); 2];
            for (n, h) in fir.taps.iter().enumerate() {
                let (s, c) = (-w * (n as f64 - 4500.0)).sin_cos();
                for ((sum, comp), v) in sums.iter_mut().zip([h * c, h * s]) {
                    let t = *sum + v;
                    *comp += if sum.abs() >= v.abs() {
                        (*sum - t) + v
                    } else {
                        (v - t) + *sum
                    };
                    *sum = t;
                }
            }
            let want = Complex::new(sums[0].0 + sums[0].1, sums[1].0 + sums[1].1);
            // The sum's conditioning: a few roundings of each term, eps sum |h_n|.
            let bound = 64.0 * f64::EPSILON * fir.taps.iter().map(|h| h.abs()).sum::<f64>();
            assert!((got - want).norm() < bound, "{f} Hz: {got} against {want}");
        }
    }

    #[test]
    fn the_fir_realizes_its_target_over_the_band() {
        let fs = 16_000.0;
        let (fir, r) = design(&resonance, fs, [100.0, 4000.0]).unwrap();
        assert_eq!(r.taps, fir.taps.len());
        assert!(r.max_gain_error_db < 0.1, "{r:?}");
        assert!(r.max_phase_error_deg < 1.0, "{r:?}");
        // A tone in the band comes out with the target's gain and phase, on the input's axis.
        let n = 16_000;
        let f = 1000.0;
        let x: Vec<f64> = (0..n)
            .map(|k| (2.0 * PI * f * k as f64 / fs).sin())
            .collect();
        let y = fir.apply(&x);
        let h = resonance(&[f])[0].unwrap();
        for k in (n / 4..3 * n / 4).step_by(97) {
            let want = h.norm() * (2.0 * PI * f * k as f64 / fs + h.arg()).sin();
            assert!(
                (y[k] - want).abs() < 0.01 * h.norm(),
                "{k}: {} vs {want}",
                y[k]
            );
        }
        // Outside the band (50 Hz, 6 kHz): blocked.
        assert!(fir.response(50.0, fs).norm() < 1e-3);
        assert!(fir.response(6000.0, fs).norm() < 1e-3);
    }
}
