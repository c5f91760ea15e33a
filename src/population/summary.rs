//! The report of a population from its ears (from one run, or from the shards that
//! `rwsim merge` joins): every result's mean and percentiles over the analysed samples of A, the
//! risk that L_eq,max falls below the threshold at each reported frequency, the L_eq,max band
//! over the grid, and with sensitivities the Sobol indices from the Saltelli rows whose ears
//! were all analysed.

use super::plan::{result_names, Plan};
use super::{
    invalid, sobol, stats, Band, Ear, EarRow, PopulationReport, ResultStats, Risk, Sensitivity,
    StudyError, PERCENTILES,
};
use crate::scenario::types::{PopulationSpec, SamplerKind};
use crate::scenario::ScenarioSet;

/// The report from the ears of `plan` (all of them, in any order).
pub fn summarize(
    set: &ScenarioSet,
    plan: &Plan,
    ears: &[Ear],
) -> Result<PopulationReport, StudyError> {
    let case = &set.cases[0];
    let p = &case.scenario.population;
    let by = in_order(set, plan, ears)?;
    let names = result_names(p);
    let n = plan.n;
    let rows: Vec<EarRow> = (0..n)
        .map(|j| EarRow {
            index: j,
            values: plan.values[j].clone(),
            error: by[j].error.clone(),
            results: by[j].results.clone(),
        })
        .collect();
    let ok: Vec<&Ear> = by[..n]
        .iter()
        .copied()
        .filter(|e| e.error.is_none())
        .collect();
    let failed = n - ok.len();
    let mut warnings = plan.warnings.clone();
    if let Some(first) = rows.iter().find_map(|s| s.error.as_ref()) {
        warnings.push(format!("{failed} of {n} samples could not be analysed (listed with their values); the first: {first}"));
        if ok.is_empty() {
            return Err(invalid(
                set,
                format!("no sample could be analysed; the first failure: {first}"),
            ));
        }
    }
    let (sensitivities, sensitivity_rows) = if plan.sobol {
        let (s, usable) = sensitivities(plan, p, &by, &names, &mut warnings);
        (s, Some(usable))
    } else {
        (Vec::new(), None)
    };
    Ok(PopulationReport {
        scenario: set.file.clone(),
        keys: plan.keys.iter().map(|k| k.key.clone()).collect(),
        sampler: match p.sampler {
            SamplerKind::Sobol => "sobol",
            SamplerKind::Lhs => "lhs",
            SamplerKind::Random => "random",
        },
        samples: n,
        evaluated: ears.len(),
        failed,
        statistics: statistics(&names, &ok),
        risk: risk(p, &names, &ok),
        results: names,
        threshold_db: p.threshold_db,
        sensitivities,
        sensitivity_rows,
        band: band(&case.validated.frequencies_hz, &ok),
        warnings,
        sample_rows: rows,
    })
}

/// The ears by their index, every one of the plan's there.
fn in_order<'a>(
    set: &ScenarioSet,
    plan: &Plan,
    ears: &'a [Ear],
) -> Result<Vec<&'a Ear>, StudyError> {
    let mut by_index: Vec<Option<&Ear>> = vec![None; plan.len()];
    for e in ears {
        if e.index < by_index.len() {
            by_index[e.index] = Some(e);
        }
    }
    if let Some(missing) = by_index.iter().position(Option::is_none) {
        return Err(invalid(
            set,
            format!(
                "ear {missing} of {} is missing (a shard's output is not among the files)",
                plan.len()
            ),
        ));
    }
    Ok(by_index.into_iter().map(|e| e.expect("checked")).collect())
}

/// Result `k` of every analysed ear.
fn column(ok: &[&Ear], k: usize) -> Vec<f64> {
    ok.iter().map(|e| e.results[k]).collect()
}

/// The mean and percentiles of every result.
fn statistics(names: &[String], ok: &[&Ear]) -> Vec<ResultStats> {
    names
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let v = column(ok, k);
            let ps = stats::percentiles(&v, &PERCENTILES);
            ResultStats {
                name: name.clone(),
                mean: v.iter().sum::<f64>() / v.len() as f64,
                percentiles: [ps[0], ps[1], ps[2], ps[3], ps[4]],
            }
        })
        .collect()
}

/// The share of ears below the threshold at each reported frequency.
fn risk(p: &PopulationSpec, names: &[String], ok: &[&Ear]) -> Vec<Risk> {
    p.frequencies_hz
        .iter()
        .map(|&f| {
            let k = names
                .iter()
                .position(|n| *n == format!("l_eq_max_db@{f}"))
                .expect("a result per frequency");
            Risk {
                freq_hz: f,
                probability: stats::share_below(&column(ok, k), p.threshold_db),
            }
        })
        .collect()
}

/// The percentiles of the curves at each grid frequency (sorted once there).
fn band(grid: &[f64], ok: &[&Ear]) -> Band {
    let at_grid: Vec<Vec<f64>> = (0..grid.len())
        .map(|g| {
            let v: Vec<f64> = ok.iter().map(|e| e.curve[g]).collect();
            stats::percentiles(&v, &PERCENTILES)
        })
        .collect();
    Band {
        frequencies_hz: grid.to_vec(),
        l_eq_max_db: (0..PERCENTILES.len())
            .map(|q| at_grid.iter().map(|ps| ps[q]).collect())
            .collect(),
    }
}

/// The Sobol indices of every key on every result, from the Saltelli rows j whose ears (A_j,
/// B_j and every AB_i,j) were all analysed; with how many rows that is.
fn sensitivities(
    plan: &Plan,
    p: &PopulationSpec,
    by: &[&Ear],
    names: &[String],
    warnings: &mut Vec<String>,
) -> (Vec<Sensitivity>, usize) {
    let (n, d) = (plan.n, plan.dimensions());
    let usable: Vec<usize> = (0..n)
        .filter(|&j| (0..d + 2).all(|m| by[m * n + j].error.is_none()))
        .collect();
    if usable.len() < n {
        warnings.push(format!("the Sobol indices use {} of {n} Saltelli rows (the others have an ear that could not be analysed)", usable.len()));
    }
    // Result k of matrix m (0: A, 1: B, 2 + i: AB_i) over the usable rows.
    let get = |m: usize, k: usize| -> Vec<f64> {
        usable.iter().map(|&j| by[m * n + j].results[k]).collect()
    };
    if usable.len() < 2 {
        return (Vec::new(), usable.len());
    }
    // Every (result, key) pair has its own bootstrap seed: computed in parallel, in order.
    let pairs: Vec<(usize, usize)> = (0..names.len())
        .flat_map(|k| (0..d).map(move |i| (k, i)))
        .collect();
    let s = crate::analysis::parallel::parallel_map(&pairs, |&(k, i)| Sensitivity {
        result: names[k].clone(),
        key: plan.keys[i].key.clone(),
        indices: sobol::indices(
            &get(0, k),
            &get(1, k),
            &get(2 + i, k),
            p.bootstrap as usize,
            p.seed ^ ((k as u64) << 8) ^ (i as u64),
        ),
    });
    (s, usable.len())
}
