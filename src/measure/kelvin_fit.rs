//! Kelvin parameters from a step-and-hold indentation record (Section 3, Eq. 4-7).
//!
//! The record (columns `t_s, y_m, f_n`) holds displacement steps: a ramp, then a hold. Ramps
//! are the samples where |dy/dt| exceeds a tenth of its largest value; a step is a ramp and
//! the hold up to the next ramp (at least 1 s). Over each step k, from its ramp start t_0 with
//! the force F_0 left by the earlier (relaxed) steps, the per-step Kelvin law is fitted:
//!
//! F(t) = F_0 + c1 (y(t) - y(t_0)) + q(t),   q' = c2 y' - q / tau,   q(t_0) = 0,
//!
//! integrated exactly for the measured, piecewise-linear y(t):
//! q(t + h) = q(t) e^(-h/tau) + c2 (dy/h) tau (1 - e^(-h/tau)). Modelling the ramp matters: at
//! 50 um/s a 20 um ramp lasts 0.4 s, about tau, and a fit of Eq. 6 from the end of the ramp
//! would miss a third of c2. The parameters (c1, c2, ln tau) are found by Levenberg-Marquardt
//! (crate `levenberg-marquardt`); d2 = c2 tau (Eq. 7). The step's displacement is the mean
//! y over its hold. Over the steps, c1, c2 and d2 are fitted by least-squares polynomials of
//! degree 3 (fewer with fewer steps) over displacement, as in Fig. 4.

use super::table::{MeasureError, Table};
use crate::math::poly::Poly;
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra034 as na;
use serde::Serialize;

/// One fitted step (the `--json` contract).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct StepFit {
    /// Displacement of the hold \[m\].
    pub y_m: f64,
    /// c1 \[N/m\].
    pub c1_n_per_m: f64,
    /// c2 \[N/m\].
    pub c2_n_per_m: f64,
    /// d2 = c2 tau \[N s/m\] (absent where the relaxation is not resolved).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub d2_ns_per_m: Option<f64>,
    /// tau \[s\] (absent where the relaxation is not resolved).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tau_s: Option<f64>,
    /// Standard error of c1 \[N/m\], from the Jacobian at the optimum.
    pub c1_std_error_n_per_m: f64,
    /// Standard error of c2 \[N/m\] (absent where the relaxation is not resolved: c2 is then
    /// 0 by the purely elastic fit).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub c2_std_error_n_per_m: Option<f64>,
    /// Standard error of tau \[s\] (where resolved).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tau_std_error_s: Option<f64>,
    /// Standard error of d2 \[N s/m\] (where resolved).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub d2_std_error_ns_per_m: Option<f64>,
    /// RMS of the residual over the step \[N\].
    pub rms_residual_n: f64,
    /// Start of the ramp \[s\].
    pub t_start_s: f64,
    /// End of the hold \[s\].
    pub t_end_s: f64,
    /// Force left by the earlier steps at the ramp start \[N\].
    pub f0_n: f64,
}

/// The polynomials over displacement (ascending powers of y, SI).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Polynomials {
    /// c1(y) \[N/m\].
    pub c1: Vec<f64>,
    /// c2(y) \[N/m\].
    pub c2: Vec<f64>,
    /// d2(y) \[N s/m\].
    pub d2: Vec<f64>,
}

/// The whole fit.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct KelvinFit {
    /// Per step.
    pub steps: Vec<StepFit>,
    /// Over displacement (of the steps whose relaxation is resolved).
    pub polynomials: Polynomials,
    /// What the data cannot determine, in words (empty when everything is).
    pub warnings: Vec<String>,
}

/// The purely elastic fit of a step, F - F_0 = c1 (y - y_0) by least squares: (c1, its
/// standard error, the RMS residual) \[N/m, N/m, N\].
fn elastic_fit(t: &[f64], y: &[f64], f: &[f64], f0: f64) -> (f64, f64, f64) {
    let dy: Vec<f64> = y.iter().map(|v| v - y[0]).collect();
    let sxx: f64 = dy.iter().map(|d| d * d).sum();
    let sxy: f64 = dy.iter().zip(f).map(|(d, fv)| d * (fv - f0)).sum();
    let c1 = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    let ssr: f64 = dy
        .iter()
        .zip(f)
        .map(|(d, fv)| (fv - f0 - c1 * d).powi(2))
        .sum();
    let n = t.len().max(2);
    let s2 = ssr / (n - 1) as f64;
    let se = if sxx > 0.0 { (s2 / sxx).sqrt() } else { 0.0 };
    (c1, se, (ssr / n as f64).sqrt())
}

/// Standard errors of (c1, c2, ln tau) from the Jacobian J and the residuals r at the
/// optimum: cov = s^2 (J^T J)^-1 with s^2 = |r|^2 / (n - 3); `None` where J^T J is singular
/// (a parameter the data cannot determine).
fn std_errors(
    j: &na::OMatrix<f64, na::Dyn, na::U3>,
    r: &na::DVector<f64>,
) -> Option<na::Matrix3<f64>> {
    let n = r.len();
    if n <= 3 {
        return None;
    }
    let s2 = r.norm_squared() / (n - 3) as f64;
    let jtj = j.transpose() * j;
    jtj.try_inverse()
        .map(|inv| inv * s2)
        .filter(|c| c.iter().all(|v| v.is_finite()))
}

/// A record: time \[s\], displacement \[m\], force \[N\].
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// File, for messages.
    pub file: String,
    /// t \[s\], strictly increasing.
    pub t_s: Vec<f64>,
    /// y \[m\].
    pub y_m: Vec<f64>,
    /// F \[N\].
    pub f_n: Vec<f64>,
}

impl Record {
    /// The record of a table with columns `t_s, y_m, f_n`; time must increase strictly.
    pub fn from_table(t: &Table) -> Result<Self, MeasureError> {
        let (ts, ys, fs) = (t.column("t_s")?, t.column("y_m")?, t.column("f_n")?);
        if let Some(i) = ts.windows(2).position(|w| w[1] <= w[0]) {
            return Err(MeasureError {
                file: t.file.clone(),
                message: format!(
                    "column `t_s`: time does not increase at data row {} ({} s after {} s); a record must be in time order without repeats",
                    i + 2,
                    ts[i + 1],
                    ts[i]
                ),
            });
        }
        Ok(Self {
            file: t.file.clone(),
            t_s: ts.to_vec(),
            y_m: ys.to_vec(),
            f_n: fs.to_vec(),
        })
    }
}

/// The median of `v` (NaN-free), 0 for an empty slice.
fn median(v: &[f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let mut w = v.to_vec();
    w.sort_by(f64::total_cmp);
    let m = w.len() / 2;
    if w.len() % 2 == 1 {
        w[m]
    } else {
        0.5 * (w[m - 1] + w[m])
    }
}

/// Ramps of the displacement as (first sample, one past the last sample), found robustly:
/// the record is reduced to block medians on a grid of at most 100 Hz (outliers vanish in
/// the medians), the level change over 0.1 s is compared with its own noise (8 robust
/// standard deviations, from the median absolute deviation, or 2 % of the range), and a run of
/// changes counts as a ramp only if the level after it differs from the level before by more
/// than that threshold (a spike goes up and comes back). A ramp's range starts a little before
/// the motion and ends a little after it.
fn find_ramps(r: &Record) -> Vec<(usize, usize)> {
    let n = r.t_s.len();
    let dts: Vec<f64> = r.t_s.windows(2).map(|w| w[1] - w[0]).collect();
    let dt = median(&dts);
    let b = ((0.01 / dt).round() as usize).max(1);
    let z: Vec<f64> = r.y_m.chunks(b).map(median).collect();
    let lag = ((0.1 / (dt * b as f64)).round() as usize).max(1);
    if z.len() <= lag + 1 {
        return Vec::new();
    }
    let d: Vec<f64> = (0..z.len() - lag).map(|i| z[i + lag] - z[i]).collect();
    let md = median(&d);
    let sigma = 1.4826 * median(&d.iter().map(|x| (x - md).abs()).collect::<Vec<_>>());
    let mut sorted = z.clone();
    sorted.sort_by(f64::total_cmp);
    let range = sorted[sorted.len() * 99 / 100] - sorted[sorted.len() / 100];
    let thr = (8.0 * sigma).max(0.02 * range);
    if thr.is_nan() || thr <= 0.0 {
        return Vec::new();
    }
    // Runs of blocks in motion: [i, i + lag] for every |d_i| above the threshold.
    let mut moving = vec![false; z.len()];
    for (i, x) in d.iter().enumerate() {
        if x.abs() > thr {
            for m in moving.iter_mut().skip(i).take(lag + 1) {
                *m = true;
            }
        }
    }
    let mut ramps = Vec::new();
    let mut i = 0;
    while i < z.len() {
        if !moving[i] {
            i += 1;
            continue;
        }
        let start = i;
        while i < z.len() && moving[i] {
            i += 1;
        }
        let (before, after) = (z[start.saturating_sub(1)], z[i.min(z.len() - 1)]);
        if (after - before).abs() <= thr {
            continue; // an outlier or a wobble, not a step
        }
        // The run starts before the ramp (by up to 0.1 s, while the old level still holds)
        // and ends after it: the fit starts on the old level and the hold on the new one.
        ramps.push(((start * b).min(n - 1), (i * b).min(n)));
    }
    ramps
}

/// Sample ranges \[ramp start, ramp end, next ramp start) of the steps.
fn find_steps(r: &Record) -> Result<Vec<(usize, usize, usize)>, MeasureError> {
    let err = |m: String| MeasureError {
        file: r.file.clone(),
        message: m,
    };
    let n = r.t_s.len();
    if n < 10 {
        return Err(err(format!(
            "{n} samples are too few for a step-and-hold record"
        )));
    }
    if r.y_m.iter().all(|y| *y == r.y_m[0]) {
        return Err(err("the displacement never changes: no steps".into()));
    }
    let ramps = find_ramps(r);
    let mut steps = Vec::new();
    for (k, &(s, e)) in ramps.iter().enumerate() {
        let next = ramps.get(k + 1).map_or(n, |r| r.0);
        if next <= e {
            continue;
        }
        let hold_s = r.t_s[next - 1] - r.t_s[e.min(n - 1)];
        if hold_s >= 1.0 {
            steps.push((s, e, next));
        }
    }
    if steps.is_empty() {
        return Err(err(
            "no step held for 1 s or more (the protocol: ramps of about 20 um, each held about 30 s)"
                .into(),
        ));
    }
    Ok(steps)
}

/// The per-step model over samples \[a, b): F_0 + c1 (y - y_a) + q.
struct StepProblem<'a> {
    t: &'a [f64],
    y: &'a [f64],
    f: &'a [f64],
    f0: f64,
    p: na::Vector3<f64>,
}

impl StepProblem<'_> {
    fn model(&self, p: &na::Vector3<f64>) -> Vec<f64> {
        let (c1, c2, tau) = (p[0], p[1], p[2].exp());
        let mut q = 0.0;
        let mut out = Vec::with_capacity(self.t.len());
        out.push(self.f0);
        for i in 1..self.t.len() {
            let h = self.t[i] - self.t[i - 1];
            let e = (-h / tau).exp();
            q = q * e + c2 * (self.y[i] - self.y[i - 1]) / h * tau * (1.0 - e);
            out.push(self.f0 + c1 * (self.y[i] - self.y[0]) + q);
        }
        out
    }
}

impl LeastSquaresProblem<f64, na::Dyn, na::U3> for StepProblem<'_> {
    type ResidualStorage = na::storage::Owned<f64, na::Dyn>;
    type JacobianStorage = na::storage::Owned<f64, na::Dyn, na::U3>;
    type ParameterStorage = na::storage::Owned<f64, na::U3>;

    fn set_params(&mut self, x: &na::Vector3<f64>) {
        self.p = *x;
    }
    fn params(&self) -> na::Vector3<f64> {
        self.p
    }
    fn residuals(&self) -> Option<na::DVector<f64>> {
        let m = self.model(&self.p);
        Some(na::DVector::from_iterator(
            m.len(),
            m.iter().zip(self.f).map(|(a, b)| a - b),
        ))
    }
    fn jacobian(&self) -> Option<na::OMatrix<f64, na::Dyn, na::U3>> {
        // Central differences; the model is smooth in (c1, c2, ln tau).
        let n = self.t.len();
        let mut j = na::OMatrix::<f64, na::Dyn, na::U3>::zeros(n);
        for k in 0..3 {
            let h = 1e-6 * self.p[k].abs().max(1e-3);
            let (mut pp, mut pm) = (self.p, self.p);
            pp[k] += h;
            pm[k] -= h;
            let (a, b) = (self.model(&pp), self.model(&pm));
            for i in 0..n {
                j[(i, k)] = (a[i] - b[i]) / (2.0 * h);
            }
        }
        Some(j)
    }
}

/// Fits every step of `r` (each from the force the earlier ones left) and the polynomials
/// over displacement.
pub fn fit(r: &Record) -> Result<KelvinFit, MeasureError> {
    let mut steps = Vec::new();
    let mut warnings = Vec::new();
    let mut f_before = None;
    for (s, e, next) in find_steps(r)? {
        let k = steps.len() + 1;
        if let Some(step) = fit_step(r, (s, e, next), f_before, k, &mut warnings)? {
            steps.push(step);
            f_before = Some(relaxed_force(r, s, next));
        }
    }
    if steps.is_empty() {
        return Err(MeasureError {
            file: r.file.clone(),
            message: "no step with a displacement change".into(),
        });
    }
    let polynomials = polynomials(&steps);
    Ok(KelvinFit {
        steps,
        polynomials,
        warnings,
    })
}

/// Fits step `k` of `r`, samples s (ramp start) to e (hold start) to next (the next step):
/// the Kelvin branch where its relaxation is resolved, else a spring (warned in `warnings`).
/// None where the step does not move. `f_before` is the force the earlier steps left \[N\].
fn fit_step(
    r: &Record,
    (s, e, next): (usize, usize, usize),
    f_before: Option<f64>,
    k: usize,
    warnings: &mut Vec<String>,
) -> Result<Option<StepFit>, MeasureError> {
    let err = |m: String| MeasureError {
        file: r.file.clone(),
        message: m,
    };
    let (t, y, f) = (&r.t_s[s..next], &r.y_m[s..next], &r.f_n[s..next]);
    // The force the earlier steps left: the mean over the last second before the ramp (or
    // the first sample), their branches relaxed by then.
    let f0 = f_before.unwrap_or(f[0]);
    let dy = r.y_m[next - 1] - r.y_m[s];
    if dy.abs() < f64::EPSILON {
        return Ok(None);
    }
    let hold_from = e.min(next - 1);
    let problem = StepProblem {
        t,
        y,
        f,
        f0,
        p: start(f0, f[f.len() - 1], r.f_n[hold_from], dy),
    };
    let (solved, report) = LevenbergMarquardt::new().minimize(problem);
    if !report.termination.was_successful() {
        return Err(err(format!(
            "the fit of the step at {:.3} s did not converge ({:?})",
            r.t_s[s], report.termination
        )));
    }
    let res = solved.residuals().expect("residuals");
    let rms = (res.iter().map(|x| x * x).sum::<f64>() / res.len() as f64).sqrt();
    let (c1, c2, tau) = (solved.p[0], solved.p[1], solved.p[2].exp());
    let y_hold = r.y_m[hold_from..next].iter().sum::<f64>() / (next - hold_from) as f64;
    let cov = std_errors(&solved.jacobian().expect("jacobian"), &res);
    let se = |i: usize| cov.map(|c| c[(i, i)].max(0.0).sqrt());
    let dt = (r.t_s[next - 1] - r.t_s[s]) / (next - s - 1).max(1) as f64;
    let hold_s = r.t_s[next - 1] - r.t_s[hold_from];
    let resolved = resolved(c2, tau, [se(0), se(1), se(2)], dt, hold_s);
    // Without a resolved relaxation the step is purely elastic: F - F_0 = c1 (y - y_0).
    let (c1, se_c1, rms) = if resolved {
        (c1, se(0).expect("resolved"), rms)
    } else {
        warnings.push(format!(
            "step {k} at {:.3} s: no relaxation resolved (c2 = {c2:.3e} N/m, tau = {tau:.3e} s against samples {dt:.2e} s apart and a {hold_s:.1} s hold): the step is fitted as a spring; c2 = 0, tau and d2 are undetermined and left out",
            r.t_s[s]
        ));
        elastic_fit(t, y, f, f0)
    };
    // An indented membrane is stiffer the more it is pressed: a stiffness that is not
    // positive (within its error or not) is no Kelvin step, and never goes into a fragment.
    if c1 <= 0.0 || (resolved && c2 <= 0.0) {
        return Err(err(format!(
            "step {k} at {:.3} s: c1 = {c1:.4e} +- {se_c1:.2e} N/m, c2 = {c2:.4e} N/m is not physical (the stiffnesses of an indented membrane are > 0): the record does not hold step-and-hold indentations the fit can resolve",
            r.t_s[s]
        )));
    }
    let c2 = if resolved { c2 } else { 0.0 };
    let var_d2 = cov.map(|c| tau * tau * (c[(1, 1)] + c2 * c2 * c[(2, 2)] + 2.0 * c2 * c[(1, 2)]));
    Ok(Some(StepFit {
        y_m: y_hold,
        c1_n_per_m: c1,
        c2_n_per_m: c2,
        d2_ns_per_m: resolved.then_some(c2 * tau),
        tau_s: resolved.then_some(tau),
        c1_std_error_n_per_m: se_c1,
        c2_std_error_n_per_m: se(1).filter(|_| resolved),
        tau_std_error_s: se(2).filter(|_| resolved).map(|e| tau * e),
        d2_std_error_ns_per_m: var_d2.filter(|_| resolved).map(|v| v.max(0.0).sqrt()),
        rms_residual_n: rms,
        t_start_s: r.t_s[s],
        t_end_s: r.t_s[next - 1],
        f0_n: f0,
    }))
}

/// The fit's start (c1, c2, ln tau) of a step of `dy` \[m\] from the force `f0` to its peak
/// `f_peak` and its end `f_end` \[N\]: c1 the relaxed stiffness, c2 1.5 times the relaxing
/// part (at least 1e-3 c1), tau 0.5 s.
fn start(f0: f64, f_end: f64, f_peak: f64, dy: f64) -> na::Vector3<f64> {
    let c1_0 = (f_end - f0) / dy;
    let c2_0 = ((f_peak - f_end) / dy * 1.5).max(1e-3 * c1_0.abs().max(1e-9));
    na::Vector3::new(c1_0, c2_0, 0.5f64.ln())
}

/// Whether a step's relaxation is resolved: c2 stands out of its error (3 standard errors),
/// tau lies between two sample intervals `dt` and the hold `hold_s` \[s\], and ln tau is known
/// within 0.5. `se` are the standard errors of c1, c2 and ln tau (None where J^T J is
/// singular).
fn resolved(c2: f64, tau: f64, se: [Option<f64>; 3], dt: f64, hold_s: f64) -> bool {
    match se {
        [Some(_), Some(e2), Some(el)] => {
            c2 > 3.0 * e2 && tau > 2.0 * dt && tau < hold_s && el < 0.5
        }
        _ => false,
    }
}

/// The relaxed force of a step: the mean over the last second of its hold \[N\].
fn relaxed_force(r: &Record, s: usize, next: usize) -> f64 {
    let t_last = r.t_s[next - 1];
    let tail: Vec<f64> = (s..next)
        .filter(|&i| r.t_s[i] >= t_last - 1.0)
        .map(|i| r.f_n[i])
        .collect();
    tail.iter().sum::<f64>() / tail.len() as f64
}

/// The polynomials over displacement of the steps with a resolved relaxation (degree up to 3,
/// below their count).
fn polynomials(steps: &[StepFit]) -> Polynomials {
    let ok: Vec<&StepFit> = steps.iter().filter(|s| s.d2_ns_per_m.is_some()).collect();
    let ys: Vec<f64> = ok.iter().map(|s| s.y_m).collect();
    let degree = 3.min(ok.len().saturating_sub(1));
    let poly = |v: Vec<f64>| -> Vec<f64> {
        Poly::fit(&ys, &v, degree).map_or_else(Vec::new, |p| p.coeffs.clone())
    };
    Polynomials {
        c1: poly(ok.iter().map(|s| s.c1_n_per_m).collect()),
        c2: poly(ok.iter().map(|s| s.c2_n_per_m).collect()),
        d2: poly(ok.iter().filter_map(|s| s.d2_ns_per_m).collect()),
    }
}

/// The fitted force at the record's samples, step by step: (t \[s\], F \[N\]).
pub fn fitted_force(r: &Record, fit: &KelvinFit) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for st in &fit.steps {
        let idx: Vec<usize> = (0..r.t_s.len())
            .filter(|&i| r.t_s[i] >= st.t_start_s && r.t_s[i] <= st.t_end_s)
            .collect();
        let (a, b) = (idx[0], idx[idx.len() - 1] + 1);
        let p = StepProblem {
            t: &r.t_s[a..b],
            y: &r.y_m[a..b],
            f: &r.f_n[a..b],
            f0: st.f0_n,
            // An unresolved relaxation is drawn without its branch.
            p: match st.tau_s {
                Some(tau) => na::Vector3::new(st.c1_n_per_m, st.c2_n_per_m, tau.ln()),
                None => na::Vector3::new(st.c1_n_per_m, 0.0, 0.0),
            },
        };
        out.extend(r.t_s[a..b].iter().copied().zip(p.model(&p.p)));
    }
    out
}

/// A scenario fragment that rwsim loads: the steps as the RWM's table (only when every step's
/// relaxation is resolved: the membrane law needs d2 > 0 at each step).
pub fn scenario_fragment(fit: &KelvinFit) -> String {
    if let Some(k) = fit.steps.iter().position(|s| s.d2_ns_per_m.is_none()) {
        return format!(
            "# no scenario fragment: step {} has no resolved relaxation (see the warnings); the RWM table needs c1, c2 and d2 at every step\n",
            k + 1
        );
    }
    let list = |f: &dyn Fn(&StepFit) -> f64| {
        fit.steps
            .iter()
            .map(|s| format!("{:e}", f(s)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    format!(
        "# Kelvin parameters fitted by rwsim fit-kelvin (paste into a scenario)\n[rwm]\nstep_y_m = [{}]\nc1_n_per_m = [{}]\nc2_n_per_m = [{}]\nd2_ns_per_m = [{}]\nfit_degree = {}\n",
        list(&|s| s.y_m),
        list(&|s| s.c1_n_per_m),
        list(&|s| s.c2_n_per_m),
        list(&|s| s.d2_ns_per_m.unwrap_or(0.0)),
        3.min(fit.steps.len().saturating_sub(1))
    )
}

/// A row of the table: its name and how to get its value from a step.
type Row = (&'static str, fn(&StepFit) -> Option<f64>);

/// The Table 1 layout.
pub fn table(fit: &KelvinFit) -> String {
    let mut s = format!("{:<10}", "step");
    for k in 1..=fit.steps.len() {
        s += &format!("{k:>10}");
    }
    s += "\n";
    let rows: [Row; 10] = [
        ("y [um]", |s| Some(s.y_m * 1e6)),
        ("c1 [N/m]", |s| Some(s.c1_n_per_m)),
        ("+- c1", |s| Some(s.c1_std_error_n_per_m)),
        ("c2 [N/m]", |s| Some(s.c2_n_per_m)),
        ("+- c2", |s| s.c2_std_error_n_per_m),
        ("d2 [Ns/m]", |s| s.d2_ns_per_m),
        ("+- d2", |s| s.d2_std_error_ns_per_m),
        ("tau [s]", |s| s.tau_s),
        ("+- tau", |s| s.tau_std_error_s),
        ("rms [uN]", |s| Some(s.rms_residual_n * 1e6)),
    ];
    for (name, get) in rows {
        s += &format!("{name:<10}");
        for st in &fit.steps {
            s += &match get(st) {
                Some(v) => format!("{v:>10.3}"),
                None => format!("{:>10}", "-"),
            };
        }
        s += "\n";
    }
    for w in &fit.warnings {
        s += &format!("warning: {w}\n");
    }
    let p = &fit.polynomials;
    s += &format!(
        "polynomials over y [m], ascending powers:\n  c1: {:?}\n  c2: {:?}\n  d2: {:?}\n",
        p.c1, p.c2, p.d2
    );
    s
}
