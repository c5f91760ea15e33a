//! Rigid-body motion from measured point displacements (Section 5.1, Eq. 16-19).
//!
//! A body-fixed point at r_i = (x_i, y_i, z_i) of a rigid body with small motion
//! u = [x_h, y_h, z_h, alpha_h, beta_h, gamma_h] (translation of the reference point and small
//! rotations about x, y, z) moves by u_i = (S - E) r_i + u_O with the linearized rotation
//! S = [[1, -gamma, beta], [gamma, 1, -alpha], [-beta, alpha, 1]] (Eq. 16-18), i.e.
//! u_i = T_i u with (Eq. 19)
//!
//! T_i = [[1, 0, 0, 0, z_i, -y_i], [0, 1, 0, -z_i, 0, x_i], [0, 0, 1, y_i, -x_i, 0]].
//!
//! Stacking n >= 3 points gives the overdetermined system [u_1; ...; u_n] = [T_1; ...; T_n] u,
//! solved in the least-squares sense (by the SVD, once for all samples). Points on one line
//! leave the rotation about it undetermined (rank 5); that is refused. The residual of a sample
//! is the RMS of the 3n equation residuals \[m\]. Complex amplitudes (a frequency response) are
//! solved for their real and imaginary parts, the matrix being real.

use super::table::MeasureError;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// A measurement point on the body.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Name, as in the motion file's column prefixes.
    pub name: String,
    /// Body-fixed position \[m\].
    pub r_m: [f64; 3],
}

/// Reads POINTS.csv: `point, x_m, y_m, z_m`.
pub fn read_points(file: &str, text: &str) -> Result<Vec<Point>, MeasureError> {
    let err = |m: String| MeasureError {
        file: file.to_string(),
        message: m,
    };
    let mut lines = super::table::content_lines(text);
    let (_, header) = lines
        .next()
        .ok_or_else(|| err("empty file (no header)".into()))?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    if names != ["point", "x_m", "y_m", "z_m"] {
        return Err(err(format!(
            "header `{}`: expected `point, x_m, y_m, z_m`",
            header.trim()
        )));
    }
    let mut points = Vec::new();
    for (n, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != 4 || cells[0].is_empty() {
            return Err(err(format!(
                "line {}: expected a name and three coordinates",
                n
            )));
        }
        let mut r = [0.0; 3];
        for (k, c) in cells[1..].iter().enumerate() {
            r[k] = c
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite() && v.abs() <= MAX_LENGTH_M)
                .ok_or_else(|| {
                    err(format!(
                        "line {}, column `{}`: `{c}` is not a position within {MAX_LENGTH_M} m",
                        n,
                        names[k + 1]
                    ))
                })?;
        }
        if points.iter().any(|p: &Point| p.name == cells[0]) {
            return Err(err(format!("line {}: point `{}` given twice", n, cells[0])));
        }
        points.push(Point {
            name: cells[0].to_string(),
            r_m: r,
        });
    }
    Ok(points)
}

/// The least-squares reconstruction for a set of points.
#[derive(Debug, Clone)]
pub struct Reconstruction {
    a: DMatrix<f64>,
    svd: nalgebra::SVD<f64, nalgebra::Dyn, nalgebra::Dyn>,
    /// Length scale of the points \[m\]: the rotation columns are scaled by it.
    scale_m: f64,
}

impl Reconstruction {
    /// The system of Eq. 19 for `points`; refused when the points do not determine all six
    /// coordinates (fewer than 3, or collinear).
    pub fn new(file: &str, points: &[Point]) -> Result<Self, MeasureError> {
        let err = |m: String| MeasureError {
            file: file.to_string(),
            message: m,
        };
        if points.len() < 3 {
            return Err(err(format!(
                "{} points cannot determine a rigid-body motion: at least 3, not on one line",
                points.len()
            )));
        }
        let mut a = DMatrix::zeros(3 * points.len(), 6);
        for (i, p) in points.iter().enumerate() {
            let [x, y, z] = p.r_m;
            let rows = [
                [1.0, 0.0, 0.0, 0.0, z, -y],
                [0.0, 1.0, 0.0, -z, 0.0, x],
                [0.0, 0.0, 1.0, y, -x, 0.0],
            ];
            for (k, row) in rows.iter().enumerate() {
                for (c, v) in row.iter().enumerate() {
                    a[(3 * i + k, c)] = *v;
                }
            }
        }
        // The rotation columns carry the points' size (~1e-3 m); scaling them to order 1 keeps
        // the SVD accurate to rounding.
        let scale_m = points
            .iter()
            .map(|p| p.r_m.iter().map(|v| v * v).sum::<f64>().sqrt())
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        let mut scaled = a.clone();
        for c in 3..6 {
            for r in 0..scaled.nrows() {
                scaled[(r, c)] /= scale_m;
            }
        }
        let svd = scaled.svd(true, true);
        let s = &svd.singular_values;
        let (smax, smin) = (s.max(), s.min());
        let rank = s.iter().filter(|&&v| v > 1e-9 * smax).count();
        if rank < 6 || smin <= 1e-9 * smax {
            return Err(err(format!(
                "the {} points determine only {rank} of the 6 coordinates (rank deficiency: are they on one line?)",
                points.len()
            )));
        }
        Ok(Self { a, svd, scale_m })
    }

    /// u \[m, rad\] and the RMS residual \[m\] for stacked point displacements b (3n).
    pub fn solve(&self, b: &[f64]) -> ([f64; 6], f64) {
        let b = DVector::from_column_slice(b);
        let mut u = self.svd.solve(&b, 0.0).expect("the SVD has both factors");
        for k in 3..6 {
            u[k] /= self.scale_m;
        }
        let r = &self.a * &u - &b;
        let rms = (r.norm_squared() / r.len() as f64).sqrt();
        ([u[0], u[1], u[2], u[3], u[4], u[5]], rms)
    }
}

/// One reconstructed sample (the `--json` contract).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Sample {
    /// Time \[s\] (time records).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub t_s: Option<f64>,
    /// Frequency \[Hz\] (complex amplitudes).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub freq_hz: Option<f64>,
    /// u \[m, rad\] (time records).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub u: Option<[f64; 6]>,
    /// Real part of u (complex amplitudes).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub u_re: Option<[f64; 6]>,
    /// Imaginary part of u.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub u_im: Option<[f64; 6]>,
    /// RMS residual of the point equations \[m\] (complex: of their magnitudes).
    pub residual_m: f64,
}

/// The largest position or displacement of a measured point \[m\]: an implant is millimetres.
pub const MAX_LENGTH_M: f64 = 1.0;

/// Reconstructs every row of MOTION.csv (`t_s` or `freq_hz`, then per point
/// `<p>_ux_m, <p>_uy_m, <p>_uz_m`, with `_re`/`_im` suffixes for complex amplitudes).
pub fn reconstruct(
    points: &[Point],
    points_file: &str,
    motion: &super::table::Table,
) -> Result<Vec<Sample>, MeasureError> {
    let rec = Reconstruction::new(points_file, points)?;
    let complex = motion.names.iter().any(|n| n == "freq_hz");
    let axis = if complex { "freq_hz" } else { "t_s" };
    let x = motion.column(axis)?;
    let col = |p: &Point, c: &str, part: &str| motion.column(&format!("{}_u{c}_m{part}", p.name));
    let mut parts: Vec<Vec<&[f64]>> = Vec::new();
    for part in if complex {
        vec!["_re", "_im"]
    } else {
        vec![""]
    } {
        let mut cols = Vec::new();
        for p in points {
            for c in ["x", "y", "z"] {
                cols.push(col(p, c, part)?);
            }
        }
        parts.push(cols);
    }
    let mut out = Vec::with_capacity(x.len());
    let err = |m: String| MeasureError {
        file: motion.file.clone(),
        message: m,
    };
    for (row, &xv) in x.iter().enumerate() {
        let mut solved: Vec<([f64; 6], f64)> = Vec::with_capacity(parts.len());
        for cols in &parts {
            let b: Vec<f64> = cols.iter().map(|c| c[row]).collect();
            if let Some(v) = b.iter().find(|v| v.abs() > MAX_LENGTH_M) {
                return Err(err(format!(
                    "data row {} ({axis} = {xv}): a displacement of {v:e} m; the points of an implant move far less than {MAX_LENGTH_M} m",
                    row + 1
                )));
            }
            let (u, residual) = rec.solve(&b);
            if !(u.iter().all(|v| v.is_finite()) && residual.is_finite()) {
                return Err(err(format!(
                    "data row {} ({axis} = {xv}): the least-squares motion is not finite",
                    row + 1
                )));
            }
            solved.push((u, residual));
        }
        out.push(if complex {
            let (re, im) = (solved[0], solved[1]);
            Sample {
                t_s: None,
                freq_hz: Some(xv),
                u: None,
                u_re: Some(re.0),
                u_im: Some(im.0),
                residual_m: (re.1 * re.1 + im.1 * im.1).sqrt(),
            }
        } else {
            Sample {
                t_s: Some(xv),
                freq_hz: None,
                u: Some(solved[0].0),
                u_re: None,
                u_im: None,
                residual_m: solved[0].1,
            }
        });
    }
    Ok(out)
}
