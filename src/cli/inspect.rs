//! `rwsim inspect`: what a recording holds.
use super::{print_json, Outcome};
use anyhow::Context;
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
    let bytes =
        std::fs::read(&a.file).with_context(|| format!("cannot read {}", a.file.display()))?;
    let name = a.file.display().to_string();
    let i = rwsim::record::inspect::inspect(&name, &bytes).map_err(anyhow::Error::from)?;
    if a.json {
        print_json(&i)
    } else {
        print!("{}", rwsim::record::inspect::report(&i));
        Ok(())
    }
}
