//! How a trial of the onset search ends ([`TrialStop`]): shared by the lift-off study
//! ([`super::liftoff`]) and its onset search ([`super::onset`]).

use crate::interrupt::Interrupt;
use crate::transient::TransientError;

/// Why a trial gave no answer.
pub(super) enum TrialStop {
    /// The user stopped it (Ctrl-C, SIGTERM).
    Interrupted,
    /// Its state left the model's validity (a body beyond the niche).
    BeyondValidity(String),
    /// The integrator failed.
    Failed(String),
}

impl TrialStop {
    /// What a trial's integration ended with, as a stop (none for a run that ended or was
    /// stopped by its observer, unless `interrupt` is set).
    pub(super) fn of(
        r: Result<crate::transient::Stats, TransientError>,
        interrupt: Interrupt<'_>,
    ) -> Result<(), Self> {
        match r {
            Ok(_) | Err(TransientError::Interrupted { .. }) => {}
            Err(e @ TransientError::Invalid { .. }) => {
                return Err(Self::BeyondValidity(e.to_string()))
            }
            Err(e) => return Err(Self::Failed(e.to_string())),
        }
        if interrupt.raised() {
            return Err(Self::Interrupted);
        }
        Ok(())
    }
}
