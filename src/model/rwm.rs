//! The nonlinear visco-elastic round-window membrane (Section 3, Table 1, docs/MODEL.md, "The round-window membrane").
//!
//! Per load step the RWM is a Kelvin element ([`super::kelvin`]); over displacement its
//! parameters follow least-squares polynomials through the steps (the paper's Fig. 4):
//! c1(y), c2(y), d2(y) evaluated at |y|. On the volume coordinate y_cf the implanted membrane
//! acts with the pressure-load factor s:
//! - quasi-static force (omega -> 0): F_rw,static(y) = s F1(y), F1(y) = sign(y) int_0^|y| c1;
//! - dynamic tangent stiffness (omega -> inf): s (c1 + c2)(y);
//! - time domain: F_rw = s [F1(y) + q] + d_rw dy/dt, dq/dt = c2(y) dy/dt - q / tau(y),
//!   tau(y) the piecewise-linear interpolation of d2_k/c2_k at y_k, clamped outside.

use crate::math::{interp, poly::Poly};

/// The fitted membrane law.
#[derive(Debug, Clone, PartialEq)]
pub struct RwmLaw {
    /// c1(y) \[N/m\], y in m.
    pub c1: Poly,
    /// c2(y) \[N/m\].
    pub c2: Poly,
    /// d2(y) \[N s/m\].
    pub d2: Poly,
    /// Antiderivative of c1 with F1(0) = 0 \[N\].
    f1: Poly,
    /// Step displacements y_k \[m\], increasing.
    pub step_displacements_m: Vec<f64>,
    /// Relaxation times d2_k / c2_k at y_k \[s\].
    pub step_tau_s: Vec<f64>,
    /// Pressure-load factor s \[-\] (volume-equivalent coordinate).
    pub load_factor: f64,
    /// Viscous damping on top of the Kelvin element \[N s/m\].
    pub damping_ns_per_m: f64,
}

/// Why a membrane law could not be built from its table.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RwmFitError {
    /// The step table does not determine a polynomial of the requested degree.
    #[error("{n} load steps cannot determine a polynomial of degree {degree} (need distinct displacements, at least degree + 1 of them)")]
    Underdetermined {
        /// Number of steps given.
        n: usize,
        /// Requested degree.
        degree: usize,
    },
    /// A fitted stiffness or damping is not positive somewhere on [0, y_max].
    #[error("the fitted {which}(y) is not positive at y = {y_m:e} m ({value}); the law would be unstable")]
    NonPositive {
        /// Name of the parameter (c1, c2, d2).
        which: &'static str,
        /// Displacement where it fails \[m\].
        y_m: f64,
        /// Fitted value there.
        value: f64,
    },
}

impl RwmLaw {
    /// Fits the law to a step table: displacements y_k \[m\] and the Kelvin parameters per step.
    pub fn fit(
        y_m: &[f64],
        c1_n_per_m: &[f64],
        c2_n_per_m: &[f64],
        d2_ns_per_m: &[f64],
        degree: usize,
        load_factor: f64,
        damping_ns_per_m: f64,
    ) -> Result<Self, RwmFitError> {
        let under = || RwmFitError::Underdetermined {
            n: y_m.len(),
            degree,
        };
        let c1 = Poly::fit(y_m, c1_n_per_m, degree).ok_or_else(under)?;
        let c2 = Poly::fit(y_m, c2_n_per_m, degree).ok_or_else(under)?;
        let d2 = Poly::fit(y_m, d2_ns_per_m, degree).ok_or_else(under)?;
        let y_max = y_m.iter().cloned().fold(0.0, f64::max);
        for (which, p) in [("c1", &c1), ("c2", &c2), ("d2", &d2)] {
            for i in 0..=200 {
                let y = y_max * i as f64 / 200.0;
                let v = p.eval(y);
                if v <= 0.0 || !v.is_finite() {
                    return Err(RwmFitError::NonPositive {
                        which,
                        y_m: y,
                        value: v,
                    });
                }
            }
        }
        let mut idx: Vec<usize> = (0..y_m.len()).collect();
        idx.sort_by(|&a, &b| y_m[a].total_cmp(&y_m[b]));
        let f1 = c1.integral();
        Ok(Self {
            c1,
            c2,
            d2,
            f1,
            step_displacements_m: idx.iter().map(|&i| y_m[i]).collect(),
            step_tau_s: idx
                .iter()
                .map(|&i| d2_ns_per_m[i] / c2_n_per_m[i])
                .collect(),
            load_factor,
            damping_ns_per_m,
        })
    }

    /// c1(|y|) \[N/m\].
    pub fn c1_n_per_m(&self, y_m: f64) -> f64 {
        self.c1.eval(y_m.abs())
    }

    /// c2(|y|) \[N/m\].
    pub fn c2_n_per_m(&self, y_m: f64) -> f64 {
        self.c2.eval(y_m.abs())
    }

    /// d2(|y|) \[N s/m\].
    pub fn d2_ns_per_m(&self, y_m: f64) -> f64 {
        self.d2.eval(y_m.abs())
    }

    /// F1(y) = sign(y) int_0^|y| c1 \[N\] (unscaled, odd in y).
    pub fn f1_n(&self, y_m: f64) -> f64 {
        y_m.signum() * self.f1.eval(y_m.abs())
    }

    /// Quasi-static membrane force on the volume coordinate: s F1(y) \[N\].
    pub fn static_force_n(&self, y_m: f64) -> f64 {
        self.load_factor * self.f1_n(y_m)
    }

    /// Quasi-static tangent stiffness d(s F1)/dy = s c1(|y|) \[N/m\].
    pub fn static_stiffness_n_per_m(&self, y_m: f64) -> f64 {
        self.load_factor * self.c1_n_per_m(y_m)
    }

    /// Dynamic tangent stiffness at an equilibrium (omega -> inf, Eq. 10): s (c1 + c2)(|y|) \[N/m\].
    pub fn dynamic_stiffness_n_per_m(&self, y_m: f64) -> f64 {
        self.load_factor * (self.c1_n_per_m(y_m) + self.c2_n_per_m(y_m))
    }

    /// Relaxation time tau(|y|) \[s\]: linear interpolation of d2_k/c2_k, clamped outside.
    pub fn tau_s(&self, y_m: f64) -> f64 {
        interp::linear_clamped(&self.step_displacements_m, &self.step_tau_s, y_m.abs())
    }

    /// d tau / dy \[s/m\] (for the Jacobian; odd in y).
    pub fn tau_slope_s_per_m(&self, y_m: f64) -> f64 {
        y_m.signum()
            * interp::linear_clamped_slope(&self.step_displacements_m, &self.step_tau_s, y_m.abs())
    }

    /// Maxwell-branch state that a quick application of y from rest leaves: q = sign(y) int_0^|y| c2 \[N\].
    /// (With the time-domain law, dq/dt = c2(y) dy/dt when the loading is fast against tau.)
    pub fn unrelaxed_branch_n(&self, y_m: f64) -> f64 {
        y_m.signum() * self.c2.integral().eval(y_m.abs())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::table1;

    fn law() -> RwmLaw {
        let y: Vec<f64> = (1..=6)
            .map(|k| k as f64 * table1::STEP_DISPLACEMENT_M)
            .collect();
        RwmLaw::fit(
            &y,
            &table1::C1_N_PER_M,
            &table1::C2_N_PER_M,
            &table1::D2_NS_PER_M,
            3,
            table1::LOAD_FACTOR,
            1e-6,
        )
        .unwrap()
    }

    #[test]
    fn cubic_fit_passes_near_the_table_points() {
        let l = law();
        for k in 0..6 {
            let y = (k + 1) as f64 * table1::STEP_DISPLACEMENT_M;
            // A cubic through six noisy points: residuals of a few N/m are what Fig. 4 shows.
            assert!((l.c1_n_per_m(y) - table1::C1_N_PER_M[k]).abs() < 8.0);
            assert!((l.c2_n_per_m(y) - table1::C2_N_PER_M[k]).abs() < 15.0);
        }
    }

    #[test]
    fn static_force_is_odd_and_its_slope_is_s_c1() {
        let l = law();
        let y = 12e-6;
        assert_eq!(l.static_force_n(-y), -l.static_force_n(y));
        let h = 1e-9;
        let fd = (l.static_force_n(y + h) - l.static_force_n(y - h)) / (2.0 * h);
        assert!((fd - l.static_stiffness_n_per_m(y)).abs() < 1e-6 * fd);
    }

    #[test]
    fn tau_interpolates_table1_and_clamps() {
        let l = law();
        let y1 = table1::STEP_DISPLACEMENT_M;
        assert!((l.tau_s(0.0) - 41.0 / 48.0).abs() < 1e-15);
        assert!((l.tau_s(y1) - 41.0 / 48.0).abs() < 1e-15);
        assert!((l.tau_s(1.5 * y1) - 0.5 * (41.0 / 48.0 + 55.0 / 77.0)).abs() < 1e-12);
        assert!((l.tau_s(1.0) - 134.0 / 348.0).abs() < 1e-15);
    }

    #[test]
    fn a_non_positive_fit_is_refused() {
        let y = [1e-5, 2e-5, 3e-5, 4e-5];
        let c = [10.0, -50.0, 10.0, 10.0];
        let err = RwmLaw::fit(&y, &c, &[1.0; 4], &[1.0; 4], 3, 12.0, 0.0).unwrap_err();
        assert!(matches!(err, RwmFitError::NonPositive { which: "c1", .. }));
    }
}
