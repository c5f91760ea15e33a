//! The step-size controller of the explicit core: the PI controller of Hairer & Wanner
//! (Solving ODEs II, IV.2, Eq. 2.43c, as in DOPRI5), with its memory of the last accepted
//! error.
//!
//! After an accepted step with error norm err (<= 1):
//! h_new = h / clamp(err^alpha / err_prev^beta / 0.9, 1/5, 10), so at most 5 times larger and
//! at most 10 times smaller, with alpha = 1/(q + 1) - 0.75 beta for an error estimate of order
//! q (0.17 for Tsitouras' pair, q = 4), beta = 0.04, err_prev >= 1e-4 the previous accepted
//! step's norm. After a rejection (err > 1):
//! h_new = h / clamp(err^alpha / 0.9, 1, 5), never larger.

/// The controller's beta.
const BETA: f64 = 0.04;
/// The controller's alpha for an error estimate of order `q`: 1/(q + 1) - 0.75 beta.
const fn alpha(q: i32) -> f64 {
    1.0 / (q as f64 + 1.0) - 0.75 * BETA
}
/// ln of the floor 1e-4 of err_prev.
const LN_ERR_FLOOR: f64 = -9.210_340_371_976_182;
/// The safety factor.
const SAFETY: f64 = 0.9;

/// The PI controller, its exponent and its memory: ln err_prev of the last accepted step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PiController {
    /// alpha \[-\].
    alpha: f64,
    /// ln err_prev, err_prev >= 1e-4.
    ln_err_prev: f64,
}

impl PiController {
    /// A controller for an error estimate of order `q`, with no accepted step yet (err_prev
    /// at its floor).
    pub const fn new(q: i32) -> Self {
        Self {
            alpha: alpha(q),
            ln_err_prev: LN_ERR_FLOOR,
        }
    }

    /// The next step size \[s\] after a step of `h` \[s\] accepted with error norm `err`
    /// (0 <= err <= 1, `ln_err` = ln err), remembering err. err^alpha / err_prev^beta is one
    /// exp of logarithms (one ln and one exp a step instead of two pow).
    pub fn accepted(&mut self, h: f64, ln_err: f64) -> f64 {
        let fac = ((self.alpha * ln_err - BETA * self.ln_err_prev).exp() / SAFETY).clamp(0.2, 10.0);
        self.ln_err_prev = ln_err.max(LN_ERR_FLOOR);
        h / fac
    }

    /// The retried step size \[s\] after a step of `h` \[s\] rejected with error norm
    /// err > 1 (`ln_err` = ln err).
    pub fn rejected(&self, h: f64, ln_err: f64) -> f64 {
        h / ((self.alpha * ln_err).exp() / SAFETY).clamp(1.0, 5.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Tsitouras' pair: q = 4, alpha = 0.17.
    const ALPHA: f64 = 0.17;

    #[test]
    fn alpha_follows_the_estimates_order() {
        assert!((PiController::new(4).alpha - ALPHA).abs() < 1e-15);
        assert!((PiController::new(5).alpha - (1.0 / 6.0 - 0.03)).abs() < 1e-15);
    }

    #[test]
    fn an_error_at_the_target_keeps_the_step_and_growth_and_shrinkage_are_bounded() {
        // After an accepted step of err 1 (err_prev = 1), a step of err e gives
        // h / (e^alpha / 0.9): the same h for e = 0.9^(1/alpha).
        let mut c = PiController::new(4);
        c.accepted(1.0, 0.0);
        let e: f64 = 0.9f64.powf(1.0 / ALPHA);
        let h = c.accepted(1.0, e.ln());
        assert!((h - 1.0).abs() < 1e-12, "{h}");
        // A tiny error grows the step at most 5 times.
        assert_eq!(PiController::new(4).accepted(1.0, (1e-30f64).ln()), 5.0);
        // A rejection just over the tolerance shrinks the step by the safety factor, and a
        // large one at most 5 times.
        let c = PiController::new(4);
        assert!((c.rejected(1.0, (1.0 + 1e-15f64).ln()) - SAFETY).abs() < 1e-12);
        assert_eq!(c.rejected(1.0, (1e30f64).ln()), 0.2);
        // Between: h / (err^alpha / 0.9).
        let err: f64 = 100.0;
        let want = 0.9 / err.powf(ALPHA);
        assert!((c.rejected(1.0, err.ln()) - want).abs() < 1e-12);
    }

    #[test]
    fn the_memory_takes_the_last_accepted_error_above_its_floor() {
        let mut c = PiController::new(4);
        c.accepted(1.0, (1e-8f64).ln());
        assert_eq!(c.ln_err_prev, LN_ERR_FLOOR);
        c.accepted(1.0, (0.5f64).ln());
        assert_eq!(c.ln_err_prev, (0.5f64).ln());
        // h / (err^alpha / err_prev^beta / 0.9) with err_prev = 0.5.
        let h = c.accepted(1.0, (0.25f64).ln());
        let want = 0.9 / (0.25f64.powf(ALPHA) / 0.5f64.powf(BETA));
        assert!((h - want).abs() < 1e-12, "{h} vs {want}");
    }
}
