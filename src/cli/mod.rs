//! The subcommands of `rwsim`, one module each: its clap arguments, the library call, the
//! printing. What they share is here: the error type that `main` maps to exit codes, the
//! output options of jobs over many cases or points, and the Ctrl-C flag.
pub mod calibrate;
pub mod check;
pub mod creep;
pub mod defaults;
pub mod figures;
pub mod fit_kelvin;
pub mod freq;
pub mod inspect;
pub mod liftoff;
pub mod merge;
pub mod population;
pub mod reconstruct;
pub mod run;
pub mod verify;

use anyhow::Context;
use rwsim::scenario::ScenarioError;
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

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

/// Set by SIGINT (Ctrl-C) or SIGTERM; runs stop at their next step and finish their
/// recordings.
pub static INTERRUPT: AtomicBool = AtomicBool::new(false);

/// The signal that set [`INTERRUPT`] (0 before any).
static SIGNAL: AtomicI32 = AtomicI32::new(0);

/// Installs the handlers of SIGINT and SIGTERM: the first signal sets [`INTERRUPT`], a second
/// exits at once with 128 + its number. (Installing replaces an inherited "ignore", so a job
/// started in the background still stops on SIGINT.)
pub fn handle_signals() {
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        // SAFETY: the action only touches atomics and calls `_exit`, both async-signal-safe.
        let installed = unsafe {
            signal_hook::low_level::register(sig, move || {
                if INTERRUPT.swap(true, Ordering::SeqCst) {
                    signal_hook::low_level::exit(128 + sig);
                }
                SIGNAL.store(sig, Ordering::SeqCst);
            })
        };
        // Without a handler the signal keeps its default action (the process ends).
        let _ = installed;
    }
}

/// The exit code of an interrupted run: 128 + the signal (130 for SIGINT, 143 for SIGTERM).
pub fn interrupted_exit_code() -> u8 {
    match SIGNAL.load(Ordering::SeqCst) {
        0 => 130,
        sig => (128 + sig).clamp(0, 255) as u8,
    }
}

/// The scenario's cases must all be implanted for a time-domain job (exit 2 naming the file,
/// the case and the key otherwise).
pub fn require_implanted(set: &rwsim::scenario::ScenarioSet, job: &str) -> Outcome {
    rwsim::analysis::require_implanted(set, job).map_err(Failure::Usage)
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

/// Prints a job's results: one JSON line per item for a shard (`{key: [item], "total":
/// total}`, for `rwsim merge`, which checks that all `total` items arrived), `{key: [items]}`
/// for --json, else the text report; then fails (exit 1) with the `errors` of the items that
/// failed, if any.
pub fn print_results<T: serde::Serialize>(
    key: &str,
    (items, total): (&[T], usize),
    errors: &[String],
    output: &JobOutput,
    text: impl FnOnce(),
) -> Outcome {
    if output.shard.is_some() {
        for it in items {
            print_json(&serde_json::json!({ key: [it], "total": total }))?;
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

/// Refuses an output path that would overwrite one of the command's `inputs` (the scenario,
/// a data file) or write through a symbolic link (exit 2).
pub fn guard_output(path: &std::path::Path, inputs: &[&std::path::Path]) -> Outcome {
    let shown = path.display();
    if std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) {
        return Err(Failure::Usage(format!(
            "{shown}: is a symbolic link; outputs are written only to regular files"
        )));
    }
    if let Ok(out) = std::fs::canonicalize(path) {
        if inputs
            .iter()
            .any(|i| std::fs::canonicalize(i).is_ok_and(|i| i == out))
        {
            return Err(Failure::Usage(format!(
                "{shown}: is an input of this command; refusing to overwrite it"
            )));
        }
    }
    Ok(())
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
