//! The calibration's report from its fit: standard errors from the Jacobian J of the weighted
//! residuals in p at the optimum, cov = s^2 (J^T J)^-1 with s^2 = cost / (m - n); the
//! correlations, with a warning where two keys exceed 0.95 in magnitude or a key sits on a
//! bound (held there for the uncertainty: the covariance is that of the free keys); the residual per frequency and their RMS; the keys as a scenario fragment.

use super::fit::Fit;
use super::levmar::{jacobian, relative_step};
use super::problem::{wrap_rad, Problem};
use super::{Calibration, Parameter, Residual, StudyError};
use nalgebra::{Complex, DMatrix, DVector};

/// The report of `fit`.
pub(super) fn summarize(problem: &Problem, fit: &Fit) -> Result<Calibration, StudyError> {
    let (spec, data) = (problem.spec, problem.data);
    let h = problem
        .model(&fit.p)
        .map_err(|e| StudyError::Failed(e.to_string()))?;
    let jac = jacobian(
        &mut |q: &DVector<f64>| problem.residuals_at(q.as_slice()),
        &DVector::from_vec(fit.p.clone()),
        &problem.residuals(&h),
        relative_step,
    )
    .ok_or_else(|| StudyError::Failed("the model fails next to the fit".into()))?;
    let mut warnings = Vec::new();
    let (std_errors, correlation) = uncertainty(problem, fit, &jac, &mut warnings);
    let parameters = parameters(problem, fit, &std_errors, &mut warnings);
    let residuals = residual_rows(problem, &h);
    let rms = |v: &mut dyn Iterator<Item = f64>| {
        let v: Vec<f64> = v.collect();
        (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt()
    };
    Ok(Calibration {
        scenario: problem.set.file.clone(),
        data: data.file.clone(),
        quantity: spec.quantity.as_str(),
        quantity_label: spec.quantity.label(),
        fragment: fragment(&parameters),
        parameters,
        correlation,
        residual_rms_db: rms(&mut residuals.iter().map(|r| r.residual_db)),
        phase_residual_rms_deg: data
            .phase_deg
            .as_ref()
            .map(|_| rms(&mut residuals.iter().filter_map(|r| r.phase_residual_deg))),
        iterations: fit.best.iterations,
        starts: fit.starts,
        starts_at_best: fit.starts_at_best,
        residuals,
        warnings,
    })
}

/// The standard errors and the correlation matrix (None where J^T J is singular), with the
/// warnings about keys the data cannot tell apart.
///
/// A key on a bound is an active constraint, not an estimate: it is held there, its column
/// leaves J, and the covariance is that of the free keys, cov = s^2 (J_f^T J_f)^-1 with
/// s^2 = cost / (m - n_f). The held key has no standard error, and its row and column of the
/// correlation matrix are 0 off the diagonal (1 on it).
fn uncertainty(
    problem: &Problem,
    fit: &Fit,
    jac: &DMatrix<f64>,
    warnings: &mut Vec<String>,
) -> (Vec<Option<f64>>, Option<Vec<Vec<f64>>>) {
    let (m, n) = (problem.residual_count(), problem.keys().len());
    let free: Vec<usize> = (0..n)
        .filter(|&i| !problem.coords[i].at_bound(fit.p[i]))
        .collect();
    let nf = free.len();
    if nf == 0 || m <= nf {
        return (vec![None; n], None);
    }
    let s2 = fit.best.cost / (m - nf) as f64;
    let jf = jac.select_columns(free.iter());
    let cov = (jf.transpose() * &jf)
        .try_inverse()
        .filter(|c| c.iter().all(|v| v.is_finite()));
    let Some(c) = cov.filter(|c| (0..nf).all(|i| c[(i, i)] > 0.0)) else {
        warnings.push(
            "the keys cannot be told apart by these data (J^T J is singular): no standard errors"
                .into(),
        );
        return (vec![None; n], None);
    };
    let slot = |i: usize| free.iter().position(|&f| f == i);
    let se: Vec<Option<f64>> = (0..n)
        .map(|i| slot(i).map(|a| (s2 * c[(a, a)]).sqrt()))
        .collect();
    let corr: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| match (slot(i), slot(j)) {
                    (Some(a), Some(b)) => c[(a, b)] / (c[(a, a)] * c[(b, b)]).sqrt(),
                    _ if i == j => 1.0,
                    _ => 0.0,
                })
                .collect()
        })
        .collect();
    let keys = problem.keys();
    for i in 0..n {
        for j in i + 1..n {
            if corr[i][j].abs() > 0.95 {
                warnings.push(format!(
                    "`{}` and `{}` cannot be told apart by these data (correlation {:.3}): they act nearly as one combination",
                    keys[i].key, keys[j].key, corr[i][j]
                ));
            }
        }
    }
    (se, Some(corr))
}

/// The fitted keys, with a warning for each that sits on a bound.
fn parameters(
    problem: &Problem,
    fit: &Fit,
    std_errors: &[Option<f64>],
    warnings: &mut Vec<String>,
) -> Vec<Parameter> {
    problem
        .keys()
        .iter()
        .zip(&problem.coords)
        .zip(fit.p.iter().zip(std_errors))
        .map(|((k, c), (&v, se))| {
            let at_bound = c.at_bound(v);
            if at_bound {
                warnings.push(format!(
                    "`{}` = {v:e} sits on its bound [{}, {}]: widen the bounds or fix the key (held there for the standard errors)",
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
        .collect()
}

/// The fit at each frequency of the band.
fn residual_rows(problem: &Problem, h: &[Complex<f64>]) -> Vec<Residual> {
    let data = problem.data;
    problem
        .rows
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
        .collect()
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
