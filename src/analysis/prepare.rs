//! The first step of every time-domain job (`run`, `creep`, `liftoff`, `check`, `figures`):
//! from a validated case to what the driver integrates: the relaxed equilibrium, the time
//! model with the preload set-up, the excitation at the amplitude the scenario asks for (and
//! F_e,ad beside it), and the driver settings that `[transient]` and `[excitation]` imply.
//! The jobs then simulate through [`super::watch`] and differ only in what they observe and
//! summarize.

use crate::excitation::{Chirp, Excitation, RampedSine};
use crate::linear::{level, LinearModel};
use crate::model::Configuration;
use crate::scenario::types::jobs::STEPS_PER_PERIOD;
use crate::scenario::types::{ExcitationKind, ExcitationSpec, MethodSpec, TransientSpec};
use crate::scenario::Case;
use crate::statics;
use crate::system::{state::N, Driven, TimeModel};
use crate::transient::{simulate, Method, Observer, Settings, Stats, TransientError};

/// A case ready to integrate: the set-up every time-domain job starts with.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The relaxed equilibrium under the case's preload.
    pub eq: statics::Equilibrium,
    /// The time model with the case's preload set-up.
    pub tm: TimeModel,
    /// The case's excitation at its amplitude.
    pub excitation: Excitation,
    /// Its amplitude A \[N\].
    pub amplitude_n: f64,
    /// F_e,ad = F_p / |G_F| at `excitation.frequency_hz` \[N\].
    pub fe_ad_n: f64,
    /// An audio excitation's force and its filter.
    pub audio: Option<super::audio::Drive>,
}

/// Why a case cannot be prepared for the time domain.
#[derive(Debug, Clone, thiserror::Error)]
pub enum PrepareError {
    /// The time domain needs the implanted ear.
    #[error("the time domain needs configuration = \"implanted\"")]
    NotImplanted,
    /// No preloaded equilibrium.
    #[error(transparent)]
    Statics(#[from] statics::StaticsError),
    /// The excitation's amplitude cannot be taken (a singular response, no F_e,ad).
    #[error("{0}")]
    Amplitude(String),
    /// The quick preload set-up failed.
    #[error("quick preload set-up: {0}")]
    Setup(#[source] crate::math::root::RootError),
    /// An audio excitation's drive cannot be made from its sound.
    #[error("{0}")]
    Drive(#[source] crate::audio::equivalent::NoValueAt),
}

/// The equilibrium, time model, excitation and F_e,ad of an implanted case.
pub fn prepare(case: &Case) -> Result<Prepared, PrepareError> {
    let model = &case.validated.model;
    if model.configuration != Configuration::Implanted {
        return Err(PrepareError::NotImplanted);
    }
    let fp = model.preload_n.expect("implanted has a preload");
    let eq = statics::equilibrium(model, fp)?;
    let x = &case.scenario.excitation;
    let (amplitude_n, fe_ad_n) =
        amplitude_of(&case.validated, &eq, x).map_err(PrepareError::Amplitude)?;
    let tm = TimeModel::with_setup(model, &eq, case.scenario.transient.preload_setup)
        .map_err(PrepareError::Setup)?;
    let audio = match &case.validated.sound {
        Some(sound) => Some(super::audio::drive(case, sound, &tm).map_err(PrepareError::Drive)?),
        None => None,
    };
    let (excitation, amplitude_n) = match &audio {
        Some(d) => (Excitation::Sampled(d.force.clone()), d.force.peak),
        None => (excitation_of(x, amplitude_n), amplitude_n),
    };
    Ok(Prepared {
        eq,
        tm,
        excitation,
        amplitude_n,
        fe_ad_n,
        audio,
    })
}

/// The excitation amplitude A \[N\] that `[excitation]` asks for (in N, in V, as L_eq or as a
/// fraction of F_e,ad at `frequency_hz`; 0 for kind "none" and "audio", whose force comes from
/// its sound), and F_e,ad = F_p / |G_F| there.
pub(crate) fn amplitude_of(
    v: &crate::scenario::Validated,
    eq: &statics::Equilibrium,
    x: &ExcitationSpec,
) -> Result<(f64, f64), String> {
    let model = &v.model;
    let f = x.frequency_hz;
    let r = LinearModel::implanted(model, eq)
        .respond(f)
        .ok_or_else(|| format!("singular dynamics at {f} Hz"))?;
    let fe_ad = level::admissible_force_n(eq.preload_n, r.f_dyn.expect("implanted").norm());
    let a = if matches!(x.kind, ExcitationKind::None | ExcitationKind::Audio) {
        0.0
    } else if let Some(a) = x.amplitude_n {
        a
    } else if let Some(v) = x.amplitude_v {
        v * model.actuator.k_uf_n_per_v
    } else if let Some(l) = x.amplitude_l_eq_db {
        let ysn = crate::analysis::freq::yardstick_m(v, &[f])[0];
        level::force_for_level_n(l, r.y_s.expect("implanted").norm(), ysn)
    } else {
        x.amplitude_fraction_of_fe_ad.unwrap_or(1.1) * fe_ad
    };
    Ok((a, fe_ad))
}

/// The excitation of `[excitation]` with amplitude A \[N\]. An audio excitation's force is
/// made from its sound by [`prepare`] ([`super::audio::drive`]); here it is none.
pub fn excitation_of(x: &ExcitationSpec, amplitude_n: f64) -> Excitation {
    match x.kind {
        ExcitationKind::Sine => Excitation::Sine(RampedSine {
            amplitude_n,
            frequency_hz: x.frequency_hz,
            ramp_periods: x.ramp_periods,
        }),
        ExcitationKind::Chirp => Excitation::Chirp(Chirp {
            amplitude_n,
            start_hz: x.frequency_hz,
            end_hz: x.chirp_end_hz,
            sweep_s: x.duration_s(),
            ramp_s: x.ramp_periods / x.frequency_hz,
        }),
        ExcitationKind::Step => Excitation::Step {
            amplitude_n,
            time_s: x.step_time_s,
        },
        ExcitationKind::None | ExcitationKind::Audio => Excitation::None,
    }
}

/// Driver settings of a run: the integrator and contact keys of `[transient]`, and the duration
/// and sampling rate that `[excitation]` implies (`samples_per_period` of the highest
/// frequency, unless `sample_rate_hz` is given).
pub fn transient_settings(t: &TransientSpec, x: &ExcitationSpec) -> Settings {
    Settings {
        method: method_of(t, x),
        t_end_s: x.duration_s(),
        sample_dt_s: 1.0 / t.sample_rate_for_hz(x),
        rtol: t.rtol,
        atol_m: t.atol_m,
        restitution: t.restitution,
        zeno_velocity_m_per_s: t.zeno_velocity_m_per_s,
        zeno_flight_s: t.zeno_flight_s,
        sparse: crate::transient::Sparse::NONE,
        max_step_s: None,
        work: crate::transient::WorkLimits::NONE,
    }
}

/// The case's `[limits]` as bounds on the real work of its integration, which samples `every`
/// times per recorded sample: the run stops at the step or sample that passes one
/// ([`crate::transient::TransientError::Limit`]).
pub fn work_limits(case: &Case, every: u64) -> crate::transient::WorkLimits {
    let l = &case.scenario.limits;
    crate::transient::WorkLimits {
        max_steps: l.max_steps,
        max_samples: l.max_samples,
        every: every.max(1),
    }
}

/// The integration method: as given, or for "auto" the per-segment choice of the explicit core
/// (vern65 or tsit45) where a segment is not stiff, with BDF as the implicit method for oscillating excitations and
/// ESDIRK 3(4) for holds and sampled inputs (see [`MethodSpec::Auto`]).
pub fn method_of(t: &TransientSpec, x: &ExcitationSpec) -> Method {
    match (t.method, x.kind) {
        (MethodSpec::Bdf, _) => Method::Bdf,
        (MethodSpec::Esdirk34, _) => Method::Esdirk34,
        (MethodSpec::TrBdf2, _) => Method::TrBdf2,
        (MethodSpec::Tsit45, _) => Method::Tsit45,
        (MethodSpec::Vern65, _) => Method::Vern65,
        (MethodSpec::Auto, ExcitationKind::Sine | ExcitationKind::Chirp) => Method::AutoBdf,
        (MethodSpec::Auto, ExcitationKind::Audio | ExcitationKind::Step | ExcitationKind::None) => {
            Method::AutoEsdirk34
        }
    }
}

/// Integrates the ear `tm` under `exc` from its initial state (the RWM closed, the wall open).
pub fn simulate_ear(
    tm: &TimeModel,
    exc: &Excitation,
    settings: &Settings,
    observer: &mut dyn Observer<N>,
) -> Result<Stats, TransientError> {
    let sys = Driven::new(tm, exc, &[]);
    simulate(&sys, tm.initial, tm.initial_modes(), settings, observer)
}

/// A run's estimated work over one of the case's `[limits]` (bad input).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: key `limits.{key}` = {limit}: {estimate}")]
pub(crate) struct WorkLimit {
    /// The scenario file.
    pub file: String,
    /// The key of `[limits]` (`max_samples`, `max_scene_frames`, `max_steps`).
    pub key: &'static str,
    /// Its value.
    pub limit: u64,
    /// The estimate and what to do.
    pub estimate: String,
}

/// Refuses a run whose estimated work exceeds the case's `[limits]`: `samples` recorded
/// samples, its `/scene` frames (duration x frame rate, at most one per recorded sample), and
/// for an oscillating excitation about [`STEPS_PER_PERIOD`] steps per period. The message
/// names the file, the key to raise and the estimate. (The integration itself stops at the
/// step or sample that passes its limit: [`work_limits`].)
pub(crate) fn check_work(file: &str, case: &Case, samples: f64) -> Result<(), WorkLimit> {
    let (x, l) = (&case.scenario.excitation, &case.scenario.limits);
    let (duration, highest) = match &case.validated.sound {
        Some(sound) => (sound.t_end_s(), case.validated.band_hz[1]),
        None => (x.duration_s(), x.highest_frequency_hz()),
    };
    let periods = duration * highest;
    let steps = match x.kind {
        ExcitationKind::Sine | ExcitationKind::Chirp | ExcitationKind::Audio => {
            periods * STEPS_PER_PERIOD
        }
        ExcitationKind::Step | ExcitationKind::None => 0.0,
    };
    let over = |key, limit, estimate| WorkLimit {
        file: file.to_string(),
        key,
        limit,
        estimate,
    };
    if samples > l.max_samples as f64 {
        return Err(over("max_samples", l.max_samples, format!(
            "the run would record about {samples:.3e} samples ({duration:.3e} s; about {:.0} MB): shorten the run, lower the recording rate (transient.samples_per_period or sample_rate_hz), or raise limits.max_samples",
            samples * case.scenario.recording.compression.bytes_per_sample() / 1e6
        )));
    }
    let r = &case.scenario.recording;
    let frames = if r.scene {
        (duration * r.scene_rate_for_hz(x)).min(samples)
    } else {
        0.0
    };
    if frames > l.max_scene_frames as f64 {
        return Err(over("max_scene_frames", l.max_scene_frames, format!(
            "the run would write about {frames:.3e} /scene frames ({duration:.3e} s at {:.3e} frames/s; about {:.0} MB): lower recording.scene_rate_hz, shorten the run, or raise limits.max_scene_frames",
            r.scene_rate_for_hz(x),
            frames * 300e-6
        )));
    }
    if steps > l.max_steps as f64 {
        return Err(over("max_steps", l.max_steps, format!(
            "the run would take about {steps:.3e} integrator steps ({periods:.3e} excitation periods): shorten the run (excitation.duration_s or periods), or raise limits.max_steps"
        )));
    }
    Ok(())
}
