//! The Kelvin model (standard linear solid) of one RWM load step, Section 3, Eq. 4-10.
//!
//! A spring c1 in parallel with a Maxwell branch (spring c2 in series with damper d2):
//! F + (d2/c2) dF/dt = c1 y + d2 (1 + c1/c2) dy/dt        (Eq. 4)

/// Parameters of one Kelvin element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kelvin {
    /// Parallel spring c1 \[N/m\].
    pub c1_n_per_m: f64,
    /// Maxwell spring c2 \[N/m\].
    pub c2_n_per_m: f64,
    /// Maxwell damper d2 \[N s/m\].
    pub d2_ns_per_m: f64,
}

impl Kelvin {
    /// Relaxation time tau = d2 / c2 \[s\] (Eq. 7).
    pub fn tau_s(&self) -> f64 {
        self.d2_ns_per_m / self.c2_n_per_m
    }

    /// Force after a displacement step y_st at t_st, evaluated dt = t - t_st later (Eq. 6):
    /// F = (c1 + c2 exp(-dt/tau)) y_st for dt >= 0, and 0 before the step.
    pub fn relaxation_force_n(&self, y_step_m: f64, dt_s: f64) -> f64 {
        if dt_s < 0.0 {
            return 0.0;
        }
        (self.c1_n_per_m + self.c2_n_per_m * (-dt_s / self.tau_s()).exp()) * y_step_m
    }

    /// Equivalent Voigt parameters (c_res \[N/m\], d_res \[N s/m\]) at angular frequency omega
    /// \[rad/s\], from the transfer function F/y (Eq. 8):
    /// c_res = (c2^2 c1 + d2^2 w^2 (c1 + c2)) / (c2^2 + d2^2 w^2),
    /// d_res = c2^2 d2 / (c2^2 + d2^2 w^2).
    pub fn voigt_equivalent(&self, omega_rad_s: f64) -> (f64, f64) {
        let (c1, c2, d2) = (self.c1_n_per_m, self.c2_n_per_m, self.d2_ns_per_m);
        let dw2 = (d2 * omega_rad_s).powi(2);
        let den = c2 * c2 + dw2;
        ((c2 * c2 * c1 + dw2 * (c1 + c2)) / den, c2 * c2 * d2 / den)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::table1;

    fn step(k: usize) -> Kelvin {
        Kelvin {
            c1_n_per_m: table1::C1_N_PER_M[k],
            c2_n_per_m: table1::C2_N_PER_M[k],
            d2_ns_per_m: table1::D2_NS_PER_M[k],
        }
    }

    #[test]
    fn table1_tau_is_d2_over_c2_within_print_rounding() {
        // Table 1 prints c2 and d2 rounded to integers and tau to two decimals, and the paper
        // computed tau from the unrounded values (step 2: 55/77 = 0.714, printed 0.72). So the
        // printed tau must lie in the interval that the roundings leave for d2/c2.
        for k in 0..6 {
            let (c2, d2) = (table1::C2_N_PER_M[k], table1::D2_NS_PER_M[k]);
            let lo = (d2 - 0.5) / (c2 + 0.5) - 0.005;
            let hi = (d2 + 0.5) / (c2 - 0.5) + 0.005;
            let printed = table1::TAU_S[k];
            assert!(
                (lo..=hi).contains(&printed),
                "step {}: d2/c2 in [{lo}, {hi}], printed {printed}",
                k + 1
            );
            assert!((step(k).tau_s() - printed).abs() < 0.01);
        }
    }

    #[test]
    fn table2_c_rw_is_twelve_times_step1_high_frequency_stiffness() {
        let s1 = step(0);
        assert_eq!(
            table1::LOAD_FACTOR * (s1.c1_n_per_m + s1.c2_n_per_m),
            crate::reference::table2::C_RW_N_PER_M
        );
    }

    #[test]
    fn relaxation_starts_at_c1_plus_c2_and_ends_at_c1() {
        let k = step(2);
        let y = 20e-6;
        assert_eq!(k.relaxation_force_n(y, -1.0), 0.0);
        assert!((k.relaxation_force_n(y, 0.0) - 160.0 * y).abs() < 1e-15);
        assert!((k.relaxation_force_n(y, 100.0) - 51.0 * y).abs() < 1e-12);
        // One time constant later the Maxwell part has decayed to 1/e.
        let f_tau = k.relaxation_force_n(y, k.tau_s());
        assert!((f_tau - (51.0 + 109.0 / std::f64::consts::E) * y).abs() < 1e-14);
    }

    #[test]
    fn relaxation_solves_the_differential_equation() {
        // Eq. 4 with y held (dy/dt = 0 after the step): F + tau dF/dt = c1 y_st.
        let k = step(4);
        let y = 1e-5;
        for &t in &[0.01, 0.3, 1.0, 3.0] {
            let h = 1e-6;
            let df = (k.relaxation_force_n(y, t + h) - k.relaxation_force_n(y, t - h)) / (2.0 * h);
            let lhs = k.relaxation_force_n(y, t) + k.tau_s() * df;
            assert!((lhs - k.c1_n_per_m * y).abs() < 1e-9 * k.c1_n_per_m * y);
        }
    }

    #[test]
    fn voigt_equivalent_is_the_transfer_function_of_eq4() {
        // Independent route: Fourier transform of Eq. 4 directly,
        // G = (c1 + j w d2 (1 + c1/c2)) / (1 + j w d2/c2).
        let k = step(1);
        for &w in &[0.1, 1.0, 10.0, 1000.0] {
            let (c1, c2, d2) = (k.c1_n_per_m, k.c2_n_per_m, k.d2_ns_per_m);
            let num = nalgebra::Complex::new(c1, w * d2 * (1.0 + c1 / c2));
            let den = nalgebra::Complex::new(1.0, w * d2 / c2);
            let g = num / den;
            let (c_res, d_res) = k.voigt_equivalent(w);
            assert!((g.re - c_res).abs() < 1e-10 * c_res);
            assert!((g.im - w * d_res).abs() < 1e-10 * g.im.abs().max(1e-30));
        }
    }

    #[test]
    fn voigt_limits_are_eq9_and_eq10() {
        let k = step(3);
        let (c0, d0) = k.voigt_equivalent(1e-9);
        assert!((c0 - k.c1_n_per_m).abs() < 1e-9 && (d0 - k.d2_ns_per_m).abs() < 1e-9);
        let (ci, di) = k.voigt_equivalent(1e9);
        assert!((ci - (k.c1_n_per_m + k.c2_n_per_m)).abs() < 1e-9);
        assert!(di < 1e-12);
    }
}
