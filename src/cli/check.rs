//! `rwsim check`: cross-checks of the time domain against independent values.
use super::{failed, print_json, Outcome};
use rwsim::scenario;
use std::path::PathBuf;

/// Cross-checks of the time domain against independent values (small-signal |G|, lift-off
/// onset against F_e,ad, creep end state against the relaxed statics, event-time
/// convergence); exits with 1 when one fails. Without SCENARIO: the shipped liftoff,
/// hammering and creep scenarios. Then, as a report that fails nothing: the forward ears
/// against three measured temporal bones per third-octave band (without SCENARIO: the
/// reference ear and scenarios/measured-ear.toml).
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file (TOML); omit for the shipped scenarios.
    scenario: Option<PathBuf>,
    #[command(flatten)]
    set: super::Overrides,
    /// Print the rows as JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// Runs it.
pub fn run(a: Args) -> Outcome {
    let sets = match &a.scenario {
        Some(path) => vec![scenario::load_file(path, &a.set.set)?],
        None => rwsim::CHECK_SCENARIOS
            .iter()
            .map(|(name, text)| scenario::load_str(name, text, &a.set.set))
            .collect::<Result<Vec<_>, _>>()?,
    };
    let results = rwsim::analysis::parallel::parallel_map(&sets, |s| {
        rwsim::analysis::check::check(s).map_err(|e| format!("{}: {e}", s.file))
    });
    let mut rows = Vec::new();
    for r in results {
        rows.extend(r.map_err(|e| failed(&[e]))?);
    }
    let measured = match &a.scenario {
        Some(_) => rwsim::analysis::measured_ears::compare(&sets),
        None => {
            rwsim::analysis::measured_ears::compare(&rwsim::analysis::measured_ears::builtin_sets())
        }
    };
    if a.json {
        let mut doc = serde_json::json!({ "checks": rows });
        if let Some(m) = &measured {
            doc["measured_ears"] = serde_json::to_value(m).map_err(anyhow::Error::from)?;
        }
        print_json(&doc)?;
    } else {
        if !rows.is_empty() {
            out!("{}", rwsim::report::table::check_table(&rows));
        }
        if let Some(m) = &measured {
            out!("{}", rwsim::report::table::measured_ears_table(m));
        }
    }
    if rows.is_empty() {
        // Nothing to disagree with: said, not failed (a forward or actuator scenario).
        match measured {
            Some(_) => eprintln!("no time-domain check applies to these cases (they need configuration = \"implanted\" and a sine, or a quick-preload hold); their ears against the measured bones are above"),
            None => eprintln!("no check applies to these cases (they need configuration = \"implanted\" and a sine, or a quick-preload hold)"),
        }
        return Ok(());
    }
    let n_failed = rows.iter().filter(|r| !r.pass).count();
    if n_failed > 0 {
        return Err(failed(&[format!(
            "{n_failed} of {} checks failed",
            rows.len()
        )]));
    }
    let departures = rows.iter().filter(|r| r.departure.is_some()).count();
    if departures > 0 {
        eprintln!(
            "all {} checks pass ({departures} of them documented departures, listed above)",
            rows.len()
        );
    } else {
        eprintln!("all {} checks pass", rows.len());
    }
    Ok(())
}
