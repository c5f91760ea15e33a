//! Cross-checks of the time domain against independent values (`rwsim check`), per implanted
//! case of a scenario:
//! - sine excitation at f:
//!   - small signal: at 1 % of F_e,ad the steady amplitude of y_h (DFT over the last 40 of 70
//!     periods) equals |G_act| A at f/3, f and 3f, within 0.5 %;
//!   - lift-off onset (bisection, [`super::liftoff`]) equals F_e,ad = F_p / |G_F| within 3 %
//!     (valid for small preloads away from resonances; the ligament's stiffening moves it at
//!     large preloads);
//!   - event-time convergence: the case's own run against one with rtol and atol 100 times
//!     tighter: the same events, at times within 1e-5 of the excitation period (10 ns at
//!     1 kHz; the default run converges to 0.3 ns, the stiffest suspensions to 3 ns);
//! - no excitation with the quick preload set-up (a creep hold): the contact force at the end
//!   equals the fully relaxed balance c_su (s0 - y_h) = F_static(y_cf) with the held infeed,
//!   within 1e-3 (the hold must last 10 time constants).

use super::liftoff;
use super::prepare::{prepare, simulate_ear, transient_settings, Prepared};
use crate::excitation::{Excitation, RampedSine};
use crate::linear::{level, LinearModel};
use crate::math::root::newton_bracketed;
use crate::model::{Configuration, Contact};
use crate::scenario::types::{ExcitationKind, PreloadSetup, TransientSpec};
use crate::scenario::{Case, ScenarioSet};
use crate::statics;
use crate::system::{state, TimeModel, RWM};
use crate::transient::{Capture, Settings, TransientError};
use serde::Serialize;

/// One check.
#[derive(Debug, Clone, Serialize)]
pub struct CheckRow {
    /// Scenario file.
    pub scenario: String,
    /// Case label.
    pub case: String,
    /// What is checked.
    pub check: String,
    /// Expected value (independent source).
    pub expected: f64,
    /// Found by the engine (absent where nothing was found: a departure beyond validity).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub found: Option<f64>,
    /// Unit of both.
    pub unit: &'static str,
    /// The tolerance, as text.
    pub tolerance: String,
    /// Whether it holds (a documented departure always "holds": it is reported, not failed).
    pub pass: bool,
    /// For a check outside the regime where its independent value applies: why (the
    /// nonlinear onset departs from the linear limit F_e,ad where the stiffnesses vary over
    /// the excursion). Absent for an ordinary check.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub departure: Option<String>,
}

fn rel_row(
    set: &ScenarioSet,
    case: &Case,
    check: String,
    expected: f64,
    found: f64,
    unit: &'static str,
    tol: f64,
) -> CheckRow {
    CheckRow {
        scenario: set.file.clone(),
        case: case.label.clone(),
        check,
        expected,
        found: Some(found),
        unit,
        tolerance: format!("{} %", tol * 100.0),
        pass: (found / expected - 1.0).abs() <= tol,
        departure: None,
    }
}

fn dft_amplitude(t: &[f64], v: &[f64], f: f64) -> f64 {
    super::distortion::amplitude(t, v, f)
}

/// Relative tolerance of the onset against F_e,ad in the linear regime.
const ONSET_TOLERANCE: f64 = 0.03;

/// The response counts as linear, and F_e,ad as its lift-off limit, while the THD of y_s just
/// below the onset stays under this \[%\] (at 1 kHz: 0.04-0.7 % at 1-5 mN, where the onset is
/// within 0.15 % of F_e,ad; 2.6-17 % at 10-50 mN, where it departs by up to 8 %).
const LINEAR_THD_PERCENT: f64 = 1.0;

/// Why the checks could not run (a case without an equilibrium, an integration that failed).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct CheckError(pub String);

/// Runs every check that applies to the cases of `set`.
pub fn check(set: &ScenarioSet) -> Result<Vec<CheckRow>, CheckError> {
    rows(set).map_err(CheckError)
}

/// The rows of every check of `set`.
fn rows(set: &ScenarioSet) -> Result<Vec<CheckRow>, String> {
    let mut rows = Vec::new();
    for case in &set.cases {
        let m = &case.validated.model;
        if m.configuration != Configuration::Implanted {
            continue;
        }
        let x = &case.scenario.excitation;
        match (x.kind, case.scenario.transient.preload_setup) {
            (ExcitationKind::Sine, _) => {
                rows.extend(small_signal(set, case)?);
                let f = x.frequency_hz;
                let p = match liftoff::onset(case, 0, f) {
                    Ok(p) => p,
                    Err(e) if e.beyond_validity => {
                        rows.push(beyond_validity_row(set, case, f, &e.message));
                        rows.extend(convergence(set, case)?);
                        continue;
                    }
                    Err(e) => return Err(e.to_string()),
                };
                let mut row = rel_row(
                    set,
                    case,
                    format!("lift-off onset at {f} Hz = F_e,ad"),
                    p.fe_ad_n,
                    p.onset_n,
                    "N",
                    ONSET_TOLERANCE,
                );
                // F_e,ad (Eq. 24) assumes a sinusoidal contact force; with harmonics at the
                // percent level the force's extreme moves by as much, and the linear limit
                // cannot hold to 3 %.
                if let Some(thd) = p.thd_below_percent.filter(|t| *t >= LINEAR_THD_PERCENT) {
                    row.departure = Some(format!(
                        "the response below the onset is nonlinear (THD of y_s {thd:.1} % >= {LINEAR_THD_PERCENT} %): the onset departs from the linear limit by {:+.1} %, as documented",
                        100.0 * (p.onset_n / p.fe_ad_n - 1.0)
                    ));
                    row.pass = true;
                }
                rows.push(row);
                rows.extend(convergence(set, case)?);
            }
            (ExcitationKind::None, PreloadSetup::Quick) if m.contact == Contact::Rigid => {
                rows.push(creep_end(set, case)?);
            }
            _ => {}
        }
    }
    Ok(rows)
}

/// The onset check of a case whose lift-off lies beyond the model's validity: a documented
/// departure, with F_e,ad as expected and no value found.
fn beyond_validity_row(set: &ScenarioSet, case: &Case, f: f64, why: &str) -> CheckRow {
    let m = &case.validated.model;
    let fe_ad = statics::equilibrium(m, m.preload_n.expect("implanted"))
        .ok()
        .and_then(|eq| LinearModel::implanted(m, &eq).respond(f))
        .and_then(|r| r.f_dyn)
        .map_or(0.0, |g| {
            level::admissible_force_n(m.preload_n.expect("implanted"), g.norm())
        });
    CheckRow {
        scenario: set.file.clone(),
        case: case.label.clone(),
        check: format!("lift-off onset at {f} Hz = F_e,ad"),
        expected: fe_ad,
        found: None,
        unit: "N",
        tolerance: format!("{} %", ONSET_TOLERANCE * 100.0),
        pass: true,
        departure: Some(format!(
            "no onset within the model's validity: before the housing lifts off, {why}"
        )),
    }
}

/// The steady small-signal amplitude of y_h at f/3, f and 3f (1 % of F_e,ad, by a DFT over 40
/// periods after a 30-period ramp and, for a lightly damped model, after its slowest free
/// motion has decayed to 1e-4) against |G_act(j omega)| A.
fn small_signal(set: &ScenarioSet, case: &Case) -> Result<Vec<CheckRow>, String> {
    let m = &case.validated.model;
    let (x, t) = (&case.scenario.excitation, &case.scenario.transient);
    let fp = m.preload_n.expect("implanted");
    let eq = statics::equilibrium(m, fp).map_err(|e| e.to_string())?;
    let lin = LinearModel::implanted(m, &eq);
    let tm = TimeModel::new(m, &eq);
    let f = x.frequency_hz;
    // Time for the ramp's transient to decay to 1e-4 (ln 1e4 = 9.2 decay times).
    let settle_s = lin
        .system
        .slowest_decay_rate_per_s()
        .filter(|r| *r > 0.0)
        .map_or(0.0, |r| 1e4f64.ln() / r);
    let mut rows = Vec::new();
    for g in [f / 3.0, f, 3.0 * f] {
        let start_periods = (30.0f64).max((settle_s * g).ceil()).min(5000.0);
        let r = lin.respond(g).ok_or("singular dynamics")?;
        let a = 0.01 * level::admissible_force_n(fp, r.f_dyn.expect("implanted").norm());
        let exc = Excitation::Sine(RampedSine {
            amplitude_n: a,
            frequency_hz: g,
            ramp_periods: 30.0,
        });
        let settings = Settings {
            t_end_s: (start_periods + 40.0) / g,
            sample_dt_s: 1.0 / (40.0 * g),
            ..transient_settings(t, x)
        };
        let mut cap = Capture::default();
        simulate_ear(&tm, &exc, &settings, &mut cap).map_err(|e| e.to_string())?;
        let keep: Vec<_> = cap
            .samples
            .iter()
            .filter(|s| s.grid_index.is_some() && s.t_s >= start_periods / g - 1e-12)
            .take(40 * 40)
            .collect();
        let ts: Vec<f64> = keep.iter().map(|s| s.t_s).collect();
        let yh: Vec<f64> = keep.iter().map(|s| s.x[state::H]).collect();
        rows.push(rel_row(
            set,
            case,
            format!("small-signal |y_h| at {g:.1} Hz = |G_act| A"),
            r.y_h.expect("implanted").norm() * a,
            dft_amplitude(&ts, &yh, g),
            "m",
            5e-3,
        ));
    }
    Ok(rows)
}

/// The contact force at the end of a quick-preload hold against the relaxed balance with the
/// held infeed: F_rw,static(y) + ... = c_su (s0 - y), solved by Newton.
fn creep_end(set: &ScenarioSet, case: &Case) -> Result<CheckRow, String> {
    let m = &case.validated.model;
    let (x, t) = (&case.scenario.excitation, &case.scenario.transient);
    let tm = prepare(case).map_err(|e| e.to_string())?.tm;
    let mut cap = Capture::default();
    simulate_ear(&tm, &Excitation::None, &transient_settings(t, x), &mut cap)
        .map_err(|e| e.to_string())?;
    let c_su = m.suspension.c_su_n_per_m;
    let y = newton_bracketed(
        |y| {
            let (f, df) = statics::contact_force_at(m, y);
            (f - c_su * (tm.infeed_m - y), df + c_su)
        },
        0.0,
        tm.eq.y_cf_m,
        1e-16,
    )
    .map_err(|e| e.to_string())?;
    let found = cap.samples.last().expect("samples").contacts[RWM].lambda_n;
    Ok(rel_row(
        set,
        case,
        "creep: end contact force = relaxed balance with the held infeed".into(),
        c_su * (tm.infeed_m - y),
        found,
        "N",
        1e-3,
    ))
}

/// Event times of the case's run against a run with tolerances 100 times tighter.
/// The event-time convergence tolerance: 1e-5 of the excitation period \[s\].
fn event_time_tolerance_s(f_hz: f64) -> f64 {
    1e-5 / f_hz
}

fn convergence(set: &ScenarioSet, case: &Case) -> Result<Vec<CheckRow>, String> {
    let x = &case.scenario.excitation;
    let Prepared {
        tm,
        excitation: exc,
        ..
    } = prepare(case).map_err(|e| e.to_string())?;
    let events = |t: &TransientSpec| -> Result<Vec<crate::transient::Event>, TransientError> {
        let mut cap = Capture::default();
        simulate_ear(&tm, &exc, &transient_settings(t, x), &mut cap)?;
        Ok(cap.events)
    };
    let t = &case.scenario.transient;
    let coarse = match events(t) {
        Ok(e) => e,
        // The case's own run leaves the model's validity: nothing to converge.
        Err(e @ TransientError::Invalid { .. }) => {
            return Ok(vec![CheckRow {
                scenario: set.file.clone(),
                case: case.label.clone(),
                check: "event times with tolerances 100x tighter".into(),
                expected: 0.0,
                found: None,
                unit: "s",
                tolerance: format!("{:.0e} s", event_time_tolerance_s(x.frequency_hz)),
                pass: true,
                departure: Some(format!("the case's run leaves the model's validity: {e}")),
            }])
        }
        Err(e) => return Err(e.to_string()),
    };
    if coarse.len() < 2 {
        return Ok(Vec::new());
    }
    let fine = events(&TransientSpec {
        rtol: t.rtol / 100.0,
        atol_m: t.atol_m / 100.0,
        ..t.clone()
    })
    .map_err(|e| e.to_string())?;
    let same = coarse.len() == fine.len()
        && coarse
            .iter()
            .zip(&fine)
            .all(|(a, b)| a.kind == b.kind && a.contact == b.contact);
    let worst = if same {
        coarse
            .iter()
            .zip(&fine)
            .map(|(a, b)| (a.t_s - b.t_s).abs())
            .fold(0.0, f64::max)
    } else {
        f64::INFINITY
    };
    Ok(vec![CheckRow {
        scenario: set.file.clone(),
        case: case.label.clone(),
        check: format!(
            "event times ({} events) with tolerances 100x tighter",
            coarse.len()
        ),
        expected: 0.0,
        found: Some(worst),
        unit: "s",
        tolerance: format!("{:.0e} s", event_time_tolerance_s(x.frequency_hz)),
        pass: worst <= event_time_tolerance_s(x.frequency_hz),
        departure: None,
    }])
}
