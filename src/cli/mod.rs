//! The subcommands of `rwsim`, one module each: its clap arguments, the library call, the
//! printing. What they share is here: the error type that `main` maps to exit codes, the
//! output options of jobs over many cases or points, and the Ctrl-C flag.
pub mod check;
pub mod creep;
pub mod defaults;
pub mod figures;
pub mod fit_kelvin;
pub mod freq;
pub mod inspect;
pub mod liftoff;
pub mod merge;
pub mod reconstruct;
pub mod run;
pub mod verify;

use anyhow::Context;
use rwsim::scenario::ScenarioError;
use std::sync::atomic::{AtomicBool, Ordering};

/// Why a subcommand failed; `main` maps each to its exit code.
pub enum Failure {
    /// Bad scenario input (exit 2).
    Input(ScenarioError),
    /// A failure while computing or writing output (exit 1).
    Other(anyhow::Error),
    /// Interrupted by Ctrl-C (exit 130).
    Interrupted(String),
    /// A bad argument value or input file (exit 2, as bad input).
    Usage(String),
}

impl From<ScenarioError> for Failure {
    fn from(e: ScenarioError) -> Self {
        Self::Input(e)
    }
}
impl From<anyhow::Error> for Failure {
    fn from(e: anyhow::Error) -> Self {
        Self::Other(e)
    }
}

/// The result of a subcommand.
pub type Outcome = Result<(), Failure>;

/// A computation failure from messages (exit 1).
pub fn failed(messages: &[String]) -> Failure {
    Failure::Other(anyhow::anyhow!(messages.join("; ")))
}

/// Set by the Ctrl-C handler; runs stop at their next step.
pub static INTERRUPT: AtomicBool = AtomicBool::new(false);

/// Installs the Ctrl-C handler: the first sets [`INTERRUPT`], a second exits at once (130).
pub fn handle_ctrl_c() {
    // A failed handler install falls back to the default action.
    let _ = ctrlc::set_handler(|| {
        if INTERRUPT.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
    });
}

/// `--set KEY=VALUE` overrides of scenario keys.
#[derive(clap::Args)]
pub struct Overrides {
    /// Override a scenario key for every case, e.g. --set preload_n=0.005 (repeatable; see
    /// `rwsim keys`).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// Ok results and the messages of the failed ones, in order.
pub fn partition<T, E: std::fmt::Display>(
    results: impl IntoIterator<Item = Result<T, E>>,
) -> (Vec<T>, Vec<String>) {
    let mut ok = Vec::new();
    let mut errors = Vec::new();
    for r in results {
        match r {
            Ok(v) => ok.push(v),
            Err(e) => errors.push(e.to_string()),
        }
    }
    (ok, errors)
}

/// How a job that runs many cases or points prints its results.
#[derive(clap::Args)]
pub struct JobOutput {
    /// Print the results as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Only shard K of N of the cases or points (cluster job arrays, by their index); prints
    /// JSON lines, one per case or point, for `rwsim merge`.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<rwsim::analysis::shard::Shard>,
}

/// Prints `value` as one line of JSON.
pub fn print_json<T: serde::Serialize + ?Sized>(value: &T) -> Outcome {
    println!(
        "{}",
        serde_json::to_string(value).context("cannot encode JSON")?
    );
    Ok(())
}

/// Prints a job's results: one JSON line per item for a shard (`{key: [item]}`, for `rwsim
/// merge`), `{key: [items]}` for --json, else the text report; then fails (exit 1) with the
/// `errors` of the items that failed, if any.
pub fn print_results<T: serde::Serialize>(
    key: &str,
    items: &[T],
    errors: &[String],
    output: &JobOutput,
    text: impl FnOnce(),
) -> Outcome {
    if output.shard.is_some() {
        for it in items {
            print_json(&serde_json::json!({ key: [it] }))?;
        }
    } else if output.json {
        print_json(&serde_json::json!({ key: items }))?;
    } else {
        text();
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(failed(errors))
    }
}

/// Creates `path` and writes it with `write` (errors name the file).
pub fn write_file(
    path: &std::path::Path,
    write: impl FnOnce(std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Outcome {
    let f =
        std::fs::File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
    write(std::io::BufWriter::new(f))
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}
