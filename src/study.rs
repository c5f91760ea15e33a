//! The one error of the studies over many ears or starts (population, design, calibrate):
//! bad input (exit 2), an interruption after part of the work, or a failure (exit 1).
use crate::failure::{Classify, FailureKind};

/// Why a study cannot run, stopped or failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StudyError {
    /// The scenario's study table, the scenario or a data file does not allow the study.
    #[error("{file}: {message}")]
    Invalid {
        /// The file (scenario or data).
        file: String,
        /// What is wrong, with the key, and what is allowed.
        message: String,
    },
    /// Stopped by its interrupt before it ended.
    #[error("interrupted after {done} of {total} {units}")]
    Interrupted {
        /// Units of work finished.
        done: usize,
        /// Units of work planned.
        total: usize,
        /// What a unit is ("ears", "ear evaluations", "starts").
        units: &'static str,
    },
    /// The study could not give a result.
    #[error("{0}")]
    Failed(String),
}

impl Classify for StudyError {
    fn kind(&self) -> FailureKind {
        match self {
            Self::Invalid { .. } => FailureKind::Input,
            Self::Interrupted { .. } => FailureKind::Interrupted,
            Self::Failed(_) => FailureKind::Computation,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_kind_is_its_exit_code_and_the_messages_name_what_was_done() {
        let bad = StudyError::Invalid {
            file: "s.toml".into(),
            message: "key `population.samples` = 0: must be >= 2".into(),
        };
        assert!(bad.is_input() && !bad.is_interrupted());
        assert_eq!(
            bad.to_string(),
            "s.toml: key `population.samples` = 0: must be >= 2"
        );
        let stopped = StudyError::Interrupted {
            done: 3,
            total: 8,
            units: "starts",
        };
        assert!(stopped.is_interrupted() && !stopped.is_input());
        assert_eq!(stopped.to_string(), "interrupted after 3 of 8 starts");
        let failed = StudyError::Failed("no start of the fit could be evaluated".into());
        assert_eq!(failed.kind(), FailureKind::Computation);
    }
}
