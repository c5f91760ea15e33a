//! `rwsim calibrate`: the `[calibrate]` keys fitted to a measured frequency response.
use super::{print_json, Outcome};
use rwsim::calibrate::{Calibration, Data};
use rwsim::files::Kind;
use rwsim::scenario;
use std::path::PathBuf;

/// Fits chosen keys (`[calibrate]`) to a measured frequency response: weighted least squares
/// on log magnitude (and phase, where given) by Levenberg-Marquardt within bounds, from
/// several starts; fitted values with standard errors and correlations, residuals, and a
/// scenario fragment.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file (TOML) with a `[calibrate]` table (see `rwsim keys`).
    scenario: PathBuf,
    /// Measured data: CSV columns f_hz, magnitude (in the quantity's unit), optionally
    /// phase_deg and weight.
    #[arg(long, value_name = "MEASURED.csv")]
    data: PathBuf,
    #[command(flatten)]
    set: super::Overrides,
    /// Print the report as JSON on stdout instead of the tables.
    #[arg(long)]
    json: bool,
    /// Draw the measured and the fitted magnitude over frequency (SVG, and a PNG beside it).
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
}

/// Runs it.
pub fn run(a: Args) -> Outcome {
    let set = scenario::load_file(&a.scenario, &a.set.set)?;
    let png = a.plot.as_deref().map(rwsim::report::figures::png_beside);
    super::check_outputs(
        &super::outputs(&[(&a.plot, Kind::Svg), (&png, Kind::Png)]),
        &[&a.scenario, &a.data],
    )?;
    let file = a.data.display().to_string();
    let text = super::read_input_text(&a.data)?;
    let data = Data::parse(&file, &text)?;
    let c = rwsim::calibrate::run(&set, &data)?;
    if let Some(path) = &a.plot {
        write_plot(&c, path)?;
    }
    for w in &c.warnings {
        eprintln!("warning: {w}");
    }
    if a.json {
        print_json(&c)
    } else {
        out!("{}", table(&c));
        Ok(())
    }
}

fn write_plot(c: &Calibration, path: &std::path::Path) -> Outcome {
    use rwsim::report::plot::{write_panels_svg, Panel};
    let pts = |f: fn(&rwsim::calibrate::Residual) -> f64| {
        c.residuals
            .iter()
            .map(|r| (r.freq_hz, f(r)))
            .collect::<Vec<_>>()
    };
    let title = format!("Calibration of {} to {}", c.quantity, c.data);
    let y_label = c.quantity_label;
    super::plot_with_png(path, |path| {
        write_panels_svg(
            path,
            &[
                Panel {
                    title: &title,
                    x_label: "frequency [Hz]",
                    y_label,
                    log_x: true,
                    log_y: true,
                    lines: vec![("fitted model".into(), pts(|r| r.model))],
                    markers: vec![("measured".into(), pts(|r| r.measured))],
                },
                Panel {
                    title: "Residual 20 log10(model / measured)",
                    x_label: "frequency [Hz]",
                    y_label: "residual [dB]",
                    log_x: true,
                    log_y: false,
                    lines: vec![("residual".into(), pts(|r| r.residual_db))],
                    markers: vec![],
                },
            ],
        )
    })
}

fn table(c: &Calibration) -> String {
    let mut s = format!(
        "calibration of {} to {}: {} points, RMS residual {:.3} dB{}, {} iterations, {} of {} starts at the best fit\n",
        c.quantity,
        c.data,
        c.residuals.len(),
        c.residual_rms_db,
        c.phase_residual_rms_deg
            .map_or(String::new(), |p| format!(" and {p:.2} deg")),
        c.iterations,
        c.starts_at_best,
        c.starts
    );
    // The value, its standard error and the bounds are in the key's unit.
    s += &format!(
        "  {:<36} {:<8} {:>14} {:>14} {:>30}\n",
        "key", "unit", "value", "std error", "bounds"
    );
    for p in &c.parameters {
        let unit = rwsim::scenario::keys::KEYS
            .iter()
            .find(|k| k.path == p.key)
            .map_or("-", |k| k.unit);
        s += &format!(
            "  {:<36} {:<8} {:>14.6e} {:>14} {:>30}{}\n",
            p.key,
            unit,
            p.value,
            p.std_error.map_or("-".into(), |e| format!("{e:.3e}")),
            format!("[{:e}, {:e}]", p.bounds[0], p.bounds[1]),
            if p.at_bound { "  AT BOUND" } else { "" }
        );
    }
    if let Some(corr) = &c.correlation {
        s += "correlation:\n";
        for row in corr {
            s += "  ";
            for v in row {
                s += &format!(" {v:>7.3}");
            }
            s += "\n";
        }
    }
    s += "\n";
    s += &c.fragment;
    s
}
