//! The calibration problem: the keys in bounded coordinates, the data in the band, the model
//! at given key values ([`response`] of the scenario with the keys set), and the weighted
//! residuals r_k = w_k (ln|H_k| - ln M_k), with phase data also w_k w_phi wrap(arg H_k - phi_k).

use super::{Data, StudyError};
use crate::analysis::freq::{forward_force_n, linear_model, stapes_velocity_per_pressure};
use crate::model::Configuration;
use crate::scenario::types::{CalibrateKey, CalibrateSpec, Quantity};
use crate::scenario::{Case, ScenarioError, ScenarioSet};
use crate::statics::StaticsError;
use nalgebra::{Complex, DVector};

/// Why the model gives no response to fit.
#[derive(Debug, Clone, thiserror::Error)]
pub enum ResponseError {
    /// The scenario with the keys' values is not valid (a value out of a key's range).
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// No preloaded equilibrium.
    #[error(transparent)]
    Statics(#[from] StaticsError),
    /// The quantity is not defined for the configuration.
    #[error("the quantity `{quantity}` is not defined for configuration = \"{configuration}\"")]
    Undefined {
        /// The quantity's name.
        quantity: &'static str,
        /// The configuration's name.
        configuration: &'static str,
    },
    /// The dynamic stiffness is singular at a frequency \[Hz\].
    #[error("singular dynamic stiffness at {0} Hz")]
    Singular(f64),
    /// The quantity is zero or not finite at a frequency.
    #[error("{quantity} is {value} at {freq_hz} Hz")]
    Degenerate {
        /// The quantity's name.
        quantity: &'static str,
        /// Its magnitude.
        value: f64,
        /// The frequency \[Hz\].
        freq_hz: f64,
    },
}

/// The model's complex `quantity` at `freqs` for `case` (the values `freq` reports as
/// magnitudes).
pub fn response(
    case: &Case,
    quantity: Quantity,
    freqs: &[f64],
) -> Result<Vec<Complex<f64>>, ResponseError> {
    let model = &case.validated.model;
    let (lin, _) = linear_model(model)?;
    let force = forward_force_n(model);
    freqs
        .iter()
        .map(|&f| {
            let r = lin.respond(f).ok_or(ResponseError::Singular(f))?;
            let v = match quantity {
                Quantity::YSAbsM if model.configuration == Configuration::Forward => {
                    r.y_s.map(|y| y * force)
                }
                Quantity::YSAbsM => r.y_s,
                Quantity::GActAbsMPerN => r.y_h,
                Quantity::GFAbs => r.f_dyn,
                Quantity::GIoRevAbs => r.y_s.zip(r.y_h).map(|(s, h)| s / h),
                Quantity::StapesVelocityPerPressureMPerSPerPa
                    if model.configuration == Configuration::Forward =>
                {
                    r.y_s
                        .map(|y| stapes_velocity_per_pressure(y, f, model.tm_area_m2))
                }
                Quantity::StapesVelocityPerPressureMPerSPerPa => None,
            };
            let v = v.ok_or(ResponseError::Undefined {
                quantity: quantity.as_str(),
                configuration: model.configuration.as_str(),
            })?;
            if v.norm().is_finite() && v.norm() > 0.0 {
                Ok(v)
            } else {
                Err(ResponseError::Degenerate {
                    quantity: quantity.as_str(),
                    value: v.norm(),
                    freq_hz: f,
                })
            }
        })
        .collect()
}

/// A key's bounded coordinate.
pub(super) struct Coord {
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
    pub(super) fn value(&self, t: f64) -> f64 {
        let x = self.lo + (self.hi - self.lo) * (1.0 + t.sin()) / 2.0;
        if self.log {
            x.exp()
        } else {
            x
        }
    }
    /// The free coordinate t of p (p within the bounds).
    pub(super) fn free(&self, p: f64) -> f64 {
        let x = if self.log { p.ln() } else { p };
        let s = (2.0 * (x - self.lo) / (self.hi - self.lo) - 1.0).clamp(-1.0, 1.0);
        s.asin()
    }
    /// The point at fraction u of the bounds (in x).
    pub(super) fn at(&self, u: f64) -> f64 {
        let x = self.lo + u * (self.hi - self.lo);
        if self.log {
            x.exp()
        } else {
            x
        }
    }
    pub(super) fn at_bound(&self, p: f64) -> bool {
        let x = if self.log { p.ln() } else { p };
        let tol = 1e-6 * (self.hi - self.lo);
        x - self.lo < tol || self.hi - x < tol
    }
}

/// An angle wrapped to (-pi, pi] \\[rad\\].
pub(super) fn wrap_rad(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let w = (a + std::f64::consts::PI).rem_euclid(t) - std::f64::consts::PI;
    if w <= -std::f64::consts::PI {
        w + t
    } else {
        w
    }
}

/// A calibration's keys, data and model.
pub(super) struct Problem<'a> {
    /// The scenario.
    pub(super) set: &'a ScenarioSet,
    /// Its `[calibrate]` table.
    pub(super) spec: &'a CalibrateSpec,
    /// The data.
    pub(super) data: &'a Data,
    /// The data rows in the band.
    pub(super) rows: Vec<usize>,
    /// Their frequencies \[Hz\].
    freqs: Vec<f64>,
    /// Whether phases are fitted.
    with_phase: bool,
    /// Each key's bounded coordinate.
    pub(super) coords: Vec<Coord>,
}

impl<'a> Problem<'a> {
    /// The problem of `set`'s `[calibrate]` table (its rules checked with the scenario) and
    /// `data`: one case, keys to fit, more residuals than keys, a model at the start values.
    pub(super) fn new(set: &'a ScenarioSet, data: &'a Data) -> Result<Self, StudyError> {
        let invalid = |m: String| StudyError::Invalid {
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
        if spec.keys.is_empty() {
            return Err(invalid("calibrate.keys: no keys to fit (e.g. [[calibrate.keys]] key = \"ear.c_tm_n_per_m\", low = 30, high = 3000)".into()));
        }
        let [b0, b1] = spec.band_hz;
        let rows: Vec<usize> = (0..data.f_hz.len())
            .filter(|&k| data.f_hz[k] >= b0 && data.f_hz[k] <= b1)
            .collect();
        let problem = Self {
            set,
            spec,
            data,
            freqs: rows.iter().map(|&k| data.f_hz[k]).collect(),
            with_phase: data.phase_deg.is_some() && spec.phase_weight > 0.0,
            coords: spec.keys.iter().map(Coord::new).collect(),
            rows,
        };
        if problem.residual_count() <= problem.keys().len() {
            return Err(StudyError::Invalid {
                file: data.file.clone(),
                message: format!(
                    "{} points in the band {b0}-{b1} Hz for {} keys: a fit needs more points than keys",
                    problem.rows.len(),
                    problem.keys().len()
                ),
            });
        }
        // Fails on the scenario itself (e.g. a quantity the configuration lacks) are bad input.
        problem
            .model(&problem.start())
            .map_err(|e| invalid(format!("at the start values: {e}")))?;
        Ok(problem)
    }

    /// The fitted keys.
    pub(super) fn keys(&self) -> &'a [CalibrateKey] {
        &self.spec.keys
    }

    /// Residuals m: one per frequency in the band, two with phases.
    pub(super) fn residual_count(&self) -> usize {
        self.rows.len() * if self.with_phase { 2 } else { 1 }
    }

    /// The given start: each key's `start`, else the geometric mean of positive bounds, else
    /// the midpoint.
    pub(super) fn start(&self) -> Vec<f64> {
        self.keys()
            .iter()
            .map(|k| {
                k.start.unwrap_or(if k.low > 0.0 {
                    (k.low * k.high).sqrt()
                } else {
                    (k.low + k.high) / 2.0
                })
            })
            .collect()
    }

    /// The model's complex quantity at the band's frequencies with the keys at `p`.
    pub(super) fn model(&self, p: &[f64]) -> Result<Vec<Complex<f64>>, ResponseError> {
        let trial: Vec<crate::scenario::Override> = self
            .keys()
            .iter()
            .zip(p)
            .map(|(k, &v)| crate::scenario::Override::number(&k.key, v))
            .collect();
        let case = self.set.case_with(0, &trial)?;
        response(&case, self.spec.quantity, &self.freqs)
    }

    /// The weighted residuals of the model values `h`.
    pub(super) fn residuals(&self, h: &[Complex<f64>]) -> DVector<f64> {
        let d = self.data;
        let mut r = Vec::with_capacity(self.residual_count());
        for (j, &k) in self.rows.iter().enumerate() {
            r.push(d.weight[k] * (h[j].norm().ln() - d.magnitude[k].ln()));
        }
        if let (true, Some(ph)) = (self.with_phase, &d.phase_deg) {
            for (j, &k) in self.rows.iter().enumerate() {
                let a = wrap_rad(h[j].arg() - ph[k].to_radians());
                r.push(d.weight[k] * self.spec.phase_weight * a);
            }
        }
        DVector::from_vec(r)
    }

    /// The residuals with the keys at `p`; None where the model cannot be evaluated.
    pub(super) fn residuals_at(&self, p: &[f64]) -> Option<DVector<f64>> {
        self.model(p).ok().map(|h| self.residuals(&h))
    }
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
