//! Calibration to a measured ear (`rwsim calibrate`): the keys of `[calibrate]` fitted to a
//! measured frequency response of one of `freq`'s per-frequency quantities.
//!
//! For data (f_k, M_k, optionally phi_k) in the band and model values H_k(p) (the linearized
//! model of the scenario with the keys at p, [`response`]), the fit minimizes
//! sum_k w_k^2 [(ln|H_k| - ln M_k)^2 + (w_phi wrap(arg H_k - phi_k))^2] by Levenberg-Marquardt
//! ([`levmar`]) in bounded coordinates: each key's x = ln p (positive bounds) or p, and
//! x = lo + (hi - lo)(1 + sin t)/2 with t free, so every iterate is within the bounds. Several
//! starts (the given one, then Sobol points of the bounds) guard against local minima; the
//! best is kept.
//!
//! Standard errors come from the Jacobian J of the weighted residuals in p at the optimum:
//! cov = s^2 (J^T J)^-1 with s^2 = cost / (m - n), m residuals, n keys. Keys whose correlation
//! exceeds 0.95 in magnitude cannot be told apart by the data; a key within 1e-6 of a bound
//! sits on it; both are warned about. A key on a bound is held there for the uncertainty (no
//! standard error; the covariance is that of the free keys, with m - n_f degrees of freedom).

pub mod data;
mod fit;
pub mod levmar;
mod problem;
mod summary;

pub use data::{Data, MAGNITUDE_RANGE};
pub use problem::{response, ResponseError};

use crate::interrupt::Interrupt;
use crate::scenario::ScenarioSet;
use serde::Serialize;

pub use crate::study::StudyError;

/// Calibrates the scenario's `[calibrate]` keys to `data`: the problem (keys, band, residuals),
/// the fit from several starts, and its summary (standard errors, warnings, residuals).
pub fn run(set: &ScenarioSet, data: &Data) -> Result<Calibration, StudyError> {
    run_interruptible(set, data, Interrupt::NEVER)
}

/// [`run`], stopped by `interrupt` when it is raised (checked before each start):
/// [`StudyError::Interrupted`] then.
pub fn run_interruptible(
    set: &ScenarioSet,
    data: &Data,
    interrupt: Interrupt<'_>,
) -> Result<Calibration, StudyError> {
    let problem = problem::Problem::new(set, data)?;
    let fit = fit::fit(&problem, interrupt)?;
    summary::summarize(&problem, &fit)
}

/// A fitted key.
#[derive(Debug, Clone, Serialize)]
pub struct Parameter {
    /// The key.
    pub key: String,
    /// The fitted value, in the key's unit.
    pub value: f64,
    /// Its standard error (absent where the data cannot determine it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub std_error: Option<f64>,
    /// Whether it sits on a bound.
    pub at_bound: bool,
    /// Its bounds.
    pub bounds: [f64; 2],
}

/// The fit at one frequency.
#[derive(Debug, Clone, Serialize)]
pub struct Residual {
    /// Frequency \[Hz\].
    pub freq_hz: f64,
    /// Measured magnitude.
    pub measured: f64,
    /// Fitted model's magnitude.
    pub model: f64,
    /// 20 log10(model / measured) \[dB\].
    pub residual_db: f64,
    /// Phase of the model minus the measured one, wrapped to (-180, 180] \[deg\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phase_residual_deg: Option<f64>,
}

/// The report (the `--json` contract).
#[derive(Debug, Clone, Serialize)]
pub struct Calibration {
    /// The scenario file.
    pub scenario: String,
    /// The data file.
    pub data: String,
    /// The fitted quantity.
    pub quantity: &'static str,
    /// Its axis label with the unit.
    #[serde(skip)]
    pub quantity_label: &'static str,
    /// The fitted keys.
    pub parameters: Vec<Parameter>,
    /// Correlation matrix of the estimates (rows and columns in the order of `parameters`;
    /// absent where J^T J is singular).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub correlation: Option<Vec<Vec<f64>>>,
    /// RMS of the magnitude residuals \[dB\].
    pub residual_rms_db: f64,
    /// RMS of the phase residuals \[deg\], with phase data.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phase_residual_rms_deg: Option<f64>,
    /// Iterations of the best start.
    pub iterations: usize,
    /// Starts run, and how many of them converged to within 1e-6 of the best cost.
    pub starts: usize,
    /// Starts that reached the best cost.
    pub starts_at_best: usize,
    /// The fit per frequency in the band.
    pub residuals: Vec<Residual>,
    /// What the reader should know.
    pub warnings: Vec<String>,
    /// The fitted keys as a scenario fragment (TOML).
    pub fragment: String,
}
