//! What a population evaluates: the varied keys with their distributions, the sampler's points
//! (rank-correlated by Iman-Conover where asked) and the ears' values: the population A, then
//! with sensitivities the Saltelli matrices B and AB_i (AB_i is A with column i from B).

use super::distribution::Distribution;
use super::{invalid, sampler, StudyError};
use crate::model::Configuration;
use crate::scenario::types::{DistributionKind, PopulationSpec, SamplerKind, VarySpec};
use crate::scenario::ScenarioSet;

/// One varied key, resolved: its distribution and truncation.
#[derive(Debug, Clone)]
pub(super) struct Varied {
    /// The scenario key.
    pub(super) key: String,
    /// Its distribution.
    pub(super) dist: Distribution,
    /// Truncation below, in the key's unit.
    pub(super) low: Option<f64>,
    /// Truncation above, in the key's unit.
    pub(super) high: Option<f64>,
}

/// The ears of a population, deterministic for the scenario and its seed.
pub struct Plan {
    /// The varied keys.
    pub(super) keys: Vec<Varied>,
    /// The drawn values of every ear, in the order of the keys: A, then with sensitivities B
    /// and each AB_i.
    pub values: Vec<Vec<f64>>,
    /// Samples of the population A (N).
    pub(super) n: usize,
    /// Whether the ears include the Saltelli rows.
    pub(super) sobol: bool,
    /// What the reader should know before any ear runs.
    pub(super) warnings: Vec<String>,
}

impl Plan {
    /// Ears to evaluate (N, or N (d + 2) with sensitivities).
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Whether there are none (never, for a plan that [`plan`] made).
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Samples of the population A (N), the first N ears.
    pub fn samples(&self) -> usize {
        self.n
    }

    /// The typed parameter set that makes ear `i`: its drawn value of each varied key.
    pub fn overrides(&self, i: usize) -> Vec<crate::scenario::Override> {
        self.keys
            .iter()
            .zip(&self.values[i])
            .map(|(k, &v)| crate::scenario::Override::number(&k.key, v))
            .collect()
    }

    /// Varied keys (d).
    pub(super) fn dimensions(&self) -> usize {
        self.keys.len()
    }
}

/// The L_eq,max curves a population may keep for its band, at the most (0.8 GB).
const MAX_BAND_VALUES: f64 = 1e8;

/// Plans the population of `set`: checks that the scenario allows one, draws the points, makes
/// the ears.
pub fn plan(set: &ScenarioSet) -> Result<Plan, StudyError> {
    check_study(set)?;
    let p = &set.cases[0].scenario.population;
    let keys: Vec<Varied> = p.vary.iter().map(varied).collect();
    let d = keys.len();
    let mut warnings = Vec::new();
    let sobol = p.sensitivities && p.correlations.is_empty();
    if p.sensitivities && !p.correlations.is_empty() {
        warnings.push("no Sobol indices: they assume independent keys, and population.correlations correlates some".into());
    }
    let dims = if sobol { 2 * d } else { d };
    let mut u = sampler::points(sampler_of(p.sampler), p.samples as usize, dims, p.seed);
    correlate(set, p, &keys, &mut u)?;
    Ok(Plan {
        values: ears(&keys, &u, sobol),
        keys,
        n: p.samples as usize,
        sobol,
        warnings,
    })
}

/// What a population needs beyond its table's rules (checked with the scenario): one implanted
/// case, keys to vary, and a band that fits in memory.
fn check_study(set: &ScenarioSet) -> Result<(), StudyError> {
    one_implanted_ear(set, "a population", "varies one ear", "")
        .map_err(|m| invalid(set, m.to_string()))?;
    let case = &set.cases[0];
    let p = &case.scenario.population;
    if p.vary.is_empty() {
        return Err(invalid(set, "population.vary: no keys to vary (give at least one table, e.g. [[population.vary]] key = \"preload_n\" ...)".into()));
    }
    // Memory: every sample of the population keeps its L_eq,max curve for the band.
    let (n, grid) = (p.samples as f64, case.validated.frequencies_hz.len() as f64);
    if n * grid > MAX_BAND_VALUES {
        return Err(invalid(set, format!("population.samples = {n} with {grid} frequencies would keep {:.1e} values for the L_eq,max band (at most 1e8, 0.8 GB): lower population.samples or frequencies.points", n * grid)));
    }
    Ok(())
}

/// Why a study over one ear cannot run on a scenario.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OneEarError {
    /// More or fewer cases than one.
    #[error("{study} {why}: the scenario has {cases} cases (leave out [[cases]]{hint})")]
    Cases {
        /// The study ("a population").
        study: String,
        /// Why one case ("varies one ear").
        why: String,
        /// The scenario's cases.
        cases: usize,
        /// What the advice adds.
        hint: String,
    },
    /// The case is not implanted.
    #[error("{study} needs configuration = \"implanted\" (its results are the lift-off limits)")]
    NotImplanted {
        /// The study.
        study: String,
    },
}

/// That a study over one ear has it: one case, implanted (its results are the lift-off
/// limits). `study` names it ("a population"), `why` says why one case ("varies one ear"),
/// `hint` adds to the advice to leave out `[[cases]]`.
pub fn one_implanted_ear(
    set: &ScenarioSet,
    study: &str,
    why: &str,
    hint: &str,
) -> Result<(), OneEarError> {
    if set.cases.len() != 1 {
        return Err(OneEarError::Cases {
            study: study.into(),
            why: why.into(),
            cases: set.cases.len(),
            hint: hint.into(),
        });
    }
    if set.cases[0].validated.model.configuration != Configuration::Implanted {
        return Err(OneEarError::NotImplanted {
            study: study.into(),
        });
    }
    Ok(())
}

/// A varied key of a validated table (its distribution has the parameters its kind needs).
fn varied(v: &VarySpec) -> Varied {
    let given = |x: Option<f64>| x.expect("validated: the distribution's parameters are given");
    let (dist, truncated) = match v.distribution {
        DistributionKind::Normal => (
            Distribution::Normal {
                mean: given(v.mean),
                sd: given(v.sd),
            },
            true,
        ),
        DistributionKind::Lognormal => (
            Distribution::LogNormal {
                median: given(v.median),
                gsd: given(v.gsd),
            },
            true,
        ),
        DistributionKind::Uniform => (
            Distribution::Uniform {
                low: given(v.low),
                high: given(v.high),
            },
            false,
        ),
        DistributionKind::Triangular => (
            Distribution::Triangular {
                low: given(v.low),
                mode: given(v.mode),
                high: given(v.high),
            },
            false,
        ),
    };
    Varied {
        key: v.key.clone(),
        dist,
        low: v.low.filter(|_| truncated),
        high: v.high.filter(|_| truncated),
    }
}

fn sampler_of(kind: SamplerKind) -> sampler::Sampler {
    match kind {
        SamplerKind::Sobol => sampler::Sampler::Sobol,
        SamplerKind::Lhs => sampler::Sampler::Lhs,
        SamplerKind::Random => sampler::Sampler::Random,
    }
}

/// Rearranges the points `u` to the table's rank correlations (none: unchanged).
fn correlate(
    set: &ScenarioSet,
    p: &PopulationSpec,
    keys: &[Varied],
    u: &mut [Vec<f64>],
) -> Result<(), StudyError> {
    if p.correlations.is_empty() {
        return Ok(());
    }
    let d = keys.len();
    let pos = |k: &str| {
        keys.iter()
            .position(|v| v.key == k)
            .expect("validated: a correlation joins varied keys")
    };
    let mut target = nalgebra::DMatrix::<f64>::identity(d, d);
    for c in &p.correlations {
        let (a, b) = (pos(&c.a), pos(&c.b));
        target[(a, b)] = c.rank;
        target[(b, a)] = c.rank;
    }
    sampler::induce_rank_correlation(u, &target)
        .map_err(|m| invalid(set, format!("population.correlations: {m}")))
}

/// The ears' values from the points: A from the first d coordinates, and with `sobol` B from
/// the next d, then every AB_i.
fn ears(keys: &[Varied], u: &[Vec<f64>], sobol: bool) -> Vec<Vec<f64>> {
    let d = keys.len();
    let value = |row: &[f64]| -> Vec<f64> {
        keys.iter()
            .zip(row)
            .map(|(k, &x)| k.dist.sample(x, k.low, k.high))
            .collect()
    };
    let mut ears: Vec<Vec<f64>> = u.iter().map(|r| value(&r[..d])).collect();
    if sobol {
        let n = ears.len();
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
    ears
}

/// The names of the results of one ear, their units in the names.
pub(super) fn result_names(p: &PopulationSpec) -> Vec<String> {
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
