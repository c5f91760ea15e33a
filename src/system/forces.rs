//! The forces of the time model at a state, without the rigid constraint force: the free
//! forces on each body (docs/MODEL.md, "The time domain"), the RWM law with its Maxwell branches on the
//! membrane's own coordinate, the compliant contacts' laws, the rigid constraint force and the
//! gaps.
use super::state::*;
use super::{Mode, Modes, TimeModel, RWM, WALL};
use crate::model::Contact;

/// Forces at one state, without the rigid constraint force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeForces {
    /// Net force on the malleus-incus complex \[N\].
    pub mi_n: f64,
    /// Net force on the fluid coordinate without a rigid lambda, (F_is - F_ar)/i_h - F_rw (+ the
    /// layer force when the layer is in contact) \[N\].
    pub cf_n: f64,
    /// Net force on the housing without a rigid lambda, c_su (s0 - y_h) - d_su y_h' + F_i - F_e
    /// (- the layer force, + the wall force, when in contact) \[N\].
    pub h_n: f64,
    /// Net force on the seismic mass, -F_i + F_e \[N\].
    pub sm_n: f64,
    /// RWM force F_rw \[N\].
    pub rwm_n: f64,
    /// The membrane's displacement from its rest position, y_cf - r \[m\].
    pub membrane_m: f64,
    /// Its rate, y_cf' - r' \[m/s\].
    pub membrane_m_per_s: f64,
}

impl TimeModel {
    /// Geometric compression y_h - y_cf at the RWM \[m\] (0 in rigid contact).
    pub(super) fn rwm_compression_m(&self, x: &[f64]) -> f64 {
        (self.eq.y_h_m - self.eq.y_cf_m) + x[H] - x[CF]
    }

    /// Penetration of the housing into the niche wall, p = -clearance - u_h \[m\].
    pub(super) fn wall_penetration_m(&self, x: &[f64]) -> f64 {
        let cl = self
            .model
            .niche_wall
            .map_or(f64::INFINITY, |w| w.clearance_m);
        -cl - x[H]
    }

    /// Gap g \[m\] of contact `i` while it is open (rigid RWM: y_cf - y_h; compliant: delta - p).
    pub fn gap_m(&self, i: usize, x: &[f64]) -> f64 {
        match (i, self.model.contact) {
            (RWM, Contact::Rigid) => -self.rwm_compression_m(x),
            (RWM, Contact::Layer { .. }) => x[D_RW] - self.rwm_compression_m(x),
            _ => x[D_W] - self.wall_penetration_m(x),
        }
    }

    /// Layer force c_il (y_h - y_cf) + d_il (v_h - v_cf) \[N\] (0 for rigid contact).
    fn layer_force_n(&self, x: &[f64]) -> f64 {
        match self.model.contact {
            Contact::Rigid => 0.0,
            Contact::Layer {
                c_il_n_per_m,
                d_il_ns_per_m,
            } => c_il_n_per_m * self.rwm_compression_m(x) + d_il_ns_per_m * (x[V_H] - x[V_CF]),
        }
    }

    /// Wall force c_w p + d_w p' on the housing, p' = -v_h \[N\].
    fn wall_force_n(&self, x: &[f64]) -> f64 {
        self.model.niche_wall.map_or(0.0, |w| {
            w.c_w_n_per_m * self.wall_penetration_m(x) - w.d_w_ns_per_m * x[V_H]
        })
    }

    /// The membrane's own displacement and velocity, y_cf - r(t) \[m\] and y_cf' - r'(t)
    /// \[m/s\], measured from its (possibly shifted) rest position r.
    pub(super) fn membrane(&self, t_s: f64, x: &[f64]) -> (f64, f64) {
        let (r, r_dot) = self.model.rwm_creep.rest_at(t_s);
        (self.eq.y_cf_m + x[CF] - r, x[V_CF] - r_dot)
    }

    /// Forces at state x with actuator force `fe_n` in `modes`, without a rigid lambda.
    pub fn free_forces(&self, modes: &Modes, t_s: f64, x: &[f64], fe_n: f64) -> FreeForces {
        let m = &self.model;
        let ear = &m.ear;
        let a = &m.actuator;
        let su = &m.suspension;
        let [y_mi, y_cf, y_h, y_sm] = self.absolute(x);
        let (v_mi, v_cf, v_h, v_sm) = (x[V_MI], x[V_CF], x[V_H], x[V_SM]);
        let (y_s, v_s) = (y_cf * self.inv.i_h, v_cf * self.inv.i_h);
        let f_is = ear.chain.c_is_n_per_m * (y_mi - y_s) + ear.chain.d_is_ns_per_m * (v_mi - v_s);
        let f_ar = ear.ligament.force_n(y_s) + ear.d_ar_ns_per_m * v_s;
        let rwm = &ear.rwm;
        let cr = &m.rwm_creep;
        let (y_m, v_m) = self.membrane(t_s, x);
        let long: f64 = QL.iter().take(cr.branches.len()).map(|&i| x[i]).sum();
        let f_rw = rwm.load_factor * (cr.kept_fraction() * rwm.f1_n(y_m) + x[Q] + long)
            + rwm.damping_ns_per_m * v_m;
        let f_i = a.c_i_n_per_m * (y_sm - y_h) + a.d_i_ns_per_m * (v_sm - v_h);
        let layer = if modes[RWM] == Mode::Contact {
            self.layer_force_n(x)
        } else {
            0.0
        };
        let wall = if self.contacts.len() > WALL && modes[WALL] == Mode::Contact {
            self.wall_force_n(x)
        } else {
            0.0
        };
        FreeForces {
            membrane_m: y_m,
            membrane_m_per_s: v_m,
            mi_n: -ear.chain.c_tm_n_per_m * y_mi - ear.chain.d_tm_ns_per_m * v_mi - f_is,
            cf_n: (f_is - f_ar) * self.inv.i_h - f_rw + layer,
            h_n: su.c_su_n_per_m * (self.infeed_m - y_h) - su.d_su_ns_per_m * v_h + f_i
                - fe_n
                - layer
                + wall,
            sm_n: -f_i + fe_n,
            rwm_n: f_rw,
        }
    }

    /// Force of contact `i` while closed \[N\]: the rigid constraint force
    /// lambda = (M_cf F_h - m_h F_cf) / (M_cf + m_h), or the compliant law.
    pub fn contact_force_n(&self, i: usize, modes: &Modes, t_s: f64, x: &[f64], fe_n: f64) -> f64 {
        match (i, self.model.contact) {
            (RWM, Contact::Rigid) => {
                let f = self.free_forces(modes, t_s, x, fe_n);
                let mh = self.model.actuator.m_h_kg;
                (self.m_cf * f.h_n - mh * f.cf_n) * self.inv.m_pair
            }
            (RWM, Contact::Layer { .. }) => self.layer_force_n(x),
            _ => self.wall_force_n(x),
        }
    }
}
