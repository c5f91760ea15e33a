//! The surgeon's question (`rwsim design`, `[design]`): which initial preload, with which
//! suspension, keeps the coupling up to a required level for most ears after the membrane has
//! crept, without giving up too much low-frequency output.
//!
//! Per suspension stiffness (one design each) and initial preload F_p on a log-spaced grid,
//! every ear (the scenario's, or each of a `[population]`) gives ([`ears`]):
//! - the long-term preload lambda_inf, the relaxed equilibrium under the held infeed
//!   ([`relaxed`]), static, not integrated;
//! - the minimum of L_eq,max over the band at implantation and in the long term, the ear
//!   linearized about the relaxed equilibrium under each force;
//! - the loss of |y_s/F_e| at `low_freq_hz` against the lowest preload searched with the most
//!   compliant suspension.
//!
//! The risk is the share of ears whose judged minimum falls below `target_db`; the window is
//! the range of preloads where the risk stays within 1 - coverage and the median ear's output
//! loss within its bound, its edges found by root finding ([`window`]), and the recommended
//! preload its geometric middle. docs/STUDIES.md ("Design") gives the method and its limits.

mod check;
pub mod ears;
pub mod relaxed;
pub mod window;

use crate::analysis::parallel::parallel_map;
use crate::interrupt::Interrupt;
use crate::scenario::types::DesignSpec;
use crate::scenario::ScenarioSet;
use check::{check, invalid};
use ears::{EarError, EarModel, EarPoint, EarScenario};
use serde::Serialize;
use std::sync::atomic::{AtomicUsize, Ordering};
use window::{edge, widest_run, Aggregate};

pub use crate::study::StudyError;

/// What the design's interruption counts.
const UNITS: &str = "ear evaluations";

/// The margins of a recommended preload on both requirements \[dB\].
#[derive(Debug, Clone, Copy, Serialize, schemars::JsonSchema)]
pub struct Margin {
    /// L_(m) - target_db: how far the ear at the coverage's edge stays above the target \[dB\].
    pub l_eq_db: f64,
    /// max_output_loss_db - the median ear's loss \[dB\].
    pub output_loss_db: f64,
}

/// One preload of a design (medians over the ears with a population).
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct Point {
    /// Initial preload F_p \[N\].
    pub preload_n: f64,
    /// Long-term preload lambda_inf \[N\] (with `long_term`; 0: lifted off).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub long_term_preload_n: Option<f64>,
    /// Minimum of L_eq,max over the band at implantation \[dB SPL\].
    pub l_eq_max_min_db: f64,
    /// The same in the long term \[dB SPL\] (absent without `long_term`, or where the median
    /// ear lifts off for good).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub l_eq_max_min_long_term_db: Option<f64>,
    /// Loss of |y_s/F_e| at low_freq_hz at implantation against the lowest preload searched
    /// with the most compliant suspension \[dB\].
    pub output_loss_db: f64,
    /// Share of the ears whose judged L_eq,max minimum is below target_db \[-\].
    pub risk: f64,
    /// Whether both requirements hold here.
    pub admissible: bool,
}

/// One suspension's design.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct Design {
    /// Suspension stiffness c_su \[N/m\].
    pub suspension_stiffness_n_per_m: f64,
    /// The window of initial preloads \[low, high\] \[N\] (absent where none meets both).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub window_n: Option<[f64; 2]>,
    /// The window's geometric middle \[N\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recommended_preload_n: Option<f64>,
    /// Its margins on both requirements.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub margin_db: Option<Margin>,
    /// Ears evaluated with this suspension.
    pub ears: usize,
    /// Ears that failed (left out of the risk; their reasons are in the warnings).
    pub failed: usize,
    /// The grid of initial preloads.
    pub points: Vec<Point>,
}

/// The report of `rwsim design` (the `--json` contract).
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct DesignReport {
    /// The scenario file.
    pub scenario: String,
    /// Required minimum of L_eq,max over the band \[dB SPL\].
    pub target_db: f64,
    /// Share of the ears that must meet it \[-\].
    pub coverage: f64,
    /// Whether the coverage is judged in the long term.
    pub long_term: bool,
    /// How the preload is put on at implantation (quick or relaxed).
    pub implantation: &'static str,
    /// The yardstick of L_eq,max (reference_ear or same_ear).
    pub l_eq_reference: &'static str,
    /// Frequency of the output-loss requirement \[Hz\].
    pub low_freq_hz: f64,
    /// The bound on the output loss \[dB\].
    pub max_output_loss_db: f64,
    /// The analysis band \[Hz\].
    pub band_hz: [f64; 2],
    /// Ears per design (1 without a population).
    pub ears: usize,
    /// One design per suspension stiffness, in the scenario's order.
    pub designs: Vec<Design>,
    /// Where no window exists and why, edges at the search range, failed ears.
    pub warnings: Vec<String>,
}

/// How a run reports progress and stops.
#[derive(Clone, Copy, Default)]
pub struct Progress<'a> {
    /// Set by a signal handler: stop.
    pub interrupt: Interrupt<'a>,
    /// Ear evaluations done (ear x suspension), for a progress bar.
    pub done: Option<&'a AtomicUsize>,
}

impl Progress<'_> {
    /// Whether the run is to stop.
    fn stopped(&self) -> bool {
        self.interrupt.raised()
    }
}

/// The ears of a design: each one's `--set` arguments and its output reference \[m/N\] (or
/// why it has none).
#[derive(Clone, Copy)]
struct Ears<'a> {
    /// Each ear's scenario, read once (or why it cannot be).
    scenarios: &'a [Result<EarScenario, EarError>],
    references: &'a [Result<f64, EarError>],
}

/// The ears of a design: each one's typed parameter set (one empty set without a population;
/// the population's first `samples` ears, without the rows of its Sobol indices).
pub fn ear_sets(set: &ScenarioSet) -> Result<Vec<Vec<crate::scenario::Override>>, StudyError> {
    check(set)?;
    let p = &set.cases[0].scenario.population;
    if p.vary.is_empty() {
        return Ok(vec![Vec::new()]);
    }
    let plan = crate::population::plan(set).map_err(|e| invalid(set, e.to_string()))?;
    Ok((0..plan.samples()).map(|i| plan.overrides(i)).collect())
}

/// Ear evaluations a design of `set` takes (ears x suspensions), for a progress bar.
pub fn size(set: &ScenarioSet, ears: usize) -> usize {
    ears * set.cases[0]
        .scenario
        .design
        .suspension_stiffness_n_per_m
        .len()
}

/// Runs the design of `set`.
///
/// # Example
/// The paper's reference ear, searched from 1 to 20 mN for a target of 110 dB SPL: at 1 mN
/// L_eq,max is about 110 dB SPL (Heckeler & Eiber 2017, Fig. 9) and it grows with the
/// preload, so the window starts near 1 mN with the compliant suspension.
/// ```
/// let text = "[design]\npoints = 8\ntarget_db = 110.0\nsuspension_stiffness_n_per_m = [10.0]\n[frequencies]\npoints = 60\n";
/// let set = rwsim::scenario::load_str("design.toml", text, &[])?;
/// let r = rwsim::design::run(&set, Default::default())?;
/// let w = r.designs[0].window_n.expect("a window");
/// assert!(w[0] < 1.3e-3 && w[1] > w[0], "{w:?}");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn run(set: &ScenarioSet, progress: Progress<'_>) -> Result<DesignReport, StudyError> {
    let sets = ear_sets(set)?;
    let mut warnings = Vec::new();
    let case = &set.cases[0];
    let d = &case.scenario.design;
    let total = size(set, sets.len());
    // Each ear's scenario and output reference once, for all designs.
    let scenarios = parallel_map(&sets, |s| {
        (!progress.stopped()).then(|| EarScenario::load(set, s))
    })
    .into_iter()
    .collect::<Option<Vec<_>>>()
    .ok_or(StudyError::Interrupted {
        done: 0,
        total,
        units: UNITS,
    })?;
    let references = parallel_map(&scenarios, |e| {
        (!progress.stopped()).then(|| {
            e.as_ref()
                .map_err(Clone::clone)
                .and_then(|e| ears::reference_output(set, e))
        })
    })
    .into_iter()
    .collect::<Option<Vec<_>>>()
    .ok_or(StudyError::Interrupted {
        done: 0,
        total,
        units: UNITS,
    })?;
    let ears = Ears {
        scenarios: &scenarios,
        references: &references,
    };
    let mut designs = Vec::new();
    for &c_su in &d.suspension_stiffness_n_per_m {
        designs.push(design(d, ears, c_su, progress, total, &mut warnings)?);
    }
    Ok(DesignReport {
        scenario: set.file.clone(),
        target_db: d.target_db,
        coverage: d.coverage,
        long_term: d.long_term,
        implantation: d.implantation.as_str(),
        l_eq_reference: case.validated.l_eq_reference.as_str(),
        low_freq_hz: d.low_freq_hz,
        max_output_loss_db: d.max_output_loss_db,
        band_hz: case.validated.band_hz,
        ears: sets.len(),
        designs,
        warnings,
    })
}

/// The log-spaced initial preloads \[N\].
pub fn preload_grid(d: &DesignSpec) -> Vec<f64> {
    let [lo, hi] = d.preload_n;
    let n = d.points.max(2);
    (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
        .collect()
}

/// One suspension's design: the ears built and evaluated on the grid (in parallel), the
/// window found on the aggregate.
fn design(
    d: &DesignSpec,
    ears: Ears<'_>,
    c_su: f64,
    progress: Progress<'_>,
    total: usize,
    warnings: &mut Vec<String>,
) -> Result<Design, StudyError> {
    let grid = preload_grid(d);
    let (evaluated, reasons) = evaluate(d, ears, c_su, &grid, progress, total)?;
    let all = ears.scenarios.len();
    let ears = evaluated;
    if ears.is_empty() {
        return Err(StudyError::Failed(format!(
            "no ear could be evaluated with c_su = {c_su} N/m: {}",
            reasons.first().map_or("", |r| r.as_str())
        )));
    }
    if !reasons.is_empty() {
        warnings.push(format!(
            "c_su = {c_su} N/m: {} of {} ears failed and are left out of the risk (the first: {})",
            reasons.len(),
            all,
            reasons[0]
        ));
    }
    let aggregates: Vec<Aggregate> = (0..grid.len())
        .map(|k| {
            let pts: Vec<EarPoint> = ears.iter().map(|(_, p)| p[k]).collect();
            Aggregate::of(&pts, d)
        })
        .collect();
    let models: Vec<&EarModel> = ears.iter().map(|(m, _)| m).collect();
    let points = grid
        .iter()
        .zip(&aggregates)
        .map(|(&fp, a)| point(d, fp, a))
        .collect();
    let mut out = Design {
        suspension_stiffness_n_per_m: c_su,
        window_n: None,
        recommended_preload_n: None,
        margin_db: None,
        ears: ears.len(),
        failed: reasons.len(),
        points,
    };
    find_window(&mut out, d, &grid, &aggregates, &models, warnings);
    Ok(out)
}

/// An ear's scenario and output reference, or why it has none.
type EarInputs<'a> = (&'a Result<EarScenario, EarError>, &'a Result<f64, EarError>);

/// An ear with its values on the grid.
type Evaluated = (EarModel, Vec<EarPoint>);

/// The `ears` with suspension `c_su` on `grid`, in parallel: those evaluated, and the
/// reasons of those that failed.
fn evaluate(
    d: &DesignSpec,
    ears: Ears<'_>,
    c_su: f64,
    grid: &[f64],
    progress: Progress<'_>,
    total: usize,
) -> Result<(Vec<Evaluated>, Vec<String>), StudyError> {
    let each: Vec<EarInputs<'_>> = ears.scenarios.iter().zip(ears.references).collect();
    let evaluated: Vec<Option<Result<Evaluated, EarError>>> = parallel_map(&each, |(s, r)| {
        if progress.stopped() {
            return None;
        }
        let r = Result::clone(r)
            .and_then(|reference| {
                let ear = s.as_ref().map_err(Clone::clone)?;
                EarModel::new(ear, c_su, reference)
            })
            .and_then(|ear| {
                let pts = grid
                    .iter()
                    .map(|&fp| ear.at(d, fp))
                    .collect::<Result<Vec<_>, _>>()?;
                Ok((ear, pts))
            });
        if let Some(n) = progress.done {
            n.fetch_add(1, Ordering::Relaxed);
        }
        Some(r)
    });
    if progress.stopped() || evaluated.iter().any(Option::is_none) {
        let done = progress.done.map_or(0, |n| n.load(Ordering::Relaxed));
        return Err(StudyError::Interrupted {
            done,
            total,
            units: UNITS,
        });
    }
    let (mut ears, mut reasons) = (Vec::new(), Vec::new());
    for r in evaluated.into_iter().flatten() {
        match r {
            Ok(e) => ears.push(e),
            Err(reason) => reasons.push(reason.to_string()),
        }
    }
    Ok((ears, reasons))
}

/// A grid point of the report from its aggregate.
fn point(d: &DesignSpec, fp: f64, a: &Aggregate) -> Point {
    let lt = a.median.l_eq_min_long_term_db;
    Point {
        preload_n: fp,
        long_term_preload_n: d.long_term.then_some(a.median.long_term_preload_n),
        l_eq_max_min_db: a.median.l_eq_min_db,
        l_eq_max_min_long_term_db: (d.long_term && lt.is_finite()).then_some(lt),
        output_loss_db: a.median.output_loss_db,
        risk: a.risk,
        admissible: a.admissible(),
    }
}

/// The aggregate of `ears` at preload `fp` (an ear that fails off the grid counts as below the
/// target and over the loss bound, so that the edge stays on the safe side).
fn aggregate_at(models: &[&EarModel], d: &DesignSpec, fp: f64) -> Aggregate {
    let pts: Vec<EarPoint> = parallel_map(models, |m| {
        m.at(d, fp).unwrap_or(EarPoint {
            long_term_preload_n: 0.0,
            l_eq_min_db: f64::NEG_INFINITY,
            l_eq_min_long_term_db: f64::NEG_INFINITY,
            output_loss_db: f64::INFINITY,
        })
    });
    Aggregate::of(&pts, d)
}

/// The window of `out`: the widest run of admissible grid points, its edges refined between
/// the grid points, the recommended preload and its margins; warnings where none exists or it
/// reaches the search range.
fn find_window(
    out: &mut Design,
    d: &DesignSpec,
    grid: &[f64],
    aggregates: &[Aggregate],
    models: &[&EarModel],
    warnings: &mut Vec<String>,
) {
    let c_su = out.suspension_stiffness_n_per_m;
    let admissible: Vec<bool> = aggregates.iter().map(Aggregate::admissible).collect();
    let (run, runs) = widest_run(&admissible);
    let Some((first, last)) = run else {
        warnings.push(no_window_reason(d, c_su, aggregates));
        return;
    };
    if runs > 1 {
        warnings.push(format!("c_su = {c_su} N/m: the admissible preloads form {runs} separate ranges; the window is the widest"));
    }
    let margin = |u: f64| aggregate_at(models, d, u.exp()).margin_db();
    let low = if first == 0 {
        warnings.push(format!("c_su = {c_su} N/m: the window reaches the lowest preload searched, {:e} N (lower design.preload_n[0] to see its edge)", grid[0]));
        grid[0]
    } else {
        edge(margin, grid[first], grid[first - 1])
    };
    let high = if last == grid.len() - 1 {
        warnings.push(format!("c_su = {c_su} N/m: the window reaches the highest preload searched, {:e} N (raise design.preload_n[1] to see its edge)", grid[last]));
        grid[last]
    } else {
        edge(margin, grid[last], grid[last + 1])
    };
    let rec = (low * high).sqrt();
    let a = aggregate_at(models, d, rec);
    out.window_n = Some([low, high]);
    out.recommended_preload_n = Some(rec);
    out.margin_db = Some(Margin {
        l_eq_db: a.level_margin_db,
        output_loss_db: a.loss_margin_db,
    });
}

/// Why no preload of the grid meets both requirements.
fn no_window_reason(d: &DesignSpec, c_su: f64, aggregates: &[Aggregate]) -> String {
    let level_ok = aggregates.iter().any(|a| a.level_margin_db >= 0.0);
    let best = aggregates
        .iter()
        .map(|a| a.risk)
        .fold(f64::INFINITY, f64::min);
    let what = if d.long_term { "long-term " } else { "" };
    if !level_ok {
        format!(
            "c_su = {c_su} N/m: no window: no preload searched keeps the {what}risk within {:.3} (the lowest is {best:.3} of the ears below {} dB SPL); raise design.preload_n[1], lower design.target_db or design.coverage, or soften the suspension",
            1.0 - d.coverage,
            d.target_db
        )
    } else {
        format!(
            "c_su = {c_su} N/m: no window: where the {what}risk is within {:.3}, the output loss at {} Hz exceeds {} dB; allow more loss (design.max_output_loss_db) or soften the suspension",
            1.0 - d.coverage,
            d.low_freq_hz,
            d.max_output_loss_db
        )
    }
}
