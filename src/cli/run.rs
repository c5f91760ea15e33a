//! `rwsim run`: the time-domain job with its recording.
use super::{failed, print_results, Failure, JobOutput, Outcome, INTERRUPT};
use rwsim::analysis::run::{run_cases, RunCase, RunError};
use rwsim::analysis::watch::{recording_path, RunOptions};
use rwsim::scenario;
use std::path::PathBuf;

/// Time-domain run with unilateral contact, recorded to MCAP. Without SCENARIO: the built-in
/// lift-off case (1 mN, rigid contact, 1 kHz at 1.1 F_e,ad), written to recordings/default.mcap.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file (TOML); omit for the built-in default (scenarios/liftoff.toml).
    scenario: Option<PathBuf>,
    #[command(flatten)]
    set: super::Overrides,
    /// Recording file; with several cases each gets the case label appended.
    #[arg(long, value_name = "FILE.mcap")]
    out: Option<PathBuf>,
    #[command(flatten)]
    output: JobOutput,
}

/// Runs it.
pub fn run(a: Args) -> Outcome {
    let (mut set, default_out) = match &a.scenario {
        Some(path) => {
            let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("run");
            (
                scenario::load_file(path, &a.set.set)?,
                PathBuf::from("recordings").join(format!("{stem}.mcap")),
            )
        }
        None => (
            scenario::load_str(
                "<built-in scenarios/liftoff.toml>",
                rwsim::DEFAULT_RUN_SCENARIO,
                &a.set.set,
            )?,
            PathBuf::from("recordings/default.mcap"),
        ),
    };
    super::require_implanted(&set, "run")?;
    let out = a.out.unwrap_or(default_out);
    let (single, total) = (set.cases.len() == 1, set.cases.len());
    if let Some(sh) = a.output.shard {
        set.cases.retain(|c| sh.takes(c.index));
    }
    let paths: Vec<PathBuf> = set
        .cases
        .iter()
        .map(|c| recording_path(&out, &c.label, single))
        .collect();
    super::handle_signals();
    let multi = indicatif::MultiProgress::new();
    let options = RunOptions {
        interrupt: Some(&INTERRUPT),
        progress: Some(&multi),
    };
    let mut results = Vec::new();
    let mut interrupted = Vec::new();
    let mut refused = Vec::new();
    let mut errors = Vec::new();
    for r in run_cases(&set, &paths, options) {
        match r {
            Ok(r) => results.push(r),
            Err(e @ RunError::Interrupted { .. }) => interrupted.push(e.to_string()),
            Err(e @ RunError::Refused { .. }) => refused.push(e.to_string()),
            Err(e) => errors.push(e.to_string()),
        }
    }
    if !refused.is_empty() {
        return Err(Failure::Usage(refused.join("; ")));
    }
    print_results("cases", (&results, total), &[], &a.output, || {
        results.iter().for_each(print_case)
    })?;
    if !interrupted.is_empty() {
        errors.iter().for_each(|m| eprintln!("error: {m}"));
        return Err(Failure::Interrupted(interrupted.join("; ")));
    }
    if !errors.is_empty() {
        return Err(failed(&errors));
    }
    Ok(())
}

/// The text report of one case.
fn print_case(r: &RunCase) {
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
