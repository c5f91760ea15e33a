//! Time-domain extensions of the RWM law for long holds: long-term Maxwell branches
//! and a slow shift of the membrane's rest position (a pressure change, Fig. 12b).
//!
//! With long-term branches i (stiffness fraction phi_i of c1, time constant T_i) and the rest
//! position r(t), the membrane force on the fluid coordinate becomes, with y' = y_cf - r and
//! v' = y_cf' - r':
//!
//! F_rw = s [(1 - sum phi_i) F1(y') + sum q_i + q] + d_rw v',
//! q'   = c2(y') v' - q / tau(y'),                  q_i' = phi_i c1(y') v' - q_i / T_i.
//!
//! At t = 0 the long-term branches carry q_i = phi_i F1(y'), so the membrane starts with the
//! paper's quasi-static force s F1 (the statics and the frequency domain are unchanged) and
//! then gives up the fraction sum phi_i of it over the times T_i.
//! The rest position moves by `shift_m` with a sin^2 ramp over `duration_s` from `start_s`:
//! r = shift_m w((t - start_s) / duration_s), w(u) = sin^2(pi u / 2) on [0, 1].

/// The most long-term branches.
pub const MAX_LONG_TERM: usize = 2;

/// One long-term Maxwell branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LongTermBranch {
    /// Fraction phi of c1 it carries \[-\], in (0, 1).
    pub fraction: f64,
    /// Time constant T \[s\].
    pub tau_s: f64,
}

/// A slow shift of the RWM's rest position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RestShift {
    /// Total shift \[m\] (positive: into the cochlea, away from the housing).
    pub shift_m: f64,
    /// Start \[s\].
    pub start_s: f64,
    /// Duration of the sin^2 ramp \[s\] (> 0).
    pub duration_s: f64,
}

impl RestShift {
    /// r(t) \[m\] and r'(t) \[m/s\].
    pub fn at(&self, t_s: f64) -> (f64, f64) {
        let u = (t_s - self.start_s) / self.duration_s;
        if u <= 0.0 {
            (0.0, 0.0)
        } else if u >= 1.0 {
            (self.shift_m, 0.0)
        } else {
            let a = std::f64::consts::FRAC_PI_2 * u;
            (
                self.shift_m * a.sin().powi(2),
                self.shift_m * std::f64::consts::FRAC_PI_2 * (2.0 * a).sin() / self.duration_s,
            )
        }
    }
}

/// The extensions of one case.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RwmCreep {
    /// Long-term branches (at most [`MAX_LONG_TERM`]).
    pub branches: Vec<LongTermBranch>,
    /// The rest-position shift, if any.
    pub shift: Option<RestShift>,
}

impl RwmCreep {
    /// 1 - sum phi_i \[-\].
    pub fn kept_fraction(&self) -> f64 {
        1.0 - self.branches.iter().map(|b| b.fraction).sum::<f64>()
    }

    /// r(t), r'(t) \[m, m/s\] (0 without a shift).
    pub fn rest_at(&self, t_s: f64) -> (f64, f64) {
        self.shift.map_or((0.0, 0.0), |s| s.at(t_s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rest_shift_ramps_smoothly_and_its_rate_is_its_derivative() {
        let s = RestShift {
            shift_m: 2e-6,
            start_s: 1.0,
            duration_s: 4.0,
        };
        assert_eq!(s.at(0.5), (0.0, 0.0));
        assert_eq!(s.at(6.0), (2e-6, 0.0));
        assert!((s.at(3.0).0 - 1e-6).abs() < 1e-18);
        for t in [1.3, 2.0, 4.9] {
            let h = 1e-6;
            let fd = (s.at(t + h).0 - s.at(t - h).0) / (2.0 * h);
            assert!((fd - s.at(t).1).abs() < 1e-9 * 2e-6, "{t}");
        }
    }
}
