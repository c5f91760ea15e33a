//! The full nonlinear implanted system in the time domain (docs/MODEL.md, "The time domain").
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
//! Where things are: the free forces and contact laws in [`forces`](self::TimeModel::free_forces),
//! dx/dt per mode in `rhs.rs`, its Jacobian in `jacobian.rs`, the interface to the driver in
//! [`hybrid`].
//!
//! Contact 1, the optional niche wall ("niche_wall", [`crate::model::NicheWall`]), is compliant
//! with compression delta_w (state [`state::D_W`]) and penetration p = -clearance - u_h.
mod forces;
pub mod hybrid;
mod jacobian;
mod rhs;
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

impl PreloadSetup {
    /// Its name in scenarios and reports ("relaxed", "quick").
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Relaxed => "relaxed",
            Self::Quick => "quick",
        }
    }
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
    /// The reciprocals of the constant divisors, made with `m_cf` from `model`.
    inv: Reciprocals,
    contacts: Vec<ContactDef>,
}

/// The reciprocals of the equations of motion's constant divisors, made once with the model,
/// so that a right-hand side multiplies where the equations divide: a division takes 13-20
/// cycles of latency and 4-5 of throughput, a multiplication 4 and 0.5, and the ten of a stage
/// were about 4 % of a run (docs/PERFORMANCE.md, "a sixth stop"). x (1/m) differs from x / m by
/// at most one rounding. The analytic Jacobian keeps the divisions: it is off the explicit
/// core's path, and the linearization's solves stay as they were (its two solvers agree to
/// 4e-7 at 50 mN, and to 2e-6 on a matrix moved by one rounding per entry).
#[derive(Debug, Clone, Copy)]
struct Reciprocals {
    /// 1 / m_mi \[1/kg\].
    m_mi: f64,
    /// 1 / m_sm \[1/kg\].
    m_sm: f64,
    /// 1 / M_cf \[1/kg\].
    m_cf: f64,
    /// 1 / m_h \[1/kg\].
    m_h: f64,
    /// 1 / (M_cf + m_h) \[1/kg\]: fluid and housing moving together (the rigid contact closed).
    m_pair: f64,
    /// 1 / i_h \[-\].
    i_h: f64,
}

impl Reciprocals {
    fn of(model: &Model, m_cf: f64) -> Self {
        let m_h = model.actuator.m_h_kg;
        Self {
            m_mi: 1.0 / model.ear.chain.m_mi_kg,
            m_sm: 1.0 / model.actuator.m_sm_kg,
            m_cf: 1.0 / m_cf,
            m_h: 1.0 / m_h,
            m_pair: 1.0 / (m_cf + m_h),
            i_h: 1.0 / model.ear.chain.i_h,
        }
    }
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
            inv: Reciprocals::of(model, m_cf),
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
        let (ih, kser) = (ear.chain.i_h, ear.series_stiffness_n_per_m());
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
#[derive(Debug, Clone)]
pub struct Driven<'a> {
    /// The time model.
    pub tm: &'a TimeModel,
    /// The actuator force.
    pub excitation: &'a Excitation,
    /// Extra times at which the integration stops exactly (probes) \[s\].
    pub stops_s: &'a [f64],
    /// The excitation's phasors, this integration's own.
    phasors: crate::excitation::Phasors,
}

impl<'a> Driven<'a> {
    /// `tm` driven by `excitation`, stopping exactly at `stops_s`.
    pub fn new(tm: &'a TimeModel, excitation: &'a Excitation, stops_s: &'a [f64]) -> Self {
        Self {
            tm,
            excitation,
            stops_s,
            phasors: crate::excitation::Phasors::new(excitation),
        }
    }

    /// F_e(t) \[N\].
    fn fe_n(&self, t: f64) -> f64 {
        self.excitation.force_n_with(t, &self.phasors)
    }
}

impl Hybrid<N> for Driven<'_> {
    fn contacts(&self) -> &[ContactDef] {
        &self.tm.contacts
    }
    fn rhs(&self, modes: &Modes, t: f64, x: &[f64], dx: &mut [f64]) {
        self.tm.rhs(modes, t, x, self.fe_n(t), dx)
    }
    fn jacobian(&self, modes: &Modes, t: f64, x: &[f64]) -> SMatrix<f64, N, N> {
        self.tm.jacobian(modes, t, x)
    }
    fn contact_force_n(&self, i: usize, modes: &Modes, t: f64, x: &[f64]) -> f64 {
        self.tm.contact_force_n(i, modes, t, x, self.fe_n(t))
    }
    fn gap_m(&self, i: usize, x: &[f64]) -> f64 {
        self.tm.gap_m(i, x)
    }
    fn close(&self, i: usize, x: &mut [f64; N]) {
        match (i, self.tm.model.contact) {
            (RWM, Contact::Rigid) => x[H] = x[CF] + (self.tm.eq.y_cf_m - self.tm.eq.y_h_m),
            (RWM, Contact::Layer { .. }) => x[D_RW] = self.tm.rwm_compression_m(x),
            _ => x[D_W] = self.tm.wall_penetration_m(x),
        }
    }
    fn atol(&self, atol_m: f64) -> [f64; N] {
        self.tm.atol(atol_m)
    }
    fn input_n(&self, t: f64) -> f64 {
        self.fe_n(t)
    }
    fn input_period_s(&self) -> Option<f64> {
        self.excitation.period_s()
    }
    fn input_smooth(&self) -> bool {
        !matches!(self.excitation, Excitation::Sampled(_))
    }
    fn breakpoints_s(&self) -> Vec<f64> {
        let mut b = self.excitation.breakpoints_s();
        b.extend(self.stops_s);
        b
    }
    fn active_states(&self) -> Vec<usize> {
        self.tm.active_states()
    }
    /// Not finite, or a body farther than [`MAX_EXCURSION_M`] from its equilibrium.
    fn invalid(&self, _t: f64, x: &[f64; N]) -> Option<String> {
        if x.iter().any(|v| !v.is_finite()) {
            return Some("the state is not finite".into());
        }
        let names = [
            (MI, "malleus-incus"),
            (CF, "fluid at the round window"),
            (H, "housing"),
            (SM, "seismic mass"),
        ];
        names.iter().find(|(i, _)| x[*i].abs() > MAX_EXCURSION_M).map(|(i, body)| {
            format!(
                "the {body} moved {:.3e} m from its equilibrium, more than the {MAX_EXCURSION_M:e} m within which the model holds (the round-window niche is about a millimetre deep; an excitation far beyond F_e,ad?)",
                x[*i]
            )
        })
    }
}

/// The largest displacement of a body from its equilibrium for which the model holds \[m\]:
/// the round-window niche is about a millimetre deep, the ossicles move micrometres.
pub const MAX_EXCURSION_M: f64 = 1e-3;

#[cfg(test)]
mod tests;
