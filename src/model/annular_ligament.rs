//! The nonlinear annular ligament (stapes - ground), docs/MODEL.md, "The annular ligament".
//!
//! Each law is given by its tangent stiffness k(y) (even in y); the elastic force is
//! F_el(y) = int_0^y k (odd in y). The same law holds statically and dynamically; the damper
//! d_ar acts in parallel. Laws:
//! - quadratic (reference): k = c_ar (1 + (y/y0)^2), F = c_ar (y + y^3 / (3 y0^2));
//! - power: k = c_ar (1 + (|y|/y0)^n), F = c_ar (y + sign(y) |y|^(n+1) / ((n+1) y0^n));
//! - exponential: k = c_ar exp(|y|/y0), F = sign(y) c_ar y0 (exp(|y|/y0) - 1);
//! - tabulated: k piecewise linear through (y_j, k_j), y_j >= 0 increasing from 0, constant
//!   beyond the last point; F the exact integral of that interpolant;
//! - linear: k = c_ar.

use crate::math::interp;

/// Tangent-stiffness law of the annular ligament.
#[derive(Debug, Clone, PartialEq)]
pub enum LigamentLaw {
    /// k = c (constant).
    Linear {
        /// Stiffness \[N/m\].
        c_n_per_m: f64,
    },
    /// k = c (1 + (|y|/y0)^n); n = 2 is the reference calibration.
    Power {
        /// Small-signal stiffness c_ar \[N/m\].
        c_n_per_m: f64,
        /// Scale y0 \[m\].
        y0_m: f64,
        /// Exponent n \[-\], > 0.
        exponent: f64,
    },
    /// k = c exp(|y|/y0).
    Exponential {
        /// Small-signal stiffness c_ar \[N/m\].
        c_n_per_m: f64,
        /// Scale y0 \[m\].
        y0_m: f64,
    },
    /// k(|y|) piecewise linear through a table.
    Tabulated {
        /// Displacements y_j \[m\]: starting at 0, strictly increasing.
        y_m: Vec<f64>,
        /// Tangent stiffnesses k_j \[N/m\], positive.
        k_n_per_m: Vec<f64>,
    },
}

/// r^n without the general pow for a whole exponent up to 20 (the range the key allows;
/// the hot path of the ligament's law): the reference exponent 2 as one product, other whole
/// ones by squaring inline (no call to the runtime's `__powidf2`), within a few ulps of powf.
#[inline]
fn pow(r: f64, n: f64) -> f64 {
    if n == 2.0 {
        r * r
    } else if n.fract() == 0.0 && (1.0..=20.0).contains(&n) {
        let (mut e, mut base, mut acc) = (n as u32, r, 1.0);
        while e > 0 {
            if e & 1 == 1 {
                acc *= base;
            }
            base *= base;
            e >>= 1;
        }
        acc
    } else {
        r.powf(n)
    }
}

impl LigamentLaw {
    /// The reference calibration (docs/MODEL.md, "The annular ligament"): quadratic with c_ar and y0.
    pub fn quadratic(c_n_per_m: f64, y0_m: f64) -> Self {
        Self::Power {
            c_n_per_m,
            y0_m,
            exponent: 2.0,
        }
    }

    /// Small-signal stiffness k(0) \[N/m\].
    pub fn small_signal_n_per_m(&self) -> f64 {
        self.tangent_n_per_m(0.0)
    }

    /// Tangent stiffness k(y) \[N/m\].
    pub fn tangent_n_per_m(&self, y_m: f64) -> f64 {
        let a = y_m.abs();
        match self {
            Self::Linear { c_n_per_m } => *c_n_per_m,
            Self::Power {
                c_n_per_m,
                y0_m,
                exponent,
            } => c_n_per_m * (1.0 + pow(a / y0_m, *exponent)),
            Self::Exponential { c_n_per_m, y0_m } => c_n_per_m * (a / y0_m).exp(),
            Self::Tabulated { y_m, k_n_per_m } => interp::linear_clamped(y_m, k_n_per_m, a),
        }
    }

    /// Elastic force F_el(y) = int_0^y k \[N\].
    pub fn force_n(&self, y_m: f64) -> f64 {
        let a = y_m.abs();
        let f = match self {
            Self::Linear { c_n_per_m } => c_n_per_m * a,
            Self::Power {
                c_n_per_m,
                y0_m,
                exponent,
            } => {
                // c (a + a^(n+1) / ((n+1) y0^n)) = c a (1 + (a/y0)^n / (n+1)).
                c_n_per_m * a * (1.0 + pow(a / y0_m, *exponent) / (exponent + 1.0))
            }
            Self::Exponential { c_n_per_m, y0_m } => c_n_per_m * y0_m * (a / y0_m).exp_m1(),
            Self::Tabulated {
                y_m: ys,
                k_n_per_m: ks,
            } => {
                let mut f = 0.0;
                for j in 0..ys.len() - 1 {
                    if a <= ys[j] {
                        break;
                    }
                    let hi = a.min(ys[j + 1]);
                    let kh = interp::linear_clamped(ys, ks, hi);
                    f += 0.5 * (ks[j] + kh) * (hi - ys[j]);
                }
                let last = ys[ys.len() - 1];
                if a > last {
                    f += ks[ks.len() - 1] * (a - last);
                }
                f
            }
        };
        y_m.signum() * f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn laws() -> Vec<LigamentLaw> {
        vec![
            LigamentLaw::Linear { c_n_per_m: 1000.0 },
            LigamentLaw::quadratic(1000.0, 3.686e-6),
            LigamentLaw::Power {
                c_n_per_m: 1000.0,
                y0_m: 5e-6,
                exponent: 1.5,
            },
            LigamentLaw::Exponential {
                c_n_per_m: 1000.0,
                y0_m: 5e-6,
            },
            LigamentLaw::Tabulated {
                y_m: vec![0.0, 5e-6, 10e-6, 20e-6],
                k_n_per_m: vec![1000.0, 2000.0, 6000.0, 20000.0],
            },
        ]
    }

    #[test]
    fn quadratic_law_has_the_closed_form_of_spec_section_3() {
        let l = LigamentLaw::quadratic(1000.0, 3.686e-6);
        let y: f64 = 7e-6;
        let expected = 1000.0 * (y + y.powi(3) / (3.0 * 3.686e-6_f64.powi(2)));
        assert!((l.force_n(y) - expected).abs() < 1e-12 * expected);
        assert_eq!(l.small_signal_n_per_m(), 1000.0);
    }

    /// The products of `pow` against exp(n ln r), for every whole exponent the key allows.
    #[test]
    fn whole_powers_by_squaring_agree_with_the_exponential_form() {
        for n in 1..=20 {
            for r in [0.03, 0.5, 1.0, 1.7, 9.0] {
                let want = (f64::from(n) * f64::ln(r)).exp();
                let got = pow(r, f64::from(n));
                assert!(
                    (got - want).abs() <= 1e-13 * want,
                    "{r}^{n}: {got} against {want}"
                );
            }
        }
    }

    /// A whole exponent (products) and a fractional one (powf) against the closed forms
    /// c (1 + (a/y0)^n) and c (a + a^(n+1) / ((n+1) y0^n)).
    #[test]
    fn power_laws_have_their_closed_forms_for_whole_and_fractional_exponents() {
        for n in [1.0, 3.0, 7.0, 2.5, 0.7] {
            let (c, y0) = (800.0, 4e-6);
            let l = LigamentLaw::Power {
                c_n_per_m: c,
                y0_m: y0,
                exponent: n,
            };
            for y in [-9e-6_f64, 2e-6, 11e-6] {
                let a = y.abs();
                let k = c * (1.0 + (a / y0).powf(n));
                let f = c * (a + a.powf(n + 1.0) / ((n + 1.0) * y0.powf(n))) * y.signum();
                assert!(
                    (l.tangent_n_per_m(y) - k).abs() < 1e-13 * k,
                    "n = {n}, y = {y}"
                );
                assert!(
                    (l.force_n(y) - f).abs() < 1e-13 * f.abs(),
                    "n = {n}, y = {y}"
                );
            }
        }
    }

    #[test]
    fn tangent_is_the_derivative_of_the_force_for_every_law() {
        for law in laws() {
            for &y in &[-17e-6, -3e-6, 1e-6, 7.5e-6, 30e-6] {
                let h = 1e-10;
                let fd = (law.force_n(y + h) - law.force_n(y - h)) / (2.0 * h);
                let k = law.tangent_n_per_m(y);
                assert!((fd - k).abs() < 1e-5 * k, "{law:?} at {y}: {fd} vs {k}");
            }
        }
    }

    #[test]
    fn forces_are_odd_and_monotone() {
        for law in laws() {
            let mut last = f64::NEG_INFINITY;
            for i in -50..=50 {
                let y = i as f64 * 1e-6;
                assert_eq!(law.force_n(-y), -law.force_n(y));
                let f = law.force_n(y);
                assert!(f > last);
                last = f;
            }
        }
    }
}
