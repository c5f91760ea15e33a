//! The `rwsim` command line: a thin shell over the library. Each subcommand lives in its own
//! module of [`cli`] (its arguments, one library call, its printing); this file dispatches and
//! maps failures to exit codes, in one place.
// Reports reach stdout through `cli::stdout` only (`outln!`, `out!`): `println!` panics on a
// write error.
#![deny(clippy::print_stdout)]
mod cli;

use clap::{Parser, Subcommand};
use cli::Failure;
use std::process::ExitCode;

const EXIT_CODES: &str = "Exit codes: 0 success; 1 a computation failed, a check failed or \
output could not be written; 2 bad input (scenario, arguments, input files: the file, key and \
allowed range are named); 130 interrupted by Ctrl-C (SIGINT), 143 by SIGTERM (recordings are \
finished up to there, with an `interrupted` event).";

#[derive(Parser)]
#[command(
    name = "rwsim",
    version,
    about = "Round-window stimulation with a Floating Mass Transducer: \
statics, frequency-domain and time-domain analysis (Heckeler & Eiber 2017)",
    after_help = EXIT_CODES
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    Freq(cli::freq::Args),
    Run(cli::run::Args),
    Liftoff(cli::liftoff::Args),
    Creep(cli::creep::Args),
    Check(cli::check::Args),
    Merge(cli::merge::Args),
    FitKelvin(cli::fit_kelvin::Args),
    Reconstruct(cli::reconstruct::Args),
    Figures(cli::figures::Args),
    Inspect(cli::inspect::Args),
    Recover(cli::recover::Args),
    Defaults(cli::defaults::DefaultsArgs),
    Keys(cli::keys::Args),
    Population(cli::population::Args),
    Calibrate(cli::calibrate::Args),
    Design(cli::design::Args),
    Verify(cli::verify::VerifyArgs),
    Diff(cli::diff::Args),
}

fn main() -> ExitCode {
    // SIGPIPE keeps Rust's disposition (ignored): a closed stdout is an EPIPE that
    // `cli::stdout` handles, ending the report quietly while the command finishes its files.
    let command = match Cli::try_parse() {
        Ok(c) => c.command,
        Err(e) => return clap_exit(&e),
    };
    // The jobs that watch for Ctrl-C themselves (and finish their recordings or print what is
    // done) install their handlers when they start; the others end at once with 130 or 143.
    let watches_signals = matches!(
        command,
        Command::Run(_)
            | Command::Liftoff(_)
            | Command::Creep(_)
            | Command::Population(_)
            | Command::Design(_)
            | Command::Verify(_)
    );
    if !watches_signals {
        cli::exit_on_signals();
    }
    let outcome = match command {
        Command::Freq(a) => cli::freq::run(a),
        Command::Run(a) => cli::run::run(a),
        Command::Liftoff(a) => cli::liftoff::run(a),
        Command::Creep(a) => cli::creep::run(a),
        Command::Check(a) => cli::check::run(a),
        Command::Merge(a) => cli::merge::run(a),
        Command::FitKelvin(a) => cli::fit_kelvin::run(a),
        Command::Reconstruct(a) => cli::reconstruct::run(a),
        Command::Figures(a) => cli::figures::run(a),
        Command::Inspect(a) => cli::inspect::run(a),
        Command::Recover(a) => cli::recover::run(a),
        Command::Defaults(a) => cli::defaults::defaults(a),
        Command::Keys(a) => cli::keys::run(a),
        Command::Population(a) => cli::population::run(a),
        Command::Calibrate(a) => cli::calibrate::run(a),
        Command::Design(a) => cli::design::run(a),
        Command::Verify(a) => cli::verify::verify(a),
        Command::Diff(a) => cli::diff::run(a),
    };
    // A job that succeeded but could not write its report to stdout failed (exit 1).
    let outcome = match (outcome, cli::stdout::error()) {
        (Ok(()), Some(e)) => Err(Failure::Other(anyhow::anyhow!(
            "cannot write to standard output: {e}"
        ))),
        (outcome, _) => outcome,
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Usage(m)) => {
            eprintln!("error: {}", cli::escaped(&m));
            ExitCode::from(2)
        }
        Err(Failure::Other(e)) => {
            eprintln!("error: {}", cli::escaped(&format!("{e:#}")));
            ExitCode::from(1)
        }
        Err(Failure::Interrupted(m)) => {
            eprintln!("interrupted: {}", cli::escaped(&m));
            ExitCode::from(cli::interrupted_exit_code())
        }
    }
}

/// Prints clap's help, version or usage error and exits with its code (0 for help and
/// version, 2 for a usage error); help that cannot be written (other than to a closed pipe)
/// is exit 1, as any report that cannot be written.
fn clap_exit(e: &clap::Error) -> ExitCode {
    let code = e.exit_code().clamp(0, 255) as u8;
    match e.print() {
        Err(w) if code == 0 && !cli::stdout::is_closed_pipe(&w) => {
            eprintln!("error: cannot write to standard output: {w}");
            ExitCode::from(1)
        }
        _ => ExitCode::from(code),
    }
}
