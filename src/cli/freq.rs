//! `rwsim freq`: the frequency-domain job.
use super::{print_json, write_file, Outcome};
use rwsim::files::Kind;
use rwsim::scenario;
use std::path::PathBuf;

/// Preloaded equilibrium, linearized transfer functions, resonances and lift-off limit per case.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file (TOML). See `rwsim keys` for every key, its unit, range and default.
    scenario: PathBuf,
    #[command(flatten)]
    set: super::Overrides,
    /// Print the results as JSON on stdout instead of the table.
    #[arg(long)]
    json: bool,
    /// Write one row per frequency to this CSV file.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Draw the magnitudes over log frequency into this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
}

/// Runs it.
pub fn run(a: Args) -> Outcome {
    let set = scenario::load_file(&a.scenario, &a.set.set)?;
    let report = rwsim::analysis::freq::run(&set)?;
    super::check_outputs(
        &super::outputs(&[(&a.csv, Kind::Csv), (&a.plot, Kind::Svg)]),
        &[&a.scenario],
    )?;
    if let Some(path) = &a.csv {
        write_file(path, |w| rwsim::report::csv::write_freq_csv(&report, w))?;
    }
    if let Some(path) = &a.plot {
        rwsim::report::plot::write_freq_svg(&report, path).map_err(anyhow::Error::from)?;
    }
    if a.json {
        print_json(&report)
    } else {
        out!("{}", rwsim::report::table::freq_table(&report));
        Ok(())
    }
}
