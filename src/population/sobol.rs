//! Variance-based sensitivities: first-order and total Sobol indices from the Saltelli
//! design. With N points of two independent matrices A and B (d columns each) and AB_i, A with
//! its column i from B, and f the result at each row:
//! - first order (Saltelli et al. 2010): S_i = mean((f(B) - f_0) (f(AB_i) - f(A))) / V, with
//!   f(B) centred on the mean f_0 (the same expectation, a smaller variance);
//! - total (Jansen 1999): ST_i = mean((f(A) - f(AB_i))^2) / (2 V);
//!
//! with V the variance of f over A and B together. Confidence intervals are the 2.5 and 97.5
//! percentiles over bootstrap resamples of the N rows (seeded). The indices assume
//! independent inputs.

use super::sampler::uniform;
use serde::Serialize;

/// An index with its 95 % bootstrap interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Index {
    /// The estimate.
    pub value: f64,
    /// 2.5 % bootstrap percentile.
    pub low: f64,
    /// 97.5 % bootstrap percentile.
    pub high: f64,
}

/// The indices of one result for one key.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Indices {
    /// First-order index S_i.
    pub first_order: Index,
    /// Total index ST_i.
    pub total: Index,
}

fn variance(a: &[f64], b: &[f64], rows: &[usize]) -> f64 {
    let n = 2.0 * rows.len() as f64;
    let mean = rows.iter().map(|&j| a[j] + b[j]).sum::<f64>() / n;
    rows.iter()
        .map(|&j| (a[j] - mean).powi(2) + (b[j] - mean).powi(2))
        .sum::<f64>()
        / (n - 1.0)
}

fn estimates(fa: &[f64], fb: &[f64], fab: &[f64], rows: &[usize]) -> (f64, f64) {
    let v = variance(fa, fb, rows);
    if v <= 0.0 || !v.is_finite() {
        return (0.0, 0.0);
    }
    let n = rows.len() as f64;
    // f(B) centred on the mean: the same expectation (f(AB_i) - f(A) has mean 0), far less
    // variance when the result's mean is large against its spread (a level in dB).
    let mean = rows.iter().map(|&j| fa[j] + fb[j]).sum::<f64>() / (2.0 * n);
    let s1 = rows
        .iter()
        .map(|&j| (fb[j] - mean) * (fab[j] - fa[j]))
        .sum::<f64>()
        / n
        / v;
    let st = rows.iter().map(|&j| (fa[j] - fab[j]).powi(2)).sum::<f64>() / (2.0 * n) / v;
    (s1, st)
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    super::stats::percentile_sorted(sorted, p)
}

/// The indices of key i from f(A), f(B) and f(AB_i) (N values each), with `bootstrap`
/// resamples seeded by `seed`.
pub fn indices(fa: &[f64], fb: &[f64], fab: &[f64], bootstrap: usize, seed: u64) -> Indices {
    let n = fa.len();
    let all: Vec<usize> = (0..n).collect();
    let (s1, st) = estimates(fa, fb, fab, &all);
    let mut b1 = Vec::with_capacity(bootstrap);
    let mut bt = Vec::with_capacity(bootstrap);
    for r in 0..bootstrap {
        let rows: Vec<usize> = (0..n)
            .map(|j| ((uniform(seed, r as u64, j as u64) * n as f64) as usize).min(n - 1))
            .collect();
        let (a, b) = estimates(fa, fb, fab, &rows);
        b1.push(a);
        bt.push(b);
    }
    b1.sort_by(f64::total_cmp);
    bt.sort_by(f64::total_cmp);
    let ci = |v: f64, s: &[f64]| Index {
        value: v,
        low: if s.is_empty() { v } else { percentile(s, 2.5) },
        high: if s.is_empty() { v } else { percentile(s, 97.5) },
    };
    Indices {
        first_order: ci(s1, &b1),
        total: ci(st, &bt),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::population::sampler::{points, Sampler};
    use std::f64::consts::PI;

    /// Ishigami: f = sin x1 + 7 sin^2 x2 + 0.1 x3^4 sin x1, x_k uniform on [-pi, pi].
    fn ishigami(x: &[f64]) -> f64 {
        x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin()
    }

    #[test]
    fn the_ishigami_function_gives_its_known_indices() {
        // Known values (Ishigami & Homma 1990; Saltelli et al. 2008): S1 = 0.314, 0.442, 0;
        // ST = 0.558, 0.442, 0.244.
        let n = 1 << 14;
        let u = points(Sampler::Sobol, n, 6, 42);
        let x = |row: &[f64]| row.iter().map(|v| -PI + 2.0 * PI * v).collect::<Vec<f64>>();
        let a: Vec<Vec<f64>> = u.iter().map(|r| x(&r[..3])).collect();
        let b: Vec<Vec<f64>> = u.iter().map(|r| x(&r[3..])).collect();
        let fa: Vec<f64> = a.iter().map(|r| ishigami(r)).collect();
        let fb: Vec<f64> = b.iter().map(|r| ishigami(r)).collect();
        let want = [(0.314, 0.558), (0.442, 0.442), (0.0, 0.244)];
        for (i, (s1, st)) in want.into_iter().enumerate() {
            let fab: Vec<f64> = a
                .iter()
                .zip(&b)
                .map(|(ra, rb)| {
                    let mut r = ra.clone();
                    r[i] = rb[i];
                    ishigami(&r)
                })
                .collect();
            let ix = indices(&fa, &fb, &fab, 100, 1);
            assert!(
                (ix.first_order.value - s1).abs() < 0.02,
                "S{} = {:?}",
                i + 1,
                ix.first_order
            );
            assert!(
                (ix.total.value - st).abs() < 0.02,
                "ST{} = {:?}",
                i + 1,
                ix.total
            );
            assert!(
                ix.first_order.low <= ix.first_order.value
                    && ix.first_order.value <= ix.first_order.high
            );
            // The interval holds the known value (bootstrap of a converged estimate).
            assert!(
                ix.total.low - 0.01 <= st && st <= ix.total.high + 0.01,
                "{:?}",
                ix.total
            );
        }
    }
}
