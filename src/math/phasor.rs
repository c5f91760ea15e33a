//! sin(w t) at times close to one another (the stages of one integration step) from one
//! sin/cos pair: with (s0, c0) = (sin w t0, cos w t0) at a reference time t0 and
//! x = w (t - t0), sin(w t) = s0 cos x + c0 sin x, where sin x and cos x are their Taylor
//! series for |x| <= [`MAX_OFFSET_RAD`] (to x^9 and x^10: remainders below x^11/11! and
//! x^12/12!, 3e-19 and 2e-21 at 0.1 rad). Farther from t0 the pair is computed anew at t,
//! which becomes the reference: about one `sin_cos` per step instead of one `sin` per stage.

use std::cell::Cell;

/// The largest offset w (t - t0) served from the reference \[rad\].
pub const MAX_OFFSET_RAD: f64 = 0.1;

/// (sin x, cos x) for |x| <= [`MAX_OFFSET_RAD`], by their Taylor series.
pub fn small_sin_cos(x: f64) -> (f64, f64) {
    let x2 = x * x;
    let s = x
        * (1.0
            + x2 * (-1.0 / 6.0
                + x2 * (1.0 / 120.0 + x2 * (-1.0 / 5040.0 + x2 * (1.0 / 362_880.0)))));
    let c = 1.0
        + x2 * (-0.5
            + x2 * (1.0 / 24.0
                + x2 * (-1.0 / 720.0 + x2 * (1.0 / 40_320.0 + x2 * (-1.0 / 3_628_800.0)))));
    (s, c)
}

/// sin(w t) for one angular frequency w \[rad/s\], with its last reference (t0, sin w t0,
/// cos w t0). One per integration (not shared between threads: it is a `Cell`).
#[derive(Debug, Clone, Default)]
pub struct Phasor {
    reference: Cell<Option<(f64, f64, f64)>>,
}

impl Phasor {
    /// sin(w t); `w` must be the same at every call.
    pub fn sin(&self, w: f64, t: f64) -> f64 {
        if let Some((t0, s0, c0)) = self.reference.get() {
            let x = w * (t - t0);
            if x.abs() <= MAX_OFFSET_RAD {
                let (sx, cx) = small_sin_cos(x);
                return s0 * cx + c0 * sx;
            }
        }
        let (s, c) = (w * t).sin_cos();
        self.reference.set(Some((t, s, c)));
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_small_angle_series_agree_with_libm() {
        for k in -1000..=1000 {
            let x = MAX_OFFSET_RAD * k as f64 / 1000.0;
            let (s, c) = small_sin_cos(x);
            assert!(
                (s - x.sin()).abs() <= 2.0 * f64::EPSILON * x.abs().max(1e-300),
                "{x}"
            );
            assert!((c - x.cos()).abs() <= f64::EPSILON, "{x}");
        }
    }

    /// Over the stage times of steps of a run at 1 kHz (75 steps a period, stages at
    /// Tsitouras' nodes), within the rounding of the angle w t itself.
    #[test]
    fn a_run_of_stage_times_agrees_with_the_direct_sine() {
        let w = 2.0 * std::f64::consts::PI * 1000.0;
        let p = Phasor::default();
        let h = 1e-3 / 75.0;
        let nodes = [0.161, 0.327, 0.9, 0.98, 1.0];
        let mut worst: f64 = 0.0;
        let mut t = 0.0;
        for n in 0..9000 {
            // Steps of varying size, one event-like jump back inside a step every 100 steps.
            let hn = h * (0.5 + (n % 7) as f64 / 7.0);
            for c in nodes {
                let ts = t + c * hn;
                worst = worst.max((p.sin(w, ts) - (w * ts).sin()).abs());
            }
            if n % 100 == 0 {
                let back = t + 0.3 * hn;
                worst = worst.max((p.sin(w, back) - (w * back).sin()).abs());
            }
            t += hn;
        }
        // The direct sine's own argument w t rounds to 1e-13 rad near t = 0.1 s.
        assert!(worst < 5e-13, "{worst}");
        assert!(t > 0.09);
    }
}
