//! The long-term preload: the relaxed equilibrium the RWM creeps to under the suspension's held
//! infeed, the t -> infinity end of a creep hold, solved as a static problem.
//!
//! With the infeed s0 held, every Maxwell branch of the membrane relaxes (q -> 0, q_i -> 0,
//! [`crate::system`] and [`crate::model::rwm_creep`]) and its rest position reaches the end
//! r_inf of its shift. The membrane then carries s (1 - sum phi_i) F1(y_cf - r_inf), and the
//! fluid, the ligament and the suspension balance at
//!
//! s (1 - sum phi_i) F1(y_cf - r_inf) + [F_ar(y_s) + k_ser y_s] / i_h = k_eff (s0 - y_cf),
//! y_s = y_cf / i_h,
//!
//! with k_eff = c_su for rigid contact and c_su c_il / (c_su + c_il) through the layer (the
//! layer and the suspension in series). The left side increases in y_cf, the right decreases:
//! one root, found by a safeguarded Newton iteration. The long-term preload is
//! lambda_inf = k_eff (s0 - y_cf); where it is not positive, the housing has lifted off the
//! membrane for good.

use crate::math::root::{newton_bracketed, RootError};
use crate::model::Contact;
use crate::system::TimeModel;

/// The relaxed end of a hold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Relaxed {
    /// Fluid displacement y_cf there \[m\] (absolute).
    pub y_cf_m: f64,
    /// Contact force lambda_inf \[N\] (0 or below: lifted off).
    pub contact_force_n: f64,
}

/// Why the relaxed equilibrium cannot be taken.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RelaxedError {
    /// The model has a niche wall, whose static share of the housing's load this leaves out.
    #[error(
        "the long-term preload leaves out the niche wall: remove [niche_wall] for `rwsim design`"
    )]
    NicheWall,
    /// No root of the balance.
    #[error("no relaxed equilibrium under the held infeed: {0}")]
    NoRoot(#[from] RootError),
}

/// The relaxed equilibrium of `tm` under its held infeed `tm.infeed_m`.
pub fn relaxed_equilibrium(tm: &TimeModel) -> Result<Relaxed, RelaxedError> {
    let m = &tm.model;
    if m.niche_wall.is_some() {
        return Err(RelaxedError::NicheWall);
    }
    let ear = &m.ear;
    let (ih, kser, s) = (
        ear.chain.i_h,
        ear.series_stiffness_n_per_m(),
        ear.rwm.load_factor,
    );
    let kept = m.rwm_creep.kept_fraction();
    let r_inf = m.rwm_creep.shift.map_or(0.0, |sh| sh.shift_m);
    let c_su = m.suspension.c_su_n_per_m;
    let k_eff = match m.contact {
        Contact::Rigid => c_su,
        Contact::Layer { c_il_n_per_m, .. } => c_su * c_il_n_per_m / (c_su + c_il_n_per_m),
    };
    let s0 = tm.infeed_m;
    let residual = |y: f64| {
        let ys = y / ih;
        let f = s * kept * ear.rwm.f1_n(y - r_inf) + (ear.ligament.force_n(ys) + kser * ys) / ih
            - k_eff * (s0 - y);
        let df = s * kept * ear.rwm.c1_n_per_m(y - r_inf)
            + (ear.ligament.tangent_n_per_m(ys) + kser) / (ih * ih)
            + k_eff;
        (f, df)
    };
    // At y = min(0, r_inf) the membrane and the ligament pull back (or nothing) and the
    // suspension pushes in: the residual is negative there.
    let lo = r_inf.min(0.0);
    let y_cf = newton_bracketed(residual, lo, lo + tm.eq.y_cf_m.abs().max(1e-9), 1e-16)?;
    Ok(Relaxed {
        y_cf_m: y_cf,
        contact_force_n: k_eff * (s0 - y_cf),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::PreloadSetup;

    fn time_model(text: &str, setup: PreloadSetup) -> TimeModel {
        let set = crate::scenario::load_str("d", text, &[]).unwrap();
        let model = &set.cases[0].validated.model;
        let eq = crate::statics::equilibrium(model, model.preload_n.unwrap()).unwrap();
        TimeModel::with_setup(model, &eq, setup).unwrap()
    }

    #[test]
    fn a_relaxed_implantation_without_creep_keeps_its_preload() {
        // Nothing relaxes: the held infeed is the relaxed equilibrium's, lambda_inf = F_p.
        for text in ["preload_n = 5e-3", "preload_n = 5e-3\ncontact = \"layer\""] {
            let tm = time_model(text, PreloadSetup::Relaxed);
            let r = relaxed_equilibrium(&tm).unwrap();
            assert!(
                (r.contact_force_n / 5e-3 - 1.0).abs() < 1e-9,
                "{text}: {r:?}"
            );
            assert!((r.y_cf_m / tm.eq.y_cf_m - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn the_relaxed_state_is_at_rest_in_the_time_models_equations() {
        // A second route: the time domain's own right-hand side (forces.rs, rhs.rs) at the
        // relaxed state (branches relaxed, bodies at rest) gives no motion, and its contact
        // force is lambda_inf; with a long-term branch and a rest shift too.
        use crate::excitation::Excitation;
        use crate::system::{state::*, Driven, Hybrid, Mode, RWM};
        let cases = [
            "preload_n = 5e-3\nsuspension.stiffness_n_per_m = 1000",
            "preload_n = 20e-3\nsuspension.stiffness_n_per_m = 10\ncontact = \"layer\"",
            "preload_n = 5e-3\nsuspension.stiffness_n_per_m = 100\nrwm.long_term_branches = [{fraction = 0.3, tau_s = 60.0}]\nrwm.rest_shift_m = 1e-6\nrwm.rest_shift_start_s = 1.0\nrwm.rest_shift_duration_s = 10.0",
        ];
        for text in cases {
            let tm = time_model(text, PreloadSetup::Quick);
            let r = relaxed_equilibrium(&tm).unwrap();
            let ear = &tm.model.ear;
            let y_s = r.y_cf_m / ear.chain.i_h;
            let y_h = match tm.model.contact {
                Contact::Rigid => r.y_cf_m,
                Contact::Layer { c_il_n_per_m, .. } => r.y_cf_m + r.contact_force_n / c_il_n_per_m,
            };
            let mut x = [0.0; N];
            x[MI] = ear.static_mi_displacement_m(y_s) - tm.eq.y_mi_m;
            x[CF] = r.y_cf_m - tm.eq.y_cf_m;
            x[H] = y_h - tm.eq.y_h_m;
            x[SM] = x[H];
            x[D_RW] = y_h - r.y_cf_m;
            let sys = Driven::new(&tm, &Excitation::None, &[]);
            let modes = [Mode::Contact, Mode::Separated];
            let t = 1e6; // long after any shift
            let mut dx = [0.0; N];
            sys.rhs(&modes, t, &x, &mut dx);
            let lambda = sys.contact_force_n(RWM, &modes, t, &x);
            assert!(
                (lambda / r.contact_force_n - 1.0).abs() < 1e-9,
                "{text}: {lambda} vs {} N",
                r.contact_force_n
            );
            // Accelerations times the masses: forces below 1e-9 of the preload.
            let masses = [
                ear.chain.m_mi_kg,
                tm.fluid_mass_kg(),
                tm.model.actuator.m_h_kg,
            ];
            for (v, m) in [V_MI, V_CF, V_H].iter().zip(masses) {
                assert!(
                    (dx[*v] * m).abs() < 1e-9 * r.contact_force_n,
                    "{text}: {dx:?}"
                );
            }
            assert!(
                r.contact_force_n < tm.eq.preload_n,
                "{text}: the quick preload creeps down"
            );
        }
    }
}
