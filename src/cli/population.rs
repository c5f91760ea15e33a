//! `rwsim population`: the scenario's ear across a population (`[population]`).
use super::{print_json, write_file, Outcome};
use rwsim::files::Kind;
use rwsim::population::{PopulationReport, PERCENTILES};
use rwsim::scenario;
use std::io::Write;
use std::path::PathBuf;

/// Samples of the ear with keys drawn from distributions (`[population]`): percentiles of the
/// resonance, L_eq,max and F_e,ad, the risk that L_eq,max falls below a threshold, and Sobol
/// sensitivities of every varied key.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file (TOML) with a `[population]` table (see `rwsim keys`).
    scenario: PathBuf,
    #[command(flatten)]
    set: super::Overrides,
    /// Print the report as JSON on stdout (with every sample) instead of the tables.
    #[arg(long)]
    json: bool,
    /// Write one row per sample (its values and results) to this CSV file.
    #[arg(long, value_name = "FILE.csv")]
    csv: Option<PathBuf>,
    /// Write one JSON line per sample to this file.
    #[arg(long, value_name = "FILE.jsonl")]
    jsonl: Option<PathBuf>,
    /// Draw the L_eq,max percentile band and a tornado chart of the indices (SVG, and a PNG
    /// beside it).
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    /// Only shard K of N of the ears (cluster job arrays): prints one JSON line with them for
    /// `rwsim merge`, which gives the report of a single run.
    #[arg(long, value_name = "K/N")]
    shard: Option<rwsim::analysis::shard::Shard>,
}

/// Runs it.
pub fn run(a: Args) -> Outcome {
    let set = scenario::load_file(&a.scenario, &a.set.set)?;
    let png = a.plot.as_deref().map(rwsim::report::figures::png_beside);
    super::check_outputs(
        &super::outputs(&[
            (&a.csv, Kind::Csv),
            (&a.jsonl, Kind::JsonLines),
            (&a.plot, Kind::Svg),
            (&png, Kind::Png),
        ]),
        &[&a.scenario],
    )?;
    super::handle_signals();
    let plan = rwsim::population::plan(&set)?;
    let total = (0..plan.len())
        .filter(|i| a.shard.is_none_or(|s| s.takes(*i)))
        .count();
    let template = "population [{bar:30}] {pos}/{len} ears, {eta} left";
    let ears = super::with_progress(template, total, |done| {
        rwsim::population::evaluate_counted(&set, &plan, a.shard, super::interrupt(), Some(done))
    })?;
    if a.shard.is_some() {
        return print_json(&rwsim::population::ShardLine::new(&set, &plan, ears));
    }
    let r = rwsim::population::summarize(&set, &plan, &ears)?;
    if let Some(path) = &a.csv {
        write_file(path, |w| {
            rwsim::report::csv::write_population_csv(&r.keys, &r.results, &r.sample_rows, w)
        })?;
    }
    if let Some(path) = &a.jsonl {
        write_file(path, |w| {
            for s in &r.sample_rows {
                serde_json::to_writer(&mut *w, s)?;
                writeln!(w)?;
            }
            Ok(())
        })?;
    }
    if let Some(path) = &a.plot {
        super::plot_with_png(path, |p| rwsim::report::population::write_svg(&r, p))?;
    }
    super::print_report(&r, &r.warnings, a.json, || table(&r))
}

/// The text report.
fn table(r: &PopulationReport) -> String {
    let mut s = format!(
        "population of {} ({} sampler): {} samples of {} keys, {} ears evaluated, {} failed\n",
        r.scenario,
        r.sampler,
        r.samples,
        r.keys.len(),
        r.evaluated,
        r.failed
    );
    s += &format!("  {:<24}", "result");
    for p in PERCENTILES {
        s += &format!(" {:>14}", format!("p{p}"));
    }
    s += &format!(" {:>14}\n", "mean");
    for st in &r.statistics {
        let name = st.name.split('@').next().unwrap_or(&st.name);
        let unit = match rwsim::analysis::verify::unit_of(name) {
            "dB" if name.starts_with("l_eq") => "dB SPL",
            u => u,
        };
        let cell = |v: f64| rwsim::report::terminal::si(v, unit);
        s += &format!("  {:<24}", st.name);
        for v in st.percentiles {
            s += &format!(" {:>14}", cell(v));
        }
        s += &format!(" {:>14}\n", cell(st.mean));
    }
    s += &format!("P(L_eq,max < {} dB SPL):", r.threshold_db);
    for k in &r.risk {
        s += &format!(
            "  {} {:.3}",
            rwsim::report::terminal::si(k.freq_hz, "Hz"),
            k.probability
        );
    }
    s += "\n";
    s += "p5..p95: percentiles over the ears that could be analysed; f1_hz: the first resonance of |G_act|; preload_rwm_share: the share of the preload the RWM carries; @f: at that frequency.\n";
    if !r.sensitivities.is_empty() {
        s += &format!(
            "Sobol indices (first order, total; 95 % bootstrap intervals) over {} rows:\n",
            r.sensitivity_rows.unwrap_or(0)
        );
        let f = |v: f64| rwsim::report::terminal::fixed(v, 3);
        for x in &r.sensitivities {
            let (a, t) = (x.indices.first_order, x.indices.total);
            s += &format!(
                "  {:<24} {:<32} S1 {:>6} [{:>6}, {:>6}]  ST {:>6} [{:>6}, {:>6}]\n",
                x.result,
                x.key,
                f(a.value),
                f(a.low),
                f(a.high),
                f(t.value),
                f(t.low),
                f(t.high)
            );
        }
    }
    s
}
