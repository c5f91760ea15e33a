//! Analyses built on the model: the frequency-domain job and the time-domain run.
pub mod freq;
pub mod run;
