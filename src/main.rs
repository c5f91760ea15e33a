//! The `rwsim` command line: parses arguments, calls the library, prints. Exit codes:
//! 0 success, 1 a failure while computing or writing output, 2 bad input (scenario, arguments),
//! 130 interrupted by Ctrl-C (SIGINT; the recordings are finished up to the interruption).

use anyhow::Context;
use clap::{Parser, Subcommand};
use rwsim::scenario::{self, ScenarioError};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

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
    /// Time-domain run with unilateral contact, recorded to MCAP. Without SCENARIO: the built-in
    /// lift-off case (1 mN, rigid contact, 1 kHz at 1.1 F_e,ad), written to recordings/default.mcap.
    Run {
        /// Scenario file (TOML); omit for the built-in default (scenarios/liftoff.toml).
        scenario: Option<PathBuf>,
        /// Override a scenario key for every case (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Recording file; with several cases each gets the case label appended.
        #[arg(long, value_name = "FILE.mcap")]
        out: Option<PathBuf>,
        #[command(flatten)]
        output: JobOutput,
    },
    /// Lift-off onset per case and frequency: F_e,ad and L_eq,max from the frequency domain, the
    /// onset amplitude by bisection in the time domain, their ratio, THD below and above.
    Liftoff {
        /// Scenario file (TOML), implanted.
        scenario: PathBuf,
        /// Frequencies [Hz], comma-separated (default: 10 log-spaced from 200 Hz to 4 kHz).
        #[arg(long, value_name = "F1,F2,...", value_delimiter = ',')]
        freqs: Option<Vec<f64>>,
        /// Override a scenario key for every case (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Write one row per point to this CSV file.
        #[arg(long, value_name = "FILE")]
        csv: Option<PathBuf>,
        /// Draw L_eq,max with the onsets as markers into this SVG file.
        #[arg(long, value_name = "FILE.svg")]
        plot: Option<PathBuf>,
        #[command(flatten)]
        output: JobOutput,
    },
    /// Long holds: the preload set up as the scenario says, the infeed held, probes of the
    /// contact force, RWM position, first resonance, F_e,ad and L_eq,max linearized about the
    /// current state (and, with creep.burst_fraction_of_initial_fe_ad, lift-off by a burst).
    Creep {
        /// Scenario file (TOML), implanted (e.g. scenarios/creep.toml).
        scenario: PathBuf,
        /// Override a scenario key for every case (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Record the hold to this MCAP file (with several cases, the label is appended).
        #[arg(long, value_name = "FILE.mcap")]
        out: Option<PathBuf>,
        #[command(flatten)]
        output: JobOutput,
    },
    /// Cross-checks of the time domain against independent values (small-signal |G|, lift-off
    /// onset against F_e,ad, creep end state against the relaxed statics, event-time
    /// convergence); exits with 1 when one fails. Without SCENARIO: the shipped liftoff,
    /// hammering and creep scenarios.
    Check {
        /// Scenario file (TOML); omit for the shipped scenarios.
        scenario: Option<PathBuf>,
        /// Override a scenario key for every case (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Print the rows as JSON on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Merges the JSON lines of `--shard` runs (liftoff, run, creep) into one `--json` result.
    Merge {
        /// JSON-lines files of the shards (any order).
        files: Vec<PathBuf>,
    },
    /// Kelvin parameters (c1, c2, d2, tau) per step of a step-and-hold indentation record
    /// (columns t_s, y_m, f_n), their polynomials over displacement, and a scenario fragment.
    FitKelvin {
        /// The record (CSV).
        data: PathBuf,
        /// Print the fit as JSON on stdout.
        #[arg(long)]
        json: bool,
        /// Draw the record and the fitted steps into this SVG file.
        #[arg(long, value_name = "FILE.svg")]
        plot: Option<PathBuf>,
    },
    /// Rigid-body motion u = [x, y, z, alpha, beta, gamma] of the housing from measured 3-D point
    /// displacements (Eq. 16-19), least squares per sample, with its residual.
    Reconstruct {
        /// Body-fixed positions: columns point, x_m, y_m, z_m (at least 3 points, not on a line).
        #[arg(long, value_name = "POINTS.csv")]
        geometry: PathBuf,
        /// Displacements: t_s (or freq_hz with _re/_im parts), then <point>_ux_m, _uy_m, _uz_m.
        motion: PathBuf,
        /// Print the samples as JSON on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Regenerates the paper's figures (Fig. 4, 5b, 9b, 11, 12a, 13) and the time-domain
    /// figures (a lift-off trajectory, a creep curve) from the shipped scenarios, as SVG and PNG.
    Figures {
        /// Output directory.
        #[arg(long, value_name = "DIR", default_value = "recordings/figures")]
        out: PathBuf,
    },
    /// Channels, message counts, time range, events and summary of a recording; also recovers
    /// what a truncated recording (a killed run) holds and says what was lost.
    Inspect {
        /// Recording (MCAP).
        file: PathBuf,
        /// Print the inspection as JSON on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Print the complete default scenario (the reference calibration) as TOML.
    Defaults {
        /// Override keys before printing, as for `freq`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
}

/// How a job that runs many cases or points prints its results.
#[derive(clap::Args)]
struct JobOutput {
    /// Print the results as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Only shard K of N of the cases or points (cluster job arrays, by their index); prints
    /// JSON lines, one per case or point, for `rwsim merge`.
    #[arg(long, value_name = "K/N")]
    shard: Option<rwsim::analysis::shard::Shard>,
}

enum Failure {
    Input(ScenarioError),
    Other(anyhow::Error),
    Interrupted(String),
    /// A bad argument value (exit 2, as bad input).
    Usage(String),
}

/// Set by the Ctrl-C handler; runs stop at their next step.
static INTERRUPT: AtomicBool = AtomicBool::new(false);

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
        Err(Failure::Usage(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(2)
        }
        Err(Failure::Interrupted(m)) => {
            eprintln!("interrupted: {m}");
            ExitCode::from(130)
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
        Command::Run {
            scenario,
            set,
            out,
            output,
        } => {
            let shard = output.shard;
            let (set, default_out) = match &scenario {
                Some(path) => {
                    let stem = path
                        .file_stem()
                        .and_then(|s| s.to_str())
                        .unwrap_or("run")
                        .to_string();
                    (
                        scenario::load_file(path, &set)?,
                        PathBuf::from("recordings").join(format!("{stem}.mcap")),
                    )
                }
                None => (
                    scenario::load_str(
                        "<built-in scenarios/liftoff.toml>",
                        rwsim::DEFAULT_RUN_SCENARIO,
                        &set,
                    )?,
                    PathBuf::from("recordings/default.mcap"),
                ),
            };
            let out = out.unwrap_or(default_out);
            let single = set.cases.len() == 1;
            let mut set = set;
            if let Some(sh) = shard {
                set.cases.retain(|c| sh.takes(c.index));
            }
            let paths: Vec<PathBuf> = set
                .cases
                .iter()
                .map(|c| rwsim::analysis::run::recording_path(&out, &c.label, single))
                .collect();
            // A second Ctrl-C (or a failed handler install) falls back to the default action.
            let _ = ctrlc::set_handler(|| {
                if INTERRUPT.swap(true, Ordering::SeqCst) {
                    std::process::exit(130);
                }
            });
            let multi = indicatif::MultiProgress::new();
            let options = rwsim::analysis::run::RunOptions {
                interrupt: Some(&INTERRUPT),
                progress: Some(&multi),
            };
            let mut results = Vec::new();
            let mut interrupted = Vec::new();
            let mut failed = Vec::new();
            for r in rwsim::analysis::run::run_cases(&set, &paths, options) {
                match r {
                    Ok(r) => results.push(r),
                    Err(e @ rwsim::analysis::run::RunError::Interrupted { .. }) => {
                        interrupted.push(e.to_string())
                    }
                    Err(e) => failed.push(e.to_string()),
                }
            }
            print_results("cases", &results, &output, || {
                results.iter().for_each(print_run)
            })?;
            if !interrupted.is_empty() {
                failed.iter().for_each(|m| eprintln!("error: {m}"));
                return Err(Failure::Interrupted(interrupted.join("; ")));
            }
            if !failed.is_empty() {
                return Err(Failure::Other(anyhow::anyhow!(failed.join("; "))));
            }
            Ok(())
        }
        Command::Liftoff {
            scenario,
            freqs,
            set,
            csv,
            plot,
            output,
        } => {
            let shard = output.shard;
            let set = scenario::load_file(&scenario, &set)?;
            let freqs = freqs.unwrap_or_else(rwsim::analysis::liftoff::default_frequencies_hz);
            if let Some(f) = freqs.iter().find(|f| !(f.is_finite() && **f > 0.0)) {
                return Err(Failure::Usage(format!(
                    "--freqs: {f} is not a frequency > 0 Hz (a comma-separated list, e.g. 500,1000)"
                )));
            }
            let mut points = Vec::new();
            let mut failed = Vec::new();
            for r in rwsim::analysis::liftoff::run(&set, &freqs, shard) {
                match r {
                    Ok(p) => points.push(p),
                    Err(e) => failed.push(e.to_string()),
                }
            }
            if let Some(path) = &csv {
                let f = std::fs::File::create(path)
                    .with_context(|| format!("cannot create {}", path.display()))?;
                rwsim::report::csv::write_liftoff_csv(&points, std::io::BufWriter::new(f))
                    .with_context(|| format!("cannot write {}", path.display()))?;
            }
            if let Some(path) = &plot {
                let report = rwsim::analysis::freq::run(&set)?;
                rwsim::report::plot::write_liftoff_svg(&report, &points, path)
                    .map_err(anyhow::Error::from)?;
            }
            print_results("points", &points, &output, || {
                print!("{}", rwsim::report::table::liftoff_table(&points))
            })?;
            if !failed.is_empty() {
                return Err(Failure::Other(anyhow::anyhow!(failed.join("; "))));
            }
            Ok(())
        }
        Command::Creep {
            scenario,
            set,
            out,
            output,
        } => {
            let shard = output.shard;
            let mut set = scenario::load_file(&scenario, &set)?;
            // Several cases name their recordings by label, also when a shard runs one of them.
            let several = set.cases.len() > 1;
            if let Some(sh) = shard {
                set.cases.retain(|c| sh.takes(c.index));
            }
            let multi = indicatif::MultiProgress::new();
            let options = rwsim::analysis::run::RunOptions {
                interrupt: None,
                progress: Some(&multi),
            };
            let mut cases = Vec::new();
            let mut failed = Vec::new();
            for r in rwsim::analysis::creep::run(&set, out.as_deref(), several, options) {
                match r {
                    Ok(c) => cases.push(c),
                    Err(e) => failed.push(e.to_string()),
                }
            }
            print_results("cases", &cases, &output, || {
                print!("{}", rwsim::report::table::creep_table(&cases))
            })?;
            if !failed.is_empty() {
                return Err(Failure::Other(anyhow::anyhow!(failed.join("; "))));
            }
            Ok(())
        }
        Command::Check {
            scenario,
            set,
            json,
        } => {
            let sets = match &scenario {
                Some(path) => vec![scenario::load_file(path, &set)?],
                None => rwsim::CHECK_SCENARIOS
                    .iter()
                    .map(|(name, text)| scenario::load_str(name, text, &set))
                    .collect::<Result<Vec<_>, _>>()?,
            };
            let results = rwsim::analysis::parallel::parallel_map(&sets, |s| {
                rwsim::analysis::check::check(s).map_err(|e| format!("{}: {e}", s.file))
            });
            let mut rows = Vec::new();
            for r in results {
                rows.extend(r.map_err(|e| Failure::Other(anyhow::anyhow!(e)))?);
            }
            if json {
                println!(
                    "{}",
                    serde_json::to_string(&serde_json::json!({ "checks": rows }))
                        .context("cannot encode JSON")?
                );
            } else {
                print!("{}", rwsim::report::table::check_table(&rows));
            }
            let failed = rows.iter().filter(|r| !r.pass).count();
            if rows.is_empty() {
                return Err(Failure::Other(anyhow::anyhow!(
                    "no check applies to these cases (they need configuration = \"implanted\" and a sine, or a quick-preload hold)"
                )));
            }
            if failed > 0 {
                return Err(Failure::Other(anyhow::anyhow!(
                    "{failed} of {} checks failed",
                    rows.len()
                )));
            }
            eprintln!("all {} checks pass", rows.len());
            Ok(())
        }
        Command::Merge { files } => {
            let mut texts = Vec::new();
            for file in &files {
                let text = std::fs::read_to_string(file)
                    .with_context(|| format!("cannot read {}", file.display()))?;
                texts.push((file.display().to_string(), text));
            }
            let lines = texts.iter().flat_map(|(name, text)| {
                text.lines()
                    .enumerate()
                    .map(move |(n, l)| (format!("{name}:{}", n + 1), l))
            });
            let merged = rwsim::analysis::shard::merge_lines(lines).map_err(Failure::Usage)?;
            println!(
                "{}",
                serde_json::to_string(&merged).context("cannot encode JSON")?
            );
            Ok(())
        }
        Command::FitKelvin { data, json, plot } => {
            use rwsim::measure::{kelvin_fit, Table};
            let usage = |e: rwsim::measure::MeasureError| Failure::Usage(e.to_string());
            let table = Table::read(&data).map_err(usage)?;
            let record = kelvin_fit::Record::from_table(&table).map_err(usage)?;
            let fit = kelvin_fit::fit(&record).map_err(usage)?;
            if let Some(path) = &plot {
                let fitted = kelvin_fit::fitted_force(&record, &fit);
                rwsim::report::plot::write_kelvin_fit_svg(&record, &fitted, path)
                    .map_err(anyhow::Error::from)?;
            }
            if json {
                println!(
                    "{}",
                    serde_json::to_string(&fit).context("cannot encode JSON")?
                );
            } else {
                print!("{}", kelvin_fit::table(&fit));
                print!("\n{}", kelvin_fit::scenario_fragment(&fit));
            }
            Ok(())
        }
        Command::Reconstruct {
            geometry,
            motion,
            json,
        } => {
            use rwsim::measure::{rigid_body, Table};
            let usage = |e: rwsim::measure::MeasureError| Failure::Usage(e.to_string());
            let gname = geometry.display().to_string();
            let gtext = std::fs::read_to_string(&geometry)
                .map_err(|e| Failure::Usage(format!("{gname}: cannot read: {e}")))?;
            let points = rigid_body::read_points(&gname, &gtext).map_err(usage)?;
            let table = Table::read(&motion).map_err(usage)?;
            let samples = rigid_body::reconstruct(&points, &gname, &table).map_err(usage)?;
            if json {
                println!(
                    "{}",
                    serde_json::to_string(&serde_json::json!({ "samples": samples }))
                        .context("cannot encode JSON")?
                );
            } else {
                println!(
                    "{:>14} {:>13} {:>13} {:>13} {:>13} {:>13} {:>13} {:>12}",
                    "t/s | f/Hz",
                    "x_h/m",
                    "y_h/m",
                    "z_h/m",
                    "alpha/rad",
                    "beta/rad",
                    "gamma/rad",
                    "residual/m"
                );
                for s in &samples {
                    let x = s.t_s.or(s.freq_hz).unwrap_or(f64::NAN);
                    let u = s.u.or(s.u_re).unwrap_or([f64::NAN; 6]);
                    print!("{x:>14.6e}");
                    for v in u {
                        print!(" {v:>13.5e}");
                    }
                    println!(
                        " {:>12.3e}{}",
                        s.residual_m,
                        if s.u_re.is_some() {
                            "  (real parts)"
                        } else {
                            ""
                        }
                    );
                }
            }
            Ok(())
        }
        Command::Figures { out } => {
            let files = rwsim::report::figures::write_all(&out).map_err(anyhow::Error::from)?;
            for f in files {
                println!("{}", f.display());
            }
            Ok(())
        }
        Command::Inspect { file, json } => {
            let bytes =
                std::fs::read(&file).with_context(|| format!("cannot read {}", file.display()))?;
            let name = file.display().to_string();
            let i = rwsim::record::inspect::inspect(&name, &bytes).map_err(anyhow::Error::from)?;
            if json {
                println!(
                    "{}",
                    serde_json::to_string(&i).context("cannot encode JSON")?
                );
            } else {
                print!("{}", rwsim::record::inspect::report(&i));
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

/// Prints a job's results: one JSON line per item for a shard (`{key: [item]}`, for `rwsim
/// merge`), `{key: [items]}` for --json, else the text report.
fn print_results<T: serde::Serialize>(
    key: &str,
    items: &[T],
    output: &JobOutput,
    text: impl FnOnce(),
) -> Result<(), Failure> {
    let line = |v: serde_json::Value| -> Result<(), Failure> {
        println!(
            "{}",
            serde_json::to_string(&v).context("cannot encode JSON")?
        );
        Ok(())
    };
    if output.shard.is_some() {
        for it in items {
            line(serde_json::json!({ key: [it] }))?;
        }
    } else if output.json {
        line(serde_json::json!({ key: items }))?;
    } else {
        text();
    }
    Ok(())
}

fn print_run(r: &rwsim::analysis::run::RunCase) {
    println!(
        "case \"{}\": {:.1} ms simulated, {} steps, recording {}",
        r.label,
        r.t_end_s * 1e3,
        r.steps,
        r.recording
    );
    match r.excitation {
        "none" => println!("  excitation            none (a hold)"),
        kind => println!(
            "  excitation            {kind}, {:.4} mN at {} Hz ({:.3} F_e,ad; F_e,ad = {:.4} mN)",
            r.amplitude_n * 1e3,
            r.frequency_hz,
            r.amplitude_n / r.fe_ad_n,
            r.fe_ad_n * 1e3
        ),
    }
    match r.first_lift_off_s {
        Some(t) => println!(
            "  lift-off              yes: first at {:.6} ms, {} times",
            t * 1e3,
            r.lift_off_count
        ),
        None => println!("  lift-off              no"),
    }
    println!(
        "  smallest contact force {:.4} mN",
        r.min_contact_force_n * 1e3
    );
    println!("  largest gap           {:.3} nm", r.max_gap_m * 1e9);
    if let (Some(thd), Some(thd_f), Some(p), Some([a, b])) = (
        r.thd_percent,
        r.thd_contact_force_percent,
        &r.periodicity,
        r.distortion_window_s,
    ) {
        println!(
            "  distortion            THD {thd:.3} % of y_s, {thd_f:.3} % of the contact force ({:.1}-{:.1} ms)",
            a * 1e3,
            b * 1e3
        );
        match p.as_str() {
            "T" => println!("  response              periodic in the excitation period"),
            "none" => println!(
                "  response              NOT periodic (no repetition within 3 excitation periods)"
            ),
            m => println!("  response              periodic in {m}, not in T (subharmonics)"),
        }
    }
    if r.wall_contacts > 0 {
        println!("  niche wall            hit {} times", r.wall_contacts);
    }
    println!(
        "  contact force         {:.4} mN at the start, {:.4} mN at the end",
        r.contact_force_start_n * 1e3,
        r.contact_force_end_n * 1e3
    );
}
