//! `rwsim liftoff`: the lift-off onset per case and frequency.
use super::{print_results, write_file, Failure, JobOutput, Outcome};
use rwsim::analysis::shard::{JobId, JobKind};
use rwsim::failure::Classify;
use rwsim::files::Kind;
use rwsim::scenario;
use std::path::PathBuf;

/// Lift-off onset per case and frequency: F_e,ad and L_eq,max from the frequency domain, the
/// onset amplitude in the time domain (the root of the smallest contact force of a trial held
/// in contact, by a safeguarded secant search from F_e,ad), their ratio, THD below and above.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file (TOML), implanted.
    scenario: PathBuf,
    /// Frequencies [Hz], comma-separated (default: the scenario's excitation.frequency_hz
    /// where it states one, else 10 log-spaced from 200 Hz to 4 kHz).
    #[arg(long, value_name = "F1,F2,...", value_delimiter = ',')]
    freqs: Option<Vec<f64>>,
    #[command(flatten)]
    set: super::Overrides,
    /// Write one row per point to this CSV file.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Draw L_eq,max with the onsets as markers into this SVG file (an audio scenario: the
    /// sound's third octaves at its lift-off level over L_eq,max, also as FILE.png).
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    output: JobOutput,
}

/// Runs it.
pub fn run(a: Args) -> Outcome {
    let set = scenario::load_file(&a.scenario, &a.set.set)?;
    super::require_implanted(&set, "liftoff")?;
    let png = a.plot.as_deref().map(rwsim::report::figures::png_beside);
    super::check_outputs(
        &super::outputs(&[(&a.csv, Kind::Csv), (&a.plot, Kind::Svg), (&png, Kind::Png)]),
        &[&a.scenario],
    )?;
    let audio = set
        .cases
        .iter()
        .filter(|c| c.validated.sound.is_some())
        .count();
    if audio > 0 {
        if audio < set.cases.len() || a.freqs.is_some() {
            return Err(Failure::Usage(format!(
                "{}: an audio scenario's lift-off is a level of its sound: every case needs excitation.kind = \"audio\", and --freqs does not apply",
                set.file
            )));
        }
        return sound_levels(&set, &a);
    }
    let freqs = a
        .freqs
        .unwrap_or_else(|| rwsim::analysis::liftoff::frequencies_for(&set));
    if let Some(f) = freqs.iter().find(|f| !(f.is_finite() && **f > 0.0)) {
        return Err(Failure::Usage(format!(
            "--freqs: {f} is not a frequency > 0 Hz (a comma-separated list, e.g. 500,1000)"
        )));
    }
    super::handle_signals();
    let total = rwsim::analysis::liftoff::point_count(&set, &freqs);
    let job = a.output.job(JobKind::Liftoff, &set, &freqs);
    let results = rwsim::analysis::liftoff::run(&set, &freqs, a.output.shard, super::interrupt());
    let interrupted = results
        .iter()
        .filter(|r| r.as_ref().is_err_and(|e| e.interrupted))
        .count();
    // A point whose onset lies beyond the model's validity is a finding, reported beside the
    // points; only other failures make the job fail.
    let beyond: Vec<rwsim::analysis::liftoff::BeyondValidity> = results
        .iter()
        .filter_map(|r| r.as_ref().err().and_then(|e| e.beyond()))
        .collect();
    let (points, errors) = super::partition(results.into_iter().filter(|r| {
        !r.as_ref()
            .is_err_and(|e| e.interrupted || e.beyond_validity)
    }));
    if let Some(path) = &a.csv {
        write_file(path, |w| rwsim::report::csv::write_liftoff_csv(&points, w))?;
    }
    if let Some(path) = &a.plot {
        let report = rwsim::analysis::freq::run(&set)?;
        super::plot_with_png(path, |p| {
            rwsim::report::plot::write_liftoff_svg(&report, &points, &beyond, p)
        })?;
    }
    let printed = print_points(&points, &beyond, &errors, (total, job.as_ref()), &a.output);
    if interrupted > 0 {
        return Err(Failure::Interrupted(format!(
            "{interrupted} of {} points not finished; the finished ones are printed",
            interrupted + points.len() + beyond.len() + errors.len()
        )));
    }
    printed
}

/// Prints the points: the table (or with `--shard` the JSON lines) and the points beyond the
/// model's validity, or the `--json` document; an error where some points failed.
fn print_points(
    points: &[rwsim::analysis::liftoff::LiftoffPoint],
    beyond: &[rwsim::analysis::liftoff::BeyondValidity],
    errors: &[String],
    (total, job): (usize, Option<&JobId>),
    output: &JobOutput,
) -> Outcome {
    if output.shard.is_none() && output.json {
        let mut doc = serde_json::json!({ "points": points });
        if !beyond.is_empty() {
            doc["beyond_validity"] = serde_json::to_value(beyond).expect("encodes");
        }
        super::print_json(&doc)?;
        return if errors.is_empty() {
            Ok(())
        } else {
            Err(super::failed(errors))
        };
    }
    let p = print_results(("points", job), (points, total), errors, output, || {
        out!("{}", rwsim::report::table::liftoff_table(points));
        out!("{}", rwsim::report::table::beyond_validity_lines(beyond));
    });
    if let Some(job) = job {
        for b in beyond {
            super::print_json(
                &serde_json::json!({"beyond_validity": [b], "total": total, "job": job}),
            )?;
        }
    }
    p
}

/// The lift-off level of each case's sound (an audio scenario).
fn sound_levels(set: &scenario::ScenarioSet, a: &Args) -> Outcome {
    use rwsim::analysis::audio::level::liftoff_level;

    super::handle_signals();
    let job = a.output.job(JobKind::Sounds, set, &[]);
    let mut cases: Vec<&scenario::Case> = set.cases.iter().collect();
    if let Some(sh) = a.output.shard {
        cases.retain(|c| sh.takes(c.index));
    }
    let results =
        rwsim::analysis::parallel::parallel_map(&cases, |c| liftoff_level(c, super::interrupt()));
    let interrupted = results
        .iter()
        .filter(|r| r.as_ref().is_err_and(|e| e.is_interrupted()))
        .count();
    if let Some(e) = results
        .iter()
        .find_map(|r| r.as_ref().err().filter(|e| e.is_input()))
    {
        return Err(Failure::Usage(format!("{}: {e}", set.file)));
    }
    let (sounds, errors) = super::partition(
        results
            .into_iter()
            .filter(|r| !r.as_ref().is_err_and(|e| e.is_interrupted())),
    );
    if let Some(path) = &a.csv {
        write_file(path, |w| {
            rwsim::report::csv::write_sound_liftoff_csv(&sounds, w)
        })?;
    }
    if let Some(path) = &a.plot {
        let report = rwsim::analysis::freq::run(set)?;
        super::plot_with_png(path, |p| {
            rwsim::report::plot::write_sound_liftoff_svg(&report, &sounds, p)
        })?;
    }
    let printed = print_results(
        ("sounds", job.as_ref()),
        (&sounds, set.cases.len()),
        &errors,
        &a.output,
        || out!("{}", rwsim::report::table::sound_liftoff_table(&sounds)),
    );
    if interrupted > 0 {
        return Err(Failure::Interrupted(format!(
            "{interrupted} of {} cases not finished; the finished ones are printed",
            interrupted + sounds.len() + errors.len()
        )));
    }
    printed
}
