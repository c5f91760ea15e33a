//! `rwsim verify` and `rwsim diff`: recordings as regression tests.
use super::{print_json, Failure, Outcome};
use rwsim::analysis::verify::{diff_files, references, verify_file, VerifyError, VerifyOptions};
use rwsim::report::verify::{junit, verdict_text, Outcome as Case};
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
    /// Keep the reruns in this folder (default: a temporary folder, removed afterwards).
    #[arg(long, value_name = "DIR")]
    keep: Option<PathBuf>,
    /// Print the verdicts as JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// Compares two existing recordings of the same case, without rerunning: what did a change
/// do to the lift-off pattern? Exit 0 when they match, 1 when they differ, 2 when one
/// cannot be read.
#[derive(clap::Args)]
pub struct DiffArgs {
    /// The reference recording.
    a: PathBuf,
    /// The recording to compare with it.
    b: PathBuf,
    /// Event-time tolerance [s] (default as for verify, from A's rtol).
    #[arg(long, value_name = "SECONDS")]
    time_tol: Option<f64>,
    /// Also compare /state and /contact sample by sample.
    #[arg(long)]
    samples: bool,
    /// Print the verdict as JSON on stdout.
    #[arg(long)]
    json: bool,
}

fn checked_tolerance(t: Option<f64>) -> Result<Option<f64>, Failure> {
    match t {
        Some(x) if !(x.is_finite() && x > 0.0) => Err(Failure::Usage(format!(
            "--time-tol: {x} is not a time > 0 s"
        ))),
        t => Ok(t),
    }
}

/// Runs `verify`.
pub fn verify(a: VerifyArgs) -> Outcome {
    let options = VerifyOptions {
        time_tol_s: checked_tolerance(a.time_tol)?,
        samples: a.samples,
    };
    let refs = references(&a.references).map_err(|e| Failure::Usage(e.to_string()))?;
    if let Some(path) = &a.junit {
        let inputs: Vec<&std::path::Path> = refs.iter().map(|r| r.as_path()).collect();
        super::guard_output(path, &inputs)?;
    }
    let dir = a.keep.clone().unwrap_or_else(|| {
        std::env::temp_dir().join(format!("rwsim-verify-{}", std::process::id()))
    });
    std::fs::create_dir_all(&dir)
        .map_err(|e| Failure::Usage(format!("{}: cannot create: {e}", dir.display())))?;
    let mut results = Vec::new();
    let mut seconds = Vec::new();
    for (k, r) in refs.iter().enumerate() {
        let name = r
            .file_name()
            .map_or("ref.mcap".into(), |n| n.to_os_string());
        let out = dir.join(format!("{k}-{}", name.to_string_lossy()));
        let start = std::time::Instant::now();
        let v = verify_file(r, &out, &options);
        seconds.push(start.elapsed().as_secs_f64());
        if !a.json {
            match &v {
                Ok(v) => print!("{}", verdict_text(v)),
                Err(e) => eprintln!("{e}"),
            }
        }
        if let (true, Ok(v)) = (a.bless, &v) {
            if !v.comparison.matches {
                std::fs::copy(&out, r)
                    .map_err(|e| anyhow::anyhow!("cannot bless {}: {e}", r.display()))?;
                println!("  blessed: {} now holds the new recording", r.display());
            }
        }
        results.push(v);
    }
    if a.keep.is_none() {
        let _ = std::fs::remove_dir_all(&dir);
    }
    let outcomes: Vec<Case> = results
        .iter()
        .map(|r| match r {
            Ok(v) => Case::Verdict(v),
            Err(
                VerifyError::Unusable { file, message } | VerifyError::Failed { file, message },
            ) => Case::Error(file, message),
        })
        .collect();
    if let Some(path) = &a.junit {
        super::write_file(path, |mut w| {
            std::io::Write::write_all(&mut w, junit(&outcomes, &seconds).as_bytes())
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
    finish(&results, a.bless)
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

/// Runs `diff`.
pub fn diff(a: DiffArgs) -> Outcome {
    let options = VerifyOptions {
        time_tol_s: checked_tolerance(a.time_tol)?,
        samples: a.samples,
    };
    let v = diff_files(&a.a, &a.b, &options).map_err(|e| Failure::Usage(e.to_string()))?;
    if a.json {
        print_json(&v)?;
    } else {
        print!("{}", verdict_text(&v));
    }
    if v.comparison.matches {
        Ok(())
    } else {
        Err(Failure::Other(anyhow::anyhow!(
            "the recordings differ: {}",
            v.comparison
                .first_difference
                .as_deref()
                .unwrap_or("in the summary or the samples")
        )))
    }
}
