//! The `rwsim` command line: parses arguments, calls the library, prints. Exit codes:
//! 0 success, 1 a failure while computing or writing output, 2 bad input (scenario, arguments).

use anyhow::Context;
use clap::{Parser, Subcommand};
use rwsim::scenario::{self, ScenarioError};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "rwsim",
    version,
    about = "Round-window stimulation with a Floating Mass Transducer: \
statics, frequency-domain and time-domain analysis (Heckeler & Eiber 2017)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Preloaded equilibrium, linearized transfer functions, resonances and lift-off limit per case.
    Freq {
        /// Scenario file (TOML). See `rwsim defaults` for every key and its default.
        scenario: PathBuf,
        /// Override a scenario key for every case, e.g. --set preload_n=0.005 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Print the results as JSON on stdout instead of the table.
        #[arg(long)]
        json: bool,
        /// Write one row per frequency to this CSV file.
        #[arg(long, value_name = "FILE")]
        csv: Option<PathBuf>,
        /// Draw the magnitudes over log frequency into this SVG file.
        #[arg(long, value_name = "FILE.svg")]
        plot: Option<PathBuf>,
    },
    /// Print the complete default scenario (the reference calibration) as TOML.
    Defaults {
        /// Override keys before printing, as for `freq`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
}

enum Failure {
    Input(ScenarioError),
    Other(anyhow::Error),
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(e)) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
        Err(Failure::Other(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Freq {
            scenario,
            set,
            json,
            csv,
            plot,
        } => {
            let set = scenario::load_file(&scenario, &set)?;
            let report = rwsim::analysis::freq::run(&set)?;
            if let Some(path) = &csv {
                let f = std::fs::File::create(path)
                    .with_context(|| format!("cannot create {}", path.display()))?;
                rwsim::report::csv::write_freq_csv(&report, std::io::BufWriter::new(f))
                    .with_context(|| format!("cannot write {}", path.display()))?;
            }
            if let Some(path) = &plot {
                rwsim::report::plot::write_freq_svg(&report, path).map_err(anyhow::Error::from)?;
            }
            if json {
                println!(
                    "{}",
                    serde_json::to_string(&report).context("cannot encode JSON")?
                );
            } else {
                print!("{}", rwsim::report::table::freq_table(&report));
            }
            Ok(())
        }
        Command::Defaults { set } => {
            let set = scenario::load_str("<defaults>", "", &set)?;
            let text =
                toml::to_string_pretty(&set.cases[0].scenario).context("cannot encode TOML")?;
            print!("{text}");
            Ok(())
        }
    }
}
