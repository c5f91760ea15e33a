//! The measured response a calibration fits: a CSV of frequencies, magnitudes and optional
//! phases and weights, read as untrusted input.

use super::StudyError;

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
    pub fn parse(file: &str, text: &str) -> Result<Self, StudyError> {
        let bad = |m: String| StudyError::Invalid {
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
