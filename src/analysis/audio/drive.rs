//! From a case's sound to the actuator force (`excitation.drive`), and the linear reference
//! of the ear under that force.
//!
//! - "equivalent": p(t) = w(t) s(t) p_rms / rms(s) with p_rms = 20 uPa 10^(L/20) (L =
//!   `level_db_spl`, the RMS of the span before its fades w), filtered by the FIR of
//!   H_eq = (y_s,n / p) / (y_s / F_e) ([`crate::audio::equivalent`]), y_s / F_e the
//!   time-domain ear linearized at its initial state ([`StateSpace`]), then faded again so
//!   that the force starts and ends at 0;
//! - "force": F = A w s / max|w s|; "voltage": the same with A = k_UF amplitude_v.
//!
//! The force is a [`Sampled`] waveform at the sound's rate; its scale is the level: at
//! L + dL the force is 10^(dL/20) times as large.

use crate::audio::equivalent::{self, FilterReport};
use crate::audio::{rms_pressure_pa, Sound};
use crate::excitation::Sampled;
use crate::linear::discrete::{Discrete, Trace};
use crate::linear::state_space::StateSpace;
use crate::scenario::types::AudioDrive;
use crate::scenario::Case;
use crate::system::{state::N, TimeModel, WALL};
use nalgebra::SVector;

/// The force of an audio case.
#[derive(Debug, Clone)]
pub struct Drive {
    /// The force at the scenario's level or amplitude (scale 1) \[N\].
    pub force: Sampled,
    /// The equivalent drive's filter and its error.
    pub filter: Option<FilterReport>,
    /// The sound's level \[dB SPL\] (equivalent drive).
    pub level_db_spl: Option<f64>,
    /// The ear linearized about its initial state, and the drift there ([`linearization`]):
    /// the equivalent filter's y_s / F_e and the linear reference's matrices.
    pub linear: (StateSpace, SVector<f64, N>),
}

/// The linearization of `tm` about its initial state (the preloaded equilibrium of a relaxed
/// set-up), with the drift x0' there (0 at an equilibrium).
pub fn linearization(tm: &TimeModel) -> (StateSpace, SVector<f64, N>) {
    let modes = tm.initial_modes();
    let ss = StateSpace::about(tm, 0.0, &tm.initial, 0.0, modes[WALL]);
    let mut r0 = [0.0; N];
    tm.rhs(&modes, 0.0, &tm.initial, 0.0, &mut r0);
    (ss, SVector::from(r0))
}

/// The force that `case`'s `[excitation]` makes of its sound.
pub(crate) fn drive(
    case: &Case,
    sound: &Sound,
    tm: &TimeModel,
) -> Result<Drive, equivalent::NoValueAt> {
    let x = &case.scenario.excitation;
    let fs = sound.sample_rate_hz;
    let faded = sound.faded();
    let peak = faded.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let scaled = |a: f64| -> Vec<f64> { faded.iter().map(|v| v * a / peak).collect() };
    let dt = 1.0 / fs;
    let linear = linearization(tm);
    Ok(match x.drive {
        AudioDrive::Force => Drive {
            force: Sampled::new(&scaled(x.amplitude_n.expect("validated")), dt),
            filter: None,
            level_db_spl: None,
            linear,
        },
        AudioDrive::Voltage => Drive {
            force: Sampled::new(
                &scaled(x.amplitude_v.expect("validated") * tm.model.actuator.k_uf_n_per_v),
                dt,
            ),
            filter: None,
            level_db_spl: None,
            linear,
        },
        AudioDrive::Equivalent => {
            let ss = &linear.0;
            let target = |freqs: &[f64]| {
                let normal = crate::analysis::freq::yardstick_per_pa(&case.validated, freqs);
                freqs
                    .iter()
                    .zip(normal)
                    .map(|(&f, n)| Some(n? / ss.respond(f)?.y_s?))
                    .collect()
            };
            let (fir, report) = equivalent::design(&target, fs, case.validated.band_hz)?;
            let gain = rms_pressure_pa(x.level_db_spl) / sound.rms;
            let p: Vec<f64> = faded.iter().map(|v| v * gain).collect();
            let mut force = fir.apply(&p);
            drop(p);
            for (k, f) in force.iter_mut().enumerate() {
                *f *= sound.fade(k);
            }
            Drive {
                force: Sampled::new(&force, dt),
                filter: Some(report),
                level_db_spl: Some(x.level_db_spl),
                linear,
            }
        }
    })
}

/// The linearized ear's response to `force` (the drive's force at some scale) at its knots
/// ([`Discrete`]).
pub fn linear_reference(drive: &Drive, force: &Sampled) -> Trace {
    let (ss, r0) = &drive.linear;
    Discrete::new(ss, r0, force.waveform.h).respond(&force.waveform, force.scale)
}
