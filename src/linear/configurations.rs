//! The three configurations of docs/MODEL.md, "Configurations", linearized, as [`SecondOrderSystem`]s with their
//! outputs.
//!
//! - forward (Fig. 5a): q = [y_mi, y_s]; input F_ec on the malleus-incus complex; the fluid
//!   and RWM act on the stapes through y_cf = i_h y_s (Table 2, linear).
//! - actuator (Fig. 9a): q = [y_h, y_sm]; input F_e (+ on y_sm, - on y_h).
//! - implanted, rigid contact (Fig. 10): q = [y_mi, y_cf = y_h, y_sm]; the housing moves with
//!   the fluid; tangent stiffnesses of RWM and ligament at the equilibrium.
//! - implanted with a layer: q = [y_mi, y_cf, y_h, y_sm]; the layer is an element on y_h - y_cf.
//!
//! The dynamic contact force follows from the housing's equation in the rigid case,
//! F_dyn = -(c_su + j w d_su) Y_h + (c_i + j w d_i)(Y_sm - Y_h) - F_e + w^2 m_h Y_h,
//! and from the layer law otherwise, F_dyn = (c_il + j w d_il)(Y_h - Y_cf) (Eq. 23).

use super::system::SecondOrderSystem;
use crate::model::{Contact, Ear, Model};
use crate::statics::Equilibrium;
use nalgebra::Complex;

/// Complex responses to a unit input at one frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Response {
    /// Housing displacement per input force \[m/N\] (actuator, implanted); G_act (Eq. 20).
    pub y_h: Option<Complex<f64>>,
    /// Stapes displacement per input force \[m/N\].
    pub y_s: Option<Complex<f64>>,
    /// Dynamic contact force per actuator force \[-\]: G_F (Eq. 23), implanted only.
    pub f_dyn: Option<Complex<f64>>,
}

/// A linearized configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearModel {
    /// The system.
    pub system: SecondOrderSystem,
    kind: Kind,
    /// Hydraulic ratio i_h \[-\] (stapes = fluid / i_h).
    i_h: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Forward,
    Actuator,
    ImplantedRigid {
        c_su: f64,
        d_su: f64,
        c_i: f64,
        d_i: f64,
        m_h: f64,
    },
    ImplantedLayer {
        c_il: f64,
        d_il: f64,
    },
}

// Coordinate indices.
const MI: usize = 0;

impl LinearModel {
    /// Forward model (Fig. 5a): the unloaded ear with the linear RWM of Table 2 and the ligament's
    /// small-signal stiffness.
    pub fn forward(ear: &Ear) -> Self {
        let ih = ear.chain.i_h;
        let s = 1;
        let mut sys = SecondOrderSystem::with_masses(&[
            ear.chain.m_mi_kg,
            ear.chain.m_s_kg + ih * ih * ear.chain.m_cf_kg,
        ]);
        add_ossicles(&mut sys, ear, s, 1.0);
        sys.add_element(
            &[(s, 1.0)],
            ear.ligament.small_signal_n_per_m(),
            ear.d_ar_ns_per_m,
        );
        sys.add_element(
            &[(s, ih)],
            ear.c_rw_forward_n_per_m,
            ear.rwm.damping_ns_per_m,
        );
        sys.input[MI] = 1.0;
        Self {
            system: sys,
            kind: Kind::Forward,
            i_h: ih,
        }
    }

    /// The actuator alone on its suspension (Fig. 9a).
    pub fn actuator(model: &Model) -> Self {
        let a = &model.actuator;
        let (h, sm) = (0, 1);
        let mut sys = SecondOrderSystem::with_masses(&[a.m_h_kg, a.m_sm_kg]);
        sys.add_element(
            &[(h, 1.0)],
            model.suspension.c_su_n_per_m,
            model.suspension.d_su_ns_per_m,
        );
        sys.add_element(&[(sm, 1.0), (h, -1.0)], a.c_i_n_per_m, a.d_i_ns_per_m);
        sys.input[h] = -1.0;
        sys.input[sm] = 1.0;
        Self {
            system: sys,
            kind: Kind::Actuator,
            i_h: model.ear.chain.i_h,
        }
    }

    /// The implanted ear linearized at `eq` (docs/MODEL.md, "Configurations".3).
    pub fn implanted(model: &Model, eq: &Equilibrium) -> Self {
        let ear = &model.ear;
        let a = &model.actuator;
        let su = &model.suspension;
        let ih = ear.chain.i_h;
        let m_cf = ear.fluid_coordinate_mass_kg();
        let (mut sys, cf, h, sm, kind) = match model.contact {
            Contact::Rigid => {
                let sys = SecondOrderSystem::with_masses(&[
                    ear.chain.m_mi_kg,
                    m_cf + a.m_h_kg,
                    a.m_sm_kg,
                ]);
                let kind = Kind::ImplantedRigid {
                    c_su: su.c_su_n_per_m,
                    d_su: su.d_su_ns_per_m,
                    c_i: a.c_i_n_per_m,
                    d_i: a.d_i_ns_per_m,
                    m_h: a.m_h_kg,
                };
                (sys, 1, 1, 2, kind)
            }
            Contact::Layer {
                c_il_n_per_m,
                d_il_ns_per_m,
            } => {
                let mut sys =
                    SecondOrderSystem::with_masses(&[ear.chain.m_mi_kg, m_cf, a.m_h_kg, a.m_sm_kg]);
                sys.add_element(&[(2, 1.0), (1, -1.0)], c_il_n_per_m, d_il_ns_per_m);
                (
                    sys,
                    1,
                    2,
                    3,
                    Kind::ImplantedLayer {
                        c_il: c_il_n_per_m,
                        d_il: d_il_ns_per_m,
                    },
                )
            }
        };
        // Ossicles on the stapes y_s = y_cf / i_h.
        add_ossicles(&mut sys, ear, cf, 1.0 / ih);
        sys.add_element(
            &[(cf, 1.0 / ih)],
            eq.c_ar_tangent_n_per_m,
            ear.d_ar_ns_per_m,
        );
        sys.add_element(
            &[(cf, 1.0)],
            eq.c_rw_tangent_n_per_m,
            ear.rwm.damping_ns_per_m,
        );
        sys.add_element(&[(h, 1.0)], su.c_su_n_per_m, su.d_su_ns_per_m);
        sys.add_element(&[(sm, 1.0), (h, -1.0)], a.c_i_n_per_m, a.d_i_ns_per_m);
        sys.input[h] = -1.0;
        sys.input[sm] = 1.0;
        Self {
            system: sys,
            kind,
            i_h: ih,
        }
    }

    /// Responses to a unit input at frequency `f_hz`.
    pub fn respond(&self, f_hz: f64) -> Option<Response> {
        let w = 2.0 * std::f64::consts::PI * f_hz;
        let q = self.system.response(w)?;
        let jw = Complex::new(0.0, w);
        Some(match self.kind {
            Kind::Forward => Response {
                y_h: None,
                y_s: Some(q[1]),
                f_dyn: None,
            },
            Kind::Actuator => Response {
                y_h: Some(q[0]),
                y_s: None,
                f_dyn: None,
            },
            Kind::ImplantedRigid {
                c_su,
                d_su,
                c_i,
                d_i,
                m_h,
            } => {
                let (yc, ysm) = (q[1], q[2]);
                let f = -(c_su + jw * d_su) * yc + (c_i + jw * d_i) * (ysm - yc) - 1.0
                    + w * w * m_h * yc;
                Response {
                    y_h: Some(yc),
                    y_s: Some(yc / self.i_h),
                    f_dyn: Some(f),
                }
            }
            Kind::ImplantedLayer { c_il, d_il } => {
                let (ycf, yh) = (q[1], q[2]);
                Response {
                    y_h: Some(yh),
                    y_s: Some(ycf / self.i_h),
                    f_dyn: Some((c_il + jw * d_il) * (yh - ycf)),
                }
            }
        })
    }
}

/// Tympanic membrane (mi - ground) and incudo-stapedial joint (mi - stapes), the stapes being
/// `a_s` times coordinate `s`.
fn add_ossicles(sys: &mut SecondOrderSystem, ear: &Ear, s: usize, a_s: f64) {
    sys.add_element(
        &[(MI, 1.0)],
        ear.chain.c_tm_n_per_m,
        ear.chain.d_tm_ns_per_m,
    );
    sys.add_element(
        &[(MI, 1.0), (s, -a_s)],
        ear.chain.c_is_n_per_m,
        ear.chain.d_is_ns_per_m,
    );
}
