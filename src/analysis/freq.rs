//! The frequency-domain job (`rwsim freq`): per case the preloaded equilibrium, the linearized
//! transfer functions on the grid, resonances, shoulders and the lift-off limit.

use crate::interrupt::Interrupt;
use crate::linear::{level, peaks, LinearModel};
use crate::model::{Configuration, Model};
use crate::scenario::types::LEqReference;
use crate::scenario::{Case, ScenarioError, ScenarioSet, Validated};
use crate::statics::{self, Equilibrium};
use serde::Serialize;

/// Result of `freq` for a scenario (the `--json` contract).
#[derive(Debug, Clone, Serialize)]
pub struct FreqReport {
    /// forward, actuator or implanted (of the first case).
    pub configuration: &'static str,
    /// The grid \[Hz\] (of the first case).
    pub frequencies_hz: Vec<f64>,
    /// One entry per case.
    pub cases: Vec<FreqCase>,
}

/// Minimum of a curve over a band.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Minimum {
    /// The minimum value.
    pub value: f64,
    /// Where \[Hz\].
    pub freq_hz: f64,
}

/// One case's frequency-domain results.
#[derive(Debug, Clone, Serialize)]
pub struct FreqCase {
    /// Label.
    pub label: String,
    /// Configuration of this case.
    pub configuration: &'static str,
    /// Preload F_p \[N\] (implanted).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub preload_n: Option<f64>,
    /// The preloaded equilibrium (implanted).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub equilibrium: Option<Equilibrium>,
    /// Resonance peaks \[Hz\] of |G_act| (forward: of |y_s|).
    pub resonances_hz: Vec<f64>,
    /// Shoulders \[Hz\] of the same curve.
    pub shoulders_hz: Vec<f64>,
    /// Undamped natural frequencies of the linearized model \[Hz\].
    pub undamped_frequencies_hz: Vec<f64>,
    /// |G_act| = |y_h / F_e| \[m/N\] (actuator, implanted).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub g_act_abs_m_per_n: Option<Vec<f64>>,
    /// |G_F| = |F_dyn / F_e| \[-\] (implanted).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub g_f_abs: Option<Vec<f64>>,
    /// |G_io,rev| = |y_s / y_h| \[-\] (implanted).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub g_io_rev_abs: Option<Vec<f64>>,
    /// Forward: |y_s| at the case's level \[m\]; implanted: |G_act G_io,rev| \[m/N\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub y_s_abs_m: Option<Vec<f64>>,
    /// Forward: equivalent level of the case's stapes motion (Eq. 14) \[dB SPL\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub l_eq_db: Option<Vec<f64>>,
    /// Forward: the stapes velocity per ear-canal sound pressure |V_s / P_ec| =
    /// 2 pi f A_tm |y_s / F_tm| \[(m/s)/Pa\], the quantity of a temporal-bone measurement
    /// (ASTM F2504), independent of the level.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stapes_velocity_per_pressure_m_per_s_per_pa: Option<Vec<f64>>,
    /// Forward: its phase, arg(V_s / P_ec) \[deg\] in (-180, 180], with the time dependence
    /// e^(+i omega t): the velocity leads the pressure by about +90 where the chain is
    /// stiffness-controlled (low frequencies) and passes 0 near its resonance.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stapes_velocity_per_pressure_phase_deg: Option<Vec<f64>>,
    /// Admissible actuator force F_e,ad = F_p / |G_F| (Eq. 24) \[N\] (implanted).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fe_ad_n: Option<Vec<f64>>,
    /// Lift-off limit L_eq,max (Eq. 26) \[dB SPL\] (implanted).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub l_eq_max_db: Option<Vec<f64>>,
    /// Minimum of L_eq,max over the analysis band.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub l_eq_max_min_db: Option<Minimum>,
    /// The analysis band \[Hz\].
    pub band_hz: [f64; 2],
}

/// The stapes velocity per ear-canal pressure V_s / P_ec = i 2 pi f A_tm (y_s / F_tm)
/// \[(m/s)/Pa\] of a forward model's y_s per tympanic-membrane force `y_s_per_n` \[m/N\] at
/// `freq_hz` (the force F_tm = A_tm P_ec on the membrane of area `a_tm_m2` \[m^2\];
/// e^(+i omega t)): what `freq` reports and `calibrate` fits.
pub fn stapes_velocity_per_pressure(
    y_s_per_n: nalgebra::Complex<f64>,
    freq_hz: f64,
    a_tm_m2: f64,
) -> nalgebra::Complex<f64> {
    y_s_per_n * nalgebra::Complex::new(0.0, 2.0 * std::f64::consts::PI * freq_hz * a_tm_m2)
}

/// |V_s / P_ec| \[(m/s)/Pa\] and its phase \[deg\] of a forward model's `responses` at
/// `freqs` \[Hz\] ([`stapes_velocity_per_pressure`]).
fn velocity_curves(
    responses: &[crate::linear::Response],
    freqs: &[f64],
    a_tm_m2: f64,
) -> (Vec<f64>, Vec<f64>) {
    responses
        .iter()
        .zip(freqs)
        .map(|(r, &f)| {
            let v = stapes_velocity_per_pressure(r.y_s.expect("forward has y_s"), f, a_tm_m2);
            (v.norm(), v.arg().to_degrees())
        })
        .unzip()
}

/// The normal ear's stapes amplitude y_s,n \[m\] at 60 dB SPL (Eq. 14) on `freqs_hz`: the
/// forward model with the reference calibration (Table 2) and its calibrated A_tm. It is the
/// fixed yardstick of every equivalent level, whatever a case changes, unless the case asks for
/// its own ear's ([`yardstick_m`]).
pub fn normal_stapes_amplitude_m(freqs_hz: &[f64]) -> Vec<f64> {
    amplitudes_at_60_db(&normal_stapes_per_pa(freqs_hz))
}

/// |y_s,n / p| p(60 dB SPL) \[m\] (NaN where the forward model is singular).
fn amplitudes_at_60_db(per_pa: &[Option<nalgebra::Complex<f64>>]) -> Vec<f64> {
    let p = level::peak_pressure_pa(crate::reference::table2::NORMAL_LEVEL_DB);
    per_pa
        .iter()
        .map(|y| y.map_or(f64::NAN, |y| y.norm() * p))
        .collect()
}

/// The normal ear's complex stapes displacement per sound pressure, y_s,n / p = A_tm Y_fwd
/// \[m/Pa\], of the same yardstick as [`normal_stapes_amplitude_m`] (None where the forward
/// model is singular).
pub fn normal_stapes_per_pa(freqs_hz: &[f64]) -> Vec<Option<nalgebra::Complex<f64>>> {
    stapes_per_pa(
        reference_model(),
        crate::reference::table2::A_TM_M2,
        freqs_hz,
    )
}

/// The model of the reference calibration (Table 2): the default scenario, validated once per
/// process (a validation fits the membrane's law and checks every key: about 0.2 ms, asked
/// for by every yardstick).
fn reference_model() -> &'static Model {
    static REFERENCE: std::sync::OnceLock<Model> = std::sync::OnceLock::new();
    REFERENCE.get_or_init(|| {
        crate::scenario::validate(&crate::scenario::Scenario::default())
            .expect("the reference calibration is valid")
            .model
    })
}

/// A_tm Y_fwd of `model`'s ear \[m/Pa\] with the area `a_tm_m2` \[m^2\].
fn stapes_per_pa(
    model: &Model,
    a_tm_m2: f64,
    freqs_hz: &[f64],
) -> Vec<Option<nalgebra::Complex<f64>>> {
    let lin = LinearModel::forward(&model.ear);
    freqs_hz
        .iter()
        .map(|&f| lin.respond(f).and_then(|r| r.y_s).map(|y| y * a_tm_m2))
        .collect()
}

/// The yardstick y_s,n / p of a case \[m/Pa\] (`analysis.l_eq_reference`): the reference
/// ear's ([`normal_stapes_per_pa`]), or with `"same_ear"` the case's own ear, its forward model
/// with its own `forward.tm_area_m2`, as a temporal-bone study measures each bone against its
/// own acoustic response (ASTM F2504).
pub fn yardstick_per_pa(v: &Validated, freqs_hz: &[f64]) -> Vec<Option<nalgebra::Complex<f64>>> {
    match v.l_eq_reference {
        LEqReference::ReferenceEar => normal_stapes_per_pa(freqs_hz),
        LEqReference::SameEar => stapes_per_pa(&v.model, v.model.tm_area_m2, freqs_hz),
    }
}

/// The yardstick y_s,n of a case \[m\] at 60 dB SPL on `freqs_hz` ([`yardstick_per_pa`]).
pub fn yardstick_m(v: &Validated, freqs_hz: &[f64]) -> Vec<f64> {
    amplitudes_at_60_db(&yardstick_per_pa(v, freqs_hz))
}

/// Runs the frequency-domain analysis of every case.
///
/// # Example
/// The paper's lift-off limit: with a preload of 1 mN the housing stays on the RWM up to
/// about 110 dB SPL (L_eq,max, its minimum over 100 Hz-4 kHz; Heckeler & Eiber 2017, Fig. 9).
/// ```
/// let text = "configuration = \"implanted\"\npreload_n = 1e-3\n";
/// let set = rwsim::scenario::load_str("ear.toml", text, &[])?;
/// let report = rwsim::analysis::freq::run(&set)?;
/// let min = report.cases[0].l_eq_max_min_db.as_ref().expect("implanted");
/// assert!((min.value - 110.0).abs() < 1.0, "{} dB SPL", min.value);
/// # Ok::<(), rwsim::scenario::ScenarioError>(())
/// ```
pub fn run(set: &ScenarioSet) -> Result<FreqReport, ScenarioError> {
    run_interruptible(set, Interrupt::NEVER)
}

/// [`run`], stopped by `interrupt` when it is raised: it is checked between cases and every
/// [`CHECK_EVERY`] frequencies, and the result is then [`ScenarioError::Interrupted`].
pub fn run_interruptible(
    set: &ScenarioSet,
    interrupt: Interrupt<'_>,
) -> Result<FreqReport, ScenarioError> {
    let first = &set.cases[0];
    // The reference ear's yardstick once on the first case's grid; the cases in parallel, in
    // order (the first error is the first case's that fails).
    let grid = &first.validated.frequencies_hz;
    let reference = normal_stapes_amplitude_m(grid);
    let cases = super::parallel::parallel_map(&set.cases, |case| {
        if interrupt.raised() {
            return Err(ScenarioError::Interrupted);
        }
        let f = &case.validated.frequencies_hz;
        let ysn = match case.validated.l_eq_reference {
            LEqReference::SameEar => yardstick_m(&case.validated, f),
            LEqReference::ReferenceEar if f == grid => reference.clone(),
            LEqReference::ReferenceEar => normal_stapes_amplitude_m(f),
        };
        run_case_interruptible(set, case, &ysn, interrupt)
    })
    .into_iter()
    .collect::<Result<Vec<_>, _>>()?;
    Ok(FreqReport {
        configuration: first.validated.model.configuration.as_str(),
        frequencies_hz: first.validated.frequencies_hz.clone(),
        cases,
    })
}

fn model_error(set: &ScenarioSet, case: &Case, message: String) -> ScenarioError {
    ScenarioError::Model {
        origin: Box::new(crate::scenario::Origin {
            file: set.file.clone(),
            line_col: None,
            case: Some(case.label.clone()),
            set_arg: None,
        }),
        message,
    }
}

/// The linearized model of a configuration: forward, actuator, or implanted about its
/// preloaded equilibrium (which is returned too; the error is the statics').
pub fn linear_model(
    model: &Model,
) -> Result<(LinearModel, Option<Equilibrium>), statics::StaticsError> {
    Ok(match model.configuration {
        Configuration::Forward => (LinearModel::forward(&model.ear), None),
        Configuration::Actuator => (LinearModel::actuator(model), None),
        Configuration::Implanted => {
            let fp = model
                .preload_n
                .expect("validated implanted case has a preload");
            let eq = statics::equilibrium(model, fp)?;
            (LinearModel::implanted(model, &eq), Some(eq))
        }
    })
}

/// The peak force of the forward excitation on the tympanic membrane, p A_tm \[N\] (p the
/// peak pressure of `forward.level_db`).
pub fn forward_force_n(model: &Model) -> f64 {
    level::peak_pressure_pa(model.forward_level_db) * model.tm_area_m2
}

/// Why the lift-off limits cannot be taken at a frequency.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LimitsError {
    /// The dynamic stiffness is singular at this frequency \[Hz\].
    #[error("singular dynamic stiffness at {0} Hz")]
    Singular(f64),
    /// The model has no contact force or no stapes (not implanted).
    #[error("the lift-off limits need configuration = \"implanted\"")]
    NotImplanted,
}

/// F_e,ad = F_p / |G_F| \[N\] and L_eq,max \[dB SPL\] (Eq. 24, 26) of the implanted `lin` with
/// preload `fp` \[N\] at `freqs`, exactly there (not interpolated from a grid), against the
/// yardstick `ysn` \[m\] at the same frequencies ([`yardstick_m`]).
pub fn limits_at(
    lin: &LinearModel,
    fp: f64,
    freqs: &[f64],
    ysn: &[f64],
) -> Result<(Vec<f64>, Vec<f64>), LimitsError> {
    let mut fe = Vec::with_capacity(freqs.len());
    let mut lmax = Vec::with_capacity(freqs.len());
    for (&f, &yn) in freqs.iter().zip(ysn) {
        let r = lin.respond(f).ok_or(LimitsError::Singular(f))?;
        let (g_f, ys) = match (r.f_dyn, r.y_s) {
            (Some(g), Some(y)) => (g.norm(), y.norm()),
            _ => return Err(LimitsError::NotImplanted),
        };
        fe.push(level::admissible_force_n(fp, g_f));
        lmax.push(level::lift_off_limit_db(fp, ys, g_f, yn));
    }
    Ok((fe, lmax))
}

/// One case; `ysn` is y_s,n on the case's grid.
pub fn run_case(set: &ScenarioSet, case: &Case, ysn: &[f64]) -> Result<FreqCase, ScenarioError> {
    run_case_interruptible(set, case, ysn, Interrupt::NEVER)
}

/// How many frequencies are computed between two checks of the interruption flag.
pub const CHECK_EVERY: usize = 4096;

/// Why [`responses`] stopped.
enum NoResponse {
    /// The interruption flag was raised.
    Interrupted,
    /// The dynamic stiffness is singular at this frequency \[Hz\].
    Singular(f64),
}

/// The linear model's responses at `freqs`, the interruption flag checked every
/// [`CHECK_EVERY`] of them.
fn responses(
    lin: &LinearModel,
    freqs: &[f64],
    interrupt: Interrupt<'_>,
) -> Result<Vec<crate::linear::Response>, NoResponse> {
    freqs
        .iter()
        .enumerate()
        .map(|(i, &f)| {
            if i % CHECK_EVERY == 0 && interrupt.raised() {
                return Err(NoResponse::Interrupted);
            }
            lin.respond(f).ok_or(NoResponse::Singular(f))
        })
        .collect()
}

fn run_case_interruptible(
    set: &ScenarioSet,
    case: &Case,
    ysn: &[f64],
    interrupt: Interrupt<'_>,
) -> Result<FreqCase, ScenarioError> {
    let model: &Model = &case.validated.model;
    let freqs = &case.validated.frequencies_hz;
    let band = case.validated.band_hz;
    let mut out = FreqCase {
        label: case.label.clone(),
        configuration: model.configuration.as_str(),
        preload_n: model.preload_n,
        equilibrium: None,
        resonances_hz: Vec::new(),
        shoulders_hz: Vec::new(),
        undamped_frequencies_hz: Vec::new(),
        g_act_abs_m_per_n: None,
        g_f_abs: None,
        g_io_rev_abs: None,
        y_s_abs_m: None,
        l_eq_db: None,
        stapes_velocity_per_pressure_m_per_s_per_pa: None,
        stapes_velocity_per_pressure_phase_deg: None,
        fe_ad_n: None,
        l_eq_max_db: None,
        l_eq_max_min_db: None,
        band_hz: band,
    };
    let (lin, eq) = linear_model(model).map_err(|m| model_error(set, case, m.to_string()))?;
    out.undamped_frequencies_hz = lin.system.undamped_frequencies_hz();
    let responses = responses(&lin, freqs, interrupt).map_err(|e| match e {
        NoResponse::Interrupted => ScenarioError::Interrupted,
        NoResponse::Singular(f) => {
            model_error(set, case, format!("singular dynamic stiffness at {f} Hz"))
        }
    })?;
    let abs =
        |get: fn(&crate::linear::Response) -> Option<nalgebra::Complex<f64>>| -> Option<Vec<f64>> {
            responses.iter().map(|r| get(r).map(|c| c.norm())).collect()
        };
    let curve = match model.configuration {
        Configuration::Forward => {
            let force = forward_force_n(model);
            let ys: Vec<f64> = abs(|r| r.y_s)
                .expect("forward has y_s")
                .iter()
                .map(|y| y * force)
                .collect();
            out.l_eq_db = Some(
                ys.iter()
                    .zip(ysn)
                    .map(|(y, n)| level::equivalent_level_db(*y, *n))
                    .collect(),
            );
            out.y_s_abs_m = Some(ys.clone());
            let (v, phase) = velocity_curves(&responses, freqs, model.tm_area_m2);
            out.stapes_velocity_per_pressure_m_per_s_per_pa = Some(v);
            out.stapes_velocity_per_pressure_phase_deg = Some(phase);
            ys
        }
        Configuration::Actuator => {
            let g = abs(|r| r.y_h).expect("actuator has y_h");
            out.g_act_abs_m_per_n = Some(g.clone());
            g
        }
        Configuration::Implanted => {
            let fp = model.preload_n.expect("preload");
            implanted_curves(&mut out, fp, &responses, freqs, ysn)
        }
    };
    out.resonances_hz = peaks::resonances_hz(freqs, &curve);
    out.shoulders_hz = peaks::shoulders_hz(freqs, &curve);
    out.equilibrium = eq;
    if let Some(what) = first_non_finite(&out, freqs) {
        return Err(model_error(
            set,
            case,
            format!("the model does not hold for these values: {what} is not finite (a combination of keys that overflows or is singular)"),
        ));
    }
    Ok(out)
}

/// The first value of `c` that is not finite, as "|G_act| at 1234 Hz".
fn first_non_finite(c: &FreqCase, freqs: &[f64]) -> Option<String> {
    if let Some(eq) = &c.equilibrium {
        let fields = [
            ("y_cf", eq.y_cf_m),
            ("y_s", eq.y_s_m),
            ("y_mi", eq.y_mi_m),
            ("y_h", eq.y_h_m),
            ("the suspension infeed", eq.infeed_m),
            ("the RWM share", eq.rwm_share),
            ("c_rw,t", eq.c_rw_tangent_n_per_m),
            ("c_ar,t", eq.c_ar_tangent_n_per_m),
        ];
        if let Some((name, _)) = fields.iter().find(|(_, v)| !v.is_finite()) {
            return Some(format!("the equilibrium's {name}"));
        }
    }
    let curves = [
        ("|G_act|", &c.g_act_abs_m_per_n),
        ("|G_F|", &c.g_f_abs),
        ("|G_io,rev|", &c.g_io_rev_abs),
        ("|y_s|", &c.y_s_abs_m),
        ("L_eq", &c.l_eq_db),
        ("F_e,ad", &c.fe_ad_n),
        ("L_eq,max", &c.l_eq_max_db),
    ];
    for (name, curve) in curves {
        if let Some(v) = curve {
            if let Some((f, _)) = freqs.iter().zip(v).find(|(_, x)| !x.is_finite()) {
                return Some(format!("{name} at {f} Hz"));
            }
        }
    }
    let lists = [
        ("a resonance", &c.resonances_hz),
        ("a shoulder", &c.shoulders_hz),
        ("an undamped natural frequency", &c.undamped_frequencies_hz),
    ];
    lists
        .iter()
        .find(|(_, v)| v.iter().any(|x| !x.is_finite()))
        .map(|(name, _)| name.to_string())
}

/// The implanted case's curves (Eq. 20, 23-26): |G_act|, |G_F|, |y_s|, G_io,rev, F_e,ad and
/// L_eq,max with its minimum over the band, into `out`; returns |G_act| (for the peaks).
fn implanted_curves(
    out: &mut FreqCase,
    fp: f64,
    responses: &[crate::linear::Response],
    freqs: &[f64],
    ysn: &[f64],
) -> Vec<f64> {
    let abs = |get: fn(&crate::linear::Response) -> Option<nalgebra::Complex<f64>>| -> Vec<f64> {
        responses
            .iter()
            .map(|r| {
                get(r)
                    .expect("the implanted model has every response")
                    .norm()
            })
            .collect()
    };
    let g_act = abs(|r| r.y_h);
    let g_f = abs(|r| r.f_dyn);
    let ys = abs(|r| r.y_s);
    let band = out.band_hz;
    out.g_io_rev_abs = Some(ys.iter().zip(&g_act).map(|(s, h)| s / h).collect());
    out.fe_ad_n = Some(
        g_f.iter()
            .map(|g| level::admissible_force_n(fp, *g))
            .collect(),
    );
    let lmax: Vec<f64> = (0..freqs.len())
        .map(|i| level::lift_off_limit_db(fp, ys[i], g_f[i], ysn[i]))
        .collect();
    out.l_eq_max_min_db = freqs
        .iter()
        .zip(&lmax)
        .filter(|(f, _)| **f >= band[0] && **f <= band[1])
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map(|(f, v)| Minimum {
            value: *v,
            freq_hz: *f,
        });
    out.l_eq_max_db = Some(lmax);
    out.g_f_abs = Some(g_f);
    out.y_s_abs_m = Some(ys);
    out.g_act_abs_m_per_n = Some(g_act.clone());
    g_act
}
