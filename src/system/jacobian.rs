//! The analytic Jacobian d(dx/dt)/dx of [`TimeModel::rhs`] per contact mode (checked against
//! finite differences in every mode by the module's tests).
use super::state::*;
use super::{Mode, Modes, TimeModel, RWM, WALL};
use crate::model::Contact;
use nalgebra::SMatrix;

impl TimeModel {
    /// The analytic Jacobian d(dx/dt)/dx in `modes` (F_e does not depend on x).
    pub fn jacobian(&self, modes: &Modes, t_s: f64, x: &[f64]) -> SMatrix<f64, N, N> {
        let m = &self.model;
        let ear = &m.ear;
        let a = &m.actuator;
        let su = &m.suspension;
        let rwm = &ear.rwm;
        let ih = ear.chain.i_h;
        let y_cf = self.eq.y_cf_m + x[CF];
        let y_s = y_cf / ih;
        let s = rwm.load_factor;
        let cr = &m.rwm_creep;
        let (y_m, _) = self.membrane(t_s, x);
        // Partial derivatives of the free forces: d(force)/d(state) rows.
        let mut dmi = [0.0; N];
        let mut dcf = [0.0; N];
        let mut dh = [0.0; N];
        let mut dsm = [0.0; N];
        let (cis, dis) = (ear.chain.c_is_n_per_m, ear.chain.d_is_ns_per_m);
        // F_is = c_is (y_mi - y_cf/ih) + d_is (v_mi - v_cf/ih)
        let dfis = {
            let mut d = [0.0; N];
            d[MI] = cis;
            d[CF] = -cis / ih;
            d[V_MI] = dis;
            d[V_CF] = -dis / ih;
            d
        };
        dmi[MI] = -ear.chain.c_tm_n_per_m;
        dmi[V_MI] = -ear.chain.d_tm_ns_per_m;
        for k in 0..N {
            dmi[k] -= dfis[k];
            dcf[k] += dfis[k] / ih;
        }
        // -F_ar / ih, F_ar = F_el(y_cf/ih) + d_ar v_cf/ih
        dcf[CF] -= ear.ligament.tangent_n_per_m(y_s) / (ih * ih);
        dcf[V_CF] -= ear.d_ar_ns_per_m / (ih * ih);
        // -F_rw
        dcf[CF] -= s * cr.kept_fraction() * rwm.c1_n_per_m(y_m);
        dcf[Q] -= s;
        for &i in QL.iter().take(cr.branches.len()) {
            dcf[i] -= s;
        }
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
        self.contact_partials(modes, &mut dcf, &mut dh, &mut j);
        j[(MI, V_MI)] = 1.0;
        j[(CF, V_CF)] = 1.0;
        j[(H, V_H)] = 1.0;
        j[(SM, V_SM)] = 1.0;
        let rigid_closed = m.contact == Contact::Rigid && modes[RWM] == Mode::Contact;
        for k in 0..N {
            j[(V_MI, k)] = dmi[k] / ear.chain.m_mi_kg;
            j[(V_SM, k)] = dsm[k] / a.m_sm_kg;
            if rigid_closed {
                let v = (dcf[k] + dh[k]) / (self.m_cf + a.m_h_kg);
                j[(V_CF, k)] = v;
                j[(V_H, k)] = v;
            } else {
                j[(V_CF, k)] = dcf[k] / self.m_cf;
                j[(V_H, k)] = dh[k] / a.m_h_kg;
            }
        }
        self.maxwell_rows(t_s, x, &mut j);
        j
    }

    /// The compliant contacts while closed: the layer L = c_il (y_h - y_cf) + d_il (v_h - v_cf)
    /// acts +L on the fluid and -L on the housing, the wall W = c_w (-clearance - u_h) - d_w v_h
    /// on the housing; the rows of their compressions (following the bodies, or recovering).
    fn contact_partials(
        &self,
        modes: &Modes,
        dcf: &mut [f64; N],
        dh: &mut [f64; N],
        j: &mut SMatrix<f64, N, N>,
    ) {
        let m = &self.model;
        // The closed layer, L = c_il (y_h - y_cf) + d_il (v_h - v_cf): +L on the fluid, -L on the housing.
        if let (
            Contact::Layer {
                c_il_n_per_m: c,
                d_il_ns_per_m: d,
            },
            Mode::Contact,
        ) = (m.contact, modes[RWM])
        {
            for (k, v) in [(H, c), (CF, -c), (V_H, d), (V_CF, -d)] {
                dcf[k] += v;
                dh[k] -= v;
            }
            j[(D_RW, V_H)] = 1.0;
            j[(D_RW, V_CF)] = -1.0;
        } else if let (
            Contact::Layer {
                c_il_n_per_m: c,
                d_il_ns_per_m: d,
            },
            Mode::Separated,
        ) = (m.contact, modes[RWM])
        {
            if d > 0.0 {
                j[(D_RW, D_RW)] = -c / d;
            }
        }
        // The wall, W = c_w (-clearance - u_h) - d_w v_h on the housing.
        if let Some(w) = m.niche_wall {
            match modes[WALL] {
                Mode::Contact => {
                    dh[H] -= w.c_w_n_per_m;
                    dh[V_H] -= w.d_w_ns_per_m;
                    j[(D_W, V_H)] = -1.0;
                }
                Mode::Separated => {
                    if w.d_w_ns_per_m > 0.0 {
                        j[(D_W, D_W)] = -w.c_w_n_per_m / w.d_w_ns_per_m;
                    }
                }
            }
        }
    }

    /// The rows of the Maxwell branches: q' = c2(y') v' - q / tau(y') and
    /// q_i' = phi_i c1(y') v' - q_i / T_i, on the membrane's coordinate y' = y_cf - r.
    fn maxwell_rows(&self, t_s: f64, x: &[f64], j: &mut SMatrix<f64, N, N>) {
        let rwm = &self.model.ear.rwm;
        let cr = &self.model.rwm_creep;
        let (y_m, v_m) = self.membrane(t_s, x);
        // q' = c2(y') v' - q / tau(y'), y' = y_cf - r, v' = v_cf - r'
        let tau = rwm.tau_s(y_m);
        j[(Q, CF)] = rwm.c2.eval_derivative(y_m.abs()) * y_m.signum() * v_m
            + x[Q] * rwm.tau_slope_s_per_m(y_m) / (tau * tau);
        j[(Q, V_CF)] = rwm.c2_n_per_m(y_m);
        j[(Q, Q)] = -1.0 / tau;
        // q_i' = phi_i c1(y') v' - q_i / T_i
        for (b, &i) in cr.branches.iter().zip(&QL) {
            j[(i, CF)] = b.fraction * rwm.c1.eval_derivative(y_m.abs()) * y_m.signum() * v_m;
            j[(i, V_CF)] = b.fraction * rwm.c1_n_per_m(y_m);
            j[(i, i)] = -1.0 / b.tau_s;
        }
    }
}
