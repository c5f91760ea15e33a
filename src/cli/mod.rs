//! The subcommands of `rwsim`, one module each: its clap arguments, the library call, the
//! printing. What they share is here: the error type that `main` maps to exit codes, the
//! output options of jobs over many cases or points, and the Ctrl-C flag.
// First, so that its `outln!` and `out!` are in scope in every subcommand's module.
#[macro_use]
pub mod stdout;
pub mod calibrate;
pub mod check;
pub mod creep;
pub mod defaults;
pub mod design;
pub mod diff;
pub mod figures;
pub mod fit_kelvin;
pub mod freq;
pub mod inspect;
pub mod keys;
pub mod liftoff;
pub mod merge;
pub mod population;
pub mod reconstruct;
pub mod recover;
pub mod run;
pub mod verify;

use anyhow::Context;
use rwsim::failure::{Classify, FailureKind};
use rwsim::scenario::ScenarioError;
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

/// Why a subcommand failed; `main` maps each to its exit code.
pub enum Failure {
    /// A failure while computing or writing output (exit 1).
    Other(anyhow::Error),
    /// Interrupted by Ctrl-C (exit 130).
    Interrupted(String),
    /// A bad argument value or input file (exit 2, as bad input).
    Usage(String),
}

impl Failure {
    /// The failure of a job's error, by its kind ([`Classify`]): bad input, a computation's
    /// failure or an interruption.
    pub fn of<E>(e: E) -> Self
    where
        E: Classify + std::error::Error + Send + Sync + 'static,
    {
        match e.kind() {
            FailureKind::Input => Self::Usage(e.to_string()),
            FailureKind::Computation => Self::Other(anyhow::Error::from(e)),
            FailureKind::Interrupted => Self::Interrupted(e.to_string()),
        }
    }
}

impl From<ScenarioError> for Failure {
    fn from(e: ScenarioError) -> Self {
        Self::of(e)
    }
}

impl From<rwsim::study::StudyError> for Failure {
    fn from(e: rwsim::study::StudyError) -> Self {
        Self::of(e)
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

/// The interrupt the signal handlers raise ([`INTERRUPT`]), for the jobs to watch.
pub fn interrupt() -> rwsim::interrupt::Interrupt<'static> {
    rwsim::interrupt::Interrupt::on(&INTERRUPT)
}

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

/// For the jobs that stop at once rather than at their next step (they keep no partial
/// output: `freq`, `check`, `calibrate`, ...): SIGINT and SIGTERM end the process with
/// 128 + the signal's number (130, 143), as the others do, instead of killing it.
pub fn exit_on_signals() {
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        // SAFETY: the action only calls `_exit`, which is async-signal-safe.
        let installed = unsafe {
            signal_hook::low_level::register(sig, move || signal_hook::low_level::exit(128 + sig))
        };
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
    rwsim::analysis::require_implanted(set, job).map_err(|e| Failure::Usage(e.0))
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

impl JobOutput {
    /// The job a shard's lines name ([`JobId::of`], a hash of the whole scenario set: taken
    /// before the set is cut to the shard), None without --shard, which needs no hash.
    ///
    /// [`JobId::of`]: rwsim::analysis::shard::JobId::of
    pub fn job(
        &self,
        kind: rwsim::analysis::shard::JobKind,
        set: &rwsim::scenario::ScenarioSet,
        sweep: &[f64],
    ) -> Option<rwsim::analysis::shard::JobId> {
        self.shard
            .map(|_| rwsim::analysis::shard::JobId::of(kind, set, sweep))
    }
}

/// Prints `value` as one line of JSON, with every negative zero written as 0.0 (a -0.0 from
/// a rounding means nothing to a reader, and some parsers keep the sign).
pub fn print_json<T: serde::Serialize + ?Sized>(value: &T) -> Outcome {
    let text = serde_json::to_string(value).context("cannot encode JSON")?;
    outln!("{}", without_negative_zero(&text));
    Ok(())
}

/// JSON text with each number token `-0.0` (outside strings) written `0.0`; everything else
/// byte for byte.
fn without_negative_zero(json: &str) -> std::borrow::Cow<'_, str> {
    if !json.contains("-0.0") {
        return std::borrow::Cow::Borrowed(json);
    }
    let b = json.as_bytes();
    let mut out = String::with_capacity(json.len());
    let (mut in_string, mut escaped, mut from) = (false, false, 0);
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if in_string {
            match (escaped, c) {
                (true, _) => escaped = false,
                (false, b'\\') => escaped = true,
                (false, b'"') => in_string = false,
                _ => {}
            }
        } else if c == b'"' {
            in_string = true;
        } else if c == b'-'
            && b[i..].starts_with(b"-0.0")
            && b.get(i + 4).is_none_or(|n| matches!(n, b',' | b']' | b'}'))
        {
            out.push_str(&json[from..i]);
            from = i + 1;
        }
        i += 1;
    }
    out.push_str(&json[from..]);
    std::borrow::Cow::Owned(out)
}

/// Prints a job's results: one JSON line per item for a shard, whose `job` is then given
/// ([`JobOutput::job`]; `{key: [item], "total": total, "job": job}`, for `rwsim merge`,
/// which checks that all lines come from one job and all `total` items arrived),
/// `{key: [items]}` for --json, else the text report; then fails (exit 1) with the `errors`
/// of the items that failed, if any.
pub fn print_results<T: serde::Serialize>(
    (key, job): (&str, Option<&rwsim::analysis::shard::JobId>),
    (items, total): (&[T], usize),
    errors: &[String],
    output: &JobOutput,
    text: impl FnOnce(),
) -> Outcome {
    if let Some(job) = job {
        for it in items {
            print_json(&serde_json::json!({ key: [it], "total": total, "job": job }))?;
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

/// Text from a file, safe for the terminal: control characters escaped
/// ([`rwsim::report::terminal::escape_controls`]).
pub fn escaped(text: &str) -> String {
    rwsim::report::terminal::escape_controls(text).into_owned()
}

impl From<rwsim::files::FileError> for Failure {
    fn from(e: rwsim::files::FileError) -> Self {
        match e.refused {
            true => Self::Usage(e.to_string()),
            false => Self::Other(anyhow::anyhow!(e.to_string())),
        }
    }
}

/// Refuses outputs that would overwrite one of the command's `inputs`, write through a
/// symbolic link, replace a file of another kind, or share a path with another output (exit
/// 2; [`rwsim::files::check_outputs`]).
pub fn check_outputs(
    outputs: &[(&std::path::Path, rwsim::files::Kind)],
    inputs: &[&std::path::Path],
) -> Outcome {
    Ok(rwsim::files::check_outputs(outputs, inputs)?)
}

/// The outputs that were given, of the optional paths of a command.
pub fn outputs<'a>(
    paths: &[(&'a Option<std::path::PathBuf>, rwsim::files::Kind)],
) -> Vec<(&'a std::path::Path, rwsim::files::Kind)> {
    paths
        .iter()
        .filter_map(|(p, k)| p.as_deref().map(|p| (p, *k)))
        .collect()
}

/// [`read_input`] of UTF-8 text.
pub fn read_input_text(path: &std::path::Path) -> Result<String, Failure> {
    Ok(rwsim::files::read_input_text(
        path,
        rwsim::files::MAX_TEXT_BYTES,
    )?)
}

/// Writes `path` atomically through a buffered writer, every write and the final flush
/// checked ([`rwsim::files::write_atomic_buffered`]): a write error is exit 1 naming the file,
/// and the old file stays.
pub fn write_file(
    path: &std::path::Path,
    write: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Outcome {
    rwsim::files::write_atomic_buffered(path, write)?;
    Ok(())
}

/// Runs `work` with a progress bar of `total` items on stderr (an indicatif `template`); `work`
/// counts the items done in the counter it is given.
pub fn with_progress<T>(
    template: &str,
    total: usize,
    work: impl FnOnce(&std::sync::atomic::AtomicUsize) -> T,
) -> T {
    use std::sync::atomic::AtomicUsize;
    let done = AtomicUsize::new(0);
    let finished = AtomicBool::new(false);
    std::thread::scope(|s| {
        s.spawn(|| {
            let bar = indicatif::ProgressBar::new(total as u64).with_style(
                indicatif::ProgressStyle::with_template(template).expect("a valid template"),
            );
            while !finished.load(Ordering::Relaxed) {
                bar.set_position(done.load(Ordering::Relaxed) as u64);
                std::thread::sleep(std::time::Duration::from_millis(100));
            }
            bar.finish_and_clear();
        });
        let r = work(&done);
        finished.store(true, Ordering::Relaxed);
        r
    })
}

/// Draws a plot into the SVG `path` and renders the PNG beside it.
pub fn plot_with_png(
    path: &std::path::Path,
    draw: impl FnOnce(&std::path::Path) -> Result<(), rwsim::report::plot::PlotError>,
) -> Outcome {
    draw(path).map_err(anyhow::Error::from)?;
    rwsim::report::figures::svg_to_png(path).map_err(anyhow::Error::from)?;
    Ok(())
}

/// The end of a study: its warnings on stderr, then the report as JSON or as the `table`.
pub fn print_report<T: serde::Serialize>(
    report: &T,
    warnings: &[String],
    json: bool,
    table: impl FnOnce() -> String,
) -> Outcome {
    for w in warnings {
        eprintln!("warning: {w}");
    }
    if json {
        print_json(report)
    } else {
        out!("{}", table());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::without_negative_zero;

    #[test]
    fn negative_zeros_become_zeros_and_nothing_else_changes() {
        assert_eq!(
            without_negative_zero(r#"{"a":-0.0,"b":[-0.0,-0.01,1.0],"c":"x -0.0 y","d":-0.0}"#),
            r#"{"a":0.0,"b":[0.0,-0.01,1.0],"c":"x -0.0 y","d":0.0}"#
        );
        assert_eq!(
            without_negative_zero(r#"{"e":"\"-0.0","f":-0.05}"#),
            r#"{"e":"\"-0.0","f":-0.05}"#
        );
    }
}
