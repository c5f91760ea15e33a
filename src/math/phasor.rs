//! sin(w t) at times close to one another (the stages of one integration step) from one
//! sin/cos pair: with (s0, c0) = (sin w t0, cos w t0) at a reference time t0 and
//! x = w (t - t0), sin(w t) = s0 cos x + c0 sin x, where sin x and cos x are their Taylor
//! series for |x| <= [`MAX_OFFSET_RAD`] (to x^9 and x^10: remainders below x^11/11! and
//! x^12/12!, 3e-19 and 2e-21 at 0.1 rad). The references sit on a fixed grid of the angle
//! (w t0 = 2 M k, M = [`MAX_OFFSET_RAD`]): one `sin_cos` per 0.2 rad instead of one `sin` per
//! stage, and the value a function of t alone.

use std::cell::Cell;

/// The largest offset w (t - t0) served from the reference \[rad\].
pub const MAX_OFFSET_RAD: f64 = 0.1;

/// 1.5 * 2^52: x + R - R is x rounded to an integer (to nearest, ties to even) for
/// |x| < 2^51.
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// x rounded to an integer without a call into libm (the baseline x86-64 target has no
/// rounding instruction, and `f64::round` was 1.3 % of a run): by [`ROUNDER`] where it holds,
/// else `f64::round`.
fn round(x: f64) -> f64 {
    if x.abs() < 2_251_799_813_685_248.0 {
        (x + ROUNDER) - ROUNDER
    } else {
        x.round()
    }
}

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

/// sin(w t) for one angular frequency w \[rad/s\], with the references of the last two
/// cells it was asked in. One per integration (not shared between threads: it is a `Cell`).
#[derive(Debug, Clone, Default)]
pub struct Phasor {
    /// (k, sin 2Mk, cos 2Mk) of the last even and the last odd cell k.
    cells: [Cell<Option<(f64, f64, f64)>>; 2],
}

impl Phasor {
    /// sin(w t); `w` must be the same at every call. A pure function of (w, t): the angle
    /// theta = w t is served from the reference of its cell k = round(theta / 2M)
    /// (M = [`MAX_OFFSET_RAD`]), theta_0 = 2Mk and x = theta - theta_0, |x| <= M, so the value
    /// does not depend on which times were asked before (a run's result does not depend on
    /// what was sampled or on where it ends). One `sin_cos` per cell and the series within.
    pub fn sin(&self, w: f64, t: f64) -> f64 {
        let theta = w * t;
        let k = round(theta * (0.5 / MAX_OFFSET_RAD));
        let theta0 = k * (2.0 * MAX_OFFSET_RAD);
        let slot = &self.cells[(k as i64).rem_euclid(2) as usize];
        let (s0, c0) = match slot.get() {
            Some((kc, s0, c0)) if kc == k => (s0, c0),
            _ => {
                let (s0, c0) = theta0.sin_cos();
                slot.set(Some((k, s0, c0)));
                (s0, c0)
            }
        };
        let (sx, cx) = small_sin_cos(theta - theta0);
        s0 * cx + c0 * sx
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

    #[test]
    fn the_rounding_is_to_the_nearest_integer() {
        for x in [
            0.0,
            0.4,
            0.5,
            0.6,
            1.5,
            2.5,
            -0.5,
            -0.6,
            -1.5,
            123456.49,
            1e15 + 0.75,
            3e15 + 0.5,
        ] {
            let r = round(x);
            assert_eq!(r.fract(), 0.0, "{x}");
            assert!((r - x).abs() <= 0.5, "{x} -> {r}");
        }
        assert_eq!(round(2.5), 2.0);
        assert_eq!(round(0.6), 1.0);
        assert_eq!(round(-0.6), -1.0);
    }

    /// The value at t does not depend on the times asked before: the same times in another
    /// order, and with others between them, give the same bits.
    #[test]
    fn the_value_is_a_function_of_the_time_alone() {
        let w = 2.0 * std::f64::consts::PI * 1234.5;
        let times: Vec<f64> = (0..5000)
            .map(|i| 1e-3 * ((i * 7919) % 5000) as f64 / 37.0)
            .collect();
        let ordered = Phasor::default();
        let a: Vec<f64> = times.iter().map(|&t| ordered.sin(w, t)).collect();
        let mixed = Phasor::default();
        let b: Vec<f64> = times
            .iter()
            .rev()
            .map(|&t| {
                mixed.sin(w, 0.7 * t + 1e-4);
                mixed.sin(w, t)
            })
            .collect();
        let b: Vec<f64> = b.into_iter().rev().collect();
        assert_eq!(a, b);
        for (&t, &s) in times.iter().zip(&a) {
            assert!((s - (w * t).sin()).abs() < 1e-14, "{t}");
        }
    }
}
