//! Settings, statistics and errors of a run.
use super::Method;

/// A grid sampled sparsely before a time: only every `every`-th sample before `until_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sparse {
    /// Every how many grid samples one is taken before `until_s` (1: all) \[-\].
    pub every: u64,
    /// From this time on every sample is taken \[s\].
    pub until_s: f64,
}

impl Sparse {
    /// The whole grid sampled.
    pub const NONE: Self = Self {
        every: 1,
        until_s: 0.0,
    };

    /// Whether grid sample `k` at time `t_s` \[s\] is left out.
    pub fn skips(&self, k: u64, t_s: f64) -> bool {
        self.every > 1 && !k.is_multiple_of(self.every) && t_s < self.until_s
    }
}

/// Solver settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Integration method.
    pub method: Method,
    /// End time \[s\].
    pub t_end_s: f64,
    /// Sampling interval \[s\].
    pub sample_dt_s: f64,
    /// Where the grid is sampled sparsely (a dense grid only where an analysis needs it).
    pub sparse: Sparse,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance of displacements \[m\] (the system scales it per state).
    pub atol_m: f64,
    /// Restitution coefficient e in \[0, 1\] of rigid contacts.
    pub restitution: f64,
    /// Impacts slower than this are plastic \[m/s\].
    pub zeno_velocity_m_per_s: f64,
    /// An impact sooner than this after the previous one on the same contact is plastic
    /// \[s\]: chatter under a force that keeps pushing the bodies together does not decay in
    /// speed, only in flight time.
    pub zeno_flight_s: f64,
    /// The longest step \[s\] of the one-step methods (tsit45, vern65, esdirk34, tr_bdf2): a
    /// sampled input's interval, so that no step passes over a sample; BDF is not limited
    /// (changing its step from outside would restart it at order 1).
    pub max_step_s: Option<f64>,
    /// Bounds on the work the run may take ([`WorkLimits::NONE`]: none).
    pub work: WorkLimits,
}

/// Bounds on the real work of one integration, checked as it goes: it stops with
/// [`TransientError::Limit`] at the step or sample that reaches one (the jobs under
/// `[limits]` set them; their estimate before the start is only an early refusal).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WorkLimits {
    /// Accepted steps (`limits.max_steps`).
    pub max_steps: u64,
    /// Recorded samples (`limits.max_samples`): the samples handed to the observer, at the
    /// grid and at events, are bounded by `max_samples * every`.
    pub max_samples: u64,
    /// Samples handed out per recorded sample (an analysis may sample more densely than the
    /// recording).
    pub every: u64,
}

impl WorkLimits {
    /// No bound.
    pub const NONE: Self = Self {
        max_steps: u64::MAX,
        max_samples: u64::MAX,
        every: 1,
    };
}

/// What went wrong in a run.
#[derive(Debug, thiserror::Error)]
pub enum TransientError {
    /// The integrator failed.
    #[error("integrator failed at t = {t_s} s: {source}")]
    Solver {
        /// Time of failure \[s\].
        t_s: f64,
        /// diffsol's error.
        #[source]
        source: diffsol::DiffsolError,
    },
    /// The explicit core failed ([`super::rk`]).
    #[error("integrator failed at t = {t_s} s: {source}")]
    Explicit {
        /// Time of failure \[s\].
        t_s: f64,
        /// Why.
        #[source]
        source: super::rk::RkError,
    },
    /// The segments stopped advancing: mode switches the event location cannot separate.
    #[error("integrator failed at t = {t_s} s: no progress: {segments} segments in a row advanced less than {min_s:e} s (mode switches the event location cannot separate; try another transient.method or tighter tolerances)")]
    Stalled {
        /// Time reached \[s\].
        t_s: f64,
        /// Segments in a row without progress.
        segments: usize,
        /// The least advance that counts as progress \[s\].
        min_s: f64,
    },
    /// The state left the model's validity ([`crate::system::Hybrid::invalid`]).
    #[error("the model does not hold at t = {t_s:.9} s: {message}")]
    Invalid {
        /// Time \[s\].
        t_s: f64,
        /// Why.
        message: String,
    },
    /// The integration reached one of its [`WorkLimits`].
    #[error("stopped at t = {t_s:.6} s: the run reached key `{key}` = {limit} ({what}); shorten the run or raise the limit deliberately")]
    Limit {
        /// Time reached \[s\].
        t_s: f64,
        /// The scenario key of the limit.
        key: &'static str,
        /// Its value.
        limit: u64,
        /// What it counts.
        what: &'static str,
    },
    /// An observer asked to stop (e.g. Ctrl-C).
    #[error("interrupted at t = {t_s} s")]
    Interrupted {
        /// Time reached \[s\].
        t_s: f64,
    },
}

impl TransientError {
    /// The simulated time at which the run stopped \[s\].
    pub fn t_s(&self) -> f64 {
        match self {
            Self::Solver { t_s, .. }
            | Self::Explicit { t_s, .. }
            | Self::Stalled { t_s, .. }
            | Self::Invalid { t_s, .. }
            | Self::Limit { t_s, .. }
            | Self::Interrupted { t_s } => *t_s,
        }
    }
}

/// Statistics of a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Stats {
    /// Accepted integrator steps.
    pub steps: usize,
    /// Integration segments (mode switches and input breakpoints + 1).
    pub segments: usize,
    /// The longest accepted step \[s\].
    pub max_step_s: f64,
    /// Segments a per-segment choice ([`super::Method::AutoBdf`], [`super::Method::AutoEsdirk34`])
    /// integrated with the explicit core (vern65 or tsit45, `Explicit::for_run` in
    /// `transient/method.rs`); the others took its implicit method.
    pub explicit_segments: usize,
}
