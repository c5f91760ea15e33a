//! Nonlinear static equilibrium of the implanted ear under the preload F_p (docs/MODEL.md, "Configurations".3).
//!
//! Statically the malleus-incus complex only adds the series stiffness k_ser of c_tm and c_is,
//! the RWM acts with its quasi-static law s F1, and the ligament with F_ar. The contact force
//! equals the preload and balances
//!
//! F_p = s F1(y_cf) + [F_ar(y_s) + k_ser y_s] / i_h,   y_s = y_cf / i_h,
//!
//! which is strictly increasing in y_cf and is solved by a safeguarded Newton iteration.
//! (The project's specification wrote the first term as "s F_rw,static"; F_rw,static already contains s, and the
//! paper's 530 Hz / 1140 Hz resonances are reproduced with s applied once.)
//! The suspension then carries F_p: c_su (s0 - y_h) = F_p, which sets its infeed s0.

use crate::math::root::{newton_bracketed, RootError};
use crate::model::{Contact, Model};

/// The preloaded equilibrium.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Equilibrium {
    /// Preload F_p \[N\].
    pub preload_n: f64,
    /// Fluid (RWM volume-equivalent) displacement y_cf \[m\].
    pub y_cf_m: f64,
    /// Stapes displacement y_s = y_cf / i_h \[m\].
    pub y_s_m: f64,
    /// Malleus-incus displacement y_mi \[m\].
    pub y_mi_m: f64,
    /// Housing displacement y_h \[m\] (y_cf, plus the layer compression F_p / c_il).
    pub y_h_m: f64,
    /// Suspension infeed s0 \[m\]: c_su (s0 - y_h) = F_p.
    pub infeed_m: f64,
    /// Share of the preload carried by the RWM, s F1(y_cf) / F_p \[-\].
    pub rwm_share: f64,
    /// Dynamic RWM tangent stiffness s (c1 + c2)(y_cf) \[N/m\].
    pub c_rw_tangent_n_per_m: f64,
    /// Ligament tangent stiffness k_ar(y_s) \[N/m\].
    pub c_ar_tangent_n_per_m: f64,
}

/// Why no equilibrium exists.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StaticsError {
    /// The preload is not positive.
    #[error("preload must be > 0 N, got {0} N")]
    NonPositivePreload(f64),
    /// The equilibrium equation has no root.
    #[error("no static equilibrium for a preload of {preload_n} N: {source}")]
    NoRoot {
        /// Preload \[N\].
        preload_n: f64,
        /// The root finder's reason.
        source: RootError,
    },
}

/// Contact force needed to hold the fluid at y_cf, and its derivative: (F \[N\], dF/dy \[N/m\]).
pub fn contact_force_at(model: &Model, y_cf_m: f64) -> (f64, f64) {
    let ear = &model.ear;
    let ih = ear.chain.i_h;
    let ys = y_cf_m / ih;
    let kser = ear.series_stiffness_n_per_m();
    let f = ear.rwm.static_force_n(y_cf_m) + (ear.ligament.force_n(ys) + kser * ys) / ih;
    let df = ear.rwm.static_stiffness_n_per_m(y_cf_m)
        + (ear.ligament.tangent_n_per_m(ys) + kser) / (ih * ih);
    (f, df)
}

/// Solves for the equilibrium under `preload_n`.
pub fn equilibrium(model: &Model, preload_n: f64) -> Result<Equilibrium, StaticsError> {
    if preload_n.is_nan() || preload_n <= 0.0 {
        return Err(StaticsError::NonPositivePreload(preload_n));
    }
    let (_, k0) = contact_force_at(model, 0.0);
    let guess = preload_n / k0;
    let y_cf = newton_bracketed(
        |y| {
            let (f, df) = contact_force_at(model, y);
            (f - preload_n, df)
        },
        0.0,
        guess,
        1e-16,
    )
    .map_err(|source| StaticsError::NoRoot { preload_n, source })?;
    Ok(equilibrium_at(model, y_cf, preload_n))
}

/// The equilibrium quantities at a given fluid displacement (the preload it implies is
/// `preload_n`, which the caller has made consistent with y_cf).
fn equilibrium_at(model: &Model, y_cf_m: f64, preload_n: f64) -> Equilibrium {
    let ear = &model.ear;
    let y_s = y_cf_m / ear.chain.i_h;
    let y_h = match model.contact {
        Contact::Rigid => y_cf_m,
        Contact::Layer { c_il_n_per_m, .. } => y_cf_m + preload_n / c_il_n_per_m,
    };
    Equilibrium {
        preload_n,
        y_cf_m,
        y_s_m: y_s,
        y_mi_m: ear.static_mi_displacement_m(y_s),
        y_h_m: y_h,
        infeed_m: y_h + preload_n / model.suspension.c_su_n_per_m,
        rwm_share: ear.rwm.static_force_n(y_cf_m) / preload_n,
        c_rw_tangent_n_per_m: ear.rwm.dynamic_stiffness_n_per_m(y_cf_m),
        c_ar_tangent_n_per_m: ear.ligament.tangent_n_per_m(y_s),
    }
}
