//! `rwsim diff`: two recordings of the same case compared, without rerunning.
use super::{escaped, print_json, Failure, Outcome};
use rwsim::analysis::verify::{diff_files, VerifyOptions};
use rwsim::report::verify::verdict_text;
use std::path::PathBuf;

/// Compares two existing recordings of the same case, without rerunning: what did a change
/// do to the lift-off pattern? Exit 0 when they match, 1 when they differ, 2 when one
/// cannot be read.
#[derive(clap::Args)]
pub struct Args {
    /// The reference recording.
    a: PathBuf,
    /// The recording to compare with it.
    b: PathBuf,
    /// Event-time tolerance [s] (default as for verify, from A's rtol).
    #[arg(long, value_name = "SECONDS")]
    time_tol: Option<f64>,
    /// Also compare /state and /contact sample by sample.
    #[arg(long)]
    samples: bool,
    /// Print the verdict as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// List every moved event, velocity and changed summary number (the text report
    /// otherwise summarizes them).
    #[arg(long, short)]
    verbose: bool,
}

/// Runs `diff`.
pub fn run(a: Args) -> Outcome {
    let options = VerifyOptions {
        time_tol_s: super::verify::checked_tolerance(a.time_tol)?,
        samples: a.samples,
        ..Default::default()
    };
    let v =
        diff_files(&a.a, &a.b, &options).map_err(|e| Failure::Usage(escaped(&e.to_string())))?;
    if a.json {
        print_json(&v)?;
    } else {
        out!("{}", escaped(&verdict_text(&v, a.verbose)));
    }
    if v.comparison.matches {
        Ok(())
    } else {
        Err(Failure::Other(anyhow::anyhow!(
            "the recordings differ: {}",
            v.comparison
                .first_difference
                .as_deref()
                .unwrap_or("in the summary or the samples")
        )))
    }
}
