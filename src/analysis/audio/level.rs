//! The lift-off level of a sound (`rwsim liftoff` with an audio scenario): the level in dB SPL
//! at which it first lifts the housing off the RWM, by bisection over `level_db_spl` with the
//! engine's lift-off detection.
//!
//! The force is linear in the sound pressure, so a trial at level L drives the force of the
//! scenario's level L0 scaled by 10^((L - L0)/20). The linear prediction comes first: the
//! linearized ear's contact force lambda0 + dlambda(t) at L0 reaches 0 at the scale
//! lambda0 / max(-dlambda), L_lin = L0 + 20 log10 of it. The bisection
//! ([`crate::analysis::liftoff`]'s bracket) starts at +-3 % of that scale, widens until it
//! holds a lift-off-free and a lifting level, and stops at a relative width of
//! `analysis.liftoff_tolerance`; trials use `analysis.liftoff_rtol` and `liftoff_atol_m` and
//! stop at the first lift-off. Beside it: the sine-based L_eq,max over the band, its minimum,
//! and the sound's third-octave levels at the found level.

use super::drive::linear_reference;
use crate::analysis::case_error::CaseErrorKind::{Failed, Interrupted, Unsupported};
use crate::analysis::case_error::{CaseError, FailedIn};
use crate::analysis::prepare::{prepare, simulate_ear, transient_settings};
use crate::audio::bands::{mean_squares, third_octaves};
use crate::audio::P_REF_PA;
use crate::excitation::Excitation;
use crate::interrupt::Interrupt;
use crate::scenario::types::AudioDrive;
use crate::scenario::Case;
use crate::transient::{Event, EventKind, Observer, Sample, Settings, TransientError};
use serde::Serialize;

/// A third-octave band level of the sound.
#[derive(Debug, Clone, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct BandLevel {
    /// Nominal centre \[Hz\].
    pub centre_hz: f64,
    /// Band level at the lift-off level \[dB SPL\]; absent where the band is more than 60 dB
    /// below the sound's strongest band (nothing there).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub level_db_spl: Option<f64>,
    /// The sine's L_eq,max at the centre \[dB SPL\].
    pub l_eq_max_db: f64,
}

/// The lift-off level of one case's sound.
#[derive(Debug, Clone, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct SoundLiftoff {
    /// Position of the case in the scenario.
    pub index: usize,
    /// Case label.
    pub label: String,
    /// The sound file.
    pub file: String,
    /// Preload F_p \[N\].
    pub preload_n: f64,
    /// The level at which the sound first lifts the housing off \[dB SPL\] (the bracket's
    /// midpoint).
    pub level_db_spl: f64,
    /// The bracket: no lift-off at its lower end, lift-off at its upper \[dB SPL\].
    pub bracket_db_spl: [f64; 2],
    /// The linearized ear's prediction \[dB SPL\].
    pub linear_level_db_spl: f64,
    /// First lift-off time at the bracket's upper end \[s\].
    pub first_lift_off_s: f64,
    /// The smallest sine L_eq,max over analysis.band_hz \[dB SPL\].
    pub l_eq_max_min_db: f64,
    /// Where it is \[Hz\].
    pub l_eq_max_min_hz: f64,
    /// The sound's third-octave levels at its lift-off level, with L_eq,max.
    pub bands: Vec<BandLevel>,
    /// Time-domain trials the bisection ran.
    pub trials: usize,
}

/// Watches a trial: stop at the first lift-off from the RWM.
struct FirstLiftOff<'a> {
    interrupt: Interrupt<'a>,
    at: Option<f64>,
}

impl Observer<{ crate::system::state::N }> for FirstLiftOff<'_> {
    fn sample(&mut self, _s: &Sample<{ crate::system::state::N }>) {}
    fn event(&mut self, e: &Event) {
        if e.kind == EventKind::LiftOff && e.contact == "rwm" && self.at.is_none() {
            self.at = Some(e.t_s);
        }
    }
    fn keep_going(&mut self) -> bool {
        !(self.interrupt.raised() || self.at.is_some())
    }
}

/// The lift-off level of `case`'s sound: the linear prediction, the bisection of the level
/// in trials that stop at the first lift-off, and beside it the sine's limits over the band
/// and the sound's third-octave levels at the level found.
pub fn liftoff_level(case: &Case, interrupt: Interrupt<'_>) -> Result<SoundLiftoff, CaseError> {
    let label = case.label.as_str();
    let error = |kind| CaseError::new(label, kind);
    let x = &case.scenario.excitation;
    let Some(sound) = &case.validated.sound else {
        return Err(error(Unsupported("not an audio excitation".into())));
    };
    if x.drive != AudioDrive::Equivalent {
        return Err(error(Unsupported(
            "the lift-off level in dB SPL needs excitation.drive = \"equivalent\"".into(),
        )));
    }
    let p = prepare(case).map_err(|e| error(e.into()))?;
    let drive = p.audio.as_ref().expect("an audio case has its drive");
    let l0 = x.level_db_spl;
    let linear_scale = linear_scale(drive)
        .ok_or_else(|| error(Failed("the sound does not move the contact force".into())))?;
    let search = match search(case, &p, sound, linear_scale, interrupt) {
        Err(Stopped::Interrupted) => {
            return Err(error(Interrupted {
                t_s: None,
                recording: None,
            }))
        }
        Err(Stopped::Failed(m)) => return Err(error(Failed(m))),
        Ok(s) => s,
    };
    let db = |s: f64| l0 + 20.0 * s.log10();
    let (lo, hi) = search.bracket.map_err(|(lo, hi)| {
        error(Failed(format!(
            "no lift-off level between {:.1} and {:.1} dB SPL",
            db(lo),
            db(hi)
        )))
    })?;
    let level = db(0.5 * (lo + hi));
    let model = &case.validated.model;
    let fp = model.preload_n.expect("implanted");
    let lin_model = crate::linear::LinearModel::implanted(model, &p.eq);
    let (l_eq_max_min_db, l_eq_max_min_hz) =
        sine_minimum(&lin_model, &case.validated, fp, case.validated.band_hz).failed_in(label)?;
    let bands = band_levels(
        &lin_model,
        &case.validated,
        fp,
        sound,
        case.validated.band_hz,
        level,
    )
    .failed_in(label)?;
    Ok(SoundLiftoff {
        index: case.index,
        label: case.label.clone(),
        file: sound.file.clone(),
        preload_n: fp,
        level_db_spl: level,
        bracket_db_spl: [db(lo), db(hi)],
        linear_level_db_spl: db(linear_scale),
        first_lift_off_s: search.first_at_hi,
        l_eq_max_min_db,
        l_eq_max_min_hz,
        bands,
        trials: search.trials,
    })
}

/// The linear prediction of the lift-off scale: lambda0 / max(lambda0 - lambda(t)) of the
/// linearized ear's contact force at the scenario's level (None where the sound does not move
/// it).
fn linear_scale(drive: &super::drive::Drive) -> Option<f64> {
    let lin = linear_reference(drive, &drive.force);
    let lambda0 = lin.lambda_n[0];
    let swing = lin.lambda_n.iter().fold(0.0f64, |m, l| m.max(lambda0 - l));
    (swing > 0.0).then(|| lambda0 / swing)
}

/// Why the level's search stopped without a bracket.
enum Stopped {
    /// By the user.
    Interrupted,
    /// A trial failed.
    Failed(String),
}

/// The bisection's outcome.
struct Search {
    /// The bracket of scales (no lift-off, lift-off), or the widest one tried without it.
    bracket: Result<(f64, f64), (f64, f64)>,
    /// First lift-off time at the lowest lifting scale \[s\].
    first_at_hi: f64,
    /// Trials run.
    trials: usize,
}

/// Brackets the lift-off scale of the sound's force from the linear prediction, one trial per
/// scale, each stopped at its first lift-off.
fn search(
    case: &Case,
    p: &crate::analysis::prepare::Prepared,
    sound: &crate::audio::Sound,
    linear_scale: f64,
    interrupt: Interrupt<'_>,
) -> Result<Search, Stopped> {
    let drive = p.audio.as_ref().expect("an audio case has its drive");
    let a = &case.scenario.analysis;
    let settings = Settings {
        rtol: a.liftoff_rtol,
        atol_m: a.liftoff_atol_m,
        t_end_s: sound.t_end_s(),
        sample_dt_s: sound.t_end_s(),
        max_step_s: Some(1.0 / sound.sample_rate_hz),
        ..transient_settings(&case.scenario.transient, &case.scenario.excitation)
    };
    let mut trials = 0;
    let mut first_at_hi = f64::NAN;
    let mut hi_seen = f64::INFINITY;
    let mut stop = None;
    let mut lifts = |scale: f64| -> Result<bool, String> {
        trials += 1;
        let exc = Excitation::Sampled(drive.force.scaled(scale));
        let mut w = FirstLiftOff {
            interrupt,
            at: None,
        };
        match simulate_ear(&p.tm, &exc, &settings, &mut w) {
            Ok(_) | Err(TransientError::Interrupted { .. }) => {}
            Err(e) => return Err(e.to_string()),
        }
        if interrupt.raised() {
            stop = Some(());
            return Err("interrupted".into());
        }
        if let Some(t) = w.at {
            if scale < hi_seen {
                hi_seen = scale;
                first_at_hi = t;
            }
        }
        Ok(w.at.is_some())
    };
    let bracket =
        crate::analysis::liftoff::bracket_onset(linear_scale, a.liftoff_tolerance, &mut lifts);
    if stop.is_some() {
        return Err(Stopped::Interrupted);
    }
    Ok(Search {
        bracket: bracket.map_err(Stopped::Failed)?,
        first_at_hi,
        trials,
    })
}

/// The smallest sine L_eq,max over the band (200 log-spaced points) \[dB SPL\] and where it is
/// \[Hz\].
fn sine_minimum(
    lin: &crate::linear::LinearModel,
    v: &crate::scenario::Validated,
    fp: f64,
    band: [f64; 2],
) -> Result<(f64, f64), crate::analysis::freq::LimitsError> {
    let grid: Vec<f64> = (0..200)
        .map(|i| band[0] * (band[1] / band[0]).powf(i as f64 / 199.0))
        .collect();
    let ysn = crate::analysis::freq::yardstick_m(v, &grid);
    let (_, lmax) = crate::analysis::freq::limits_at(lin, fp, &grid, &ysn)?;
    let (imin, lmin) =
        lmax.iter().enumerate().fold(
            (0, f64::INFINITY),
            |(i, m), (j, &v)| if v < m { (j, v) } else { (i, m) },
        );
    Ok((lmin, grid[imin]))
}

/// The sound's third-octave levels at `level` \[dB SPL\], with the sine's L_eq,max at each
/// centre; a band more than 60 dB below the strongest has no level.
fn band_levels(
    lin: &crate::linear::LinearModel,
    v: &crate::scenario::Validated,
    fp: f64,
    sound: &crate::audio::Sound,
    band: [f64; 2],
    level: f64,
) -> Result<Vec<BandLevel>, crate::analysis::freq::LimitsError> {
    let bands = third_octaves(band);
    let ranges: Vec<[f64; 2]> = bands.iter().map(|b| [b.lo_hz, b.hi_hz]).collect();
    let gain = crate::audio::rms_pressure_pa(level) / sound.rms;
    let pressure: Vec<f64> = sound.faded().iter().map(|v| v * gain).collect();
    let levels: Vec<f64> = mean_squares(&pressure, sound.sample_rate_hz, &ranges)
        .iter()
        .map(|m| 10.0 * (m.max(1e-300) / (P_REF_PA * P_REF_PA)).log10())
        .collect();
    let strongest = levels.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let centres: Vec<f64> = bands.iter().map(|b| b.centre_hz).collect();
    let ysn = crate::analysis::freq::yardstick_m(v, &centres);
    let (_, lmax_c) = crate::analysis::freq::limits_at(lin, fp, &centres, &ysn)?;
    Ok(bands
        .iter()
        .zip(levels)
        .zip(lmax_c)
        .map(|((b, l), lmax)| BandLevel {
            centre_hz: b.nominal_hz(),
            level_db_spl: (l > strongest - 60.0).then_some(l),
            l_eq_max_db: lmax,
        })
        .collect())
}
