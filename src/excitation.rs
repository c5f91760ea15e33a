//! Actuator excitation F_e(t) (docs/MODEL.md, "The time domain"): a ramped sinusoid, a linear chirp, a force step,
//! a sampled waveform (audio) or nothing.

use crate::math::phasor::Phasor;
use crate::math::spline::UniformSpline;
use std::f64::consts::PI;
use std::sync::Arc;

/// The sin^2 ramp w(t) = sin^2(pi t / (2 T_r)) for 0 < t < T_r, 0 before, 1 after.
pub fn ramp(t_s: f64, ramp_s: f64) -> f64 {
    if t_s <= 0.0 {
        0.0
    } else if t_s < ramp_s {
        (PI * t_s / (2.0 * ramp_s)).sin().powi(2)
    } else {
        1.0
    }
}

/// A sinusoid with a sin^2 ramp: F_e = A w(t) sin(2 pi f t), T_r = n_ramp / f.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RampedSine {
    /// Amplitude A \[N\].
    pub amplitude_n: f64,
    /// Frequency f \[Hz\].
    pub frequency_hz: f64,
    /// Ramp length in periods (0: no ramp).
    pub ramp_periods: f64,
}

impl RampedSine {
    /// F_e(t) \[N\].
    pub fn force_n(&self, t_s: f64) -> f64 {
        self.amplitude_n * ramp(t_s, self.ramp_end_s()) * (2.0 * PI * self.frequency_hz * t_s).sin()
    }

    /// [`Self::force_n`] with both sines from `p`'s phasors (one `sin_cos` per step instead of
    /// up to two `sin` per stage, [`crate::math::phasor`]).
    pub fn force_n_with(&self, t_s: f64, p: &Phasors) -> f64 {
        SinePlan::of(self).force_n(t_s, p)
    }

    /// End of the ramp \[s\].
    pub fn ramp_end_s(&self) -> f64 {
        self.ramp_periods / self.frequency_hz
    }
}

/// A ramped sine's constants, computed once per integration instead of per call (two
/// divisions): w = 2 pi f \[rad/s\], T_r = n_ramp / f \[s\], w_r = pi / (2 T_r) \[rad/s\]. The
/// same operations as [`RampedSine::force_n_with`] made them, so the same force to the bit.
#[derive(Debug, Clone, Copy, PartialEq)]
struct SinePlan {
    /// The sine it was made for.
    of: RampedSine,
    /// w = 2 pi f \[rad/s\].
    w_rad_per_s: f64,
    /// T_r \[s\].
    ramp_end_s: f64,
    /// w_r = pi / (2 T_r) \[rad/s\] (the ramp's sin^2(w_r t)).
    w_ramp_rad_per_s: f64,
}

impl SinePlan {
    fn of(s: &RampedSine) -> Self {
        let ramp_end_s = s.ramp_end_s();
        Self {
            of: *s,
            w_rad_per_s: 2.0 * PI * s.frequency_hz,
            ramp_end_s,
            w_ramp_rad_per_s: PI / (2.0 * ramp_end_s),
        }
    }

    /// F_e = A w(t) sin(w t) \[N\] from `p`'s phasors.
    fn force_n(&self, t_s: f64, p: &Phasors) -> f64 {
        let w = if t_s <= 0.0 {
            0.0
        } else if t_s < self.ramp_end_s {
            p.ramp.sin(self.w_ramp_rad_per_s, t_s).powi(2)
        } else {
            1.0
        };
        self.of.amplitude_n * w * p.sine.sin(self.w_rad_per_s, t_s)
    }
}

/// A linear chirp with a sin^2 ramp: f(t) = f0 + (f1 - f0) t / T for t <= T, then f1;
/// F_e = A w(t) sin(phi(t)), phi = 2 pi (f0 t + (f1 - f0) t^2 / (2 T)) (continued at f1 after T).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chirp {
    /// Amplitude A \[N\].
    pub amplitude_n: f64,
    /// Start frequency f0 \[Hz\].
    pub start_hz: f64,
    /// End frequency f1 \[Hz\].
    pub end_hz: f64,
    /// Sweep duration T \[s\].
    pub sweep_s: f64,
    /// Ramp length T_r \[s\].
    pub ramp_s: f64,
}

impl Chirp {
    /// Instantaneous frequency \[Hz\].
    pub fn frequency_hz(&self, t_s: f64) -> f64 {
        let t = t_s.clamp(0.0, self.sweep_s);
        self.start_hz + (self.end_hz - self.start_hz) * t / self.sweep_s
    }

    /// Phase phi(t) \[rad\].
    pub fn phase_rad(&self, t_s: f64) -> f64 {
        let (f0, f1, big_t) = (self.start_hz, self.end_hz, self.sweep_s);
        let t = t_s.min(big_t);
        let mut phi = 2.0 * PI * (f0 * t + (f1 - f0) * t * t / (2.0 * big_t));
        if t_s > big_t {
            phi += 2.0 * PI * f1 * (t_s - big_t);
        }
        phi
    }

    /// F_e(t) \[N\].
    pub fn force_n(&self, t_s: f64) -> f64 {
        self.amplitude_n * ramp(t_s, self.ramp_s) * self.phase_rad(t_s).sin()
    }
}

/// A sampled force: F_e(t) = scale s(t), s the natural cubic spline through the samples
/// ([`UniformSpline`]; 0 outside them). The samples are shared, the scale is the level.
#[derive(Debug, Clone, PartialEq)]
pub struct Sampled {
    /// The spline through the unit waveform \[N per unit of `scale`\].
    pub waveform: Arc<UniformSpline>,
    /// The scale \[-\].
    pub scale: f64,
    /// max |samples| of the unit waveform \[N\].
    pub peak: f64,
}

impl Sampled {
    /// The waveform through `samples` \[N\] at spacing `dt_s`, at scale 1.
    pub fn new(samples: &[f64], dt_s: f64) -> Self {
        Self {
            waveform: Arc::new(UniformSpline::new(samples, dt_s)),
            scale: 1.0,
            peak: samples.iter().fold(0.0f64, |m, v| m.max(v.abs())),
        }
    }

    /// The same waveform at another scale.
    pub fn scaled(&self, scale: f64) -> Self {
        Self {
            scale,
            ..self.clone()
        }
    }
}

/// The actuator force over time.
#[derive(Debug, Clone, PartialEq)]
pub enum Excitation {
    /// F_e = 0.
    None,
    /// A ramped sinusoid.
    Sine(RampedSine),
    /// A ramped linear chirp.
    Chirp(Chirp),
    /// F_e = A for t >= t_step, else 0.
    Step {
        /// A \[N\].
        amplitude_n: f64,
        /// t_step \[s\].
        time_s: f64,
    },
    /// A sampled waveform (an audio excitation).
    Sampled(Sampled),
}

/// The phasors of one integration's ramped sine: its sine and its ramp's, the sine's constants
/// ([`SinePlan`], made by [`Phasors::new`]), and the last force given (the driver asks again at
/// the same time: a step's last stage, then its root functions there; a sample, then its
/// contact force; about a quarter of the calls).
#[derive(Debug, Clone, Default)]
pub struct Phasors {
    sine: Phasor,
    ramp: Phasor,
    /// The constants of the sine these phasors serve (checked against the sine at each call).
    plan: Option<SinePlan>,
    /// (t \[s\], F_e \[N\]) of the last call.
    last: std::cell::Cell<Option<(f64, f64)>>,
}

impl Phasors {
    /// Phasors for an integration driven by `e`, with a sine's constants made once.
    pub fn new(e: &Excitation) -> Self {
        Self {
            plan: match e {
                Excitation::Sine(s) => Some(SinePlan::of(s)),
                _ => None,
            },
            ..Self::default()
        }
    }
}

impl Excitation {
    /// F_e(t) \[N\] during an integration that owns `p`: a ramped sine from its phasors (the
    /// same force within the rounding of its angle), the others as [`Self::force_n`]; a call
    /// at the time of the previous one returns its force.
    pub fn force_n_with(&self, t_s: f64, p: &Phasors) -> f64 {
        if let Some((t, f)) = p.last.get() {
            if t == t_s {
                return f;
            }
        }
        let f = match self {
            Self::Sine(s) => match p.plan {
                Some(plan) if plan.of == *s => plan.force_n(t_s, p),
                _ => s.force_n_with(t_s, p),
            },
            _ => self.force_n(t_s),
        };
        p.last.set(Some((t_s, f)));
        f
    }

    /// F_e(t) \[N\].
    pub fn force_n(&self, t_s: f64) -> f64 {
        match self {
            Self::None => 0.0,
            Self::Sine(s) => s.force_n(t_s),
            Self::Chirp(c) => c.force_n(t_s),
            Self::Step {
                amplitude_n,
                time_s,
            } => {
                if t_s >= *time_s {
                    *amplitude_n
                } else {
                    0.0
                }
            }
            Self::Sampled(w) => w.scale * w.waveform.value(t_s),
        }
    }

    /// Times where F_e is not smooth (the step; the chirp's end of sweep).
    pub fn breakpoints_s(&self) -> Vec<f64> {
        match self {
            Self::Step { time_s, .. } if *time_s > 0.0 => vec![*time_s],
            Self::Chirp(c) => vec![c.sweep_s],
            _ => Vec::new(),
        }
    }

    /// The shortest period \[s\] of an oscillating force: 1/f of a sine, 1/f of a chirp's
    /// highest frequency; None for none, a step and a sampled waveform (whose steps the
    /// sample interval limits, [`crate::transient::Settings::max_step_s`]).
    pub fn period_s(&self) -> Option<f64> {
        match self {
            Self::Sine(s) => Some(1.0 / s.frequency_hz),
            Self::Chirp(c) => Some(1.0 / c.start_hz.max(c.end_hz)),
            Self::None | Self::Step { .. } | Self::Sampled(_) => None,
        }
    }

    /// Amplitude \[N\] (a sampled waveform: its peak sample).
    pub fn amplitude_n(&self) -> f64 {
        match self {
            Self::None => 0.0,
            Self::Sine(s) => s.amplitude_n,
            Self::Chirp(c) => c.amplitude_n,
            Self::Step { amplitude_n, .. } => *amplitude_n,
            Self::Sampled(w) => w.scale * w.peak,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_rises_smoothly_to_the_full_amplitude() {
        let e = RampedSine {
            amplitude_n: 2.0,
            frequency_hz: 100.0,
            ramp_periods: 4.0,
        };
        assert_eq!(e.force_n(0.0), 0.0);
        // A quarter period after the ramp: the full amplitude.
        assert!((e.force_n(0.04 + 0.0025) - 2.0).abs() < 1e-12);
        // Inside the ramp, at a crest of the sine (t = 22.5 ms): A sin^2(pi t / (2 T_r)).
        let expected = 2.0 * (PI * 0.0225 / 0.08).sin().powi(2);
        assert!((e.force_n(0.0225) - expected).abs() < 1e-12);
        assert!(expected > 0.5 * 2.0 && expected < 2.0);
    }

    #[test]
    fn chirp_phase_is_the_integral_of_its_frequency() {
        let c = Chirp {
            amplitude_n: 1.0,
            start_hz: 100.0,
            end_hz: 1100.0,
            sweep_s: 0.5,
            ramp_s: 0.0,
        };
        // d phi / dt = 2 pi f(t), checked by central differences before and after the sweep end.
        for t in [0.01, 0.2, 0.49, 0.6] {
            let h = 1e-6;
            let dphi = (c.phase_rad(t + h) - c.phase_rad(t - h)) / (2.0 * h);
            assert!(
                (dphi / (2.0 * PI * c.frequency_hz(t)) - 1.0).abs() < 1e-8,
                "{t}"
            );
        }
        // Closed form at the end of the sweep: 2 pi T (f0 + f1) / 2.
        assert!((c.phase_rad(0.5) - 2.0 * PI * 0.5 * 600.0).abs() < 1e-9);
    }

    /// The phasors' memo of the last call serves only that time: a sequence with repeats and
    /// returns agrees with the direct sine at every call.
    #[test]
    fn repeated_and_returning_times_give_the_direct_force() {
        let e = Excitation::Sine(RampedSine {
            amplitude_n: 1e-3,
            frequency_hz: 1000.0,
            ramp_periods: 2.0,
        });
        // Without the sine's constants, with them, and with another sine's (not used).
        let other = Excitation::Sine(RampedSine {
            amplitude_n: 2e-3,
            frequency_hz: 700.0,
            ramp_periods: 3.0,
        });
        for p in [Phasors::default(), Phasors::new(&e), Phasors::new(&other)] {
            for t in [1e-3, 2.5e-3, 2.5e-3, 1e-3, 1e-3, 0.0123, 2.5e-3, 0.0123] {
                let direct = e.force_n(t);
                assert!((e.force_n_with(t, &p) - direct).abs() <= 1e-15, "{t}");
            }
        }
    }

    /// The constants made once give the force of the constants made per call, to the bit.
    #[test]
    fn the_sine_constants_made_once_give_the_same_bits() {
        let s = RampedSine {
            amplitude_n: 1.3e-3,
            frequency_hz: 1234.5,
            ramp_periods: 30.0,
        };
        let e = Excitation::Sine(s);
        let (once, per_call) = (Phasors::new(&e), Phasors::default());
        for i in 0..20_000 {
            let t = i as f64 * 2.7e-6;
            // Not the excitation's memo: another time between the two calls.
            let a = e.force_n_with(t, &once);
            let b = s.force_n_with(t, &per_call);
            assert_eq!(a.to_bits(), b.to_bits(), "{t}");
        }
    }

    #[test]
    fn step_switches_at_its_time() {
        let s = Excitation::Step {
            amplitude_n: 3e-3,
            time_s: 0.01,
        };
        assert_eq!(s.force_n(0.0099), 0.0);
        assert_eq!(s.force_n(0.01), 3e-3);
        assert_eq!(s.breakpoints_s(), vec![0.01]);
    }
}
