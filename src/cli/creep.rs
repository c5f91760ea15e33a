//! `rwsim creep`: long holds with probes.
use super::{print_results, Failure, JobOutput, Outcome};
use rwsim::analysis::shard::JobKind;
use rwsim::analysis::watch::RunOptions;
use rwsim::failure::Classify;
use rwsim::scenario;
use std::path::PathBuf;

/// Long holds: the preload set up as the scenario says, the infeed held, probes of the
/// contact force, RWM position, first resonance, F_e,ad and L_eq,max linearized about the
/// current state (and, with creep.burst_fraction_of_initial_fe_ad, lift-off by a burst).
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file (TOML), implanted (e.g. scenarios/creep.toml).
    scenario: PathBuf,
    #[command(flatten)]
    set: super::Overrides,
    /// Record the hold to this MCAP file (with several cases, the label is appended).
    #[arg(long, value_name = "FILE.mcap")]
    out: Option<PathBuf>,
    #[command(flatten)]
    output: JobOutput,
}

/// Runs it.
pub fn run(a: Args) -> Outcome {
    let mut set = scenario::load_file(&a.scenario, &a.set.set)?;
    super::require_implanted(&set, "creep")?;
    rwsim::analysis::refuse_audio(&set, "creep").map_err(|e| Failure::Usage(e.0))?;
    // Several cases name their recordings by label, also when a shard runs one of them.
    let (several, total) = (set.cases.len() > 1, set.cases.len());
    let job = a.output.job(JobKind::Creep, &set, &[]);
    if let Some(sh) = a.output.shard {
        set.cases.retain(|c| sh.takes(c.index));
    }
    let multi = indicatif::MultiProgress::new();
    super::handle_signals();
    let options = RunOptions {
        interrupt: super::interrupt(),
        progress: Some(&multi),
        ..Default::default()
    };
    let results = rwsim::analysis::creep::run(&set, a.out.as_deref(), several, options);
    let refused: Vec<String> = results
        .iter()
        .filter_map(|r| r.as_ref().err().filter(|e| e.is_input()))
        .map(|e| e.to_string())
        .collect();
    if !refused.is_empty() {
        return Err(Failure::Usage(refused.join("; ")));
    }
    let interrupted: Vec<String> = results
        .iter()
        .filter_map(|r| r.as_ref().err().filter(|e| e.is_interrupted()))
        .map(|e| e.to_string())
        .collect();
    let (cases, errors) = super::partition(
        results
            .into_iter()
            .filter(|r| !r.as_ref().is_err_and(|e| e.is_interrupted())),
    );
    let printed = print_results(
        ("cases", job.as_ref()),
        (&cases, total),
        &errors,
        &a.output,
        || out!("{}", rwsim::report::table::creep_table(&cases)),
    );
    if !interrupted.is_empty() {
        return Err(Failure::Interrupted(interrupted.join("; ")));
    }
    printed
}
