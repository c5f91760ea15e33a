//! `rwsim design`: the preload window per suspension (`[design]`).
use super::{write_file, Outcome};
use rwsim::design::DesignReport;
use rwsim::files::Kind;
use rwsim::scenario;
use std::path::PathBuf;

/// The surgeon's question (`[design]`): per suspension stiffness, the window of initial
/// preloads in which the lift-off limit L_eq,max stays above the target for the required share
/// of ears after the membrane's creep, and the low-frequency output loss within its bound; the
/// recommended preload is the window's geometric middle.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file (TOML) with a `[design]` table, and optionally a `[population]` (see
    /// `rwsim keys design`).
    scenario: PathBuf,
    #[command(flatten)]
    set: super::Overrides,
    /// Print the report as JSON on stdout instead of the tables.
    #[arg(long)]
    json: bool,
    /// Write one row per suspension and preload to this CSV file.
    #[arg(long, value_name = "FILE.csv")]
    csv: Option<PathBuf>,
    /// Draw the design map (initial preload against suspension stiffness, coloured by the
    /// risk, with the output-loss bound and the windows) as SVG, and a PNG beside it.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
}

/// Runs it.
pub fn run(a: Args) -> Outcome {
    let set = scenario::load_file(&a.scenario, &a.set.set)?;
    let png = a.plot.as_deref().map(rwsim::report::figures::png_beside);
    super::check_outputs(
        &super::outputs(&[(&a.csv, Kind::Csv), (&a.plot, Kind::Svg), (&png, Kind::Png)]),
        &[&a.scenario],
    )?;
    super::handle_signals();
    let ears = rwsim::design::ear_sets(&set)?;
    let total = rwsim::design::size(&set, ears.len());
    let r = super::with_progress(
        "design [{bar:30}] {pos}/{len} ears x suspensions, {eta} left",
        total,
        |done| {
            rwsim::design::run(
                &set,
                rwsim::design::Progress {
                    interrupt: super::interrupt(),
                    done: Some(done),
                },
            )
        },
    )?;
    if let Some(path) = &a.csv {
        write_file(path, |w| rwsim::report::csv::write_design_csv(&r, w))?;
    }
    if let Some(path) = &a.plot {
        super::plot_with_png(path, |p| rwsim::report::design::write_svg(&r, p))?;
    }
    super::print_report(&r, &r.warnings, a.json, || table(&r))
}

/// The text report: per design its window and recommendation, then its grid.
fn table(r: &DesignReport) -> String {
    let si = |v: f64, u: &str| rwsim::report::terminal::si(v, u);
    let judged = if r.long_term {
        "long-term"
    } else {
        "at implantation"
    };
    let mut s = format!(
        "design of {}: L_eq,max >= {} dB SPL over {}-{} Hz ({judged}) for {:.0} % of {} ear(s); output loss at {} Hz <= {} dB; implantation {}, yardstick {}\n",
        r.scenario,
        r.target_db,
        r.band_hz[0],
        r.band_hz[1],
        100.0 * r.coverage,
        r.ears,
        r.low_freq_hz,
        r.max_output_loss_db,
        r.implantation,
        r.l_eq_reference
    );
    for d in &r.designs {
        s += &format!("\nc_su = {}: ", si(d.suspension_stiffness_n_per_m, "N/m"));
        match (d.window_n, d.recommended_preload_n, d.margin_db) {
            (Some([lo, hi]), Some(rec), Some(m)) => {
                s += &format!(
                    "window {} - {}, recommended {} (margins {:+.2} dB on the level, {:+.2} dB on the output loss)\n",
                    si(lo, "N"),
                    si(hi, "N"),
                    si(rec, "N"),
                    m.l_eq_db,
                    m.output_loss_db
                )
            }
            _ => s += "no window (see the warning)\n",
        }
        s += &format!(
            "  {:>10} {:>12} {:>16} {:>16} {:>10} {:>6}\n",
            "F_p", "long-term F", "L_eq,max min", "long-term min", "loss", "risk"
        );
        for p in &d.points {
            let db = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.1} dB SPL"));
            s += &format!(
                "  {:>10} {:>12} {:>16} {:>16} {:>10} {:>6.3}{}\n",
                si(p.preload_n, "N"),
                p.long_term_preload_n.map_or("-".into(), |v| si(v, "N")),
                format!("{:.1} dB SPL", p.l_eq_max_min_db),
                db(p.l_eq_max_min_long_term_db),
                format!("{:.2} dB", p.output_loss_db),
                p.risk,
                if p.admissible { "  *" } else { "" }
            );
        }
    }
    s += "\n* admissible: both requirements hold\n";
    s
}
