//! Analyses built on the model: the frequency-domain job.
pub mod freq;
