//! One ear of a population: the scenario with `--set key=value` for its drawn values, loaded and
//! validated as any scenario, analysed in the frequency domain (and optionally by the
//! time-domain lift-off onset). Ears run in parallel; an ear that fails is kept with its reason.

use super::plan::Plan;
use super::StudyError;
use crate::analysis::freq::{normal_stapes_amplitude_m, run_case, yardstick_m};
use crate::analysis::shard::Shard;
use crate::interrupt::Interrupt;
use crate::scenario::types::{LEqReference, PopulationSpec};
use crate::scenario::ScenarioSet;
use serde::Serialize;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// What one ear gave, as a `--shard` run prints it (`{"ears": [...], "total", "scenario"}`
/// lines that `rwsim merge` joins into the report).
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct Ear {
    /// Its position among all ears.
    pub index: usize,
    /// Its results (absent when it failed).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub results: Vec<f64>,
    /// Its L_eq,max on the scenario's grid \[dB SPL\] (absent when it failed).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub curve: Vec<f64>,
    /// Why it failed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// The results of an analysed ear and its L_eq,max curve on the scenario's grid \[dB SPL\].
struct Analysed {
    results: Vec<f64>,
    curve: Vec<f64>,
}

/// Evaluates the ears of `plan` that `shard` takes (all without one), in parallel.
pub fn evaluate(
    set: &ScenarioSet,
    plan: &Plan,
    shard: Option<Shard>,
    interrupt: Interrupt<'_>,
) -> Result<Vec<Ear>, StudyError> {
    evaluate_counted(set, plan, shard, interrupt, None)
}

/// As [`evaluate`], counting the ears done in `done` (for a progress bar).
pub fn evaluate_counted(
    set: &ScenarioSet,
    plan: &Plan,
    shard: Option<Shard>,
    interrupt: Interrupt<'_>,
    done: Option<&AtomicUsize>,
) -> Result<Vec<Ear>, StudyError> {
    let case = &set.cases[0];
    let p = &case.scenario.population;
    // The reference ear's yardstick once, on the grid and at the reported frequencies (each
    // ear's own, with `same_ear`, is taken with the ear).
    let reference = Yardstick {
        grid: normal_stapes_amplitude_m(&case.validated.frequencies_hz),
        at: normal_stapes_amplitude_m(&p.frequencies_hz),
    };
    let chosen: Vec<usize> = (0..plan.len())
        .filter(|i| shard.is_none_or(|s| s.takes(*i)))
        .collect();
    let stop = AtomicBool::new(false);
    let out: Vec<Option<Ear>> = crate::analysis::parallel::parallel_map(&chosen, |&i| {
        if stop.load(Ordering::Relaxed) || interrupt.raised() {
            stop.store(true, Ordering::Relaxed);
            return None;
        }
        let ear = analyse(set, &plan.overrides(i), p, &reference);
        if let Some(d) = done {
            d.fetch_add(1, Ordering::Relaxed);
        }
        Some(match ear {
            // Only the population A makes the band: the Saltelli rows keep their results.
            Ok(a) => Ear {
                index: i,
                results: a.results,
                curve: if i < plan.n { a.curve } else { Vec::new() },
                error: None,
            },
            Err(e) => Ear {
                index: i,
                results: Vec::new(),
                curve: Vec::new(),
                error: Some(e),
            },
        })
    });
    let finished = out.iter().filter(|o| o.is_some()).count();
    if finished < out.len() {
        return Err(StudyError::Interrupted {
            done: finished,
            total: out.len(),
            units: "ears",
        });
    }
    Ok(out.into_iter().map(|o| o.expect("all done")).collect())
}

/// The yardstick y_s,n \[m\] on the scenario's grid and at `population.frequencies_hz`.
struct Yardstick {
    grid: Vec<f64>,
    at: Vec<f64>,
}

/// Analyses the scenario with an ear's drawn values (`ear_sets`) against the
/// `reference` ear's yardstick, or its own; the error is the ear's reason, as the report lists
/// it.
fn analyse(
    set: &ScenarioSet,
    ear_sets: &[crate::scenario::Override],
    p: &PopulationSpec,
    reference: &Yardstick,
) -> Result<Analysed, String> {
    let case = &set.case_with(0, ear_sets).map_err(|e| e.to_string())?;
    let own;
    let ysn = match case.validated.l_eq_reference {
        LEqReference::ReferenceEar => reference,
        LEqReference::SameEar => {
            own = Yardstick {
                grid: yardstick_m(&case.validated, &case.validated.frequencies_hz),
                at: yardstick_m(&case.validated, &p.frequencies_hz),
            };
            &own
        }
    };
    let fc = run_case(set, case, &ysn.grid).map_err(|e| e.to_string())?;
    let f1 = fc
        .resonances_hz
        .first()
        .copied()
        .ok_or("no resonance of |G_act| on the grid")?;
    let m = fc.l_eq_max_min_db.ok_or("no L_eq,max in the band")?;
    let eq = fc.equilibrium.as_ref().expect("implanted");
    // The requested frequencies exactly, about the same equilibrium.
    let lin = crate::linear::LinearModel::implanted(&case.validated.model, eq);
    let (fe, lmax) =
        crate::analysis::freq::limits_at(&lin, eq.preload_n, &p.frequencies_hz, &ysn.at)
            .map_err(|e| e.to_string())?;
    let mut r = vec![f1, m.value, m.freq_hz, eq.rwm_share];
    for i in 0..p.frequencies_hz.len() {
        r.push(lmax[i]);
        r.push(fe[i]);
    }
    if p.time_domain {
        for (i, &f) in p.frequencies_hz.iter().enumerate() {
            let pt = crate::analysis::liftoff::onset(case, i, f).map_err(|e| e.to_string())?;
            r.push(pt.ratio);
        }
    }
    if let Some(i) = r.iter().position(|v| !v.is_finite()) {
        return Err(format!("result {i} is not finite"));
    }
    Ok(Analysed {
        results: r,
        curve: fc.l_eq_max_db.expect("implanted"),
    })
}
