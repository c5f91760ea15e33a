//! Analyses built on the model: the frequency-domain job and the time-domain run.
pub mod check;
pub mod creep;
pub mod distortion;
pub mod freq;
pub mod liftoff;
pub mod parallel;
pub mod run;
pub mod shard;
