//! Analyses built on the model: the frequency-domain job ([`freq`]) and the time-domain jobs,
//! which all go the same way: [`prepare`] a case, simulate it through [`watch`] with the job's
//! own observer, summarize what that observer saw. `run`, `creep`, `liftoff`, `check` and
//! `figures` differ only in what they ask and what they summarize.
pub mod audio;
pub mod case_error;
pub mod check;
pub mod creep;
pub mod distortion;
pub mod freq;
pub mod liftoff;
pub mod measured_ears;
pub mod merge;
pub mod onset;
pub mod parallel;
pub mod prepare;
pub mod run;
pub mod shard;
mod trial;
pub mod verify;
pub mod watch;

/// A scenario a job does not take (bad input): the message names the file, the case, the key
/// and what the job needs.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct NotForJob(pub String);

/// The time-domain jobs (`run`, `liftoff`, `creep`) need the implanted ear: the message for
/// the first case of `set` that is not (bad input), naming the job.
pub fn require_implanted(set: &crate::scenario::ScenarioSet, job: &str) -> Result<(), NotForJob> {
    match set
        .cases
        .iter()
        .find(|c| c.validated.model.configuration != crate::model::Configuration::Implanted)
    {
        None => Ok(()),
        Some(c) => Err(NotForJob(format!(
            "{} (case \"{}\"): key `configuration` = \"{}\": `rwsim {job}` needs \"implanted\" (the actuator on the round window); `rwsim freq` analyses the other configurations",
            set.file,
            c.label,
            c.validated.model.configuration.as_str()
        ))),
    }
}

/// `rwsim creep` holds the preload (excitation "none", or a sine, chirp or step): the message
/// for the first case of `set` with an audio excitation (bad input), naming the job.
pub fn refuse_audio(set: &crate::scenario::ScenarioSet, job: &str) -> Result<(), NotForJob> {
    match set
        .cases
        .iter()
        .find(|c| c.scenario.excitation.kind == crate::scenario::types::ExcitationKind::Audio)
    {
        None => Ok(()),
        Some(c) => Err(NotForJob(format!(
            "{} (case \"{}\"): key `excitation.kind` = \"audio\": `rwsim {job}` takes \"none\", \"sine\", \"chirp\" or \"step\"; a sound runs with `rwsim run` and `rwsim liftoff`",
            set.file, c.label
        ))),
    }
}
