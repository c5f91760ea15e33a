//! `rwsim creep`: long holds with probes.
use super::{print_results, JobOutput, Outcome};
use rwsim::analysis::watch::RunOptions;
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
    // Several cases name their recordings by label, also when a shard runs one of them.
    let several = set.cases.len() > 1;
    if let Some(sh) = a.output.shard {
        set.cases.retain(|c| sh.takes(c.index));
    }
    let multi = indicatif::MultiProgress::new();
    let options = RunOptions {
        interrupt: None,
        progress: Some(&multi),
    };
    let (cases, errors) = super::partition(rwsim::analysis::creep::run(
        &set,
        a.out.as_deref(),
        several,
        options,
    ));
    print_results("cases", &cases, &errors, &a.output, || {
        print!("{}", rwsim::report::table::creep_table(&cases))
    })
}
