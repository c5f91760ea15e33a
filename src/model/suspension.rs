//! The actuator suspension (housing - skull) through its cable, Section 5.2 and Eq. 21.

use crate::reference::table3;

/// Parameters of the suspension.
#[derive(Debug, Clone, PartialEq)]
pub struct Suspension {
    /// Stiffness c_su \[N/m\].
    pub c_su_n_per_m: f64,
    /// Damping d_su \[N s/m\].
    pub d_su_ns_per_m: f64,
}

/// Suspension stiffness from the cable length by linear beam theory, c_su ~ 1/l_c^3 (Eq. 21),
/// scaled from the measured c_su = 0.01 N/m at l_c = 50 mm (Table 3) \[N/m\].
pub fn stiffness_from_cable_length_n_per_m(cable_length_m: f64) -> f64 {
    table3::C_SU_N_PER_M * (table3::CABLE_LENGTH_M / cable_length_m).powi(3)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn five_millimetre_cable_gives_the_implanted_ten_newton_per_metre() {
        let c = stiffness_from_cable_length_n_per_m(5e-3);
        assert!((c - table3::C_SU_IMPLANTED_N_PER_M).abs() < 1e-9);
    }
}
