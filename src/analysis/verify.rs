//! A recording as its own regression test (`rwsim verify`, `rwsim diff`). Every recording of
//! `rwsim run` carries its scenario text (attachment `scenario.toml`) and, in its metadata,
//! the case, the `--set` arguments, the solver and its tolerances, the rwsim version and git
//! revision. [`verify_file`] reruns the case from these and compares the new recording with
//! the stored one ([`crate::record::compare`]); [`diff_files`] compares two recordings as they
//! are.

use super::case_error::CaseErrorKind;
use super::run::run_case_with;
use crate::audio::SoundFiles;
use crate::interrupt::Interrupt;
use crate::record::compare::{compare, compare_samples, Comparison, Tolerances};
use crate::record::inspect::{Inspection, Walked};
use crate::record::walk::{Head, Walker};
use crate::scenario::load_str_with;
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
    /// The rerun was interrupted (Ctrl-C or SIGTERM).
    #[error("{file}: the rerun was interrupted")]
    Interrupted {
        /// The reference.
        file: String,
    },
}

/// Replaces `reference` with the recording `candidate` (`verify --bless`): under the lock
/// that `rwsim run` takes on a recording it writes (refused while another process writes
/// it), never through a symbolic link or over a file that is not a recording, and atomically
/// (a copy beside it, flushed, then renamed over it: a kill at any moment leaves the old
/// reference or the new one, whole).
pub fn bless(candidate: &Path, reference: &Path) -> Result<(), crate::files::FileError> {
    use crate::files::{check_output, write_atomic, FileError, Kind};
    check_output(reference, Kind::Mcap, &[candidate])?;
    let refused = |m: String| FileError {
        file: reference.display().to_string(),
        message: m,
        refused: true,
    };
    let held = std::fs::OpenOptions::new()
        .read(true)
        .open(reference)
        .map_err(|e| refused(format!("cannot open: {e}")))?;
    match held.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            return Err(refused(
                "another process is writing this recording; bless it once that run has ended"
                    .into(),
            ))
        }
        Err(std::fs::TryLockError::Error(e)) => return Err(refused(format!("cannot lock: {e}"))),
    }
    let copied = write_atomic(reference, |tmp| std::fs::copy(candidate, tmp).map(|_| ()));
    drop(held);
    copied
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
    /// The input keys that differ between the two recordings' scenarios (with their `--set`
    /// arguments), resolved per case: empty for a rerun of the same scenario.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub inputs: Vec<InputChange>,
    /// Every number of the two summaries that differs, largest relative change first.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub changes: Vec<SummaryChange>,
}

/// A scenario key whose value differs between two recordings.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct InputChange {
    /// Dotted key.
    pub key: String,
    /// In the reference (TOML text; "absent" when not set).
    pub reference: String,
    /// In the candidate.
    pub candidate: String,
    /// The key's SI unit ("-" none, "" words).
    pub unit: String,
}

/// A number of the `/summary` that differs between two recordings.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SummaryChange {
    /// The summary field (a list element as `field[i]`).
    pub field: String,
    /// In the reference.
    pub reference: f64,
    /// In the candidate.
    pub candidate: f64,
    /// |candidate - reference| / max(|reference|, |candidate|) \[-\].
    pub relative: f64,
    /// The unit, from the field's name (`_n` N, `_s` s, `_m` m, `_hz` Hz, `_db` dB,
    /// `_percent` %, `_m_per_s` m/s; "" for counts).
    pub unit: String,
}

/// The unit a summary or scenario field's name states.
pub fn unit_of(field: &str) -> &'static str {
    let f = field.split('[').next().unwrap_or(field);
    for (suffix, unit) in [
        ("_m_per_s", "m/s"),
        ("_n_per_m", "N/m"),
        ("_percent", "%"),
        ("_db_spl", "dB SPL"),
        ("_db", "dB"),
        ("_hz", "Hz"),
        ("_kg", "kg"),
        ("_ms", "ms"),
        ("_n", "N"),
        ("_s", "s"),
        ("_m", "m"),
    ] {
        if f.ends_with(suffix) {
            return unit;
        }
    }
    ""
}

/// The numbers of a summary by field (list elements as `field[i]`).
fn summary_numbers(v: &serde_json::Value) -> std::collections::BTreeMap<String, f64> {
    let mut out = std::collections::BTreeMap::new();
    if let Some(o) = v.as_object() {
        for (k, x) in o {
            match x {
                serde_json::Value::Number(n) => {
                    out.insert(k.clone(), n.as_f64().unwrap_or(0.0));
                }
                serde_json::Value::Array(items) => {
                    for (i, it) in items.iter().enumerate() {
                        if let Some(n) = it.as_f64() {
                            out.insert(format!("{k}[{i}]"), n);
                        }
                    }
                }
                _ => {}
            }
        }
    }
    out
}

/// Every number that differs between two summaries, the largest relative change first.
pub fn summary_changes(
    a: Option<&serde_json::Value>,
    b: Option<&serde_json::Value>,
) -> Vec<SummaryChange> {
    let (Some(a), Some(b)) = (a, b) else {
        return Vec::new();
    };
    let (na, nb) = (summary_numbers(a), summary_numbers(b));
    let mut out: Vec<SummaryChange> = na
        .iter()
        .filter_map(|(k, &x)| {
            let y = *nb.get(k)?;
            (x != y).then(|| SummaryChange {
                field: k.clone(),
                reference: x,
                candidate: y,
                relative: (y - x).abs() / x.abs().max(y.abs()),
                unit: unit_of(k).to_string(),
            })
        })
        .collect();
    out.sort_by(|p, q| {
        q.relative
            .total_cmp(&p.relative)
            .then(p.field.cmp(&q.field))
    });
    out
}

/// The resolved scenario values of `case` of a recording, by dotted key (TOML text), or None
/// where its scenario does not load from what the recording carries.
fn resolved_inputs(i: &Inspection) -> Option<std::collections::BTreeMap<String, String>> {
    let p = provenance(i).ok()?;
    let sounds = SoundFiles::Attached(i.sounds.clone());
    let set = load_str_with(
        &p.scenario_file,
        i.scenario.as_deref()?,
        &p.set_args,
        &sounds,
    )
    .ok()?;
    let case = set.cases.iter().find(|c| c.label == p.case)?;
    let v = toml::Value::try_from(&case.scenario).ok()?;
    let mut out = std::collections::BTreeMap::new();
    flatten("", &v, &mut out);
    Some(out)
}

fn flatten(prefix: &str, v: &toml::Value, out: &mut std::collections::BTreeMap<String, String>) {
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, x, out);
            }
        }
        other => {
            out.insert(prefix.to_string(), other.to_string());
        }
    }
}

/// The input keys that differ between two recordings (empty where either scenario does not
/// load from its recording).
pub fn input_changes(a: &Inspection, b: &Inspection) -> Vec<InputChange> {
    let (Some(ra), Some(rb)) = (resolved_inputs(a), resolved_inputs(b)) else {
        return Vec::new();
    };
    let keys: std::collections::BTreeSet<&String> = ra.keys().chain(rb.keys()).collect();
    keys.into_iter()
        .filter(|k| ra.get(*k) != rb.get(*k))
        .map(|k| {
            let path = k.as_str();
            let unit = crate::scenario::keys::KEYS
                .iter()
                .find(|key| key.path == path)
                .map_or_else(|| unit_of(path).to_string(), |key| key.unit.to_string());
            InputChange {
                key: k.clone(),
                reference: ra.get(k).cloned().unwrap_or_else(|| "absent".into()),
                candidate: rb.get(k).cloned().unwrap_or_else(|| "absent".into()),
                unit,
            }
        })
        .collect()
}

fn unusable(file: &str, message: impl Into<String>) -> VerifyError {
    VerifyError::Unusable {
        file: file.to_string(),
        message: message.into(),
    }
}

/// Reads a recording that must be a complete rwsim recording.
/// It is streamed ([`crate::record::walk`]): what it reports (its events, its attachments) is
/// held, not the file; its schemas and channels come with it.
pub fn read_recording(path: &Path) -> Result<(Inspection, Head), VerifyError> {
    let file = path.display().to_string();
    let walk = Walker::open(path).map_err(|e| unusable(&file, e.message))?;
    let Walked {
        inspection: i,
        head,
    } = crate::record::inspect::inspect_walk(&file, walk, |_, _| {});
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
    Ok((i, head))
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
#[derive(Clone, Default)]
pub struct VerifyOptions {
    /// Event-time tolerance \[s\]; default from the reference's rtol ([`Tolerances::for_rtol`]).
    pub time_tol_s: Option<f64>,
    /// Also compare the sampled channels.
    pub samples: bool,
    /// When set, the rerun stops at its next step (Ctrl-C) and the verification ends as
    /// interrupted.
    pub interrupt: Interrupt<'static>,
    /// The limits a rerun is held to: this machine's (the defaults, or `verify --max-steps`
    /// and `--max-samples`), never the `[limits]` of the recording's own scenario.
    pub limits: crate::scenario::types::LimitsSpec,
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
    (ra, pa): (&Inspection, &Path),
    (rb, pb): (&Inspection, &Path),
    tol: &Tolerances,
    o: &VerifyOptions,
) -> Result<Comparison, VerifyError> {
    let mut comparison = compare(ra, rb, tol);
    if o.samples {
        let s = compare_samples((&ra.file, pa), (&rb.file, pb), tol)
            .map_err(|(file, why)| unusable(&file, format!("--samples: {why}")))?;
        comparison.matches &= s.iter().all(|d| d.ok);
        comparison.samples = Some(s);
    }
    Ok(comparison)
}

/// A reference must be a finished run: one stopped by a signal (its summary `interrupted`)
/// holds an arbitrary part of a run, which no rerun reproduces.
fn check_finished(r: &Inspection) -> Result<(), VerifyError> {
    let interrupted = r
        .summary
        .as_ref()
        .filter(|s| s.get("interrupted") == Some(&serde_json::Value::Bool(true)));
    match interrupted {
        Some(s) => Err(unusable(
            &r.file,
            format!(
                "its run was interrupted (Ctrl-C or SIGTERM) at t = {} s, so it holds only the part done by then, which no rerun reproduces; a reference must be a finished run: make it again to its end",
                s.get("t_s").and_then(serde_json::Value::as_f64).map_or("?".into(), |t| format!("{t:.6}"))
            ),
        )),
        None => Ok(()),
    }
}

/// With `--samples`, the sampled channels' schemas of `r` must be readable: refused before
/// any rerun or comparison otherwise (bad input).
fn check_sample_schemas(r: &Inspection, head: &Head, o: &VerifyOptions) -> Result<(), VerifyError> {
    if !o.samples {
        return Ok(());
    }
    let refused = crate::record::compare::refused_sample_schemas(head);
    if !refused.is_empty() {
        return Err(unusable(
            &r.file,
            format!("--samples: {}", refused.join("; ")),
        ));
    }
    Ok(())
}

/// The sound a recording carries must be the one it was made with: its SHA-256 against the
/// metadata's `sound_sha256`.
fn check_sounds(i: &Inspection) -> Result<(), VerifyError> {
    let (Some(file), Some(hash)) = (i.metadata.get("sound_file"), i.metadata.get("sound_sha256"))
    else {
        return Ok(());
    };
    match crate::audio::attached(&i.sounds, file) {
        None => Err(unusable(
            &i.file,
            format!("its sound \"{file}\" is not attached (attachment {})", crate::audio::attachment_name(file)),
        )),
        Some(bytes) if crate::audio::sha256_hex(bytes) != *hash => Err(unusable(
            &i.file,
            format!("its attached sound \"{file}\" does not have the SHA-256 its metadata gives ({hash})"),
        )),
        Some(_) => Ok(()),
    }
}

/// Reruns the reference at `path` into `out` and compares. The rerun reads nothing but the
/// recording: its scenario and sound come from its attachments (a path in the scenario that
/// is absolute, leaves the folder or names a file it does not carry is refused).
pub fn verify_file(path: &Path, out: &Path, o: &VerifyOptions) -> Result<Verdict, VerifyError> {
    let (reference, ref_head) = read_recording(path)?;
    check_finished(&reference)?;
    check_sample_schemas(&reference, &ref_head, o)?;
    let p = provenance(&reference)?;
    let file = reference.file.clone();
    let text = reference
        .scenario
        .as_deref()
        .ok_or_else(|| unusable(&file, "no scenario.toml attachment"))?;
    check_sounds(&reference)?;
    let sounds = SoundFiles::Attached(reference.sounds.clone());
    let set = load_str_with(&p.scenario_file, text, &p.set_args, &sounds)
        .map_err(|e| unusable(&file, format!("its scenario does not load: {e}")))?;
    let mut case = set
        .cases
        .iter()
        .find(|c| c.label == p.case)
        .ok_or_else(|| unusable(&file, format!("its scenario has no case \"{}\"", p.case)))?
        .clone();
    case.scenario.limits = o.limits.clone();
    let watch = super::watch::RunOptions {
        interrupt: o.interrupt,
        single_case: true,
        ..Default::default()
    };
    run_case_with(&set, &case, out, watch).map_err(|e| match e.kind {
        CaseErrorKind::Interrupted { .. } => VerifyError::Interrupted {
            file: file.clone(),
        },
        CaseErrorKind::Refused(message) => unusable(
            &file,
            format!(
                "its rerun is refused under this machine's limits (the recording's own [limits] do not apply; raise them with verify --max-steps / --max-samples): {message}"
            ),
        ),
        kind => VerifyError::Failed {
            file: file.clone(),
            message: super::case_error::CaseError { kind, ..e }.to_string(),
        },
    })?;
    let (candidate, _) = read_recording(out)?;
    let tol = tolerances(p.rtol, o);
    let comparison = compare_recordings((&reference, path), (&candidate, out), &tol, o)?;
    Ok(Verdict {
        reference: file,
        candidate: out.display().to_string(),
        notes: notes(&p),
        provenance: Some(p),
        inputs: input_changes(&reference, &candidate),
        changes: summary_changes(reference.summary.as_ref(), candidate.summary.as_ref()),
        comparison,
    })
}

/// Compares two recordings as they are (`rwsim diff`).
pub fn diff_files(a: &Path, b: &Path, o: &VerifyOptions) -> Result<Verdict, VerifyError> {
    let (ra, ha) = read_recording(a)?;
    let (rb, hb) = read_recording(b)?;
    check_sample_schemas(&ra, &ha, o)?;
    check_sample_schemas(&rb, &hb, o)?;
    let rtol = ra
        .metadata
        .get("rtol")
        .and_then(|r| r.parse().ok())
        .unwrap_or(1e-8);
    let tol = tolerances(rtol, o);
    let comparison = compare_recordings((&ra, a), (&rb, b), &tol, o)?;
    Ok(Verdict {
        reference: ra.file.clone(),
        candidate: rb.file.clone(),
        provenance: provenance(&ra).ok(),
        notes: Vec::new(),
        inputs: input_changes(&ra, &rb),
        changes: summary_changes(ra.summary.as_ref(), rb.summary.as_ref()),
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
