//! The right-hand side dx/dt per contact mode: the bodies' accelerations from the free forces
//! (rigid contact closed: fluid and housing as one body, y_h'' = y_cf''), the Maxwell branches,
//! and the compliant compressions (following the bodies while closed, recovering while open).
use super::state::*;
use super::{Mode, Modes, TimeModel, RWM, WALL};
use crate::model::Contact;

impl TimeModel {
    /// dx/dt in `modes` at state x, actuator force `fe_n`.
    pub fn rhs(&self, modes: &Modes, t_s: f64, x: &[f64], fe_n: f64, dx: &mut [f64]) {
        let f = self.free_forces(modes, t_s, x, fe_n);
        let rwm = &self.model.ear.rwm;
        dx[MI] = x[V_MI];
        dx[V_MI] = f.mi_n * self.inv.m_mi;
        dx[CF] = x[V_CF];
        dx[H] = x[V_H];
        dx[SM] = x[V_SM];
        dx[V_SM] = f.sm_n * self.inv.m_sm;
        let rigid_closed = self.model.contact == Contact::Rigid && modes[RWM] == Mode::Contact;
        if rigid_closed {
            let acc = (f.cf_n + f.h_n) * self.inv.m_pair;
            dx[V_CF] = acc;
            dx[V_H] = acc;
        } else {
            dx[V_CF] = f.cf_n * self.inv.m_cf;
            dx[V_H] = f.h_n * self.inv.m_h;
        }
        let cr = &self.model.rwm_creep;
        let (y_m, v_m) = (f.membrane_m, f.membrane_m_per_s);
        dx[Q] = rwm.c2_n_per_m(y_m) * v_m - x[Q] / rwm.tau_s(y_m);
        for (k, &i) in QL.iter().enumerate() {
            dx[i] = match cr.branches.get(k) {
                Some(b) => b.fraction * rwm.c1_n_per_m(y_m) * v_m - x[i] / b.tau_s,
                None => 0.0,
            };
        }
        dx[D_RW] = match (self.model.contact, modes[RWM]) {
            (Contact::Rigid, _) => 0.0,
            (Contact::Layer { .. }, Mode::Contact) => x[V_H] - x[V_CF],
            (
                Contact::Layer {
                    c_il_n_per_m,
                    d_il_ns_per_m,
                },
                Mode::Separated,
            ) => Self::recovery_rate(c_il_n_per_m, d_il_ns_per_m, x[D_RW]),
        };
        dx[D_W] = match (self.model.niche_wall, modes[WALL]) {
            (None, _) => 0.0,
            (Some(_), Mode::Contact) => -x[V_H],
            (Some(w), Mode::Separated) => {
                Self::recovery_rate(w.c_w_n_per_m, w.d_w_ns_per_m, x[D_W])
            }
        };
    }

    /// Recovery rate of a separated compliant contact, delta' = -(c / d) delta \[m/s\] (a layer
    /// without damping recovers at once: its delta is 0 from the lift-off on).
    fn recovery_rate(c: f64, d: f64, delta: f64) -> f64 {
        if d > 0.0 {
            -(c / d) * delta
        } else {
            0.0
        }
    }
}
