//! The one way a job is asked to stop early: an [`Interrupt`], raised by Ctrl-C or SIGTERM
//! in the CLI ([`crate::cli`]'s signal handlers) and by KeyboardInterrupt in the Python
//! bindings. Jobs look at it between units of work (a case, a trial, a start, a frequency
//! block, an integration step) and end with what they have, as their `Interrupted` error
//! says.
use std::sync::atomic::{AtomicBool, Ordering};

/// A flag a job watches; [`Interrupt::NEVER`] for a job that runs to its end.
#[derive(Debug, Clone, Copy, Default)]
pub struct Interrupt<'a>(Option<&'a AtomicBool>);

impl<'a> Interrupt<'a> {
    /// An interrupt that is never raised.
    pub const NEVER: Interrupt<'static> = Interrupt(None);

    /// The interrupt that `flag` raises when it is set.
    pub fn on(flag: &'a AtomicBool) -> Self {
        Self(Some(flag))
    }

    /// Whether the job was asked to stop.
    pub fn raised(self) -> bool {
        self.0.is_some_and(|f| f.load(Ordering::Relaxed))
    }
}

impl<'a> From<&'a AtomicBool> for Interrupt<'a> {
    fn from(flag: &'a AtomicBool) -> Self {
        Self::on(flag)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn it_is_raised_when_its_flag_is_set_and_never_otherwise() {
        let flag = AtomicBool::new(false);
        let i = Interrupt::on(&flag);
        assert!(!i.raised());
        flag.store(true, Ordering::Relaxed);
        assert!(i.raised());
        assert!(!Interrupt::NEVER.raised());
        assert!(!Interrupt::default().raised());
    }
}
