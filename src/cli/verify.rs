//! `rwsim verify`: recordings as regression tests, rerun from what they carry.
use super::{check_outputs, escaped, print_json, Failure, Outcome, INTERRUPT};
use rwsim::analysis::verify::{bless, references, verify_file, VerifyError, VerifyOptions};
use rwsim::files::{Kind, ScratchDir};
use rwsim::report::verify::{junit, verdict_text, JunitCase};
use std::path::PathBuf;

/// Reruns reference recordings from the scenario and settings they carry and compares the new
/// trajectories with the stored ones: events one to one (kind, contact, time, velocities),
/// counts per kind, summary fields, optionally the sampled channels. Exit 0 when all match,
/// 1 when one differs, 2 when a reference cannot be used.
#[derive(clap::Args)]
pub struct VerifyArgs {
    /// Reference recordings (MCAP), or folders: every .mcap in them.
    #[arg(required = true, value_name = "REF.mcap|DIR")]
    references: Vec<PathBuf>,
    /// Event-time tolerance [s] (default: 1 ns at the reference's rtol of 1e-8, in proportion
    /// to a larger rtol).
    #[arg(long, value_name = "SECONDS")]
    time_tol: Option<f64>,
    /// Also compare /state and /contact sample by sample (largest deviation per field).
    #[arg(long)]
    samples: bool,
    /// Rewrite the references that differ with the new recordings, after showing the diff.
    #[arg(long, alias = "update")]
    bless: bool,
    /// Write a JUnit XML report here (one test case per reference).
    #[arg(long, value_name = "FILE.xml")]
    junit: Option<PathBuf>,
    /// Keep the reruns in this folder (default: a private temporary folder, removed
    /// afterwards).
    #[arg(long, value_name = "DIR")]
    keep: Option<PathBuf>,
    /// The most integrator steps a rerun may take (estimated before it starts; default that
    /// of `[limits]`, 2e8). The recording's own `[limits]` never apply.
    #[arg(long, value_name = "N")]
    max_steps: Option<u64>,
    /// The most samples a rerun may record (default that of `[limits]`, 1e7).
    #[arg(long, value_name = "N")]
    max_samples: Option<u64>,
    /// Print the verdicts as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// List every moved event, velocity and changed summary number (the text report
    /// otherwise summarizes them).
    #[arg(long, short)]
    verbose: bool,
}

/// The `--time-tol` of verify and diff: a time > 0 s where given.
pub(super) fn checked_tolerance(t: Option<f64>) -> Result<Option<f64>, Failure> {
    match t {
        Some(x) if !(x.is_finite() && x > 0.0) => Err(Failure::Usage(format!(
            "--time-tol: {x} is not a time > 0 s"
        ))),
        t => Ok(t),
    }
}

/// Runs `verify`: the options, the outputs checked, the reruns one by one (each printed and,
/// with `--bless`, blessed), then the reports.
pub fn verify(a: VerifyArgs) -> Outcome {
    let options = options(&a)?;
    let refs = references(&a.references).map_err(|e| Failure::Usage(escaped(&e.to_string())))?;
    let inputs: Vec<&std::path::Path> = refs.iter().map(|r| r.as_path()).collect();
    check_outputs(&super::outputs(&[(&a.junit, Kind::Xml)]), &inputs)?;
    if a.bless {
        for r in &refs {
            check_outputs(&[(r, Kind::Mcap)], &[])?;
        }
    }
    // Reruns go to --keep, or to a private folder made afresh (0700, a name that did not
    // exist) and removed with its contents when this ends.
    let scratch;
    let dir = match &a.keep {
        Some(d) => {
            std::fs::create_dir_all(d)
                .map_err(|e| Failure::Usage(format!("{}: cannot create: {e}", d.display())))?;
            d.clone()
        }
        None => {
            scratch = ScratchDir::new("verify").map_err(|e| Failure::Other(e.into()))?;
            scratch.path().to_path_buf()
        }
    };
    let reruns: Vec<PathBuf> = refs
        .iter()
        .enumerate()
        .map(|(k, r)| dir.join(rerun_name(k, r)))
        .collect();
    if let Some(keep) = &a.keep {
        check_keep(keep, &reruns, &inputs)?;
    }
    super::handle_signals();
    let mut results = Vec::new();
    let mut seconds = Vec::new();
    for (k, r) in refs.iter().enumerate() {
        if interrupted() {
            break;
        }
        let start = std::time::Instant::now();
        results.push(verify_one(&a, &options, r, &reruns[k])?);
        seconds.push(start.elapsed().as_secs_f64());
    }
    if interrupted() {
        let done = results
            .iter()
            .filter(|r| !matches!(r, Err(VerifyError::Interrupted { .. })))
            .count();
        return Err(Failure::Interrupted(format!(
            "verified {done} of {} references",
            refs.len()
        )));
    }
    write_reports(&a, &results, &seconds)?;
    finish(&results, a.bless)
}

fn interrupted() -> bool {
    INTERRUPT.load(std::sync::atomic::Ordering::SeqCst)
}

/// The rerun's options: the tolerances asked for and this machine's limits.
fn options(a: &VerifyArgs) -> Result<VerifyOptions, Failure> {
    let mut limits = rwsim::scenario::types::LimitsSpec::default();
    limits.max_steps = a.max_steps.unwrap_or(limits.max_steps);
    limits.max_samples = a.max_samples.unwrap_or(limits.max_samples);
    Ok(VerifyOptions {
        time_tol_s: checked_tolerance(a.time_tol)?,
        samples: a.samples,
        interrupt: super::interrupt(),
        limits,
    })
}

/// Refuses a `--keep` folder where a rerun would be written over a reference (`verify
/// k/a.mcap k/0-a.mcap --keep k`, or `verify refs/ --keep refs/` with `1-b.mcap` beside
/// `b.mcap`), over another file, or over another rerun (exit 2, before any rerun).
fn check_keep(keep: &std::path::Path, reruns: &[PathBuf], refs: &[&std::path::Path]) -> Outcome {
    let outputs: Vec<(&std::path::Path, Kind)> =
        reruns.iter().map(|p| (p.as_path(), Kind::Mcap)).collect();
    rwsim::files::check_outputs(&outputs, refs).map_err(|e| {
        Failure::Usage(format!(
            "--keep {}: {e} (the reruns are named K-NAME.mcap there; keep them in a folder that holds no reference)",
            keep.display()
        ))
    })
}

/// The file name of the k-th reference's rerun.
fn rerun_name(k: usize, r: &std::path::Path) -> String {
    let name = r
        .file_name()
        .map_or("ref.mcap".into(), |n| n.to_string_lossy());
    format!("{k}-{name}")
}

/// One reference's verdict, or why it has none.
type Verdicted = Result<rwsim::analysis::verify::Verdict, VerifyError>;

/// Reruns one reference into `out`, prints its verdict (unless --json) and, with --bless,
/// replaces a reference that differs.
fn verify_one(
    a: &VerifyArgs,
    options: &VerifyOptions,
    r: &std::path::Path,
    out: &std::path::Path,
) -> Result<Verdicted, Failure> {
    let v = verify_file(r, out, options);
    if !a.json {
        match &v {
            Ok(v) => out!("{}", escaped(&verdict_text(v, a.verbose))),
            Err(e) => eprintln!("{}", escaped(&e.to_string())),
        }
    }
    if let (true, Ok(v)) = (a.bless, &v) {
        if !v.comparison.matches {
            bless(out, r).map_err(|e| match e.refused {
                true => Failure::Usage(format!("cannot bless: {e}")),
                false => Failure::Other(anyhow::anyhow!("cannot bless: {e}")),
            })?;
            outln!(
                "  blessed: {} now holds the new recording",
                escaped(&r.display().to_string())
            );
        }
    }
    Ok(v)
}

/// The JUnit file and the JSON on stdout, as asked for.
fn write_reports(a: &VerifyArgs, results: &[Verdicted], seconds: &[f64]) -> Outcome {
    if let Some(path) = &a.junit {
        let outcomes: Vec<JunitCase> = results
            .iter()
            .map(|r| match r {
                Ok(v) => JunitCase::Verdict(v),
                Err(
                    VerifyError::Unusable { file, message } | VerifyError::Failed { file, message },
                ) => JunitCase::Error(file, message),
                Err(VerifyError::Interrupted { file }) => JunitCase::Error(file, "interrupted"),
            })
            .collect();
        super::write_file(path, |w| {
            std::io::Write::write_all(w, junit(&outcomes, seconds).as_bytes())
        })?;
    }
    if a.json {
        let verdicts: Vec<_> = results.iter().filter_map(|r| r.as_ref().ok()).collect();
        let errors: Vec<_> = results
            .iter()
            .filter_map(|r| r.as_ref().err())
            .map(|e| serde_json::json!({"message": e.to_string()}))
            .collect();
        print_json(&serde_json::json!({"verdicts": verdicts, "errors": errors}))?;
    }
    Ok(())
}

/// The exit of a verification: 2 if a reference could not be used, 1 if the rerun of one
/// failed or (unblessed) differs, else 0.
fn finish(
    results: &[Result<rwsim::analysis::verify::Verdict, VerifyError>],
    blessed: bool,
) -> Outcome {
    let unusable: Vec<String> = results
        .iter()
        .filter_map(|r| match r {
            Err(e @ VerifyError::Unusable { .. }) => Some(e.to_string()),
            _ => None,
        })
        .collect();
    if !unusable.is_empty() {
        return Err(Failure::Usage(format!(
            "{} of {} references cannot be used (reasons above)",
            unusable.len(),
            results.len()
        )));
    }
    let failed = results
        .iter()
        .filter(|r| match r {
            Ok(v) => !v.comparison.matches && !blessed,
            Err(_) => true,
        })
        .count();
    if failed > 0 {
        return Err(Failure::Other(anyhow::anyhow!(
            "{failed} of {} references differ (or could not be rerun)",
            results.len()
        )));
    }
    eprintln!("all {} references match", results.len());
    Ok(())
}
