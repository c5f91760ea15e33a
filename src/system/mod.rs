//! The full nonlinear implanted system in the time domain (SPEC section 5), rigid contact.
//!
//! Equations of motion, with y = y_eq + u and y_s = y_cf / i_h:
//! - m_mi y_mi'' = -c_tm y_mi - d_tm y_mi' - F_is
//! - M_cf y_cf'' = (F_is - F_ar) / i_h - F_rw + lambda,      M_cf = m_cf + m_s / i_h^2
//! - m_h y_h''   = c_su (s0 - y_h) - d_su y_h' + F_i - F_e - lambda
//! - m_sm y_sm'' = -F_i + F_e
//! - q' = c2(y_cf) y_cf' - q / tau(y_cf)                       (RWM Maxwell branch)
//!
//! with F_is = c_is (y_mi - y_s) + d_is (y_mi' - y_s'), F_ar = F_ar,el(y_s) + d_ar y_s',
//! F_i = c_i (y_sm - y_h) + d_i (y_sm' - y_h'), F_rw = s [F1(y_cf) + q] + d_rw y_cf'.
//!
//! Two modes: in contact the housing moves with the fluid (y_h = y_cf) and lambda follows from
//! the constraint, lambda = (M_cf F_h - m_h F_cf) / (M_cf + m_h), where F_cf, F_h are the
//! contact-free forces on fluid and housing; separated, lambda = 0 and both move freely.
//! The gap is g = y_cf - y_h >= 0 (the membrane ahead of the housing).
pub mod state;

use crate::model::Model;
use crate::statics::Equilibrium;
use nalgebra::SMatrix;
use state::*;

/// Contact mode of the housing at the RWM.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Housing on the membrane, lambda >= 0 from the constraint.
    Contact,
    /// Housing off the membrane, lambda = 0, gap >= 0.
    Separated,
}

/// Forces at one state, with the contact left out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeForces {
    /// Net force on the malleus-incus complex \[N\].
    pub mi_n: f64,
    /// Net contact-free force on the fluid coordinate, (F_is - F_ar)/i_h - F_rw \[N\].
    pub cf_n: f64,
    /// Net contact-free force on the housing, c_su (s0 - y_h) - d_su y_h' + F_i - F_e \[N\].
    pub h_n: f64,
    /// Net force on the seismic mass, -F_i + F_e \[N\].
    pub sm_n: f64,
    /// RWM force F_rw \[N\].
    pub rwm_n: f64,
}

/// The time-domain model: parameters and the equilibrium the state deviates from.
#[derive(Debug, Clone)]
pub struct TimeModel {
    /// The validated model.
    pub model: Model,
    /// The equilibrium the displacements deviate from.
    pub eq: Equilibrium,
    /// Suspension infeed s0 \[m\] (held fixed during the run).
    pub infeed_m: f64,
    /// M_cf \[kg\].
    m_cf: f64,
}

impl TimeModel {
    /// The model about `eq`, with the suspension infeed that holds the preload there.
    pub fn new(model: &Model, eq: &Equilibrium) -> Self {
        Self {
            model: model.clone(),
            eq: *eq,
            infeed_m: eq.infeed_m,
            m_cf: model.ear.fluid_coordinate_mass_kg(),
        }
    }

    /// M_cf = m_cf + m_s / i_h^2 \[kg\].
    pub fn fluid_mass_kg(&self) -> f64 {
        self.m_cf
    }

    /// Absolute displacements (y_mi, y_cf, y_h, y_sm) \[m\] of a state.
    pub fn absolute(&self, x: &[f64]) -> [f64; 4] {
        [
            self.eq.y_mi_m + x[MI],
            self.eq.y_cf_m + x[CF],
            self.eq.y_h_m + x[H],
            self.eq.y_h_m + x[SM], // the seismic mass rests where the housing does
        ]
    }

    /// Gap g = y_cf - y_h \[m\] (rigid contact: zero in contact).
    pub fn gap_m(&self, x: &[f64]) -> f64 {
        (self.eq.y_cf_m + x[CF]) - (self.eq.y_h_m + x[H])
    }

    /// Contact-free forces at state x with actuator force `fe_n`.
    pub fn free_forces(&self, x: &[f64], fe_n: f64) -> FreeForces {
        let m = &self.model;
        let ear = &m.ear;
        let a = &m.actuator;
        let su = &m.suspension;
        let ih = ear.i_h;
        let [y_mi, y_cf, y_h, y_sm] = self.absolute(x);
        let (v_mi, v_cf, v_h, v_sm) = (x[V_MI], x[V_CF], x[V_H], x[V_SM]);
        let (y_s, v_s) = (y_cf / ih, v_cf / ih);
        let f_is = ear.c_is_n_per_m * (y_mi - y_s) + ear.d_is_ns_per_m * (v_mi - v_s);
        let f_ar = ear.ligament.force_n(y_s) + ear.d_ar_ns_per_m * v_s;
        let rwm = &ear.rwm;
        let f_rw = rwm.load_factor * (rwm.f1_n(y_cf) + x[Q]) + rwm.damping_ns_per_m * v_cf;
        let f_i = a.c_i_n_per_m * (y_sm - y_h) + a.d_i_ns_per_m * (v_sm - v_h);
        FreeForces {
            mi_n: -ear.c_tm_n_per_m * y_mi - ear.d_tm_ns_per_m * v_mi - f_is,
            cf_n: (f_is - f_ar) / ih - f_rw,
            h_n: su.c_su_n_per_m * (self.infeed_m - y_h) - su.d_su_ns_per_m * v_h + f_i - fe_n,
            sm_n: -f_i + fe_n,
            rwm_n: f_rw,
        }
    }

    /// Contact force in contact mode: lambda = (M_cf F_h - m_h F_cf) / (M_cf + m_h) \[N\].
    pub fn contact_force_n(&self, f: &FreeForces) -> f64 {
        let mh = self.model.actuator.m_h_kg;
        (self.m_cf * f.h_n - mh * f.cf_n) / (self.m_cf + mh)
    }

    /// dx/dt in `mode` at state x, actuator force `fe_n`.
    pub fn rhs(&self, mode: Mode, x: &[f64], fe_n: f64, dx: &mut [f64]) {
        let f = self.free_forces(x, fe_n);
        let a = &self.model.actuator;
        let rwm = &self.model.ear.rwm;
        let y_cf = self.eq.y_cf_m + x[CF];
        dx[MI] = x[V_MI];
        dx[V_MI] = f.mi_n / self.model.ear.m_mi_kg;
        dx[CF] = x[V_CF];
        dx[H] = x[V_H];
        dx[SM] = x[V_SM];
        dx[V_SM] = f.sm_n / a.m_sm_kg;
        match mode {
            Mode::Contact => {
                let acc = (f.cf_n + f.h_n) / (self.m_cf + a.m_h_kg);
                dx[V_CF] = acc;
                dx[V_H] = acc;
            }
            Mode::Separated => {
                dx[V_CF] = f.cf_n / self.m_cf;
                dx[V_H] = f.h_n / a.m_h_kg;
            }
        }
        dx[Q] = rwm.c2_n_per_m(y_cf) * x[V_CF] - x[Q] / rwm.tau_s(y_cf);
    }

    /// The analytic Jacobian d(dx/dt)/dx in `mode` (F_e does not depend on x).
    pub fn jacobian(&self, mode: Mode, x: &[f64]) -> SMatrix<f64, N, N> {
        let m = &self.model;
        let ear = &m.ear;
        let a = &m.actuator;
        let su = &m.suspension;
        let rwm = &ear.rwm;
        let ih = ear.i_h;
        let y_cf = self.eq.y_cf_m + x[CF];
        let y_s = y_cf / ih;
        let s = rwm.load_factor;
        // Partial derivatives of the free forces: d(force)/d(state) rows.
        let mut dmi = [0.0; N];
        let mut dcf = [0.0; N];
        let mut dh = [0.0; N];
        let mut dsm = [0.0; N];
        let (cis, dis) = (ear.c_is_n_per_m, ear.d_is_ns_per_m);
        // F_is = c_is (y_mi - y_cf/ih) + d_is (v_mi - v_cf/ih)
        let dfis = {
            let mut d = [0.0; N];
            d[MI] = cis;
            d[CF] = -cis / ih;
            d[V_MI] = dis;
            d[V_CF] = -dis / ih;
            d
        };
        dmi[MI] = -ear.c_tm_n_per_m;
        dmi[V_MI] = -ear.d_tm_ns_per_m;
        for k in 0..N {
            dmi[k] -= dfis[k];
            dcf[k] += dfis[k] / ih;
        }
        // -F_ar / ih, F_ar = F_el(y_cf/ih) + d_ar v_cf/ih
        dcf[CF] -= ear.ligament.tangent_n_per_m(y_s) / (ih * ih);
        dcf[V_CF] -= ear.d_ar_ns_per_m / (ih * ih);
        // -F_rw
        dcf[CF] -= s * rwm.c1_n_per_m(y_cf);
        dcf[Q] -= s;
        dcf[V_CF] -= rwm.damping_ns_per_m;
        // Housing: c_su (s0 - y_h) - d_su v_h + F_i, F_i = c_i (y_sm - y_h) + d_i (v_sm - v_h)
        dh[H] = -su.c_su_n_per_m - a.c_i_n_per_m;
        dh[V_H] = -su.d_su_ns_per_m - a.d_i_ns_per_m;
        dh[SM] = a.c_i_n_per_m;
        dh[V_SM] = a.d_i_ns_per_m;
        dsm[H] = a.c_i_n_per_m;
        dsm[V_H] = a.d_i_ns_per_m;
        dsm[SM] = -a.c_i_n_per_m;
        dsm[V_SM] = -a.d_i_ns_per_m;

        let mut j = SMatrix::<f64, N, N>::zeros();
        j[(MI, V_MI)] = 1.0;
        j[(CF, V_CF)] = 1.0;
        j[(H, V_H)] = 1.0;
        j[(SM, V_SM)] = 1.0;
        for k in 0..N {
            j[(V_MI, k)] = dmi[k] / ear.m_mi_kg;
            j[(V_SM, k)] = dsm[k] / a.m_sm_kg;
            match mode {
                Mode::Contact => {
                    let v = (dcf[k] + dh[k]) / (self.m_cf + a.m_h_kg);
                    j[(V_CF, k)] = v;
                    j[(V_H, k)] = v;
                }
                Mode::Separated => {
                    j[(V_CF, k)] = dcf[k] / self.m_cf;
                    j[(V_H, k)] = dh[k] / a.m_h_kg;
                }
            }
        }
        // q' = c2(y) v - q / tau(y)
        let tau = rwm.tau_s(y_cf);
        j[(Q, CF)] = rwm.c2.eval_derivative(y_cf.abs()) * y_cf.signum() * x[V_CF]
            + x[Q] * rwm.tau_slope_s_per_m(y_cf) / (tau * tau);
        j[(Q, V_CF)] = rwm.c2_n_per_m(y_cf);
        j[(Q, Q)] = -1.0 / tau;
        j
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{validate, Scenario};

    fn model(fp: f64) -> TimeModel {
        let m = validate(&Scenario::default()).unwrap().model;
        let eq = crate::statics::equilibrium(&m, fp).unwrap();
        TimeModel::new(&m, &eq)
    }

    #[test]
    fn the_equilibrium_is_at_rest_with_the_preload_as_contact_force() {
        for fp in [1e-3, 20e-3] {
            let tm = model(fp);
            let x = [0.0; N];
            let mut dx = [1.0; N];
            tm.rhs(Mode::Contact, &x, 0.0, &mut dx);
            for (i, d) in dx.iter().enumerate() {
                assert!(d.abs() < 1e-9, "state {} derivative {d}", NAMES[i]);
            }
            let lam = tm.contact_force_n(&tm.free_forces(&x, 0.0));
            assert!((lam / fp - 1.0).abs() < 1e-9, "{lam}");
        }
    }

    #[test]
    fn analytic_jacobian_matches_finite_differences_in_both_modes() {
        let tm = model(5e-3);
        let x = [3e-8, 1e-4, -2e-8, 3e-4, 5e-8, -2e-4, 1e-7, 4e-4, 2e-6];
        let scale = [1e-9, 1e-6, 1e-9, 1e-6, 1e-9, 1e-6, 1e-9, 1e-6, 1e-8];
        for mode in [Mode::Contact, Mode::Separated] {
            let j = tm.jacobian(mode, &x);
            for k in 0..N {
                let mut xp = x;
                let mut xm = x;
                xp[k] += scale[k];
                xm[k] -= scale[k];
                let (mut fp, mut fm) = ([0.0; N], [0.0; N]);
                tm.rhs(mode, &xp, 1e-4, &mut fp);
                tm.rhs(mode, &xm, 1e-4, &mut fm);
                for i in 0..N {
                    let fd = (fp[i] - fm[i]) / (2.0 * scale[k]);
                    // Relative 1e-6, with an absolute floor of 1e-7 for entries near zero.
                    let tol = (1e-6 * (fd.abs() + j[(i, k)].abs())).max(1e-7);
                    assert!(
                        (fd - j[(i, k)]).abs() < tol,
                        "{mode:?} d{}/d{}: fd {fd} vs {}",
                        NAMES[i],
                        NAMES[k],
                        j[(i, k)]
                    );
                }
            }
        }
    }
}
