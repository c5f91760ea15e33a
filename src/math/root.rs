//! Safeguarded Newton iteration for a scalar monotone equation f(x) = 0.

/// Why a root could not be found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RootError {
    /// f did not change sign on the widened search interval.
    #[error("no sign change of the residual found up to x = {upper:e}")]
    NotBracketed {
        /// Largest abscissa tried.
        upper: f64,
    },
    /// The iteration did not converge.
    #[error("no convergence after {iterations} iterations (residual {residual:e})")]
    NoConvergence {
        /// Iterations taken.
        iterations: usize,
        /// Residual at the last iterate.
        residual: f64,
    },
}

/// Solves f(x) = 0 for x >= `lo`, where f(lo) < 0 and f increases.
///
/// The upper bracket starts at `hi_guess` and is doubled until f(hi) > 0 (at most 60 times).
/// Each step is Newton's x - f/f'; a step that leaves the bracket, or a non-positive f', is
/// replaced by bisection (the bracketing fallback). Stops when |dx| <= `x_tol`.
pub fn newton_bracketed(
    f: impl Fn(f64) -> (f64, f64),
    lo: f64,
    hi_guess: f64,
    x_tol: f64,
) -> Result<f64, RootError> {
    let mut a = lo;
    let mut b = hi_guess.max(lo + x_tol);
    let mut tries = 0;
    while f(b).0 <= 0.0 {
        a = b;
        b = lo + 2.0 * (b - lo);
        tries += 1;
        if tries > 60 || !b.is_finite() {
            return Err(RootError::NotBracketed { upper: b });
        }
    }
    let mut x = 0.5 * (a + b);
    for _ in 0..200 {
        let (fx, dfx) = f(x);
        if fx == 0.0 {
            return Ok(x);
        }
        if fx < 0.0 {
            a = x;
        } else {
            b = x;
        }
        let newton = x - fx / dfx;
        let next = if dfx > 0.0 && newton > a && newton < b {
            newton
        } else {
            0.5 * (a + b)
        };
        let dx = (next - x).abs();
        x = next;
        if dx <= x_tol || (b - a) <= x_tol {
            return Ok(x);
        }
    }
    Err(RootError::NoConvergence {
        iterations: 200,
        residual: f(x).0,
    })
}

/// The first point where f changes sign on \[a, b\], with f(a) >= 0 > f(b), by the Illinois
/// variant of regula falsi (superlinear, always bracketed). Returns the end b' of the final
/// bracket, where f(b') < 0, once b' - a' <= `x_tol`: the crossing lies in \[b' - x_tol, b'\].
pub fn illinois_crossing(mut f: impl FnMut(f64) -> f64, a: f64, b: f64, x_tol: f64) -> f64 {
    let (mut a, mut b) = (a, b);
    let (mut fa, mut fb) = (f(a), f(b));
    if fa < 0.0 {
        return a;
    }
    let mut side = 0;
    for _ in 0..200 {
        if b - a <= x_tol {
            break;
        }
        let mut c = (a * fb - b * fa) / (fb - fa);
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
        }
        let fc = f(c);
        if fc < 0.0 {
            b = c;
            fb = fc;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            fa = fc;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_a_cube_root() {
        let x = newton_bracketed(|x| (x * x * x - 27.0, 3.0 * x * x), 0.0, 1e-3, 1e-14).unwrap();
        assert!((x - 3.0).abs() < 1e-12);
    }

    #[test]
    fn survives_a_flat_derivative() {
        // f' = 0 at the start: Newton alone would fail, bisection carries it.
        let x = newton_bracketed(|x| (x.powi(3) - 1e-9, 3.0 * x * x), 0.0, 1.0, 1e-15).unwrap();
        assert!((x - 1e-3).abs() < 1e-12);
    }

    #[test]
    fn illinois_brackets_the_first_crossing_tightly() {
        let t = illinois_crossing(|t| (1.0 - t * t).cbrt(), 0.0, 3.0, 1e-13);
        assert!(t >= 1.0 && t - 1.0 <= 1e-13, "{t}");
    }

    #[test]
    fn reports_a_missing_root() {
        assert!(matches!(
            newton_bracketed(|_| (-1.0, 0.0), 0.0, 1.0, 1e-9),
            Err(RootError::NotBracketed { .. })
        ));
    }
}
