//! Analyses built on the model: the frequency-domain job ([`freq`]) and the time-domain jobs,
//! which all go the same way: [`prepare`] a case, simulate it through [`watch`] with the job's
//! own observer, summarize what that observer saw. `run`, `creep`, `liftoff`, `check` and
//! `figures` differ only in what they ask and what they summarize.
pub mod check;
pub mod creep;
pub mod distortion;
pub mod freq;
pub mod liftoff;
pub mod parallel;
pub mod prepare;
pub mod run;
pub mod shard;
pub mod verify;
pub mod watch;
