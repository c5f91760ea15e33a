//! The one error of a case of a job (`run`, `creep`, the lift-off level of a sound): the case's
//! label and what kind of failure it was. Bad input (`Unsupported`, `Refused`) exits 2, an
//! interruption 130/143, a failure 1; the messages name the case, then the cause.

use super::prepare::PrepareError;

/// Why a case gave no result.
#[derive(Debug, thiserror::Error)]
#[error("case \"{label}\": {kind}")]
pub struct CaseError {
    /// The case's label.
    pub label: String,
    /// What went wrong.
    pub kind: CaseErrorKind,
}

/// The kinds of [`CaseError`].
#[derive(Debug, thiserror::Error)]
pub enum CaseErrorKind {
    /// The case cannot run as this job asks (not implanted, not an audio case, another
    /// drive): bad input.
    #[error("{0}")]
    Unsupported(String),
    /// Refused before anything ran (the recording's path, the work it would take): bad input.
    #[error("{0}")]
    Refused(String),
    /// Stopped by the user (Ctrl-C, SIGTERM); a recording holds everything up to `t_s`.
    #[error("{}", interrupted_text(*.t_s, .recording.as_deref()))]
    Interrupted {
        /// Simulated time reached \[s\], where a single integration was stopped.
        t_s: Option<f64>,
        /// The recording kept, if the job records.
        recording: Option<String>,
    },
    /// The case could not be prepared (no equilibrium, no drive from its sound).
    #[error(transparent)]
    Prepare(#[from] PrepareError),
    /// The integration, the recording or the analysis failed.
    #[error("{0}")]
    Failed(String),
}

impl CaseError {
    /// The error of case `label`.
    pub fn new(label: &str, kind: CaseErrorKind) -> Self {
        Self {
            label: label.to_string(),
            kind,
        }
    }
}

impl crate::failure::Classify for CaseError {
    /// Refused and unsupported cases are bad input (exit 2), an interruption is one, the
    /// rest failed.
    fn kind(&self) -> crate::failure::FailureKind {
        use crate::failure::FailureKind;
        match self.kind {
            CaseErrorKind::Refused(_) | CaseErrorKind::Unsupported(_) => FailureKind::Input,
            CaseErrorKind::Interrupted { .. } => FailureKind::Interrupted,
            CaseErrorKind::Prepare(_) | CaseErrorKind::Failed(_) => FailureKind::Computation,
        }
    }
}

fn interrupted_text(t_s: Option<f64>, recording: Option<&str>) -> String {
    match (t_s, recording) {
        (None, _) => "interrupted".into(),
        (Some(t), None) => format!("interrupted at t = {t:.6} s"),
        (Some(t), Some(r)) => {
            format!("interrupted at t = {t:.6} s (recording of everything up to there kept in {r})")
        }
    }
}

/// Maps any displayable error of case `label` to a [`CaseErrorKind::Failed`] (in place of a
/// closure per job).
pub trait FailedIn<T> {
    /// The result, its error a failure of case `label`.
    fn failed_in(self, label: &str) -> Result<T, CaseError>;
}

impl<T, E: std::fmt::Display> FailedIn<T> for Result<T, E> {
    fn failed_in(self, label: &str) -> Result<T, CaseError> {
        self.map_err(|e| CaseError::new(label, CaseErrorKind::Failed(e.to_string())))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::failure::Classify;

    #[test]
    fn messages_name_the_case_then_the_cause() {
        let e = CaseError::new(
            "a",
            CaseErrorKind::Interrupted {
                t_s: Some(0.5),
                recording: Some("r.mcap".into()),
            },
        );
        assert_eq!(
            e.to_string(),
            "case \"a\": interrupted at t = 0.500000 s (recording of everything up to there kept in r.mcap)"
        );
        assert!(e.is_interrupted() && !e.is_input());
        let f: Result<(), _> = Err("no equilibrium").failed_in("b");
        assert_eq!(f.unwrap_err().to_string(), "case \"b\": no equilibrium");
        let p = CaseError::new("c", PrepareError::NotImplanted.into());
        assert!(p
            .to_string()
            .ends_with("needs configuration = \"implanted\""));
    }
}
