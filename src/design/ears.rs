//! One ear of a design with one suspension, evaluated at one initial preload F_p:
//! - at implantation, the ear linearized about the relaxed equilibrium under F_p (as `rwsim
//!   freq` does): the minimum of L_eq,max = 20 log10(F_p |y_s/F_e| / (|G_F| y_s,n)) + 60 dB
//!   over `analysis.band_hz` (Eq. 24, 26) on the scenario's grid, and |y_s/F_e| at
//!   `design.low_freq_hz`, whose loss is taken against the same ear at the lowest preload
//!   searched with the most compliant suspension compared (so that designs compare);
//! - in the long term, the preload lambda_inf once the membrane has relaxed under the held
//!   infeed ([`super::relaxed`]), and the same minimum with the ear linearized about the
//!   relaxed equilibrium under lambda_inf.

use super::relaxed::relaxed_equilibrium;
use crate::analysis::freq::yardstick_m;
use crate::linear::{level, LinearModel};
use crate::scenario::types::DesignSpec;
use crate::scenario::{ScenarioSet, Validated};
use crate::system::TimeModel;

/// An ear with one suspension, ready to evaluate at any preload.
pub struct EarModel {
    /// The validated case (its `preload_n` is not used: the design sets F_p).
    v: Validated,
    /// The grid frequencies within the band \[Hz\].
    band_hz: Vec<f64>,
    /// The yardstick y_s,n there \[m\].
    ysn: Vec<f64>,
    /// |y_s/F_e| at low_freq_hz at the lowest preload searched, with the most compliant
    /// suspension compared \[m/N\]: the output every design's loss is measured against.
    output_reference: f64,
}

/// What one ear gives at one preload.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EarPoint {
    /// The long-term preload lambda_inf \[N\] (0: lifted off; F_p without `long_term`).
    pub long_term_preload_n: f64,
    /// Minimum of L_eq,max over the band at implantation \[dB SPL\].
    pub l_eq_min_db: f64,
    /// The same in the long term \[dB SPL\] (-inf where the housing lifts off for good).
    pub l_eq_min_long_term_db: f64,
    /// Loss of |y_s/F_e| at low_freq_hz at implantation against the same ear at the lowest
    /// preload with the most compliant suspension \[dB\].
    pub output_loss_db: f64,
}

impl EarPoint {
    /// The L_eq,max minimum the coverage is judged on: long-term or at implantation \[dB SPL\].
    pub fn judged_db(&self, long_term: bool) -> f64 {
        if long_term {
            self.l_eq_min_long_term_db
        } else {
            self.l_eq_min_db
        }
    }
}

/// The case of `set` with the suspension `c_su` \[N/m\], validated through the scenario's
/// text (errors located by line and `--set`): the design's check of its scenario
/// ([`EarScenario`] serves the ears).
pub(super) fn validated(set: &ScenarioSet, c_su: f64) -> Result<Validated, EarError> {
    let c_su = crate::scenario::Override::number("suspension.stiffness_n_per_m", c_su);
    let case = set.case_with(0, &[c_su])?;
    Ok(case.validated)
}

/// Why an ear cannot be evaluated with its drawn values and a suspension (the ear's reason in
/// the design's report): its scenario, its equilibrium, its relaxed state, or what its
/// analysis found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EarError {
    /// The ear's scenario does not load or validate.
    #[error(transparent)]
    Scenario(#[from] crate::scenario::ScenarioError),
    /// No preloaded equilibrium.
    #[error(transparent)]
    Statics(#[from] crate::statics::StaticsError),
    /// No relaxed equilibrium under the held infeed.
    #[error(transparent)]
    Relaxed(#[from] super::relaxed::RelaxedError),
    /// No state at implantation (the quick preload set-up failed).
    #[error("no implantation state: {0}")]
    Implantation(#[source] crate::math::root::RootError),
    /// What the analysis of the ear found (a singular response, an empty band, ...).
    #[error("{0}")]
    Analysis(String),
}

/// One ear's scenario: the design's case with the ear's drawn values (its `--set` arguments)
/// applied, read from the text once; each suspension is then set on the typed scenario and
/// validated ([`EarScenario::with_suspension`]). (Reading the text per suspension parsed the
/// design's whole list of suspensions each time: quadratic in their number.)
#[derive(Debug, Clone)]
pub struct EarScenario(crate::scenario::types::Scenario);

impl EarScenario {
    /// The ear of `set` with the typed parameter set `sets`; the error is the ear's reason.
    pub fn load(set: &ScenarioSet, sets: &[crate::scenario::Override]) -> Result<Self, EarError> {
        let case = set.case_with(0, sets)?;
        let mut s = case.scenario;
        // The design's own list is not the ear's: one entry keeps each ear small.
        s.design.suspension_stiffness_n_per_m.truncate(1);
        Ok(Self(s))
    }

    /// The ear with the suspension `c_su` \[N/m\] (`suspension.stiffness_n_per_m`), validated
    /// as the scenario's loader validates it.
    pub fn with_suspension(&self, c_su: f64) -> Result<Validated, EarError> {
        let mut s = self.0.clone();
        s.suspension.stiffness_n_per_m = Some(c_su);
        crate::scenario::validate(&s).map_err(|vs| {
            EarError::Analysis(
                vs.iter()
                    .map(|v| format!("key `{}` = {}: must be {}", v.key, v.value, v.allowed))
                    .collect::<Vec<_>>()
                    .join("; "),
            )
        })
    }
}

/// The ear `model` linearized about the relaxed equilibrium under `fp` \[N\].
fn linear(
    model: &crate::model::Model,
    fp: f64,
) -> Result<(LinearModel, crate::statics::Equilibrium), EarError> {
    let eq = crate::statics::equilibrium(model, fp)?;
    Ok((LinearModel::implanted(model, &eq), eq))
}

/// |y_s/F_e| of `lin` at `f` \[Hz\] \[m/N\].
fn output_of(lin: &LinearModel, f: f64) -> Result<f64, EarError> {
    lin.respond(f)
        .and_then(|r| r.y_s)
        .map(|y| y.norm())
        .ok_or_else(|| EarError::Analysis(format!("singular dynamic stiffness at {f} Hz")))
}

/// The output every design's loss is measured against \[m/N\]: |y_s/F_e| at `low_freq_hz` of
/// the ear at the lowest preload searched with the most compliant suspension (the first: they
/// increase).
pub fn reference_output(set: &ScenarioSet, ear: &EarScenario) -> Result<f64, EarError> {
    let d = &set.cases[0].scenario.design;
    let v = ear.with_suspension(d.suspension_stiffness_n_per_m[0])?;
    let (lin, _) = linear(&v.model, d.preload_n[0])?;
    output_of(&lin, d.low_freq_hz)
}

impl EarModel {
    /// The ear `ear` with the suspension stiffness `c_su` \[N/m\], its losses taken against
    /// `output_reference` \[m/N\] ([`reference_output`]); the error is the ear's reason.
    pub fn new(ear: &EarScenario, c_su: f64, output_reference: f64) -> Result<Self, EarError> {
        let v = ear.with_suspension(c_su)?;
        let [lo, hi] = v.band_hz;
        let band_hz: Vec<f64> = v
            .frequencies_hz
            .iter()
            .copied()
            .filter(|f| (lo..=hi).contains(f))
            .collect();
        if band_hz.is_empty() {
            return Err(EarError::Analysis(format!(
                "no grid frequency within analysis.band_hz = [{lo}, {hi}] Hz"
            )));
        }
        let ysn = yardstick_m(&v, &band_hz);
        Ok(Self {
            v,
            band_hz,
            ysn,
            output_reference,
        })
    }

    /// The minimum of L_eq,max over the band of `lin`, linearized under `fp` \[N\] \[dB SPL\].
    fn l_eq_min_db(&self, lin: &LinearModel, fp: f64) -> Result<f64, EarError> {
        let mut min = f64::INFINITY;
        for (&f, &yn) in self.band_hz.iter().zip(&self.ysn) {
            let r = lin.respond(f).ok_or_else(|| {
                EarError::Analysis(format!("singular dynamic stiffness at {f} Hz"))
            })?;
            let (g_f, ys) = (r.f_dyn.expect("implanted"), r.y_s.expect("implanted"));
            min = min.min(level::lift_off_limit_db(fp, ys.norm(), g_f.norm(), yn));
        }
        Ok(min)
    }

    /// The ear at initial preload `fp` \[N\].
    pub fn at(&self, d: &DesignSpec, fp: f64) -> Result<EarPoint, EarError> {
        let (lin, eq) = linear(&self.v.model, fp)?;
        let out = output_of(&lin, d.low_freq_hz)?;
        let l_eq_min_db = self.l_eq_min_db(&lin, fp)?;
        let (long_term_preload_n, l_eq_min_long_term_db) = if d.long_term {
            let tm = TimeModel::with_setup(&self.v.model, &eq, d.implantation)
                .map_err(EarError::Implantation)?;
            let lt = relaxed_equilibrium(&tm)?;
            if lt.contact_force_n > 0.0 {
                let (lin_lt, _) = linear(&self.v.model, lt.contact_force_n)?;
                (
                    lt.contact_force_n,
                    self.l_eq_min_db(&lin_lt, lt.contact_force_n)?,
                )
            } else {
                (0.0, f64::NEG_INFINITY)
            }
        } else {
            (fp, l_eq_min_db)
        };
        let p = EarPoint {
            long_term_preload_n,
            l_eq_min_db,
            l_eq_min_long_term_db,
            output_loss_db: 20.0 * (self.output_reference / out).log10(),
        };
        let finite = [p.long_term_preload_n, p.l_eq_min_db, p.output_loss_db]
            .iter()
            .all(|x| x.is_finite())
            && p.l_eq_min_long_term_db < f64::INFINITY
            && !p.l_eq_min_long_term_db.is_nan();
        if !finite {
            return Err(EarError::Analysis(format!(
                "the model does not hold at a preload of {fp:e} N: a result is not finite"
            )));
        }
        Ok(p)
    }
}
