//! The per-segment method choice of [`super::Method::AutoBdf`] and
//! [`super::Method::AutoEsdirk34`]: explicit where the segment is not stiff, implicit where it
//! is.
//!
//! An explicit method is stable on y' = J y while h rho(J) <= [`TSIT45_STABILITY`], rho the
//! spectral radius of J (the real-axis bound of Tsitouras 5(4); the ear's poles are well damped
//! or near the imaginary axis, where the bound is similar; Verner 6(5)'s region is larger, 4.86
//! on the real axis, so the bound holds for either pair). A segment is stiff when that bound
//! holds the explicit step below the step an implicit method would take for accuracy:
//!
//!   explicit  <=>  rho(J) h_imp <= [`TSIT45_STABILITY`],
//!
//!   h_imp = min(T_input / [`IMPLICIT_STEPS_PER_PERIOD`], h_max, span / [`IMPLICIT_STEPS_PER_SEGMENT`]),
//!
//! with T_input the shortest period of the input ([`crate::system::Hybrid::input_period_s`]),
//! h_max the step cap ([`super::Settings::max_step_s`]) and span the time to the segment's stop.
//! Where explicit, the explicit step is accuracy-limited and about 3 times longer than the
//! implicit one, while a step costs little more than a BDF step, so it pays wherever the
//! stability bound does not shorten it (the measured steps and costs: docs/TIME_DOMAIN.md and
//! docs/PERFORMANCE.md).
//!
//! The choice only moves cost, not accuracy: an explicit method whose estimate was low (the
//! Jacobian is taken at the first segment of each mode combination) stays stable through its
//! error control, at the price of short steps.
use nalgebra::DMatrix;

/// Stability bound of Tsitouras 5(4) on the negative real axis, |h lambda| (3.3; the method's
/// region reaches about 3.5).
pub const TSIT45_STABILITY: f64 = 3.3;

/// Steps per period of an oscillating input an implicit method takes for accuracy (BDF on the
/// default run at rtol 1e-8: 113 before the first lift-off, 245 after).
pub const IMPLICIT_STEPS_PER_PERIOD: f64 = 100.0;

/// Steps an implicit method takes over a segment without an oscillating input (a hold:
/// ESDIRK 3(4) crosses a quasi-static hold in tens to hundreds of steps).
pub const IMPLICIT_STEPS_PER_SEGMENT: f64 = 100.0;

/// Spectral radius max |lambda_k| of the square matrix `j`: the eigenvalues of its real Schur
/// form after Parlett-Reinsch balancing (a similarity, so the same eigenvalues; the ear's
/// Jacobian in SI units mixes entries of 1 and 1e10). 0 for an empty matrix; infinite if an
/// entry is not finite or the QR iteration does not converge within 100 n sweeps, so that such
/// a segment goes to the implicit method.
pub fn spectral_radius(mut j: DMatrix<f64>) -> f64 {
    let n = j.nrows();
    if n == 0 {
        return 0.0;
    }
    if j.iter().any(|v| !v.is_finite()) {
        return f64::INFINITY;
    }
    nalgebra::linalg::balancing::balance_parlett_reinsch(&mut j);
    match nalgebra::Schur::try_new(j, 1e-15, 100 * n) {
        Some(s) => s
            .complex_eigenvalues()
            .iter()
            .fold(0.0f64, |m, l| m.max(l.norm())),
        None => f64::INFINITY,
    }
}

/// The step \[s\] an implicit method would take for accuracy (h_imp above).
pub fn implicit_step_s(input_period_s: Option<f64>, max_step_s: Option<f64>, span_s: f64) -> f64 {
    let mut h = span_s / IMPLICIT_STEPS_PER_SEGMENT;
    if let Some(t) = input_period_s {
        h = h.min(t / IMPLICIT_STEPS_PER_PERIOD);
    }
    if let Some(cap) = max_step_s {
        h = h.min(cap);
    }
    h
}

/// Whether a segment with spectral radius `rho` \[1/s\] and implicit step `h_imp` \[s\] goes
/// to the explicit method.
pub fn explicit_pays(rho: f64, h_imp_s: f64) -> bool {
    rho * h_imp_s <= TSIT45_STABILITY
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_spectral_radius_of_an_oscillator_is_its_natural_frequency() {
        // x'' + 2 zeta w x' + w^2 x = 0: |lambda| = w for every zeta < 1.
        let w = 2.0 * std::f64::consts::PI * 1500.0;
        for zeta in [0.0, 0.05, 0.7] {
            let j = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * zeta * w]);
            let rho = spectral_radius(j);
            assert!((rho / w - 1.0).abs() < 1e-12, "zeta {zeta}: {rho} vs {w}");
        }
        // Overdamped: the fast pole, w (zeta + sqrt(zeta^2 - 1)).
        let zeta: f64 = 5.0;
        let j = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * zeta * w]);
        let fast = w * (zeta + (zeta * zeta - 1.0).sqrt());
        assert!((spectral_radius(j) / fast - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_badly_scaled_oscillator_has_the_same_radius() {
        // x' = 1e-6 v, v' = -1e16 x (a displacement in um against a velocity in m/s):
        // lambda^2 = -1e10, |lambda| = 1e5.
        let j = DMatrix::from_row_slice(2, 2, &[0.0, 1e-6, -1e16, 0.0]);
        let rho = spectral_radius(j);
        assert!((rho / 1e5 - 1.0).abs() < 1e-12, "{rho}");
        // A triangular block with a stiff first-order pole at -2e9 (an open wall's recovery).
        let j = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -1e8, -10.0, 5e3, 0.0, 0.0, -2e9]);
        assert!((spectral_radius(j) / 2e9 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_spectral_radius_is_zero_for_nothing_and_infinite_for_a_broken_jacobian() {
        assert_eq!(spectral_radius(DMatrix::zeros(0, 0)), 0.0);
        let j = DMatrix::from_row_slice(2, 2, &[0.0, f64::NAN, 1.0, 0.0]);
        assert_eq!(spectral_radius(j), f64::INFINITY);
        assert!(!explicit_pays(f64::INFINITY, 1e-6));
    }

    #[test]
    fn the_implicit_step_is_the_shortest_of_period_cap_and_span() {
        assert_eq!(implicit_step_s(None, None, 1.0), 0.01);
        assert_eq!(implicit_step_s(Some(1e-3), None, 1.0), 1e-5);
        assert_eq!(implicit_step_s(Some(1e-3), Some(2e-6), 1.0), 2e-6);
        assert_eq!(implicit_step_s(Some(1.0), None, 1e-3), 1e-5);
    }

    #[test]
    fn the_ear_at_1_khz_is_explicit_and_a_long_hold_implicit() {
        // |lambda|max of the ear, 1.6e4 1/s (measured at 1-50 mN).
        let rho = 1.6e4;
        assert!(explicit_pays(rho, implicit_step_s(Some(1e-3), None, 0.12)));
        // At 100 Hz too (h_imp = 100 us, h rho = 1.6).
        assert!(explicit_pays(rho, implicit_step_s(Some(1e-2), None, 1.0)));
        // A 10 s hold: h_imp = 0.1 s.
        assert!(!explicit_pays(rho, implicit_step_s(None, None, 10.0)));
        // A stiff contact layer (rho 1e8) even at 10 kHz.
        assert!(!explicit_pays(1e8, implicit_step_s(Some(1e-4), None, 0.01)));
    }
}
