//! The fit from several starts: the given start, then `starts - 1` Sobol points of the bounds,
//! each minimized by Levenberg-Marquardt in the free coordinates t (p = value(t) stays within
//! the bounds); the lowest cost is kept, and how many starts reached it is counted.
//!
//! A start that ends with keys on a bound is polished: those keys are held there and the
//! others minimized again from where it ended (an active-set step). The bound is a stationary
//! point of p = lo + (hi - lo)(1 + sin t)/2, so J^T J is nearly singular there and the joint
//! iteration stalls before the free keys have converged.

use super::levmar::{self, Minimum};
use super::problem::Problem;
use super::StudyError;
use crate::interrupt::Interrupt;
use crate::population::sampler::{points, Sampler};
use nalgebra::DVector;

/// The best fit.
pub(super) struct Fit {
    /// The keys' fitted values, in their units.
    pub(super) p: Vec<f64>,
    /// Its minimum in the free coordinates.
    pub(super) best: Minimum,
    /// Starts run.
    pub(super) starts: usize,
    /// Starts that reached the best cost (within 1e-6 of it).
    pub(super) starts_at_best: usize,
}

/// The starts: the given one, then points of a Sobol sample of the bounds.
fn starts(problem: &Problem) -> Vec<Vec<f64>> {
    let spec = problem.spec;
    let mut starts: Vec<Vec<f64>> = vec![problem.start()];
    let extra = spec.starts.saturating_sub(1) as usize;
    let pts = points(Sampler::Sobol, extra, problem.keys().len(), spec.seed);
    starts.extend(pts.iter().map(|u| {
        problem
            .coords
            .iter()
            .zip(u)
            .map(|(c, &u)| c.at(u))
            .collect()
    }));
    starts
}

/// Minimizes from every start and keeps the best; `interrupt`, when raised, stops it before
/// the next start.
pub(super) fn fit(problem: &Problem, interrupt: Interrupt<'_>) -> Result<Fit, StudyError> {
    let coords = &problem.coords;
    let value = |t: &DVector<f64>| -> Vec<f64> {
        coords
            .iter()
            .zip(t.iter())
            .map(|(c, &t)| c.value(t))
            .collect()
    };
    let starts = starts(problem);
    let mut best: Option<Minimum> = None;
    let mut finals = Vec::new();
    for (done, s) in starts.iter().enumerate() {
        if interrupt.raised() {
            return Err(StudyError::Interrupted {
                done,
                total: starts.len(),
                units: "starts",
            });
        }
        let t0 = DVector::from_iterator(s.len(), coords.iter().zip(s).map(|(c, &p)| c.free(p)));
        let mut r = |t: &DVector<f64>| problem.residuals_at(&value(t));
        if let Some(mn) = levmar::minimize(&mut r, t0, 200) {
            let mn = polish(problem, mn);
            finals.push(mn.cost);
            if best.as_ref().is_none_or(|b| mn.cost < b.cost) {
                best = Some(mn);
            }
        }
    }
    let best =
        best.ok_or_else(|| StudyError::Failed("no start of the fit could be evaluated".into()))?;
    let starts_at_best = finals
        .iter()
        .filter(|&&c| c <= best.cost * (1.0 + 1e-6) + 1e-300)
        .count();
    Ok(Fit {
        p: value(&best.x),
        best,
        starts: starts.len(),
        starts_at_best,
    })
}

/// `mn` with its keys on a bound held there and the others minimized again, when that lowers
/// the cost; `mn` itself when no key is on a bound (or the polish does not help).
fn polish(problem: &Problem, mn: Minimum) -> Minimum {
    let coords = &problem.coords;
    let p: Vec<f64> = coords
        .iter()
        .zip(mn.x.iter())
        .map(|(c, &t)| c.value(t))
        .collect();
    let free: Vec<usize> = (0..p.len())
        .filter(|&i| !coords[i].at_bound(p[i]))
        .collect();
    if free.len() == p.len() || free.is_empty() {
        return mn;
    }
    let full = |tf: &DVector<f64>| -> Vec<f64> {
        let mut q = p.clone();
        for (&i, &t) in free.iter().zip(tf.iter()) {
            q[i] = coords[i].value(t);
        }
        q
    };
    let t0 = DVector::from_iterator(free.len(), free.iter().map(|&i| mn.x[i]));
    let mut r = |tf: &DVector<f64>| problem.residuals_at(&full(tf));
    match levmar::minimize(&mut r, t0, 200) {
        Some(m) if m.cost < mn.cost => {
            let mut x = mn.x.clone();
            for (&i, &t) in free.iter().zip(m.x.iter()) {
                x[i] = t;
            }
            Minimum {
                x,
                cost: m.cost,
                iterations: mn.iterations + m.iterations,
            }
        }
        _ => mn,
    }
}
