//! `rwsim fit-kelvin`: Kelvin parameters of an indentation record.
use super::{print_json, Failure, Outcome};
use rwsim::files::Kind;
use rwsim::measure::{kelvin_fit, MeasureError, Table};
use std::path::PathBuf;

/// Kelvin parameters (c1, c2, d2, tau) per step of a step-and-hold indentation record
/// (columns t_s, y_m, f_n), their polynomials over displacement, and a scenario fragment.
#[derive(clap::Args)]
pub struct Args {
    /// The record (CSV).
    data: PathBuf,
    /// Print the fit as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Draw the record and the fitted steps into this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
}

/// Runs it.
pub fn run(a: Args) -> Outcome {
    let usage = |e: MeasureError| Failure::Usage(e.to_string());
    super::check_outputs(&super::outputs(&[(&a.plot, Kind::Svg)]), &[&a.data])?;
    let table = Table::read(&a.data).map_err(usage)?;
    let record = kelvin_fit::Record::from_table(&table).map_err(usage)?;
    let fit = kelvin_fit::fit(&record).map_err(usage)?;
    if let Some(path) = &a.plot {
        let fitted = kelvin_fit::fitted_force(&record, &fit);
        rwsim::report::plot::write_kelvin_fit_svg(&record, &fitted, path)
            .map_err(anyhow::Error::from)?;
    }
    if a.json {
        print_json(&fit)
    } else {
        out!("{}", kelvin_fit::table(&fit));
        out!("\n{}", kelvin_fit::scenario_fragment(&fit));
        Ok(())
    }
}
