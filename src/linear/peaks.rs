//! Resonances and shoulders of a magnitude curve sampled on a frequency grid.
//!
//! Both work on the log-log curve l(x) = ln|G|, x = ln f.
//! - A resonance is a strict local maximum of l on the grid, refined by the vertex of the
//!   parabola through it and its two neighbours.
//! - A shoulder is a resonance too weak to make a peak: a strict local maximum of the slope
//!   l'(x) (central differences) at which the slope stays negative, i.e. the curve falls,
//!   flattens and falls again. Refined the same way on the slope.

/// Frequencies \[Hz\] of the resonance peaks of `mag` over `freqs_hz` (ascending grid).
pub fn resonances_hz(freqs_hz: &[f64], mag: &[f64]) -> Vec<f64> {
    let x: Vec<f64> = freqs_hz.iter().map(|f| f.ln()).collect();
    let l: Vec<f64> = mag.iter().map(|m| m.ln()).collect();
    local_maxima(&x, &l)
        .into_iter()
        .map(|(xm, _)| xm.exp())
        .collect()
}

/// Frequencies \[Hz\] of the shoulders of `mag` over `freqs_hz`.
pub fn shoulders_hz(freqs_hz: &[f64], mag: &[f64]) -> Vec<f64> {
    let x: Vec<f64> = freqs_hz.iter().map(|f| f.ln()).collect();
    let l: Vec<f64> = mag.iter().map(|m| m.ln()).collect();
    let n = x.len();
    if n < 5 {
        return Vec::new();
    }
    let xs = &x[1..n - 1];
    let slope: Vec<f64> = (1..n - 1)
        .map(|i| (l[i + 1] - l[i - 1]) / (x[i + 1] - x[i - 1]))
        .collect();
    local_maxima(xs, &slope)
        .into_iter()
        .filter(|&(_, s)| s < 0.0)
        .map(|(xm, _)| xm.exp())
        .collect()
}

/// Strict interior local maxima of y over x, each refined by a parabola: (x*, y*).
fn local_maxima(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for i in 1..x.len().saturating_sub(1) {
        if y[i] > y[i - 1] && y[i] > y[i + 1] && y[i].is_finite() {
            out.push(parabola_vertex(
                (x[i - 1], y[i - 1]),
                (x[i], y[i]),
                (x[i + 1], y[i + 1]),
            ));
        }
    }
    out
}

/// Vertex of the parabola through three points (the middle one the largest).
fn parabola_vertex(a: (f64, f64), b: (f64, f64), c: (f64, f64)) -> (f64, f64) {
    let (x0, y0) = a;
    let (x1, y1) = b;
    let (x2, y2) = c;
    let d01 = (y1 - y0) / (x1 - x0);
    let d12 = (y2 - y1) / (x2 - x1);
    let curv = (d12 - d01) / (x2 - x0); // = half the second derivative
    if curv >= 0.0 {
        return b;
    }
    // p(x) = y1 + d (x - x1) + curv (x - x1)^2 with d the slope at x1.
    let d = d01 + curv * (x1 - x0);
    let xv = x1 - d / (2.0 * curv);
    let xv = xv.clamp(x0, x2);
    (xv, y1 + d * (xv - x1) + curv * (xv - x1).powi(2))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| 100.0 * 100f64.powf(i as f64 / (n - 1) as f64))
            .collect()
    }

    #[test]
    fn finds_the_peak_of_a_single_oscillator_between_grid_points() {
        // |1/(k - m w^2 + j w d)| peaks at w = sqrt(k/m - d^2/(2 m^2)).
        let (m, k, d) = (1e-5, 400.0, 1e-4);
        let f = grid(300);
        let mag: Vec<f64> = f
            .iter()
            .map(|&fr| {
                let w = 2.0 * std::f64::consts::PI * fr;
                1.0 / ((k - m * w * w).powi(2) + (w * d).powi(2)).sqrt()
            })
            .collect();
        let peaks = resonances_hz(&f, &mag);
        let exact = (k / m - d * d / (2.0 * m * m)).sqrt() / (2.0 * std::f64::consts::PI);
        assert_eq!(peaks.len(), 1);
        assert!(
            (peaks[0] - exact).abs() / exact < 2e-3,
            "{} vs {exact}",
            peaks[0]
        );
    }

    #[test]
    fn a_flattening_of_a_falling_curve_is_a_shoulder_not_a_peak() {
        // ln|G| = -2 x + 0.3 tanh((x - x0)/0.05): slope -2 + 6 sech^2(...) > 0 -> that would be a
        // peak; use a small bump so the slope stays negative.
        let f = grid(1000);
        let x0 = 2500f64.ln();
        let mag: Vec<f64> = f
            .iter()
            .map(|&fr| {
                let x = fr.ln();
                (-2.0 * x + 0.05 * ((x - x0) / 0.05_f64).tanh()).exp()
            })
            .collect();
        assert!(resonances_hz(&f, &mag).is_empty());
        let s = shoulders_hz(&f, &mag);
        assert_eq!(s.len(), 1);
        assert!((s[0] / 2500.0 - 1.0).abs() < 1e-3, "{s:?}");
    }
}
