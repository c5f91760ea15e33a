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
pub mod evaluate;
pub mod plan;
pub mod sampler;
pub mod shard;
pub mod sobol;
pub mod stats;
pub mod summary;

pub use evaluate::{evaluate, evaluate_counted, Ear};
pub use plan::{plan, Plan};
pub use shard::{is_shard_line, merge_shard_lines, ShardLine, ShardScenario};
pub use summary::summarize;

use crate::interrupt::Interrupt;
use crate::scenario::ScenarioSet;
use serde::Serialize;

/// The percentiles reported.
pub const PERCENTILES: [f64; 5] = [5.0, 25.0, 50.0, 75.0, 95.0];

pub use crate::study::StudyError;

/// The error of `set`'s population that `message` describes.
fn invalid(set: &ScenarioSet, message: String) -> StudyError {
    StudyError::Invalid {
        file: set.file.clone(),
        message,
    }
}

/// Runs the population of `set` (one implanted case, a `[population]` table with keys to
/// vary): plans the ears, evaluates them, summarizes them. `interrupt` stops it between ears.
///
/// # Example
/// Preloads drawn uniformly from 1 to 4 mN: L_eq,max grows with the preload (Eq. 26:
/// F_e,ad = F_p / |G_F|), so its percentiles at 1 kHz lie within those of the ends and in order.
/// ```
/// let text = "configuration = \"implanted\"\n[population]\nsamples = 16\n\
///     sensitivities = false\nfrequencies_hz = [1000]\n[[population.vary]]\n\
///     key = \"preload_n\"\ndistribution = \"uniform\"\nlow = 1e-3\nhigh = 4e-3\n";
/// let set = rwsim::scenario::load_str("ears.toml", text, &[])?;
/// let r = rwsim::population::run(&set, rwsim::interrupt::Interrupt::NEVER).expect("a population");
/// assert_eq!((r.samples, r.failed), (16, 0));
/// let at_1k = r.statistics.iter().find(|s| s.name == "l_eq_max_db@1000").unwrap();
/// assert!(at_1k.percentiles.windows(2).all(|w| w[0] <= w[1]));
/// // 20 log10(4): a fourfold preload raises the limit by 12 dB at the most.
/// let spread = at_1k.percentiles[4] - at_1k.percentiles[0];
/// assert!(spread > 0.0 && spread < 20.0 * 4f64.log10());
/// # Ok::<(), rwsim::scenario::ScenarioError>(())
/// ```
pub fn run(set: &ScenarioSet, interrupt: Interrupt<'_>) -> Result<PopulationReport, StudyError> {
    let plan = plan(set)?;
    let ears = evaluate(set, &plan, None, interrupt)?;
    summarize(set, &plan, &ears)
}

/// One ear of the population A, as the report lists it: its drawn values and its results
/// (read back from a report's JSON for its CSV, [`crate::report::csv::write_population_csv`]).
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct EarRow {
    /// Position in the population (0-based; the Saltelli rows B and AB_i are not listed).
    pub index: usize,
    /// The drawn values, in the order of `keys`.
    pub values: Vec<f64>,
    /// Why the ear could not be analysed (no equilibrium, a value out of range, ...).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// The results by name (see `results` of the report), when analysed.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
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
    pub sample_rows: Vec<EarRow>,
}
