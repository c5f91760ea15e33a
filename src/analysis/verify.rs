//! A recording as its own regression test (`rwsim verify`, `rwsim diff`). Every recording of
//! `rwsim run` carries its scenario text (attachment `scenario.toml`) and, in its metadata,
//! the case, the `--set` arguments, the solver and its tolerances, the rwsim version and git
//! revision. [`verify_file`] reruns the case from these and compares the new recording with
//! the stored one ([`crate::record::compare`]); [`diff_files`] compares two recordings as they
//! are.

use super::run::run_case;
use crate::record::compare::{compare, compare_samples, Comparison, Tolerances};
use crate::record::inspect::{inspect, Inspection};
use crate::scenario::load_str;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Why a verification could not give a verdict.
#[derive(Debug, thiserror::Error)]
pub enum VerifyError {
    /// The reference cannot be used (exit 2): not an rwsim recording, truncated, made by a
    /// version that did not store what a rerun needs, or its scenario no longer loads.
    #[error("{file}: {message}")]
    Unusable {
        /// The reference.
        file: String,
        /// Why.
        message: String,
    },
    /// The rerun failed (exit 1).
    #[error("{file}: the rerun failed: {message}")]
    Failed {
        /// The reference.
        file: String,
        /// Why.
        message: String,
    },
}

/// How a reference was made, from its metadata.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Provenance {
    /// rwsim version.
    pub rwsim_version: String,
    /// Git revision of the build ("unknown" outside a checkout; absent in old recordings).
    pub git_revision: String,
    /// Platform (architecture-os).
    pub platform: String,
    /// The case label.
    pub case: String,
    /// The scenario file's name when recorded.
    pub scenario_file: String,
    /// The `--set` arguments.
    pub set_args: Vec<String>,
    /// Relative tolerance of the integration.
    pub rtol: f64,
}

/// What this build is, in the same terms.
pub fn this_build() -> (String, String) {
    (
        env!("CARGO_PKG_VERSION").to_string(),
        env!("RWSIM_GIT_REVISION").to_string(),
    )
}

/// The outcome of one reference.
#[derive(Debug, Clone, Serialize)]
pub struct Verdict {
    /// The reference.
    pub reference: String,
    /// The recording it was compared with (the rerun, or the second file of a diff).
    pub candidate: String,
    /// How the reference was made (absent for a diff of recordings that lack it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub provenance: Option<Provenance>,
    /// Remarks: another version or platform made the reference.
    pub notes: Vec<String>,
    /// The comparison.
    pub comparison: Comparison,
}

fn unusable(file: &str, message: impl Into<String>) -> VerifyError {
    VerifyError::Unusable {
        file: file.to_string(),
        message: message.into(),
    }
}

/// Reads a recording that must be a complete rwsim recording.
pub fn read_recording(path: &Path) -> Result<(Inspection, Vec<u8>), VerifyError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| unusable(&file, format!("cannot read: {e}")))?;
    let i = inspect(&file, &bytes).map_err(|e| unusable(&file, e.message))?;
    if !i.complete {
        return Err(unusable(
            &file,
            format!(
                "truncated or damaged ({}); a reference must be a complete recording",
                i.truncation.as_deref().unwrap_or("incomplete")
            ),
        ));
    }
    if i.metadata.is_empty() {
        return Err(unusable(
            &file,
            "not an rwsim recording (no rwsim metadata)",
        ));
    }
    Ok((i, bytes))
}

/// The reference's provenance, or why a rerun cannot use it.
pub fn provenance(i: &Inspection) -> Result<Provenance, VerifyError> {
    let m = &i.metadata;
    let get = |k: &str| m.get(k).cloned();
    match get("job").as_deref() {
        Some("run") => {}
        Some(job) => {
            return Err(unusable(
                &i.file,
                format!("a recording of `rwsim {job}`; verify reruns recordings of `rwsim run`"),
            ))
        }
        None => {
            return Err(unusable(
                &i.file,
                "made by an rwsim that did not record its job and --set arguments; \
                 regenerate it with this version",
            ))
        }
    }
    let need =
        |k: &str| get(k).ok_or_else(|| unusable(&i.file, format!("no `{k}` in its metadata")));
    let set_args: Vec<String> = serde_json::from_str(&need("set_args")?)
        .map_err(|e| unusable(&i.file, format!("metadata `set_args` is not a list: {e}")))?;
    Ok(Provenance {
        rwsim_version: need("rwsim_version")?,
        git_revision: get("git_revision").unwrap_or_else(|| "unknown".into()),
        platform: get("platform").unwrap_or_else(|| "unknown".into()),
        case: need("case")?,
        scenario_file: need("scenario_file")?,
        set_args,
        rtol: need("rtol")?.parse().unwrap_or(1e-8),
    })
}

/// Remarks on a reference made by another build or platform.
fn notes(p: &Provenance) -> Vec<String> {
    let (version, revision) = this_build();
    let platform = format!("{}-{}", std::env::consts::ARCH, std::env::consts::OS);
    let mut n = Vec::new();
    if p.rwsim_version != version || p.git_revision != revision {
        n.push(format!(
            "made by rwsim {} (revision {}), compared with rwsim {version} (revision {revision})",
            p.rwsim_version, p.git_revision
        ));
    }
    if p.platform != platform {
        n.push(format!("made on {}, rerun on {platform}", p.platform));
    }
    n
}

/// How to verify.
#[derive(Debug, Clone, Default)]
pub struct VerifyOptions {
    /// Event-time tolerance \[s\]; default from the reference's rtol ([`Tolerances::for_rtol`]).
    pub time_tol_s: Option<f64>,
    /// Also compare the sampled channels.
    pub samples: bool,
}

fn tolerances(p_rtol: f64, o: &VerifyOptions) -> Tolerances {
    let mut t = Tolerances::for_rtol(p_rtol);
    if let Some(dt) = o.time_tol_s {
        t.time_s = dt;
    }
    t
}

/// Events and summary of two read recordings compared, and with `--samples` their samples.
fn compare_recordings(
    (ra, ba): (&Inspection, &[u8]),
    (rb, bb): (&Inspection, &[u8]),
    tol: &Tolerances,
    o: &VerifyOptions,
) -> Comparison {
    let mut comparison = compare(ra, rb, tol);
    if o.samples {
        let s = compare_samples(ba, bb, tol);
        comparison.matches &= s.iter().all(|d| d.ok);
        comparison.samples = Some(s);
    }
    comparison
}

/// Reruns the reference at `path` into `out` and compares.
pub fn verify_file(path: &Path, out: &Path, o: &VerifyOptions) -> Result<Verdict, VerifyError> {
    let (reference, ref_bytes) = read_recording(path)?;
    let p = provenance(&reference)?;
    let file = reference.file.clone();
    let text = reference
        .scenario
        .as_deref()
        .ok_or_else(|| unusable(&file, "no scenario.toml attachment"))?;
    let set = load_str(&p.scenario_file, text, &p.set_args)
        .map_err(|e| unusable(&file, format!("its scenario no longer loads: {e}")))?;
    let case = set
        .cases
        .iter()
        .find(|c| c.label == p.case)
        .ok_or_else(|| unusable(&file, format!("its scenario has no case \"{}\"", p.case)))?;
    run_case(&set, case, out).map_err(|e| VerifyError::Failed {
        file: file.clone(),
        message: e.to_string(),
    })?;
    let (candidate, cand_bytes) = read_recording(out)?;
    let tol = tolerances(p.rtol, o);
    let comparison =
        compare_recordings((&reference, &ref_bytes), (&candidate, &cand_bytes), &tol, o);
    Ok(Verdict {
        reference: file,
        candidate: out.display().to_string(),
        notes: notes(&p),
        provenance: Some(p),
        comparison,
    })
}

/// Compares two recordings as they are (`rwsim diff`).
pub fn diff_files(a: &Path, b: &Path, o: &VerifyOptions) -> Result<Verdict, VerifyError> {
    let (ra, ba) = read_recording(a)?;
    let (rb, bb) = read_recording(b)?;
    let rtol = ra
        .metadata
        .get("rtol")
        .and_then(|r| r.parse().ok())
        .unwrap_or(1e-8);
    let tol = tolerances(rtol, o);
    let comparison = compare_recordings((&ra, &ba), (&rb, &bb), &tol, o);
    Ok(Verdict {
        reference: ra.file.clone(),
        candidate: rb.file.clone(),
        provenance: provenance(&ra).ok(),
        notes: Vec::new(),
        comparison,
    })
}

/// The recordings to verify: the files given, and every `.mcap` in the folders given (sorted).
pub fn references(paths: &[PathBuf]) -> Result<Vec<PathBuf>, VerifyError> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let listing = std::fs::read_dir(p)
                .map_err(|e| unusable(&p.display().to_string(), format!("cannot list: {e}")))?;
            let mut found: Vec<PathBuf> = listing
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.extension().is_some_and(|x| x == "mcap"))
                .collect();
            if found.is_empty() {
                return Err(unusable(
                    &p.display().to_string(),
                    "holds no .mcap recording",
                ));
            }
            found.sort();
            out.extend(found);
        } else {
            out.push(p.clone());
        }
    }
    Ok(out)
}
