//! What kind of failure an error of a job is, decided once per error type ([`Classify`]):
//! bad input (the CLI's exit 2, Python's `InputError`), a computation that failed (exit 1,
//! `ComputationError`) or an interruption (exit 130/143; Python raises the
//! `KeyboardInterrupt` that caused it). The CLI's `main` and the Python bindings both map
//! from it, so a given input is the same kind of error everywhere.

/// The kinds of failure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FailureKind {
    /// The input cannot be used: a scenario, an argument, a file (exit 2).
    Input,
    /// The computation, or writing its output, failed (exit 1).
    Computation,
    /// The job was asked to stop ([`crate::interrupt::Interrupt`]; exit 130/143).
    Interrupted,
}

/// An error that knows its [`FailureKind`].
pub trait Classify {
    /// What kind of failure it is.
    fn kind(&self) -> FailureKind;

    /// Whether it is bad input.
    fn is_input(&self) -> bool {
        self.kind() == FailureKind::Input
    }

    /// Whether the job was interrupted.
    fn is_interrupted(&self) -> bool {
        self.kind() == FailureKind::Interrupted
    }
}
