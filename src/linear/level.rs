//! Equivalent sound-pressure levels and the lift-off limit (Eq. 14, 24, 26).

use crate::reference::table2;

/// Peak sound pressure of a level L \[dB SPL\]: p_hat = sqrt(2) * 20 uPa * 10^(L/20) \[Pa\].
pub fn peak_pressure_pa(level_db: f64) -> f64 {
    std::f64::consts::SQRT_2 * table2::P_REF_PA * 10f64.powf(level_db / 20.0)
}

/// Equivalent level (Eq. 14): L_eq = 60 dB + 20 log10(|y_s| / |y_s,n|) \[dB SPL\].
pub fn equivalent_level_db(y_s_abs_m: f64, y_s_normal_abs_m: f64) -> f64 {
    table2::NORMAL_LEVEL_DB + 20.0 * (y_s_abs_m / y_s_normal_abs_m).log10()
}

/// Admissible actuator force without lift-off (Eq. 24): F_e,ad = F_p / |G_F| \[N\].
pub fn admissible_force_n(preload_n: f64, g_f_abs: f64) -> f64 {
    preload_n / g_f_abs
}

/// Inverse of [`equivalent_level_db`] for an actuator: the force amplitude \[N\] that gives the
/// equivalent level `l_eq_db` through the stapes transfer |G_act G_io,rev| \[m/N\].
pub fn force_for_level_n(l_eq_db: f64, y_s_per_n_abs: f64, y_s_normal_abs_m: f64) -> f64 {
    y_s_normal_abs_m * 10f64.powf((l_eq_db - table2::NORMAL_LEVEL_DB) / 20.0) / y_s_per_n_abs
}

/// Lift-off limit (Eq. 26, rewritten): L_eq,max = 60 dB + 20 log10(F_p |y_s / F_dyn| / |y_s,n|),
/// with |y_s / F_dyn| = |G_act G_io,rev| / |G_F| \[dB SPL\].
pub fn lift_off_limit_db(
    preload_n: f64,
    y_s_per_n_abs: f64,
    g_f_abs: f64,
    y_s_normal_abs_m: f64,
) -> f64 {
    equivalent_level_db(
        admissible_force_n(preload_n, g_f_abs) * y_s_per_n_abs,
        y_s_normal_abs_m,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sixty_db_is_twenty_millipascal_rms() {
        assert!((peak_pressure_pa(60.0) - 2f64.sqrt() * 0.02).abs() < 1e-15);
        assert_eq!(equivalent_level_db(1e-9, 1e-9), 60.0);
        assert!((equivalent_level_db(1e-8, 1e-9) - 80.0).abs() < 1e-12);
    }

    #[test]
    fn force_for_level_inverts_the_equivalent_level() {
        let (g, ysn) = (3e-5, 2e-10);
        let f = force_for_level_n(97.0, g, ysn);
        assert!((equivalent_level_db(f * g, ysn) - 97.0).abs() < 1e-12);
    }
}
