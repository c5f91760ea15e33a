//! Lift-off onset (`rwsim liftoff`): per case and frequency, the frequency-domain limit
//! F_e,ad = F_p / |G_F| (Eq. 24) and L_eq,max (Eq. 26) beside the onset amplitude found in the
//! time domain.
//!
//! A trial drives the relaxed equilibrium with the scenario's sine (its ramp, then
//! `analysis.liftoff_periods` periods) at amplitude A with the RWM contact held, and gives the
//! smallest contact force g(A); the housing lifts off within the trial exactly where g < 0
//! ([`super::onset`]). A safeguarded secant iteration from F_e,ad brackets the root of g until
//! the bracket's width is below `analysis.liftoff_tolerance` times its upper end; the onset is
//! its midpoint. Trials integrate
//! with `analysis.liftoff_rtol` and `analysis.liftoff_atol_m` (1e-6, 1e-13 m: the contact force
//! to about 1e-10 N, far below 0.1 % of any preload). The distortion
//! just below and just above are the THD of y_s at the bracket's two ends over the distortion
//! window ([`super::distortion`]): each end's held trial, from its last state with the contact
//! pressed, continued with the contact unilateral for the window's 36 periods (the held trial
//! is the unilateral one until its first lift-off, so below the onset this is the run from the
//! start; above, its lift-offs come as they come from there).

use super::distortion;
use super::distortion::{densely_in, distortion_plan, Window};
use super::parallel::parallel_map;
use super::prepare::{excitation_of, simulate_ear, transient_settings};
use super::shard::Shard;
use super::trial::TrialStop;
use crate::interrupt::Interrupt;
use crate::linear::{level, LinearModel};
use crate::model::Configuration;
use crate::scenario::types::{ExcitationKind, ExcitationSpec};
use crate::scenario::{Case, ScenarioSet};
use crate::statics;
use crate::system::{state, TimeModel};
use crate::transient::{Event, Observer, Sample};
use serde::Serialize;

/// One point (the `--json` contract, plus its index for merging shards).
#[derive(Debug, Clone, Serialize, serde::Deserialize, PartialEq)]
pub struct LiftoffPoint {
    /// Position in the full list of points (case-major, then frequency).
    pub index: usize,
    /// Case label.
    pub label: String,
    /// Preload F_p \[N\].
    pub preload_n: f64,
    /// Frequency \[Hz\].
    pub freq_hz: f64,
    /// F_e,ad from the frequency domain \[N\].
    pub fe_ad_n: f64,
    /// Onset amplitude from the time domain \[N\].
    pub onset_n: f64,
    /// onset_n / fe_ad_n.
    pub ratio: f64,
    /// L_eq,max at freq_hz (Eq. 26) \[dB SPL\].
    pub l_eq_max_db: f64,
    /// Equivalent level of the onset amplitude through the linear stapes transfer \[dB SPL\].
    pub l_eq_onset_db: f64,
    /// THD of y_s just below the onset \[%\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thd_below_percent: Option<f64>,
    /// THD of y_s just above the onset \[%\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thd_above_percent: Option<f64>,
    /// Time-domain runs from the start: the onset search's held trials (the distortion
    /// figures continue the two at the bracket's ends), plus a distortion run of its own for an
    /// end whose trial could not be continued.
    pub trials: usize,
}

/// Why a point failed.
#[derive(Debug, thiserror::Error)]
#[error("case \"{label}\" at {freq_hz} Hz: {message}")]
pub struct LiftoffError {
    /// Position of the point (as [`LiftoffPoint::index`]).
    pub index: usize,
    /// Case label.
    pub label: String,
    /// Frequency \[Hz\].
    pub freq_hz: f64,
    /// Reason.
    pub message: String,
    /// Whether it was stopped by the user (Ctrl-C, SIGTERM) rather than failing.
    pub interrupted: bool,
    /// Whether a trial left the model's validity (a body beyond the niche): the onset lies
    /// where the model does not hold.
    pub beyond_validity: bool,
}

/// A point whose onset lies beyond the model's validity (the `--json` contract): the
/// bisection drove a body more than 1 mm from its equilibrium before the housing lifted off,
/// so the model cannot say where the onset is (a finding, not a failure).
#[derive(Debug, Clone, Serialize, serde::Deserialize, PartialEq)]
pub struct BeyondValidity {
    /// Position of the point.
    pub index: usize,
    /// Case label.
    pub label: String,
    /// Frequency \[Hz\].
    pub freq_hz: f64,
    /// What left the validity, and where.
    pub message: String,
}

impl LiftoffError {
    /// The point as beyond validity, if that is why it has no onset.
    pub fn beyond(&self) -> Option<BeyondValidity> {
        // The report lists these points under "beyond the model's validity": the message
        // says what left it and where, without saying so again.
        self.beyond_validity.then(|| BeyondValidity {
            index: self.index,
            label: self.label.clone(),
            freq_hz: self.freq_hz,
            message: self
                .message
                .strip_prefix(BEYOND)
                .unwrap_or(&self.message)
                .to_string(),
        })
    }
}

/// How a point's error begins when a trial left the model's validity.
const BEYOND: &str = "beyond the model's validity: ";

/// Watches a distortion run: the y_s samples of the distortion window.
struct Watch<'a> {
    interrupt: Interrupt<'a>,
    window: Option<Window>,
    t: Vec<f64>,
    ys: Vec<f64>,
    i_h: f64,
}

impl Observer<{ state::N }> for Watch<'_> {
    fn sample(&mut self, s: &Sample<{ state::N }>) {
        if let (Some(w), Some(k)) = (self.window, s.grid_index) {
            if k >= w.k_start && k < w.k_end {
                self.t.push(s.t_s);
                self.ys.push(s.x[state::CF] / self.i_h);
            }
        }
    }
    fn event(&mut self, _e: &Event) {}
    fn keep_going(&mut self) -> bool {
        !self.interrupt.raised()
    }
}

/// The THD of y_s \[%\] of the unilateral ear (lift-offs as they come) at `amplitude_n`, over
/// the distortion window of a sine `x` ([`distortion_plan`]), at the tolerances of the onset
/// trials (`analysis.liftoff_rtol`, `analysis.liftoff_atol_m`: the THD's relative error there
/// is about 1e-5, docs/PERFORMANCE.md "The default tolerances", far below the digits
/// reported).
///
/// With `resume`, a state of the held trial at this amplitude with the contact still pressed,
/// the run continues from it (the held trial is the unilateral one until its first lift-off;
/// `x` then starts its window at or after the resume time). Without, it runs from the start.
/// Returns the THD (None where the window is not measurable) and whether a new run from the
/// start was needed.
fn distortion_run(
    case: &Case,
    tm: &TimeModel,
    x: &ExcitationSpec,
    amplitude_n: f64,
    resume: Option<super::onset::Resume>,
    interrupt: Interrupt<'_>,
) -> Result<(Option<f64>, bool), TrialStop> {
    let t = &case.scenario.transient;
    let a = &case.scenario.analysis;
    let (m, window) = distortion_plan(t, x);
    if window.is_none() {
        return Ok((None, false));
    }
    let base = crate::transient::Settings {
        rtol: a.liftoff_rtol,
        atol_m: a.liftoff_atol_m,
        ..transient_settings(t, x)
    };
    let settings = densely_in(base, m, window);
    let mut w = Watch {
        interrupt,
        window,
        t: Vec::new(),
        ys: Vec::new(),
        i_h: tm.model.ear.chain.i_h,
    };
    let exc = excitation_of(x, amplitude_n);
    // The continuation serves where the window starts at or after the resume state.
    let resume = resume
        .filter(|r| window.is_some_and(|win| win.k_start as f64 * settings.sample_dt_s >= r.t_s));
    let fresh = resume.is_none();
    let r = match resume {
        Some(r) => {
            let sys = crate::system::Driven::new(tm, &exc, &[]);
            crate::transient::simulate_from(&sys, r.t_s, r.x, r.modes, &settings, &mut w)
        }
        None => simulate_ear(tm, &exc, &settings, &mut w),
    };
    TrialStop::of(r, interrupt)?;
    let thd = window
        .filter(|win| w.t.len() as u64 == win.k_end - win.k_start)
        .and_then(|win| distortion::analyse(&w.t, &w.ys, win.frequency_hz, win.per_period).thd());
    Ok((thd, fresh))
}

/// THD of y_s \[%\] just below and just above the onset (None where not measurable).
type EndsThd = (Option<f64>, Option<f64>);

/// The THD of y_s \[%\] just below and just above the onset: the held trials at the bracket's
/// ends (`held`: each trial's amplitude and resume state) continued with the contact
/// unilateral over the distortion window; with the number of runs from the start that an end
/// whose trial could not be continued took.
fn distortion_at_ends(
    case: &Case,
    tm: &TimeModel,
    x: &ExcitationSpec,
    (lo, hi): Bracket,
    held: &[(f64, Option<super::onset::Resume>)],
    interrupt: Interrupt<'_>,
) -> Result<(EndsThd, usize), TrialStop> {
    let x_long = continuation_of(x);
    let resume_at = |amp: f64| held.iter().rev().find(|(a, _)| *a == amp).and_then(|h| h.1);
    let (below, fresh_lo) = distortion_run(case, tm, &x_long, lo, resume_at(lo), interrupt)?;
    let (above, fresh_hi) = distortion_run(case, tm, &x_long, hi, resume_at(hi), interrupt)?;
    Ok((
        (below, above),
        usize::from(fresh_lo) + usize::from(fresh_hi),
    ))
}

/// The sine of a distortion run that continues a held trial of `x` (ramp, then
/// `analysis.liftoff_periods` periods): its last `DISTORTION_PERIODS` whole periods begin at
/// or after the trial's end and at least `SETTLE_PERIODS` after the ramp.
fn continuation_of(x: &ExcitationSpec) -> ExcitationSpec {
    let settled = x.ramp_periods + x.periods.max(distortion::SETTLE_PERIODS);
    // Half a period past the window's last whole period keeps floor() of the duration in
    // periods clear of rounding.
    let whole = settled.ceil() + distortion::DISTORTION_PERIODS as f64;
    ExcitationSpec {
        periods: whole + 0.5 - x.ramp_periods,
        ..x.clone()
    }
}

/// The onset at one frequency of one case.
pub fn onset(case: &Case, index: usize, freq_hz: f64) -> Result<LiftoffPoint, LiftoffError> {
    onset_with(case, index, freq_hz, Interrupt::NEVER)
}

/// [`onset`], stopped when `interrupt` is set.
pub fn onset_with(
    case: &Case,
    index: usize,
    freq_hz: f64,
    interrupt: Interrupt<'_>,
) -> Result<LiftoffPoint, LiftoffError> {
    let err = |m: String| LiftoffError {
        index,
        label: case.label.clone(),
        freq_hz,
        interrupted: false,
        beyond_validity: false,
        message: m,
    };
    let stopped = |s: TrialStop| match s {
        TrialStop::Interrupted => LiftoffError {
            interrupted: true,
            ..err("interrupted".into())
        },
        TrialStop::BeyondValidity(m) => LiftoffError {
            beyond_validity: true,
            ..err(format!("{BEYOND}{m}"))
        },
        TrialStop::Failed(m) => err(m),
    };
    let model = &case.validated.model;
    if model.configuration != Configuration::Implanted {
        return Err(err("lift-off needs configuration = \"implanted\"".into()));
    }
    let fp = model.preload_n.expect("implanted has a preload");
    let eq = statics::equilibrium(model, fp).map_err(|e| err(e.to_string()))?;
    let lin = SmallSignal::at(&case.validated, &eq, freq_hz)
        .ok_or_else(|| err("singular dynamics".into()))?;
    let fe_ad = level::admissible_force_n(fp, lin.g_f);
    let tm = TimeModel::new(model, &eq);
    let a = &case.scenario.analysis;
    let x = ExcitationSpec {
        kind: ExcitationKind::Sine,
        frequency_hz: freq_hz,
        periods: a.liftoff_periods,
        duration_s: None,
        ..case.scenario.excitation.clone()
    };
    let mut trials = 0;
    // Each trial's resume state, to continue the bracket's ends for their distortion.
    let mut held: Vec<(f64, Option<super::onset::Resume>)> = Vec::new();
    let margin = |amp: f64| -> Result<f64, LiftoffError> {
        trials += 1;
        let h = super::onset::held_trial(case, &tm, &x, amp, interrupt).map_err(stopped)?;
        held.push((amp, h.resume));
        Ok(h.min_force_n)
    };
    let (lo, hi) =
        super::onset::solve(fp, fe_ad, a.liftoff_tolerance, margin)?.map_err(|(lo, hi)| {
            err(format!(
                "no bracket of the onset between {lo:e} N and {hi:e} N"
            ))
        })?;
    let onset_n = 0.5 * (lo + hi);
    let ((below, above), fresh) =
        distortion_at_ends(case, &tm, &x, (lo, hi), &held, interrupt).map_err(stopped)?;
    trials += fresh;
    Ok(LiftoffPoint {
        index,
        label: case.label.clone(),
        preload_n: fp,
        freq_hz,
        fe_ad_n: fe_ad,
        onset_n,
        ratio: onset_n / fe_ad,
        l_eq_max_db: level::lift_off_limit_db(fp, lin.y_s_per_n, lin.g_f, lin.ysn),
        l_eq_onset_db: level::equivalent_level_db(onset_n * lin.y_s_per_n, lin.ysn),
        thd_below_percent: below,
        thd_above_percent: above,
        trials,
    })
}

/// The implanted ear's small-signal response at one frequency, with its case's yardstick.
struct SmallSignal {
    /// |G_F| = |F_dyn / F_e| \[-\].
    g_f: f64,
    /// |y_s / F_e| \[m/N\].
    y_s_per_n: f64,
    /// The yardstick's stapes amplitude at 60 dB SPL there, y_s,n \[m\].
    ysn: f64,
}

impl SmallSignal {
    /// The response of `model` linearized about `eq` at `freq_hz` (None where the dynamic
    /// stiffness is singular).
    fn at(v: &crate::scenario::Validated, eq: &statics::Equilibrium, freq_hz: f64) -> Option<Self> {
        let r = LinearModel::implanted(&v.model, eq).respond(freq_hz)?;
        Some(Self {
            g_f: r.f_dyn.expect("implanted").norm(),
            y_s_per_n: r.y_s.expect("implanted").norm(),
            ysn: super::freq::yardstick_m(v, &[freq_hz])[0],
        })
    }
}

/// An amplitude interval (lo, hi) \[N\].
type Bracket = (f64, f64);

/// The onset of a monotone test `lifts(A)` (false below the onset, true above) as a bracket
/// \[lo, hi\] narrower than `tolerance` hi: it starts at +-3 % of `guess` and widens by growing
/// factors (10 %, 20 %, 40 %, then 50 % per trial) until the lower end stays in contact and the
/// upper end lifts off, then bisects. `Err((lo, hi))` inside: no bracket within 30 widenings.
pub(crate) fn bracket_onset<E>(
    guess: f64,
    tolerance: f64,
    lifts: &mut impl FnMut(f64) -> Result<bool, E>,
) -> Result<Result<Bracket, Bracket>, E> {
    let (mut lo, mut hi) = (0.97 * guess, 1.03 * guess);
    let mut hi_lifts = false;
    let mut widen = 0.1;
    let mut bracketed = false;
    for _ in 0..30 {
        if lifts(lo)? {
            hi = lo;
            hi_lifts = true;
            lo *= 1.0 - widen;
        } else if hi_lifts || lifts(hi)? {
            bracketed = true;
            break;
        } else {
            lo = hi;
            hi *= 1.0 + widen;
        }
        widen = (2.0 * widen).min(0.5);
    }
    if !bracketed {
        return Ok(Err((lo, hi)));
    }
    while hi - lo > tolerance * hi {
        let mid = 0.5 * (lo + hi);
        if lifts(mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(Ok((lo, hi)))
}

/// The default frequencies: 10 log-spaced from 200 Hz to 4 kHz.
pub fn default_frequencies_hz() -> Vec<f64> {
    (0..10)
        .map(|i| 200.0 * (4000.0f64 / 200.0).powf(i as f64 / 9.0))
        .collect()
}

/// The frequencies a lift-off sweep of `set` takes without `--freqs`: the scenario's own
/// excitation frequencies where it states one (a `excitation.frequency_hz` in the file, a
/// case or a `--set`; each distinct value once, ascending), else
/// [`default_frequencies_hz`].
pub fn frequencies_for(set: &ScenarioSet) -> Vec<f64> {
    let key = "excitation.frequency_hz";
    let stated = crate::scenario::locate::locate_key(&set.text, key, None).is_some()
        || (0..set.cases.len())
            .any(|i| crate::scenario::locate::locate_key(&set.text, key, Some(i)).is_some())
        || set
            .overrides
            .iter()
            .any(|o| o.split('=').next().map(str::trim) == Some(key));
    if !stated {
        return default_frequencies_hz();
    }
    let mut f: Vec<f64> = set
        .cases
        .iter()
        .map(|c| c.scenario.excitation.frequency_hz)
        .collect();
    f.sort_by(f64::total_cmp);
    f.dedup();
    f
}

/// The number of points of a scenario: every case at every frequency.
pub fn point_count(set: &ScenarioSet, freqs_hz: &[f64]) -> usize {
    set.cases.len() * freqs_hz.len()
}

/// All points of a scenario (every case at every frequency), or the shard's share, in
/// parallel; stopped (the remaining points failing as interrupted) when `interrupt` is set.
pub fn run(
    set: &ScenarioSet,
    freqs_hz: &[f64],
    shard: Option<Shard>,
    interrupt: Interrupt<'_>,
) -> Vec<Result<LiftoffPoint, LiftoffError>> {
    let points: Vec<(usize, &Case, f64)> = set
        .cases
        .iter()
        .flat_map(|c| freqs_hz.iter().map(move |&f| (c, f)))
        .enumerate()
        .map(|(i, (c, f))| (i, c, f))
        .filter(|(i, _, _)| shard.is_none_or(|s| s.takes(*i)))
        .collect();
    parallel_map(&points, |&(i, c, f)| onset_with(c, i, f, interrupt))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_frequencies_span_200_hz_to_4_khz() {
        let f = default_frequencies_hz();
        assert_eq!(f.len(), 10);
        assert!((f[0] - 200.0).abs() < 1e-9 && (f[9] - 4000.0).abs() < 1e-9);
    }

    #[test]
    fn the_bracket_holds_a_known_threshold_above_or_below_the_guess() {
        for threshold in [1.0, 1.234, 0.41, 37.0, 1e-3] {
            let mut lifts = |a: f64| -> Result<bool, ()> { Ok(a > threshold) };
            let (lo, hi) = bracket_onset(1.0, 1e-3, &mut lifts).unwrap().unwrap();
            assert!(
                lo <= threshold && threshold < hi,
                "{threshold}: [{lo}, {hi}]"
            );
            assert!(hi - lo <= 1e-3 * hi);
        }
        // Nothing lifts off: no bracket, said so.
        let mut never = |_a: f64| -> Result<bool, ()> { Ok(false) };
        assert!(bracket_onset(1.0, 1e-3, &mut never).unwrap().is_err());
    }
}
