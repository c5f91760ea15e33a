//! The full nonlinear implanted system in the time domain (SPEC section 5).
//!
//! Equations of motion, with y = y_eq + u and y_s = y_cf / i_h:
//! - m_mi y_mi'' = -c_tm y_mi - d_tm y_mi' - F_is
//! - M_cf y_cf'' = (F_is - F_ar) / i_h - F_rw + lambda,      M_cf = m_cf + m_s / i_h^2
//! - m_h y_h''   = c_su (s0 - y_h) - d_su y_h' + F_i - F_e - lambda + lambda_w
//! - m_sm y_sm'' = -F_i + F_e
//! - q' = c2(y_cf) y_cf' - q / tau(y_cf)                       (RWM Maxwell branch)
//!
//! with F_is = c_is (y_mi - y_s) + d_is (y_mi' - y_s'), F_ar = F_ar,el(y_s) + d_ar y_s',
//! F_i = c_i (y_sm - y_h) + d_i (y_sm' - y_h'), F_rw = s [F1(y_cf) + q] + d_rw y_cf'.
//!
//! Contact 0, the RWM ("rwm"), is either
//! - rigid: in contact the housing moves with the fluid (y_h = y_cf) and lambda follows from the
//!   constraint, lambda = (M_cf F_h - m_h F_cf) / (M_cf + m_h), F_cf and F_h the contact-free
//!   forces on fluid and housing; separated, lambda = 0 and the gap is g = y_cf - y_h; or
//! - the compliant layer: compression delta (state [`state::D_RW`]); in contact
//!   delta = y_h - y_cf and lambda = c_il delta + d_il delta'; separated, lambda = 0,
//!   delta' = -(c_il / d_il) delta and g = delta - (y_h - y_cf).
//!
//! Contact 1, the optional niche wall ("niche_wall", [`crate::model::NicheWall`]), is compliant
//! with compression delta_w (state [`state::D_W`]) and penetration p = -clearance - u_h.
pub mod hybrid;
pub mod state;

use crate::excitation::Excitation;
use crate::math::root::{newton_bracketed, RootError};
use crate::model::{Contact, Model};
use crate::statics::Equilibrium;
pub use hybrid::{Body, ContactDef, Hybrid, Law, Mode, Modes, MAX_CONTACTS};
use nalgebra::SMatrix;
use state::*;

/// Index of the RWM contact.
pub const RWM: usize = 0;
/// Index of the niche-wall contact.
pub const WALL: usize = 1;

/// How the preload is put on at t = 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PreloadSetup {
    /// The relaxed static equilibrium (q = 0): nothing creeps.
    Relaxed,
    /// Applied quickly against tau: the RWM branch carries q = int_0^y c2, the contact force is
    /// F_p at t = 0; the infeed is then held and the preload creeps.
    Quick,
}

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

/// The time-domain model: parameters, the equilibrium the state deviates from, the contacts.
#[derive(Debug, Clone)]
pub struct TimeModel {
    /// The validated model.
    pub model: Model,
    /// The relaxed equilibrium the displacements deviate from.
    pub eq: Equilibrium,
    /// Suspension infeed s0 \[m\] (held fixed during the run).
    pub infeed_m: f64,
    /// The state at t = 0.
    pub initial: [f64; N],
    /// M_cf \[kg\].
    m_cf: f64,
    contacts: Vec<ContactDef>,
}

impl TimeModel {
    /// The model about the relaxed equilibrium `eq`, relaxed, with the infeed that holds it.
    pub fn new(model: &Model, eq: &Equilibrium) -> Self {
        let m_cf = model.ear.fluid_coordinate_mass_kg();
        let fluid = Body {
            mass_kg: m_cf,
            velocity: V_CF,
        };
        let housing = Body {
            mass_kg: model.actuator.m_h_kg,
            velocity: V_H,
        };
        let mut contacts = vec![ContactDef {
            name: "rwm",
            law: match model.contact {
                Contact::Rigid => Law::Rigid,
                Contact::Layer { .. } => Law::Compliant,
            },
            a: fluid,
            b: Some(housing),
        }];
        if model.niche_wall.is_some() {
            contacts.push(ContactDef {
                name: "niche_wall",
                law: Law::Compliant,
                a: housing,
                b: None,
            });
        }
        let mut initial = [0.0; N];
        initial[D_RW] = eq.y_h_m - eq.y_cf_m;
        // The long-term branches start loaded with their share of the quasi-static force.
        for (b, &i) in model.rwm_creep.branches.iter().zip(&QL) {
            initial[i] = b.fraction * model.ear.rwm.f1_n(eq.y_cf_m);
        }
        Self {
            model: model.clone(),
            eq: *eq,
            infeed_m: eq.infeed_m,
            initial,
            m_cf,
            contacts,
        }
    }

    /// The model with the preload set up as `setup` says: `Relaxed` as [`Self::new`]; `Quick`
    /// starts where the unrelaxed balance F_p = s (F1 + int c2)(y_cf) + (F_ar + k_ser y_s) / i_h
    /// holds, with q = int_0^y_cf c2 and the infeed s0 = y_h + F_p / c_su that then stays fixed.
    pub fn with_setup(
        model: &Model,
        eq: &Equilibrium,
        setup: PreloadSetup,
    ) -> Result<Self, RootError> {
        let mut tm = Self::new(model, eq);
        if setup == PreloadSetup::Relaxed {
            return Ok(tm);
        }
        let fp = eq.preload_n;
        let ear = &model.ear;
        let (ih, kser) = (ear.i_h, ear.series_stiffness_n_per_m());
        let s = ear.rwm.load_factor;
        let y_cf = newton_bracketed(
            |y| {
                let ys = y / ih;
                let f = s * (ear.rwm.f1_n(y) + ear.rwm.unrelaxed_branch_n(y))
                    + (ear.ligament.force_n(ys) + kser * ys) / ih;
                let df = ear.rwm.dynamic_stiffness_n_per_m(y)
                    + (ear.ligament.tangent_n_per_m(ys) + kser) / (ih * ih);
                (f - fp, df)
            },
            0.0,
            eq.y_cf_m,
            1e-16,
        )?;
        let y_s = y_cf / ih;
        let y_h = y_cf + (eq.y_h_m - eq.y_cf_m); // the layer compression is F_p / c_il either way
        let mut x = tm.initial;
        x[MI] = ear.static_mi_displacement_m(y_s) - eq.y_mi_m;
        x[CF] = y_cf - eq.y_cf_m;
        x[H] = y_h - eq.y_h_m;
        x[SM] = x[H];
        x[Q] = ear.rwm.unrelaxed_branch_n(y_cf);
        for (b, &i) in model.rwm_creep.branches.iter().zip(&QL) {
            x[i] = b.fraction * ear.rwm.f1_n(y_cf);
        }
        tm.initial = x;
        tm.infeed_m = y_h + fp / model.suspension.c_su_n_per_m;
        Ok(tm)
    }

    /// M_cf = m_cf + m_s / i_h^2 \[kg\].
    pub fn fluid_mass_kg(&self) -> f64 {
        self.m_cf
    }

    /// The contacts: the RWM, then the niche wall if there is one.
    pub fn contact_defs(&self) -> &[ContactDef] {
        &self.contacts
    }

    /// Modes at t = 0: the RWM in contact, the wall open.
    pub fn initial_modes(&self) -> Modes {
        [Mode::Contact, Mode::Separated]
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

    /// Geometric compression y_h - y_cf at the RWM \[m\] (0 in rigid contact).
    fn rwm_compression_m(&self, x: &[f64]) -> f64 {
        (self.eq.y_h_m - self.eq.y_cf_m) + x[H] - x[CF]
    }

    /// Penetration of the housing into the niche wall, p = -clearance - u_h \[m\].
    fn wall_penetration_m(&self, x: &[f64]) -> f64 {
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

    /// Recovery rate of a separated compliant contact, delta' = -(c / d) delta \[m/s\] (a layer
    /// without damping recovers at once: its delta is 0 from the lift-off on).
    fn recovery_rate(c: f64, d: f64, delta: f64) -> f64 {
        if d > 0.0 {
            -(c / d) * delta
        } else {
            0.0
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
    fn membrane(&self, t_s: f64, x: &[f64]) -> (f64, f64) {
        let (r, r_dot) = self.model.rwm_creep.rest_at(t_s);
        (self.eq.y_cf_m + x[CF] - r, x[V_CF] - r_dot)
    }

    /// Forces at state x with actuator force `fe_n` in `modes`, without a rigid lambda.
    pub fn free_forces(&self, modes: &Modes, t_s: f64, x: &[f64], fe_n: f64) -> FreeForces {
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
            mi_n: -ear.c_tm_n_per_m * y_mi - ear.d_tm_ns_per_m * v_mi - f_is,
            cf_n: (f_is - f_ar) / ih - f_rw + layer,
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
                (self.m_cf * f.h_n - mh * f.cf_n) / (self.m_cf + mh)
            }
            (RWM, Contact::Layer { .. }) => self.layer_force_n(x),
            _ => self.wall_force_n(x),
        }
    }

    /// dx/dt in `modes` at state x, actuator force `fe_n`.
    pub fn rhs(&self, modes: &Modes, t_s: f64, x: &[f64], fe_n: f64, dx: &mut [f64]) {
        let f = self.free_forces(modes, t_s, x, fe_n);
        let a = &self.model.actuator;
        let rwm = &self.model.ear.rwm;
        dx[MI] = x[V_MI];
        dx[V_MI] = f.mi_n / self.model.ear.m_mi_kg;
        dx[CF] = x[V_CF];
        dx[H] = x[V_H];
        dx[SM] = x[V_SM];
        dx[V_SM] = f.sm_n / a.m_sm_kg;
        let rigid_closed = self.model.contact == Contact::Rigid && modes[RWM] == Mode::Contact;
        if rigid_closed {
            let acc = (f.cf_n + f.h_n) / (self.m_cf + a.m_h_kg);
            dx[V_CF] = acc;
            dx[V_H] = acc;
        } else {
            dx[V_CF] = f.cf_n / self.m_cf;
            dx[V_H] = f.h_n / a.m_h_kg;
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

    /// The analytic Jacobian d(dx/dt)/dx in `modes` (F_e does not depend on x).
    pub fn jacobian(&self, modes: &Modes, t_s: f64, x: &[f64]) -> SMatrix<f64, N, N> {
        let m = &self.model;
        let ear = &m.ear;
        let a = &m.actuator;
        let su = &m.suspension;
        let rwm = &ear.rwm;
        let ih = ear.i_h;
        let y_cf = self.eq.y_cf_m + x[CF];
        let y_s = y_cf / ih;
        let s = rwm.load_factor;
        let cr = &m.rwm_creep;
        let (y_m, v_m) = self.membrane(t_s, x);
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
        // The closed layer, L = c_il (y_h - y_cf) + d_il (v_h - v_cf): +L on the fluid, -L on the housing.
        let mut j = SMatrix::<f64, N, N>::zeros();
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

        j[(MI, V_MI)] = 1.0;
        j[(CF, V_CF)] = 1.0;
        j[(H, V_H)] = 1.0;
        j[(SM, V_SM)] = 1.0;
        let rigid_closed = m.contact == Contact::Rigid && modes[RWM] == Mode::Contact;
        for k in 0..N {
            j[(V_MI, k)] = dmi[k] / ear.m_mi_kg;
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
        j
    }

    /// The states that evolve in this model: the bodies and the RWM branch always, the layer's
    /// compression with a layer, the wall's with a wall, the long-term branches in use.
    pub fn active_states(&self) -> Vec<usize> {
        let m = &self.model;
        let mut v: Vec<usize> = (0..=Q).collect();
        if matches!(m.contact, Contact::Layer { .. }) {
            v.push(D_RW);
        }
        if m.niche_wall.is_some() {
            v.push(D_W);
        }
        v.extend(QL.iter().take(m.rwm_creep.branches.len()));
        v
    }

    /// Absolute tolerances: `atol_m` on displacements and compressions, times 2 pi 10 kHz on
    /// velocities, times 1000 N/m on q.
    pub fn atol(&self, atol_m: f64) -> [f64; N] {
        let mut a = [atol_m; N];
        for i in [V_MI, V_CF, V_H, V_SM] {
            a[i] = atol_m * 2.0 * std::f64::consts::PI * 1e4;
        }
        a[Q] = atol_m * 1e3;
        a
    }
}

/// The ear driven by an excitation: what the driver integrates.
#[derive(Debug, Clone, Copy)]
pub struct Driven<'a> {
    /// The model.
    pub model: &'a TimeModel,
    /// The actuator force.
    pub excitation: &'a Excitation,
    /// Extra times at which the integration stops exactly (probes) \[s\].
    pub stops_s: &'a [f64],
}

impl Hybrid<N> for Driven<'_> {
    fn contacts(&self) -> &[ContactDef] {
        &self.model.contacts
    }
    fn rhs(&self, modes: &Modes, t: f64, x: &[f64], dx: &mut [f64]) {
        self.model.rhs(modes, t, x, self.excitation.force_n(t), dx)
    }
    fn jacobian(&self, modes: &Modes, t: f64, x: &[f64]) -> SMatrix<f64, N, N> {
        self.model.jacobian(modes, t, x)
    }
    fn contact_force_n(&self, i: usize, modes: &Modes, t: f64, x: &[f64]) -> f64 {
        self.model
            .contact_force_n(i, modes, t, x, self.excitation.force_n(t))
    }
    fn gap_m(&self, i: usize, x: &[f64]) -> f64 {
        self.model.gap_m(i, x)
    }
    fn close(&self, i: usize, x: &mut [f64; N]) {
        match (i, self.model.model.contact) {
            (RWM, Contact::Rigid) => x[H] = x[CF] + (self.model.eq.y_cf_m - self.model.eq.y_h_m),
            (RWM, Contact::Layer { .. }) => x[D_RW] = self.model.rwm_compression_m(x),
            _ => x[D_W] = self.model.wall_penetration_m(x),
        }
    }
    fn atol(&self, atol_m: f64) -> [f64; N] {
        self.model.atol(atol_m)
    }
    fn input_n(&self, t: f64) -> f64 {
        self.excitation.force_n(t)
    }
    fn breakpoints_s(&self) -> Vec<f64> {
        let mut b = self.excitation.breakpoints_s();
        b.extend(self.stops_s);
        b
    }
    fn active_states(&self) -> Vec<usize> {
        self.model.active_states()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{validate, Scenario};

    fn model_of(s: &Scenario, fp: f64) -> TimeModel {
        let m = validate(s).unwrap().model;
        let eq = crate::statics::equilibrium(&m, fp).unwrap();
        TimeModel::new(&m, &eq)
    }

    const CLOSED: Modes = [Mode::Contact, Mode::Separated];

    fn layered(clearance_m: Option<f64>) -> Scenario {
        let mut s = Scenario {
            contact: crate::scenario::types::ContactKind::Layer,
            ..Default::default()
        };
        s.niche_wall.clearance_m = clearance_m;
        s
    }

    #[test]
    fn the_equilibrium_is_at_rest_with_the_preload_as_contact_force() {
        for s in [Scenario::default(), layered(None)] {
            for fp in [1e-3, 20e-3] {
                let tm = model_of(&s, fp);
                let x = tm.initial;
                let mut dx = [1.0; N];
                tm.rhs(&CLOSED, 0.0, &x, 0.0, &mut dx);
                for (i, d) in dx.iter().enumerate() {
                    assert!(d.abs() < 1e-9, "state {} derivative {d}", NAMES[i]);
                }
                let lam = tm.contact_force_n(RWM, &CLOSED, 0.0, &x, 0.0);
                assert!((lam / fp - 1.0).abs() < 1e-9, "{lam}");
            }
        }
    }

    #[test]
    fn quick_preload_starts_with_the_preload_and_the_unrelaxed_branch() {
        let m = validate(&Scenario::default()).unwrap().model;
        let fp = 1e-3;
        let eq = crate::statics::equilibrium(&m, fp).unwrap();
        let tm = TimeModel::with_setup(&m, &eq, PreloadSetup::Quick).unwrap();
        let x = tm.initial;
        // At rest: only the branch relaxes (q' = -q / tau), every force balances.
        let mut dx = [0.0; N];
        tm.rhs(&CLOSED, 0.0, &x, 0.0, &mut dx);
        for i in [V_MI, V_CF, V_H, V_SM] {
            assert!(dx[i].abs() < 1e-6, "{} {}", NAMES[i], dx[i]);
        }
        let y_cf = eq.y_cf_m + x[CF];
        assert!((dx[Q] + x[Q] / m.ear.rwm.tau_s(y_cf)).abs() < 1e-12);
        assert!((tm.contact_force_n(RWM, &CLOSED, 0.0, &x, 0.0) / fp - 1.0).abs() < 1e-9);
        // Stiffer unrelaxed membrane: less indentation than the relaxed equilibrium.
        assert!(x[CF] < 0.0 && x[Q] > 0.0);
    }

    #[test]
    fn analytic_jacobian_matches_finite_differences_in_every_mode() {
        // The layer and the wall, and the creep extensions: two long-term branches and a rest
        // shift in the middle of its ramp.
        let mut layer = layered(Some(1e-7));
        layer.rwm.long_term_branches = vec![
            crate::scenario::types::LongTermBranchSpec {
                fraction: 0.2,
                tau_s: 60.0,
            },
            crate::scenario::types::LongTermBranchSpec {
                fraction: 0.1,
                tau_s: 900.0,
            },
        ];
        layer.rwm.rest_shift_m = 3e-7;
        layer.rwm.rest_shift_start_s = 0.1;
        layer.rwm.rest_shift_duration_s = 0.5;
        let t = 0.3;
        let x = [
            3e-8, 1e-4, -2e-8, 3e-4, 5e-8, -2e-4, 1e-7, 4e-4, 2e-6, 1e-5, 2e-8, 3e-7, -1e-7,
        ];
        let scale = [
            1e-9, 1e-6, 1e-9, 1e-6, 1e-9, 1e-6, 1e-9, 1e-6, 1e-8, 1e-9, 1e-9, 1e-8, 1e-8,
        ];
        for s in [Scenario::default(), layer] {
            let tm = model_of(&s, 5e-3);
            for modes in [
                [Mode::Contact, Mode::Separated],
                [Mode::Separated, Mode::Separated],
                [Mode::Contact, Mode::Contact],
                [Mode::Separated, Mode::Contact],
            ] {
                let j = tm.jacobian(&modes, t, &x);
                for k in 0..N {
                    let mut xp = x;
                    let mut xm = x;
                    xp[k] += scale[k];
                    xm[k] -= scale[k];
                    let (mut fp, mut fm) = ([0.0; N], [0.0; N]);
                    tm.rhs(&modes, t, &xp, 1e-4, &mut fp);
                    tm.rhs(&modes, t, &xm, 1e-4, &mut fm);
                    for i in 0..N {
                        let fd = (fp[i] - fm[i]) / (2.0 * scale[k]);
                        // Relative 1e-6, with an absolute floor of 1e-7 for entries near zero.
                        let tol = (1e-6 * (fd.abs() + j[(i, k)].abs())).max(1e-7);
                        assert!(
                            (fd - j[(i, k)]).abs() < tol,
                            "{modes:?} d{}/d{}: fd {fd} vs {}",
                            NAMES[i],
                            NAMES[k],
                            j[(i, k)]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn compliant_gaps_close_where_compression_meets_penetration() {
        let s = layered(Some(2e-7));
        let tm = model_of(&s, 1e-3);
        let mut x = tm.initial;
        // At equilibrium the layer gap is 0, the wall is the clearance away.
        assert!(tm.gap_m(RWM, &x).abs() < 1e-18);
        assert!((tm.gap_m(WALL, &x) - 2e-7).abs() < 1e-18);
        // The housing 3e-7 back: the wall penetrated by 1e-7; closing sets delta_w to it.
        x[H] = -3e-7;
        let d = Driven {
            model: &tm,
            excitation: &Excitation::None,
            stops_s: &[],
        };
        d.close(WALL, &mut x);
        assert!((x[D_W] - 1e-7).abs() < 1e-20 && tm.gap_m(WALL, &x).abs() < 1e-20);
        let f = tm.contact_force_n(WALL, &[Mode::Separated, Mode::Contact], 0.0, &x, 0.0);
        assert!((f - 1e-7 * s.niche_wall.stiffness_n_per_m).abs() < 1e-15);
    }
}
