//! Harmonic distortion measured from a trajectory.
//!
//! From uniform samples v_n = v(t_n) over a window of whole excitation periods, the amplitude
//! of the component at frequency g is the DFT amplitude
//! A(g) = (2 / N) |sum_n (v_n - mean) exp(-j 2 pi g t_n)|, exact for every g that completes a
//! whole number of cycles in the window. With A_k = A(k f):
//! - THD = sqrt(sum_{k=2..10} A_k^2) / A_1 (in per cent),
//! - harmonics_db\[k-2\] = 20 log10(A_k / A_1) for k = 2..10,
//! - subharmonic_db at f/2 and f/3, relative to A_1 (a period-doubled response shows at f/2).
//!
//! The window is the last `DISTORTION_PERIODS` (36, a multiple of 2 and 3, so f/2 and f/3 fall
//! on DFT bins) whole periods, after at least `SETTLE_PERIODS` periods past the ramp.
//! Periodicity: the response repeats with period mT (m = 1, 2 or 3) when the last m periods
//! equal the m before them to `PERIODIC_TOL` of the peak-to-peak value.

use crate::scenario::types::{ExcitationKind, ExcitationSpec, TransientSpec};
use crate::transient::Settings;
use serde::Serialize;
use std::f64::consts::PI;

/// Periods in the analysis window.
pub const DISTORTION_PERIODS: usize = 36;
/// Periods after the ramp that are left out so that the transient has died down.
pub const SETTLE_PERIODS: f64 = 10.0;
/// Relative tolerance of the periodicity check.
pub const PERIODIC_TOL: f64 = 1e-3;
/// Samples per period the analysis needs (harmonics up to 10 well below Nyquist).
pub const MIN_SAMPLES_PER_PERIOD: usize = 64;

/// Distortion of one signal.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Distortion {
    /// Fundamental amplitude A_1 (in the signal's unit).
    pub fundamental: f64,
    /// THD over harmonics 2-10 \[%\] (not finite where the fundamental is 0: see
    /// [`Distortion::thd`]).
    pub thd_percent: f64,
    /// Harmonics 2..10 relative to A_1 \[dB\].
    pub harmonics_db: Vec<f64>,
    /// Components at f/2 and f/3 relative to A_1 \[dB\].
    pub subharmonic_db: Subharmonics,
    /// Smallest m in {1, 2, 3} with v(t) = v(t - mT) over the last m periods, or `None`.
    pub period_multiple: Option<usize>,
}

impl Distortion {
    /// The THD \[%\] where it is defined: None where the signal has no fundamental in the
    /// window (A_1 = 0, e.g. a contact force that is 0 throughout because the housing is off
    /// the membrane), so that no NaN or infinity reaches a report.
    pub fn thd(&self) -> Option<f64> {
        self.thd_percent.is_finite().then_some(self.thd_percent)
    }
}

/// Subharmonic content.
#[derive(Debug, Clone, Copy, Serialize, serde::Deserialize, PartialEq, schemars::JsonSchema)]
pub struct Subharmonics {
    /// At f/2 \[dB re A_1\].
    pub half: f64,
    /// At f/3 \[dB re A_1\].
    pub third: f64,
}

/// DFT amplitude of `v` (mean removed) at frequency `g_hz`, samples at `t`.
pub fn amplitude(t: &[f64], v: &[f64], g_hz: f64) -> f64 {
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    let w = 2.0 * PI * g_hz;
    let (mut c, mut s) = (0.0, 0.0);
    for (ti, vi) in t.iter().zip(v) {
        let (sn, cs) = (w * ti).sin_cos();
        c += (vi - mean) * cs;
        s += (vi - mean) * sn;
    }
    2.0 * (c * c + s * s).sqrt() / v.len() as f64
}

fn db(ratio: f64) -> f64 {
    20.0 * ratio.max(1e-300).log10()
}

/// Amplitudes A(m f / 6) in one pass for the m that the analysis reads (2 and 3: f/3 and f/2;
/// 6 k for k = 1..=10: the harmonics; the other entries stay 0): per sample the phasor
/// z = exp(j w t / 6) and z^2, z^3, z^6 from it, then the harmonics by repeated products with
/// z^6 (12 complex products a sample instead of 60). The samples are uniform, so z advances by
/// one rotation exp(j w dt / 6) a sample (dt their mean spacing), and is made afresh from t
/// every `ANCHOR` samples against the rotations' drift.
fn sixth_spectrum(t: &[f64], v: &[f64], f_hz: f64) -> [f64; 61] {
    const ANCHOR: usize = 64;
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    let w = 2.0 * PI * f_hz / 6.0;
    let mul = |(a, b): (f64, f64), (c, d): (f64, f64)| (a * c - b * d, b * c + a * d);
    let dt = match t {
        [first, .., last] => (last - first) / (t.len() - 1) as f64,
        _ => 0.0,
    };
    debug_assert!(t
        .windows(2)
        .all(|p| ((p[1] - p[0]) - dt).abs() <= 1e-6 * dt.abs()));
    let step = {
        let (s, c) = (w * dt).sin_cos();
        (c, s)
    };
    let mut re = [0.0; 61];
    let mut im = [0.0; 61];
    let mut z1 = (1.0, 0.0);
    for (n, (ti, vi)) in t.iter().zip(v).enumerate() {
        z1 = if n % ANCHOR == 0 {
            let (s, c) = (w * ti).sin_cos();
            (c, s)
        } else {
            mul(z1, step)
        };
        let d = vi - mean;
        let z2 = mul(z1, z1);
        let z3 = mul(z2, z1);
        let z6 = mul(z3, z3);
        for (m, z) in [(2, z2), (3, z3)] {
            re[m] += d * z.0;
            im[m] += d * z.1;
        }
        let mut z = z6;
        for k in 1..=10 {
            re[6 * k] += d * z.0;
            im[6 * k] += d * z.1;
            z = mul(z, z6);
        }
    }
    let n = v.len() as f64;
    let mut a = [0.0; 61];
    for m in 1..=60 {
        a[m] = 2.0 * (re[m] * re[m] + im[m] * im[m]).sqrt() / n;
    }
    a
}

/// Distortion of `v` sampled uniformly at `t` over whole periods of `f_hz`, `per_period`
/// samples per period (the window must hold a multiple of 6 periods for the subharmonics).
pub fn analyse(t: &[f64], v: &[f64], f_hz: f64, per_period: usize) -> Distortion {
    let spec = sixth_spectrum(t, v, f_hz);
    let a1 = spec[6];
    let harmonics: Vec<f64> = (2..=10).map(|k| spec[6 * k]).collect();
    let thd = 100.0 * harmonics.iter().map(|a| a * a).sum::<f64>().sqrt() / a1;
    let (lo, hi) = v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let span = (hi - lo).max(f64::MIN_POSITIVE);
    let n = v.len();
    let period_multiple = (1..=3).find(|&m| {
        let lag = m * per_period;
        n >= 2 * lag && (n - lag..n).all(|i| (v[i] - v[i - lag]).abs() <= PERIODIC_TOL * span)
    });
    Distortion {
        fundamental: a1,
        thd_percent: thd,
        harmonics_db: harmonics.iter().map(|a| db(a / a1)).collect(),
        subharmonic_db: Subharmonics {
            half: db(spec[3] / a1),
            third: db(spec[2] / a1),
        },
        period_multiple,
    }
}

/// The distortion window of a sine run: grid samples k in \[k_start, k_end).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    /// Excitation frequency \[Hz\].
    pub frequency_hz: f64,
    /// Grid samples per period.
    pub per_period: usize,
    /// First grid index.
    pub k_start: u64,
    /// One past the last grid index.
    pub k_end: u64,
}

/// How densely a run samples for its distortion analysis and which samples form the window:
/// for a sine with at least `SETTLE_PERIODS + DISTORTION_PERIODS` periods after the ramp, the
/// recording's `samples_per_period` times the smallest integer m that reaches
/// `MIN_SAMPLES_PER_PERIOD` (the recording keeps every m-th sample). Returns (m, window).
pub fn distortion_plan(t: &TransientSpec, x: &ExcitationSpec) -> (u64, Option<Window>) {
    let spp = t.samples_per_period;
    let usable = x.kind == ExcitationKind::Sine
        && t.sample_rate_hz.is_none()
        && spp.fract() == 0.0
        && spp >= 1.0;
    if !usable {
        return (1, None);
    }
    let m = (MIN_SAMPLES_PER_PERIOD as f64 / spp).ceil().max(1.0) as u64;
    let per_period = spp as usize * m as usize;
    let total_periods = x.duration_s() * x.frequency_hz;
    let whole = total_periods.floor();
    let start = whole - DISTORTION_PERIODS as f64;
    if start < x.ramp_periods + SETTLE_PERIODS {
        return (m, None);
    }
    let k_end = whole as u64 * per_period as u64;
    (
        m,
        Some(Window {
            frequency_hz: x.frequency_hz,
            per_period,
            k_start: k_end - (DISTORTION_PERIODS * per_period) as u64,
            k_end,
        }),
    )
}

/// Why a sine run of `t` and `x` has no distortion window ([`distortion_plan`]), in words a
/// report can print; None where it has one, or where the run is not a sine (distortion is a
/// sine's measure; an audio run has its own against the linearized ear).
pub fn no_window_reason(t: &TransientSpec, x: &ExcitationSpec) -> Option<String> {
    if x.kind != ExcitationKind::Sine || distortion_plan(t, x).1.is_some() {
        return None;
    }
    let spp = t.samples_per_period;
    Some(if t.sample_rate_hz.is_some() {
        "not measured: transient.sample_rate_hz is set (the window is sampled per period: give transient.samples_per_period instead)".into()
    } else if spp.fract() != 0.0 || spp < 1.0 {
        format!(
            "not measured: transient.samples_per_period = {spp} is not a whole number of samples"
        )
    } else {
        // excitation.periods counts the periods after the ramp.
        let after_ramp = SETTLE_PERIODS + DISTORTION_PERIODS as f64;
        format!(
            "not measured: the run has {:.0} whole periods, and the window takes the last {DISTORTION_PERIODS} after the {} ramp periods and {SETTLE_PERIODS} of settling (raise excitation.periods to at least {after_ramp})",
            (x.duration_s() * x.frequency_hz).floor(),
            x.ramp_periods
        )
    })
}

/// `base` sampled `oversample` times as densely inside the distortion window and as before
/// outside it (the driver skips the extra samples there).
pub fn densely_in(base: Settings, oversample: u64, window: Option<Window>) -> Settings {
    let fine_dt = base.sample_dt_s / oversample as f64;
    Settings {
        sample_dt_s: fine_dt,
        sparse: crate::transient::Sparse {
            every: oversample,
            until_s: window.map_or(f64::INFINITY, |w| w.k_start as f64 * fine_dt),
        },
        ..base
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(f: f64, periods: usize, per: usize) -> Vec<f64> {
        (0..periods * per)
            .map(|i| 1.0 + i as f64 / (per as f64 * f))
            .collect()
    }

    #[test]
    fn a_known_mixture_gives_its_harmonics_and_thd() {
        let (f, per) = (1000.0, 64);
        let t = grid(f, 36, per);
        // 1.0 at f, 0.1 at 2f, 0.05 at 3f, 0.02 at f/2, and an offset.
        let v: Vec<f64> = t
            .iter()
            .map(|&t| {
                let w = 2.0 * PI * f * t;
                3.0 + w.sin()
                    + 0.1 * (2.0 * w + 0.3).sin()
                    + 0.05 * (3.0 * w).cos()
                    + 0.02 * (0.5 * w).sin()
            })
            .collect();
        let d = analyse(&t, &v, f, per);
        assert!((d.fundamental - 1.0).abs() < 1e-9);
        let thd = 100.0 * (0.1f64.powi(2) + 0.05f64.powi(2)).sqrt();
        assert!((d.thd_percent - thd).abs() < 1e-6, "{}", d.thd_percent);
        assert!((d.harmonics_db[0] - 20.0 * 0.1f64.log10()).abs() < 1e-6);
        assert!((d.subharmonic_db.half - 20.0 * 0.02f64.log10()).abs() < 1e-6);
        assert!(d.subharmonic_db.third < -200.0);
        assert_eq!(d.period_multiple, Some(2));
    }

    /// At 64 samples a period (the phasor made afresh at every period's start) and at 80 (the
    /// default run's, the fresh phasors at other phases), against the DFT with each sample's
    /// phasor from its own time.
    #[test]
    fn the_one_pass_spectrum_equals_the_direct_dft() {
        for per in [64, 80] {
            let f = 700.0;
            let t = grid(f, 36, per);
            let v: Vec<f64> = t
                .iter()
                .map(|&t| {
                    let w = 2.0 * PI * f * t;
                    w.sin().powi(3)
                        + 0.3 * (w / 3.0).cos()
                        + 0.2 * (w / 2.0 + 0.4).sin()
                        + 0.01 * (7.0 * w).cos()
                })
                .collect();
            let spec = sixth_spectrum(&t, &v, f);
            let bins = [2, 3].into_iter().chain((1..=10).map(|k| 6 * k));
            for m in bins {
                let direct = amplitude(&t, &v, m as f64 * f / 6.0);
                assert!(
                    (spec[m] - direct).abs() < 1e-12,
                    "{per}, bin {m}: {} vs {direct}",
                    spec[m]
                );
            }
            // The signal's own lines: f/3, f/2, f (3/4 of sin^3), 3 f (1/4), 7 f.
            for (m, a) in [(2, 0.3), (3, 0.2), (6, 0.75), (18, 0.25), (42, 0.01)] {
                assert!(
                    (spec[m] - a).abs() < 1e-12,
                    "{per}, bin {m}: {} vs {a}",
                    spec[m]
                );
            }
        }
    }

    #[test]
    fn a_pure_tone_is_periodic_without_distortion() {
        let (f, per) = (250.0, 64);
        let t = grid(f, 36, per);
        let v: Vec<f64> = t.iter().map(|&t| (2.0 * PI * f * t).sin()).collect();
        let d = analyse(&t, &v, f, per);
        assert!(d.thd_percent < 1e-9);
        assert_eq!(d.period_multiple, Some(1));
    }
}
