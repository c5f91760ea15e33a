//! Actuator excitation F_e(t).

use std::f64::consts::PI;

/// A sinusoid with a sin^2 ramp: F_e = A w(t) sin(2 pi f t), w = sin^2(pi t / (2 T_r)) for
/// t < T_r = n_ramp / f, then 1.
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
        let tr = self.ramp_periods / self.frequency_hz;
        let w = if t_s <= 0.0 {
            0.0
        } else if t_s < tr {
            (PI * t_s / (2.0 * tr)).sin().powi(2)
        } else {
            1.0
        };
        self.amplitude_n * w * (2.0 * PI * self.frequency_hz * t_s).sin()
    }

    /// End of the ramp \[s\].
    pub fn ramp_end_s(&self) -> f64 {
        self.ramp_periods / self.frequency_hz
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
}
