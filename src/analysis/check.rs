//! Cross-checks of the time domain against independent values (`rwsim check`), per implanted
//! case of a scenario:
//! - sine excitation at f:
//!   - small signal: at 1 % of F_e,ad the steady amplitude of y_h (DFT over the last 40 of 70
//!     periods) equals |G_act| A at f/3, f and 3f, within 0.5 %;
//!   - lift-off onset (bisection, [`super::liftoff`]) equals F_e,ad = F_p / |G_F| within 3 %
//!     (valid for small preloads away from resonances; the ligament's stiffening moves it at
//!     large preloads);
//!   - event-time convergence: the case's own run against one with rtol and atol 100 times
//!     tighter: the same events, at times within 1e-9 s;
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
use crate::transient::{Capture, Settings};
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
    /// Found by the engine.
    pub found: f64,
    /// Unit of both.
    pub unit: &'static str,
    /// The tolerance, as text.
    pub tolerance: String,
    /// Whether it holds.
    pub pass: bool,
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
        found,
        unit,
        tolerance: format!("{} %", tol * 100.0),
        pass: (found / expected - 1.0).abs() <= tol,
    }
}

fn dft_amplitude(t: &[f64], v: &[f64], f: f64) -> f64 {
    super::distortion::amplitude(t, v, f)
}

/// Runs every check that applies to the cases of `set`.
pub fn check(set: &ScenarioSet) -> Result<Vec<CheckRow>, String> {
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
                let p = liftoff::onset(case, 0, f).map_err(|e| e.to_string())?;
                rows.push(rel_row(
                    set,
                    case,
                    format!("lift-off onset at {f} Hz = F_e,ad"),
                    p.fe_ad_n,
                    p.onset_n,
                    "N",
                    0.03,
                ));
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

/// The steady small-signal amplitude of y_h at f/3, f and 3f (1 % of F_e,ad, 40 periods after
/// a 30-period ramp, by a DFT) against |G_act(j omega)| A.
fn small_signal(set: &ScenarioSet, case: &Case) -> Result<Vec<CheckRow>, String> {
    let m = &case.validated.model;
    let (x, t) = (&case.scenario.excitation, &case.scenario.transient);
    let fp = m.preload_n.expect("implanted");
    let eq = statics::equilibrium(m, fp).map_err(|e| e.to_string())?;
    let lin = LinearModel::implanted(m, &eq);
    let tm = TimeModel::new(m, &eq);
    let f = x.frequency_hz;
    let mut rows = Vec::new();
    for g in [f / 3.0, f, 3.0 * f] {
        let r = lin.respond(g).ok_or("singular dynamics")?;
        let a = 0.01 * level::admissible_force_n(fp, r.f_dyn.expect("implanted").norm());
        let exc = Excitation::Sine(RampedSine {
            amplitude_n: a,
            frequency_hz: g,
            ramp_periods: 30.0,
        });
        let settings = Settings {
            t_end_s: 70.0 / g,
            sample_dt_s: 1.0 / (40.0 * g),
            ..transient_settings(t, x)
        };
        let mut cap = Capture::default();
        simulate_ear(&tm, &exc, &settings, &mut cap).map_err(|e| e.to_string())?;
        let keep: Vec<_> = cap
            .samples
            .iter()
            .filter(|s| s.grid_index.is_some() && s.t_s >= 30.0 / g - 1e-12)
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
    let tm = prepare(case)?.tm;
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
fn convergence(set: &ScenarioSet, case: &Case) -> Result<Vec<CheckRow>, String> {
    let x = &case.scenario.excitation;
    let Prepared {
        tm,
        excitation: exc,
        ..
    } = prepare(case)?;
    let events = |t: &TransientSpec| -> Result<Vec<crate::transient::Event>, String> {
        let mut cap = Capture::default();
        simulate_ear(&tm, &exc, &transient_settings(t, x), &mut cap).map_err(|e| e.to_string())?;
        Ok(cap.events)
    };
    let t = &case.scenario.transient;
    let coarse = events(t)?;
    if coarse.len() < 2 {
        return Ok(Vec::new());
    }
    let fine = events(&TransientSpec {
        rtol: t.rtol / 100.0,
        atol_m: t.atol_m / 100.0,
        ..t.clone()
    })?;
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
        found: worst,
        unit: "s",
        tolerance: "1e-9 s".into(),
        pass: worst <= 1e-9,
    }])
}
