//! `rwsim inspect`: what a recording holds.
use super::{print_json, Failure, Outcome};
use std::path::PathBuf;

/// Channels, message counts, time range, events and summary of a recording; also recovers
/// what a truncated recording (a killed run) holds and says what was lost.
#[derive(clap::Args)]
pub struct Args {
    /// Recording (MCAP).
    file: PathBuf,
    /// Print the inspection as JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// Runs it.
pub fn run(a: Args) -> Outcome {
    // A file that is no recording at all is bad input (exit 2), as a missing one is.
    let i =
        rwsim::record::inspect::inspect_file(&a.file).map_err(|e| Failure::Usage(e.to_string()))?;
    if a.json {
        print_json(&i)
    } else {
        out!("{}", super::escaped(&rwsim::record::inspect::report(&i)));
        Ok(())
    }
}
