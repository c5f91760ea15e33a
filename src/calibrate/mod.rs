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
//! sits on it; both are warned about.

pub mod levmar;

use crate::model::Configuration;
use crate::scenario::types::{CalibrateKey, Quantity};
use crate::scenario::{Case, ScenarioSet};
use nalgebra::{Complex, DMatrix, DVector};
use serde::Serialize;

/// Why a calibration cannot run (bad input: exit 2) or failed (exit 1).
#[derive(Debug, thiserror::Error)]
pub enum CalibrateError {
    /// The scenario's `[calibrate]` table or the data is unusable.
    #[error("{file}: {message}")]
    Invalid {
        /// The file (scenario or data).
        file: String,
        /// What is wrong, where.
        message: String,
    },
    /// No start led to a fit.
    #[error("{0}")]
    Failed(String),
}

/// Measured data: frequencies, magnitudes, optional phases and weights.
#[derive(Debug, Clone)]
pub struct Data {
    /// File name.
    pub file: String,
    /// Frequencies \[Hz\], strictly increasing.
    pub f_hz: Vec<f64>,
    /// Magnitudes, in the quantity's unit, > 0.
    pub magnitude: Vec<f64>,
    /// Phases \[deg\], if measured.
    pub phase_deg: Option<Vec<f64>>,
    /// Weights (default 1).
    pub weight: Vec<f64>,
}

/// The magnitudes a measured response may hold (SI units) \[-\]: far beyond any transfer
/// function of an ear, yet with finite logarithmic residuals against any model value.
pub const MAGNITUDE_RANGE: [f64; 2] = [1e-100, 1e100];

impl Data {
    /// Reads the CSV `text` (columns `f_hz`, `magnitude`, optional `phase_deg`, `weight`);
    /// errors name the file, the line and the column.
    pub fn parse(file: &str, text: &str) -> Result<Self, CalibrateError> {
        let bad = |m: String| CalibrateError::Invalid {
            file: file.to_string(),
            message: m,
        };
        let t = crate::measure::table::Table::parse(file, text).map_err(|e| bad(e.message))?;
        let col = |n: &str| t.column(n).map(|c| c.to_vec()).map_err(|e| bad(e.message));
        let (f, m) = (col("f_hz")?, col("magnitude")?);
        let phase = t.column("phase_deg").ok().map(<[f64]>::to_vec);
        let weight = t
            .column("weight")
            .ok()
            .map_or(vec![1.0; f.len()], <[f64]>::to_vec);
        // Data row k is the (k + 2)-th line with content (after the header).
        let lines: Vec<usize> = crate::measure::table::content_lines(text)
            .skip(1)
            .map(|(n, _)| n)
            .collect();
        for k in 0..f.len() {
            let line = lines[k];
            if !(f[k] > 0.0 && f[k] <= 1e6) {
                return Err(bad(format!(
                    "line {line}, column `f_hz`: {} is outside the model's band (0, 1e6] Hz",
                    f[k]
                )));
            }
            if k > 0 && f[k] <= f[k - 1] {
                return Err(bad(format!("line {line}, column `f_hz`: {} after {}: frequencies must increase strictly (sort the file)", f[k], f[k - 1])));
            }
            // Residuals are 20 log10(model / measured): a magnitude within 1e-100..1e100 keeps
            // that ratio, and so every reported residual, finite.
            if !(MAGNITUDE_RANGE[0]..=MAGNITUDE_RANGE[1]).contains(&m[k]) {
                return Err(bad(format!(
                    "line {line}, column `magnitude`: {} (a magnitude must be within {:e} to {:e}, in SI units)",
                    m[k], MAGNITUDE_RANGE[0], MAGNITUDE_RANGE[1]
                )));
            }
            if !(0.0..=1e100).contains(&weight[k]) {
                return Err(bad(format!(
                    "line {line}, column `weight`: {} (a weight must be within 0 to 1e100)",
                    weight[k]
                )));
            }
            if let Some(p) = phase
                .as_ref()
                .map(|p| p[k])
                .filter(|p| !(-1e6..=1e6).contains(p))
            {
                return Err(bad(format!(
                    "line {line}, column `phase_deg`: {p} (a phase must be within -1e6 to 1e6 deg)"
                )));
            }
        }
        Ok(Self {
            file: file.to_string(),
            f_hz: f,
            magnitude: m,
            phase_deg: phase,
            weight,
        })
    }
}

/// The model's complex `quantity` at `freqs` for `case` (the values `freq` reports as
/// magnitudes).
pub fn response(
    case: &Case,
    quantity: Quantity,
    freqs: &[f64],
) -> Result<Vec<Complex<f64>>, String> {
    let model = &case.validated.model;
    let (lin, _) = crate::analysis::freq::linear_model(model)?;
    let force = crate::analysis::freq::forward_force_n(model);
    let what = || {
        format!(
            "the quantity `{}` is not defined for configuration = \"{}\"",
            quantity.as_str(),
            model.configuration.as_str()
        )
    };
    freqs
        .iter()
        .map(|&f| {
            let r = lin
                .respond(f)
                .ok_or(format!("singular dynamic stiffness at {f} Hz"))?;
            let v = match quantity {
                Quantity::YSAbsM if model.configuration == Configuration::Forward => {
                    r.y_s.map(|y| y * force)
                }
                Quantity::YSAbsM => r.y_s,
                Quantity::GActAbsMPerN => r.y_h,
                Quantity::GFAbs => r.f_dyn,
                Quantity::GIoRevAbs => r.y_s.zip(r.y_h).map(|(s, h)| s / h),
            };
            let v = v.ok_or_else(what)?;
            if v.norm().is_finite() && v.norm() > 0.0 {
                Ok(v)
            } else {
                Err(format!("{} is {} at {f} Hz", quantity.as_str(), v.norm()))
            }
        })
        .collect()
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

/// A key's bounded coordinate.
struct Coord {
    log: bool,
    lo: f64,
    hi: f64,
}

impl Coord {
    fn new(k: &CalibrateKey) -> Self {
        let log = k.low > 0.0;
        let (lo, hi) = if log {
            (k.low.ln(), k.high.ln())
        } else {
            (k.low, k.high)
        };
        Self { log, lo, hi }
    }
    /// p from the free coordinate t.
    fn value(&self, t: f64) -> f64 {
        let x = self.lo + (self.hi - self.lo) * (1.0 + t.sin()) / 2.0;
        if self.log {
            x.exp()
        } else {
            x
        }
    }
    /// The free coordinate t of p (p within the bounds).
    fn free(&self, p: f64) -> f64 {
        let x = if self.log { p.ln() } else { p };
        let s = (2.0 * (x - self.lo) / (self.hi - self.lo) - 1.0).clamp(-1.0, 1.0);
        s.asin()
    }
    /// The point at fraction u of the bounds (in x).
    fn at(&self, u: f64) -> f64 {
        let x = self.lo + u * (self.hi - self.lo);
        if self.log {
            x.exp()
        } else {
            x
        }
    }
    fn at_bound(&self, p: f64) -> bool {
        let x = if self.log { p.ln() } else { p };
        let tol = 1e-6 * (self.hi - self.lo);
        x - self.lo < tol || self.hi - x < tol
    }
}

fn wrap_rad(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let w = (a + std::f64::consts::PI).rem_euclid(t) - std::f64::consts::PI;
    if w <= -std::f64::consts::PI {
        w + t
    } else {
        w
    }
}

/// Calibrates the scenario's `[calibrate]` keys to `data`.
pub fn run(set: &ScenarioSet, data: &Data) -> Result<Calibration, CalibrateError> {
    let invalid = |m: String| CalibrateError::Invalid {
        file: set.file.clone(),
        message: m,
    };
    if set.cases.len() != 1 {
        return Err(invalid(format!(
            "a calibration fits one ear: the scenario has {} cases",
            set.cases.len()
        )));
    }
    let spec = &set.cases[0].scenario.calibrate;
    let keys = &spec.keys;
    if keys.is_empty() {
        return Err(invalid("calibrate.keys: no keys to fit (e.g. [[calibrate.keys]] key = \"ear.c_tm_n_per_m\", low = 30, high = 3000)".into()));
    }
    for (i, k) in keys.iter().enumerate() {
        crate::scenario::keys::require_real_scalar(&k.key)
            .map_err(|m| invalid(format!("calibrate.keys[{i}].key: {m}")))?;
        if k.low >= k.high {
            return Err(invalid(format!(
                "calibrate.keys[{i}]: low = {} must be below high = {}",
                k.low, k.high
            )));
        }
        if let Some(s) = k.start.filter(|s| !(k.low..=k.high).contains(s)) {
            return Err(invalid(format!(
                "calibrate.keys[{i}].start = {s}: must lie within [{}, {}]",
                k.low, k.high
            )));
        }
        if keys[..i].iter().any(|o| o.key == k.key) {
            return Err(invalid(format!(
                "calibrate.keys[{i}]: key `{}` is fitted twice",
                k.key
            )));
        }
    }
    let [b0, b1] = spec.band_hz;
    let idx: Vec<usize> = (0..data.f_hz.len())
        .filter(|&k| data.f_hz[k] >= b0 && data.f_hz[k] <= b1)
        .collect();
    let with_phase = data.phase_deg.is_some() && spec.phase_weight > 0.0;
    let m = idx.len() * if with_phase { 2 } else { 1 };
    if m <= keys.len() {
        return Err(CalibrateError::Invalid {
            file: data.file.clone(),
            message: format!(
                "{} points in the band {b0}-{b1} Hz for {} keys: a fit needs more points than keys",
                idx.len(),
                keys.len()
            ),
        });
    }
    let freqs: Vec<f64> = idx.iter().map(|&k| data.f_hz[k]).collect();
    let coords: Vec<Coord> = keys.iter().map(Coord::new).collect();
    // The model at the keys' values p.
    let model = |p: &[f64]| -> Result<Vec<Complex<f64>>, String> {
        let mut sets = set.overrides.clone();
        sets.extend(keys.iter().zip(p).map(|(k, v)| format!("{}={v:e}", k.key)));
        let one =
            crate::scenario::load_str(&set.file, &set.text, &sets).map_err(|e| e.to_string())?;
        response(&one.cases[0], spec.quantity, &freqs)
    };
    let residuals = |h: &[Complex<f64>]| -> DVector<f64> {
        let mut r = Vec::with_capacity(m);
        for (j, &k) in idx.iter().enumerate() {
            r.push(data.weight[k] * (h[j].norm().ln() - data.magnitude[k].ln()));
        }
        if let (true, Some(ph)) = (with_phase, &data.phase_deg) {
            for (j, &k) in idx.iter().enumerate() {
                let d = wrap_rad(h[j].arg() - ph[k].to_radians());
                r.push(data.weight[k] * spec.phase_weight * d);
            }
        }
        DVector::from_vec(r)
    };
    // Fails on the scenario itself (e.g. a quantity the configuration lacks) are bad input.
    let start0: Vec<f64> = keys
        .iter()
        .map(|k| {
            k.start.unwrap_or(if k.low > 0.0 {
                (k.low * k.high).sqrt()
            } else {
                (k.low + k.high) / 2.0
            })
        })
        .collect();
    model(&start0).map_err(|e| invalid(format!("at the start values: {e}")))?;
    let n = keys.len();
    let mut starts: Vec<Vec<f64>> = vec![start0];
    let extra = spec.starts.saturating_sub(1) as usize;
    let pts = crate::population::sampler::points(
        crate::population::sampler::Sampler::Sobol,
        extra,
        n,
        spec.seed,
    );
    starts.extend(
        pts.iter()
            .map(|u| coords.iter().zip(u).map(|(c, &u)| c.at(u)).collect()),
    );
    let mut best: Option<levmar::Minimum> = None;
    let mut finals = Vec::new();
    for s in &starts {
        let t0 = DVector::from_iterator(n, coords.iter().zip(s).map(|(c, &p)| c.free(p)));
        let mut r = |t: &DVector<f64>| -> Option<DVector<f64>> {
            let p: Vec<f64> = coords
                .iter()
                .zip(t.iter())
                .map(|(c, &t)| c.value(t))
                .collect();
            model(&p).ok().map(|h| residuals(&h))
        };
        if let Some(mn) = levmar::minimize(&mut r, t0, 200) {
            finals.push(mn.cost);
            if best.as_ref().is_none_or(|b| mn.cost < b.cost) {
                best = Some(mn);
            }
        }
    }
    let best = best
        .ok_or_else(|| CalibrateError::Failed("no start of the fit could be evaluated".into()))?;
    let starts_at_best = finals
        .iter()
        .filter(|&&c| c <= best.cost * (1.0 + 1e-6) + 1e-300)
        .count();
    let p: Vec<f64> = coords
        .iter()
        .zip(best.x.iter())
        .map(|(c, &t)| c.value(t))
        .collect();
    let h = model(&p).map_err(CalibrateError::Failed)?;
    let r0 = residuals(&h);
    // Jacobian in p (relative steps), for the standard errors.
    let rp = |q: &DVector<f64>| -> Option<DVector<f64>> {
        model(q.as_slice()).ok().map(|h| residuals(&h))
    };
    let pv = DVector::from_vec(p.clone());
    let mut jac = DMatrix::zeros(m, n);
    for i in 0..n {
        let step = 1e-6 * p[i].abs().max(1e-300);
        let mut q = pv.clone();
        q[i] += step;
        let ri = rp(&q)
            .ok_or_else(|| CalibrateError::Failed("the model fails next to the fit".into()))?;
        jac.set_column(i, &((ri - &r0) / step));
    }
    let s2 = best.cost / (m - n) as f64;
    let cov = (jac.transpose() * &jac)
        .try_inverse()
        .filter(|c| c.iter().all(|v| v.is_finite()));
    let mut warnings = Vec::new();
    let (std_errors, correlation) = match &cov {
        Some(c) if (0..n).all(|i| c[(i, i)] > 0.0) => {
            let se: Vec<f64> = (0..n).map(|i| (s2 * c[(i, i)]).sqrt()).collect();
            let corr: Vec<Vec<f64>> = (0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| c[(i, j)] / (c[(i, i)] * c[(j, j)]).sqrt())
                        .collect()
                })
                .collect();
            (se.into_iter().map(Some).collect::<Vec<_>>(), Some(corr))
        }
        _ => {
            warnings.push("the keys cannot be told apart by these data (J^T J is singular): no standard errors".into());
            (vec![None; n], None)
        }
    };
    if let Some(c) = &correlation {
        for i in 0..n {
            for j in i + 1..n {
                if c[i][j].abs() > 0.95 {
                    warnings.push(format!(
                        "`{}` and `{}` cannot be told apart by these data (correlation {:.3}): they act nearly as one combination",
                        keys[i].key, keys[j].key, c[i][j]
                    ));
                }
            }
        }
    }
    let parameters: Vec<Parameter> = keys
        .iter()
        .zip(&coords)
        .zip(p.iter().zip(&std_errors))
        .map(|((k, c), (&v, se))| {
            let at_bound = c.at_bound(v);
            if at_bound {
                warnings.push(format!(
                    "`{}` = {v:e} sits on its bound [{}, {}]: widen the bounds or fix the key",
                    k.key, k.low, k.high
                ));
            }
            Parameter {
                key: k.key.clone(),
                value: v,
                std_error: *se,
                at_bound,
                bounds: [k.low, k.high],
            }
        })
        .collect();
    let res: Vec<Residual> = idx
        .iter()
        .enumerate()
        .map(|(j, &k)| Residual {
            freq_hz: data.f_hz[k],
            measured: data.magnitude[k],
            model: h[j].norm(),
            residual_db: 20.0 * (h[j].norm() / data.magnitude[k]).log10(),
            phase_residual_deg: data
                .phase_deg
                .as_ref()
                .map(|ph| wrap_rad(h[j].arg() - ph[k].to_radians()).to_degrees()),
        })
        .collect();
    let rms = |v: &mut dyn Iterator<Item = f64>| {
        let v: Vec<f64> = v.collect();
        (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt()
    };
    let residual_rms_db = rms(&mut res.iter().map(|r| r.residual_db));
    let phase_residual_rms_deg = data
        .phase_deg
        .as_ref()
        .map(|_| rms(&mut res.iter().filter_map(|r| r.phase_residual_deg)));
    Ok(Calibration {
        scenario: set.file.clone(),
        data: data.file.clone(),
        quantity: spec.quantity.as_str(),
        quantity_label: spec.quantity.label(),
        fragment: fragment(&parameters),
        parameters,
        correlation,
        residual_rms_db,
        phase_residual_rms_deg,
        iterations: best.iterations,
        starts: starts.len(),
        starts_at_best,
        residuals: res,
        warnings,
    })
}

/// The fitted keys as TOML: top-level keys first, then one table per section.
fn fragment(ps: &[Parameter]) -> String {
    let mut s = String::from("# Fitted by rwsim calibrate (paste into a scenario)\n");
    let mut sections: Vec<(&str, Vec<(&str, f64)>)> = Vec::new();
    for p in ps {
        match p.key.rsplit_once('.') {
            None => s += &format!("{} = {:e}\n", p.key, p.value),
            Some((sec, name)) => match sections.iter_mut().find(|(n, _)| *n == sec) {
                Some((_, v)) => v.push((name, p.value)),
                None => sections.push((sec, vec![(name, p.value)])),
            },
        }
    }
    for (sec, v) in sections {
        s += &format!("[{sec}]\n");
        for (name, x) in v {
            s += &format!("{name} = {x:e}\n");
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounded_coordinates_map_back_and_stay_inside() {
        let k = CalibrateKey {
            key: "a".into(),
            low: 10.0,
            high: 1000.0,
            start: None,
        };
        let c = Coord::new(&k);
        for p in [10.0, 55.0, 999.0] {
            assert!((c.value(c.free(p)) / p - 1.0).abs() < 1e-9);
        }
        for t in [-10.0, 0.3, 7.0] {
            assert!((10.0..=1000.0).contains(&c.value(t)));
        }
        assert!(c.at_bound(1000.0) && !c.at_bound(500.0));
        assert!((wrap_rad(3.5 * std::f64::consts::PI) + 0.5 * std::f64::consts::PI).abs() < 1e-12);
    }
}
