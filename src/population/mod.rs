//! Population studies (`rwsim population`): the scenario's ear as one of many, with keys drawn
//! from distributions ([`distribution`]) at points of a sampler ([`sampler`]), each sample
//! analysed in the frequency domain (and optionally by the time-domain lift-off onset), the
//! results summarized by percentiles ([`stats`]), the risk that L_eq,max falls below a
//! threshold, and variance-based sensitivities ([`sobol`]).
//!
//! A sample is the scenario with `--set key=value` for its drawn values: it goes through the
//! same loading and validation as any scenario, so a value outside a key's range fails that
//! sample with the message, and the sample is counted and reported with its values.
//!
//! Sensitivities use the Saltelli design: points of 2d dimensions give the matrices A (the
//! population itself) and B, and the d matrices AB_i; N (d + 2) ears in all.

pub mod distribution;
pub mod sampler;
pub mod sobol;
pub mod stats;

use crate::analysis::freq::{normal_stapes_amplitude_m, run_case};
use crate::model::Configuration;
use crate::scenario::types::{PopulationSpec, SamplerKind};
use crate::scenario::{Case, ScenarioSet};
use distribution::Distribution;
use serde::Serialize;
use std::sync::atomic::{AtomicBool, Ordering};

/// The percentiles reported.
pub const PERCENTILES: [f64; 5] = [5.0, 25.0, 50.0, 75.0, 95.0];

/// Why a population cannot run (bad input: exit 2) or stopped.
#[derive(Debug, thiserror::Error)]
pub enum PopulationError {
    /// The `[population]` table or the scenario does not allow a study.
    #[error("{file}: {message}")]
    Invalid {
        /// Scenario file.
        file: String,
        /// What is wrong, with the key.
        message: String,
    },
    /// Stopped by the user.
    #[error("interrupted after {done} of {total} ears")]
    Interrupted {
        /// Ears evaluated.
        done: usize,
        /// Ears planned.
        total: usize,
    },
}

/// One varied key, resolved.
#[derive(Debug, Clone)]
struct Varied {
    key: String,
    dist: Distribution,
    low: Option<f64>,
    high: Option<f64>,
}

/// The results of one ear.
#[derive(Debug, Clone, Serialize)]
pub struct Sample {
    /// Position in the population (0-based; the Saltelli rows B and AB_i are not listed).
    pub index: usize,
    /// The drawn values, in the order of `keys`.
    pub values: Vec<f64>,
    /// Why the ear could not be analysed (no equilibrium, a value out of range, ...).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// The results by name (see `results` of the report), when analysed.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub results: Vec<f64>,
}

/// Percentiles of one result.
#[derive(Debug, Clone, Serialize)]
pub struct ResultStats {
    /// Result name, its unit in the name.
    pub name: String,
    /// Mean over the analysed samples.
    pub mean: f64,
    /// The 5, 25, 50, 75 and 95th percentiles.
    pub percentiles: [f64; 5],
}

/// The risk at one frequency.
#[derive(Debug, Clone, Serialize)]
pub struct Risk {
    /// Frequency \[Hz\].
    pub freq_hz: f64,
    /// Share of the analysed samples with L_eq,max below `threshold_db` \[-\].
    pub probability: f64,
}

/// The indices of one key on one result.
#[derive(Debug, Clone, Serialize)]
pub struct Sensitivity {
    /// Result name.
    pub result: String,
    /// The varied key.
    pub key: String,
    /// First-order and total index with 95 % bootstrap intervals.
    #[serde(flatten)]
    pub indices: sobol::Indices,
}

/// The L_eq,max percentile band over the scenario's frequency grid.
#[derive(Debug, Clone, Serialize)]
pub struct Band {
    /// Frequencies \[Hz\].
    pub frequencies_hz: Vec<f64>,
    /// Per percentile of [`PERCENTILES`], L_eq,max over frequency \[dB SPL\].
    pub l_eq_max_db: Vec<Vec<f64>>,
}

/// The report of a population (the `--json` contract).
#[derive(Debug, Clone, Serialize)]
pub struct PopulationReport {
    /// The scenario file.
    pub scenario: String,
    /// The varied keys.
    pub keys: Vec<String>,
    /// The sampler.
    pub sampler: &'static str,
    /// Samples in the population (N).
    pub samples: usize,
    /// Ears evaluated in all (N, or N (d + 2) with sensitivities).
    pub evaluated: usize,
    /// Samples that could not be analysed (with their values and why).
    pub failed: usize,
    /// The names of the results, their units in the names.
    pub results: Vec<String>,
    /// Percentiles of every result over the analysed samples.
    pub statistics: Vec<ResultStats>,
    /// L_eq,max threshold of the risk \[dB SPL\].
    pub threshold_db: f64,
    /// The risk per frequency of `frequencies_hz`.
    pub risk: Vec<Risk>,
    /// Sobol indices (absent without sensitivities or with correlations).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub sensitivities: Vec<Sensitivity>,
    /// Saltelli rows used by the indices (rows with a failed ear are left out).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensitivity_rows: Option<usize>,
    /// The L_eq,max band over frequency.
    pub band: Band,
    /// What the reader should know (failed samples, skipped indices).
    pub warnings: Vec<String>,
    /// Every sample (the population A).
    pub sample_rows: Vec<Sample>,
}

fn invalid(set: &ScenarioSet, message: String) -> PopulationError {
    PopulationError::Invalid {
        file: set.file.clone(),
        message,
    }
}

/// Resolves the `[population]` table: every varied key with its distribution's parameters.
fn varied(set: &ScenarioSet, p: &PopulationSpec) -> Result<Vec<Varied>, PopulationError> {
    let mut out: Vec<Varied> = Vec::new();
    for (i, v) in p.vary.iter().enumerate() {
        let at = format!("population.vary[{i}]");
        let need = |name: &str, x: Option<f64>| {
            x.ok_or_else(|| {
                invalid(
                    set,
                    format!("{at}: distribution \"{}\" needs `{name}`", v.distribution),
                )
            })
        };
        crate::scenario::keys::require_real_scalar(&v.key)
            .map_err(|m| invalid(set, format!("{at}.key: {m}")))?;
        if out.iter().any(|o| o.key == v.key) {
            return Err(invalid(
                set,
                format!("{at}: key `{}` is varied twice", v.key),
            ));
        }
        let (dist, low, high) = match v.distribution.as_str() {
            "normal" => (
                Distribution::Normal {
                    mean: need("mean", v.mean)?,
                    sd: need("sd", v.sd)?,
                },
                v.low,
                v.high,
            ),
            "lognormal" => (
                Distribution::LogNormal {
                    median: need("median", v.median)?,
                    gsd: need("gsd", v.gsd)?,
                },
                v.low,
                v.high,
            ),
            "uniform" => {
                let (l, h) = (need("low", v.low)?, need("high", v.high)?);
                (Distribution::Uniform { low: l, high: h }, None, None)
            }
            "triangular" => {
                let (l, m, h) = (need("low", v.low)?, need("mode", v.mode)?, need("high", v.high)?);
                if l > m || m > h {
                    return Err(invalid(set, format!("{at}: needs low <= mode <= high, got {l}, {m}, {h}")));
                }
                (Distribution::Triangular { low: l, mode: m, high: h }, None, None)
            }
            d => {
                return Err(invalid(
                    set,
                    format!("{at}.distribution = \"{d}\": must be one of \"normal\", \"lognormal\", \"uniform\", \"triangular\""),
                ))
            }
        };
        if let (Some(l), Some(h)) = (low.or(v.low), high.or(v.high)) {
            if l > h {
                return Err(invalid(
                    set,
                    format!("{at}: low = {l} must not be above high = {h}"),
                ));
            }
        }
        out.push(Varied {
            key: v.key.clone(),
            dist,
            low,
            high,
        });
    }
    Ok(out)
}

/// The names of the results of one ear.
fn result_names(p: &PopulationSpec) -> Vec<String> {
    let mut n = vec![
        "f1_hz".to_string(),
        "l_eq_max_min_db".to_string(),
        "l_eq_max_min_freq_hz".to_string(),
        "preload_rwm_share".to_string(),
    ];
    for f in &p.frequencies_hz {
        n.push(format!("l_eq_max_db@{f}"));
        n.push(format!("fe_ad_n@{f}"));
    }
    if p.time_domain {
        for f in &p.frequencies_hz {
            n.push(format!("onset_ratio@{f}"));
        }
    }
    n
}

/// What one ear gives: its results and its L_eq,max curve on the grid.
type Outcome = Result<(Vec<f64>, Vec<f64>), String>;

/// Analyses the scenario with the drawn `values` of `keys`.
fn evaluate_ear(
    set: &ScenarioSet,
    keys: &[Varied],
    values: &[f64],
    p: &PopulationSpec,
    ysn: &[f64],
) -> Outcome {
    let mut sets = set.overrides.clone();
    sets.extend(
        keys.iter()
            .zip(values)
            .map(|(k, v)| format!("{}={v:e}", k.key)),
    );
    let one = crate::scenario::load_str(&set.file, &set.text, &sets).map_err(|e| e.to_string())?;
    let case: &Case = &one.cases[0];
    let fc = run_case(&one, case, ysn).map_err(|e| e.to_string())?;
    let f1 = fc
        .resonances_hz
        .first()
        .copied()
        .ok_or("no resonance of |G_act| on the grid")?;
    let m = fc.l_eq_max_min_db.ok_or("no L_eq,max in the band")?;
    let eq = fc.equilibrium.as_ref().expect("implanted");
    // The requested frequencies exactly, about the same equilibrium.
    let lin = crate::linear::LinearModel::implanted(&case.validated.model, eq);
    let (fe, lmax) = crate::analysis::freq::limits_at(&lin, eq.preload_n, &p.frequencies_hz)?;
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
    Ok((r, fc.l_eq_max_db.expect("implanted")))
}

/// What a population evaluates: the varied keys and every ear's values (A, then with
/// sensitivities B and each AB_i), deterministic for the scenario and its seed.
pub struct Plan {
    keys: Vec<Varied>,
    /// The values of every ear, in the order of the keys.
    pub ears: Vec<Vec<f64>>,
    n: usize,
    d: usize,
    sobol: bool,
    warnings: Vec<String>,
}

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

/// Runs the population of `set` (one implanted case, a `[population]` table with keys to
/// vary). `interrupt` stops it between ears.
pub fn run(
    set: &ScenarioSet,
    interrupt: Option<&AtomicBool>,
) -> Result<PopulationReport, PopulationError> {
    let plan = plan(set)?;
    let ears = evaluate(set, &plan, None, interrupt)?;
    summarize(set, &plan, &ears)
}

/// Evaluates the ears of `plan` that `shard` takes (all without one), in parallel.
pub fn evaluate(
    set: &ScenarioSet,
    plan: &Plan,
    shard: Option<crate::analysis::shard::Shard>,
    interrupt: Option<&AtomicBool>,
) -> Result<Vec<Ear>, PopulationError> {
    evaluate_counted(set, plan, shard, interrupt, None)
}

/// As [`evaluate`], counting the ears done in `done` (for a progress bar).
pub fn evaluate_counted(
    set: &ScenarioSet,
    plan: &Plan,
    shard: Option<crate::analysis::shard::Shard>,
    interrupt: Option<&AtomicBool>,
    done: Option<&std::sync::atomic::AtomicUsize>,
) -> Result<Vec<Ear>, PopulationError> {
    let case = &set.cases[0];
    let p = &case.scenario.population;
    let ysn = normal_stapes_amplitude_m(&case.validated.frequencies_hz);
    let chosen: Vec<usize> = (0..plan.ears.len())
        .filter(|i| shard.is_none_or(|s| s.takes(*i)))
        .collect();
    let stop = AtomicBool::new(false);
    let out: Vec<Option<Ear>> = crate::analysis::parallel::parallel_map(&chosen, |&i| {
        if stop.load(Ordering::Relaxed) || interrupt.is_some_and(|f| f.load(Ordering::Relaxed)) {
            stop.store(true, Ordering::Relaxed);
            return None;
        }
        let ear = evaluate_ear(set, &plan.keys, &plan.ears[i], p, &ysn);
        if let Some(d) = done {
            d.fetch_add(1, Ordering::Relaxed);
        }
        Some(match ear {
            // Only the population A makes the band: the Saltelli rows keep their results.
            Ok((results, curve)) => Ear {
                index: i,
                results,
                curve: if i < plan.n { curve } else { Vec::new() },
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
        return Err(PopulationError::Interrupted {
            done: finished,
            total: out.len(),
        });
    }
    Ok(out.into_iter().map(|o| o.expect("all done")).collect())
}

/// Plans the population of `set`: checks the tables, draws the points, makes the ears.
pub fn plan(set: &ScenarioSet) -> Result<Plan, PopulationError> {
    if set.cases.len() != 1 {
        return Err(invalid(
            set,
            format!(
                "a population varies one ear: the scenario has {} cases (leave out [[cases]])",
                set.cases.len()
            ),
        ));
    }
    let case = &set.cases[0];
    if case.validated.model.configuration != Configuration::Implanted {
        return Err(invalid(set, "a population needs configuration = \"implanted\" (its results are the lift-off limits)".into()));
    }
    let p = &case.scenario.population;
    let keys = varied(set, p)?;
    if keys.is_empty() {
        return Err(invalid(set, "population.vary: no keys to vary (give at least one table, e.g. [[population.vary]] key = \"preload_n\" ...)".into()));
    }
    let n = p.samples as usize;
    let d = keys.len();
    // Memory: every sample of the population keeps its L_eq,max curve for the band.
    let grid = case.validated.frequencies_hz.len();
    if (n as f64) * (grid as f64) > 1e8 {
        return Err(invalid(set, format!("population.samples = {n} with {grid} frequencies would keep {:.1e} values for the L_eq,max band (at most 1e8, 0.8 GB): lower population.samples or frequencies.points", n as f64 * grid as f64)));
    }
    let mut warnings = Vec::new();
    let sobol = p.sensitivities && p.correlations.is_empty();
    if p.sensitivities && !p.correlations.is_empty() {
        warnings.push("no Sobol indices: they assume independent keys, and population.correlations correlates some".into());
    }
    let dims = if sobol { 2 * d } else { d };
    let sampler = match p.sampler {
        SamplerKind::Sobol => {
            if n > 1 << 16 {
                return Err(invalid(set, format!("population.samples = {n}: the Sobol sampler gives at most 65536 points (use sampler = \"lhs\" or \"random\")")));
            }
            if dims > 256 {
                return Err(invalid(
                    set,
                    format!("population.vary: {d} keys need {dims} Sobol dimensions, at most 256"),
                ));
            }
            sampler::Sampler::Sobol
        }
        SamplerKind::Lhs => sampler::Sampler::Lhs,
        SamplerKind::Random => sampler::Sampler::Random,
    };
    let mut u = sampler::points(sampler, n, dims, p.seed);
    if !p.correlations.is_empty() {
        let mut target = nalgebra::DMatrix::<f64>::identity(d, d);
        for (i, c) in p.correlations.iter().enumerate() {
            let pos = |k: &str| {
                keys.iter().position(|v| v.key == k).ok_or_else(|| {
                    invalid(
                        set,
                        format!("population.correlations[{i}]: `{k}` is not a varied key"),
                    )
                })
            };
            let (a, b) = (pos(&c.a)?, pos(&c.b)?);
            if a == b {
                return Err(invalid(
                    set,
                    format!("population.correlations[{i}]: a key with itself"),
                ));
            }
            target[(a, b)] = c.rank;
            target[(b, a)] = c.rank;
        }
        sampler::induce_rank_correlation(&mut u, &target)
            .map_err(|m| invalid(set, format!("population.correlations: {m}")))?;
    }
    let value = |row: &[f64]| -> Vec<f64> {
        keys.iter()
            .zip(row)
            .map(|(k, &x)| k.dist.sample(x, k.low, k.high))
            .collect()
    };
    // The ears: A, then (with indices) B and every AB_i.
    let mut ears: Vec<Vec<f64>> = u.iter().map(|r| value(&r[..d])).collect();
    if sobol {
        let b: Vec<Vec<f64>> = u.iter().map(|r| value(&r[d..])).collect();
        ears.extend(b.iter().cloned());
        for i in 0..d {
            for j in 0..n {
                let mut r = ears[j].clone();
                r[i] = b[j][i];
                ears.push(r);
            }
        }
    }
    Ok(Plan {
        keys,
        ears,
        n,
        d,
        sobol,
        warnings,
    })
}

/// The report from the ears of `plan` (all of them, in any order: from one run or from the
/// shards that `rwsim merge` joins).
pub fn summarize(
    set: &ScenarioSet,
    plan: &Plan,
    ears: &[Ear],
) -> Result<PopulationReport, PopulationError> {
    let case = &set.cases[0];
    let p = &case.scenario.population;
    let (n, d, sobol, keys) = (plan.n, plan.d, plan.sobol, &plan.keys);
    let mut warnings = plan.warnings.clone();
    let mut by_index: Vec<Option<&Ear>> = vec![None; plan.ears.len()];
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
                plan.ears.len()
            ),
        ));
    }
    let by: Vec<&Ear> = by_index.into_iter().map(|e| e.expect("checked")).collect();
    let names = result_names(p);
    // The population A.
    let rows: Vec<Sample> = (0..n)
        .map(|j| Sample {
            index: j,
            values: plan.ears[j].clone(),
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
    if let Some(first) = rows.iter().find_map(|s| s.error.as_ref()) {
        warnings.push(format!("{failed} of {n} samples could not be analysed (listed with their values); the first: {first}"));
        if ok.is_empty() {
            return Err(invalid(
                set,
                format!("no sample could be analysed; the first failure: {first}"),
            ));
        }
    }
    let column = |k: usize| -> Vec<f64> { ok.iter().map(|e| e.results[k]).collect() };
    let statistics: Vec<ResultStats> = names
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let v = column(k);
            let ps = stats::percentiles(&v, &PERCENTILES);
            ResultStats {
                name: name.clone(),
                mean: v.iter().sum::<f64>() / v.len() as f64,
                percentiles: [ps[0], ps[1], ps[2], ps[3], ps[4]],
            }
        })
        .collect();
    let risk = p
        .frequencies_hz
        .iter()
        .map(|&f| {
            let k = names
                .iter()
                .position(|n| *n == format!("l_eq_max_db@{f}"))
                .expect("a result per frequency");
            Risk {
                freq_hz: f,
                probability: stats::share_below(&column(k), p.threshold_db),
            }
        })
        .collect();
    // The band: the percentiles of the curves at each grid frequency, sorted once there.
    let grid = &case.validated.frequencies_hz;
    let at_grid: Vec<Vec<f64>> = (0..grid.len())
        .map(|g| {
            let v: Vec<f64> = ok.iter().map(|e| e.curve[g]).collect();
            stats::percentiles(&v, &PERCENTILES)
        })
        .collect();
    let band = Band {
        frequencies_hz: grid.clone(),
        l_eq_max_db: (0..PERCENTILES.len())
            .map(|q| at_grid.iter().map(|ps| ps[q]).collect())
            .collect(),
    };
    let (sensitivities, sensitivity_rows) = if sobol {
        let usable: Vec<usize> = (0..n)
            .filter(|&j| (0..d + 2).all(|m| by[m * n + j].error.is_none()))
            .collect();
        if usable.len() < n {
            warnings.push(format!("the Sobol indices use {} of {n} Saltelli rows (the others have an ear that could not be analysed)", usable.len()));
        }
        let get = |m: usize, k: usize| -> Vec<f64> {
            usable.iter().map(|&j| by[m * n + j].results[k]).collect()
        };
        let mut s = Vec::new();
        if usable.len() >= 2 {
            for (k, name) in names.iter().enumerate() {
                let (fa, fb) = (get(0, k), get(1, k));
                for (i, key) in keys.iter().enumerate() {
                    let fab = get(2 + i, k);
                    s.push(Sensitivity {
                        result: name.clone(),
                        key: key.key.clone(),
                        indices: sobol::indices(
                            &fa,
                            &fb,
                            &fab,
                            p.bootstrap as usize,
                            p.seed ^ ((k as u64) << 8) ^ (i as u64),
                        ),
                    });
                }
            }
        }
        (s, Some(usable.len()))
    } else {
        (Vec::new(), None)
    };
    Ok(PopulationReport {
        scenario: set.file.clone(),
        keys: keys.iter().map(|k| k.key.clone()).collect(),
        sampler: match p.sampler {
            SamplerKind::Sobol => "sobol",
            SamplerKind::Lhs => "lhs",
            SamplerKind::Random => "random",
        },
        samples: n,
        evaluated: ears.len(),
        failed,
        results: names,
        statistics,
        threshold_db: p.threshold_db,
        risk,
        sensitivities,
        sensitivity_rows,
        band,
        warnings,
        sample_rows: rows,
    })
}

/// The scenario a shard line carries, so that `rwsim merge` can summarize without it.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct ShardScenario {
    /// File name as given.
    pub file: String,
    /// Its text.
    pub text: String,
    /// The `--set` arguments.
    pub set: Vec<String>,
}

/// One `--shard` line: the shard's ears, how many there are in all, and the scenario.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct ShardLine {
    /// The ears this shard evaluated.
    pub ears: Vec<Ear>,
    /// Ears of the whole population.
    pub total: usize,
    /// The scenario.
    pub scenario: ShardScenario,
}

impl ShardLine {
    /// The line of a shard of `set`.
    pub fn new(set: &ScenarioSet, plan: &Plan, ears: Vec<Ear>) -> Self {
        Self {
            ears,
            total: plan.ears.len(),
            scenario: ShardScenario {
                file: set.file.clone(),
                text: set.text.clone(),
                set: set.overrides.clone(),
            },
        }
    }
}

/// Whether a JSON line is a population shard's.
pub fn is_shard_line(line: &str) -> bool {
    serde_json::from_str::<serde_json::Value>(line)
        .is_ok_and(|v| v.get("ears").is_some() && v.get("scenario").is_some())
}

/// Joins the lines of population shards (`origin` names each for errors) into the report a
/// single run gives.
pub fn merge_shard_lines<'a>(
    lines: impl Iterator<Item = (String, &'a str)>,
) -> Result<PopulationReport, String> {
    let mut scenario: Option<ShardScenario> = None;
    let mut ears = Vec::new();
    let mut total = None;
    for (origin, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let l: ShardLine = serde_json::from_str(line)
            .map_err(|e| format!("{origin}: not a line of `rwsim population --shard`: {e}"))?;
        match &scenario {
            Some(s) if *s != l.scenario => {
                return Err(format!(
                    "{origin}: a shard of another scenario or other --set arguments"
                ))
            }
            _ => scenario = Some(l.scenario.clone()),
        }
        if total.is_some_and(|t| t != l.total) {
            return Err(format!(
                "{origin}: a shard of a population of {} ears mixed with one of {}",
                l.total,
                total.unwrap_or(0)
            ));
        }
        total = Some(l.total);
        ears.extend(l.ears.into_iter().map(|e| (origin.clone(), e)));
    }
    let s = scenario.ok_or("no JSON lines to merge")?;
    // A shard's scenario is read from the line alone: a sound it names is not opened.
    let no_files = crate::audio::SoundFiles::Attached(Default::default());
    let set = crate::scenario::load_str_with(&s.file, &s.text, &s.set, &no_files)
        .map_err(|e| format!("the shards' scenario: {e}"))?;
    let plan = plan(&set).map_err(|e| e.to_string())?;
    if plan.ears.len() != total.unwrap_or(0) {
        return Err(format!(
            "the shards hold a population of {} ears, the scenario makes {}",
            total.unwrap_or(0),
            plan.ears.len()
        ));
    }
    let expected = EarShape {
        ears: plan.ears.len(),
        band_ears: plan.n,
        results: result_names(&set.cases[0].scenario.population).len(),
        grid: set.cases[0].validated.frequencies_hz.len(),
    };
    let mut seen = vec![false; plan.ears.len()];
    for (origin, e) in &ears {
        expected
            .check(e)
            .map_err(|m| format!("{origin}: ear {}: {m}", e.index))?;
        if std::mem::replace(&mut seen[e.index], true) {
            return Err(format!(
                "{origin}: ear {} is given twice (the same shard merged twice?)",
                e.index
            ));
        }
    }
    let ears: Vec<Ear> = ears.into_iter().map(|(_, e)| e).collect();
    summarize(&set, &plan, &ears).map_err(|e| e.to_string())
}

/// What an ear of a shard line must hold, read as untrusted input.
struct EarShape {
    /// Ears of the population (indices below it).
    ears: usize,
    /// Ears of the population A, which carry an L_eq,max curve.
    band_ears: usize,
    /// Results per ear.
    results: usize,
    /// Frequencies of the grid (the curve's length).
    grid: usize,
}

impl EarShape {
    /// Whether `e` is an ear of this population: an index in range, and, unless it failed,
    /// as many finite results as the population has and a finite curve on its grid.
    fn check(&self, e: &Ear) -> Result<(), String> {
        if e.index >= self.ears {
            return Err(format!(
                "an index beyond the population's {} ears",
                self.ears
            ));
        }
        if e.error.is_some() {
            return Ok(());
        }
        if e.results.len() != self.results {
            return Err(format!(
                "{} results where the population has {}",
                e.results.len(),
                self.results
            ));
        }
        let curve = if e.index < self.band_ears {
            self.grid
        } else {
            0
        };
        if e.curve.len() != curve {
            return Err(format!(
                "an L_eq,max curve of {} values where the grid has {curve}",
                e.curve.len()
            ));
        }
        // Results are levels, frequencies and forces: finite and far below 1e300 (a sum of
        // 1e308 would overflow the mean).
        if let Some(v) = e
            .results
            .iter()
            .chain(&e.curve)
            .find(|v| !(v.is_finite() && v.abs() < 1e300))
        {
            return Err(format!("a value of {v:e}, not a finite result below 1e300"));
        }
        Ok(())
    }
}
