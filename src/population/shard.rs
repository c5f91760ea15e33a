//! A population across machines: a `--shard K/N` run prints one line with its ears, the
//! population's size and the scenario; [`merge_shard_lines`] joins such lines (read as
//! untrusted input) into the report a single run gives, through the shard merger's checks
//! ([`crate::analysis::shard`]): the lines agree on the size, every ear is there once, and each
//! ear has the shape of its population.

use super::evaluate::Ear;
use super::plan::{plan, result_names, Plan};
use super::{summarize, PopulationReport};
use crate::analysis::shard::{check_complete, content, ShardError, Total};
use crate::scenario::ScenarioSet;
use serde::Serialize;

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
            total: plan.len(),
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

/// Joins the lines of population shards (each with its origin, file:line, for errors) into the
/// report a single run gives.
pub fn merge_shard_lines<'a>(
    lines: impl Iterator<Item = (String, &'a str)>,
) -> Result<PopulationReport, ShardError> {
    let Shards {
        scenario,
        total,
        ears,
    } = read_lines(lines)?;
    // A shard's scenario is read from the line alone: a sound it names is not opened.
    let no_files = crate::audio::SoundFiles::Attached(Default::default());
    let set =
        crate::scenario::load_str_with(&scenario.file, &scenario.text, &scenario.set, &no_files)
            .map_err(|e| ShardError(format!("the shards' scenario: {e}")))?;
    let plan = plan(&set).map_err(|e| ShardError(e.to_string()))?;
    if plan.len() as u64 != total {
        return Err(ShardError(format!(
            "the shards hold a population of {total} ears, the scenario makes {}",
            plan.len()
        )));
    }
    let shape = EarShape::of(&set, &plan);
    let mut have = std::collections::BTreeSet::new();
    for (origin, e) in &ears {
        shape
            .check(e)
            .map_err(|m| ShardError(format!("{origin}: ear {}: {m}", e.index)))?;
        if !have.insert(e.index as u64) {
            return Err(ShardError(format!(
                "{origin}: ear {} is given twice (the same shard merged twice?)",
                e.index
            )));
        }
    }
    check_complete(&have, total, "ears")?;
    let ears: Vec<Ear> = ears.into_iter().map(|(_, e)| e).collect();
    summarize(&set, &plan, &ears).map_err(|e| ShardError(e.to_string()))
}

/// What the shard lines hold together.
struct Shards {
    /// Their scenario (the same on every line).
    scenario: ShardScenario,
    /// Their population's size.
    total: u64,
    /// Their ears, each with the line it came from.
    ears: Vec<(String, Ear)>,
}

/// Reads the shard lines.
fn read_lines<'a>(lines: impl Iterator<Item = (String, &'a str)>) -> Result<Shards, ShardError> {
    let mut scenario: Option<ShardScenario> = None;
    let mut total = Total::default();
    let mut ears = Vec::new();
    for (origin, line) in content(lines) {
        let l: ShardLine = serde_json::from_str(line).map_err(|e| {
            ShardError(format!(
                "{origin}: not a line of `rwsim population --shard`: {e}"
            ))
        })?;
        match &scenario {
            Some(s) if *s != l.scenario => {
                return Err(ShardError(format!(
                    "{origin}: a shard of another scenario or other --set arguments"
                )))
            }
            _ => scenario = Some(l.scenario.clone()),
        }
        total.agree(&origin, l.total as u64, "ears")?;
        ears.extend(l.ears.into_iter().map(|e| (origin.clone(), e)));
    }
    let scenario = scenario.ok_or_else(|| ShardError("no JSON lines to merge".into()))?;
    Ok(Shards {
        scenario,
        total: total.get().unwrap_or(0),
        ears,
    })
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
    /// The shape of the ears of `plan`.
    fn of(set: &ScenarioSet, plan: &Plan) -> Self {
        Self {
            ears: plan.len(),
            band_ears: plan.n,
            results: result_names(&set.cases[0].scenario.population).len(),
            grid: set.cases[0].validated.frequencies_hz.len(),
        }
    }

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
