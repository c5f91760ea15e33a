//! `rwsim merge` of the `--shard` lines of lift-off, run and creep (the population's have their
//! own merger, [`crate::population::merge_shard_lines`]): lines read as untrusted input and
//! joined into the job's `--json` document, ordered by index.
//!
//! Each line is `{"<list>": [entries], "total": T, "job": {"kind": K, "sha256": H}}`, and the
//! merge holds it to what the job printed:
//! - **one job**: every line names the same job ([`JobId`]: the subcommand and the SHA-256 of
//!   the resolved scenario with its `--set` arguments and the sweep) and the same total;
//! - **typed entries**: each entry is read into the job's own result type ([`LiftoffPoint`],
//!   [`BeyondValidity`], [`SoundLiftoff`], [`RunCase`], [`CreepCase`]), so a field of the wrong
//!   type, a missing field or a number that is not finite (JSON has none) is refused, naming
//!   the field's path; the document is written from the typed entries;
//! - **every entry once**: an index at or beyond the total is refused, a second copy of an
//!   entry must be byte-equal to the first (the same shard given twice) or is refused, and
//!   every index below the total must be there.
//!
//! Every error names the file and line it comes from.

use super::audio::level::SoundLiftoff;
use super::creep::CreepCase;
use super::liftoff::{BeyondValidity, LiftoffPoint};
use super::run::RunCase;
use super::shard::{check_complete, content, JobId, JobKind, ShardError, Total};
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::collections::BTreeMap;

/// An entry of a shard line: a job's result type, with its index.
trait Entry: DeserializeOwned + Serialize {
    /// Its index in the job (0 to total - 1).
    fn index(&self) -> usize;
}

macro_rules! entries {
    ($($t:ty),*) => {$(
        impl Entry for $t {
            fn index(&self) -> usize {
                self.index
            }
        }
    )*};
}
entries!(
    LiftoffPoint,
    BeyondValidity,
    SoundLiftoff,
    RunCase,
    CreepCase
);

/// The lists a job's lines may carry.
fn lists(kind: JobKind) -> &'static [&'static str] {
    match kind {
        JobKind::Liftoff => &["points", "beyond_validity"],
        JobKind::Sounds => &["sounds"],
        JobKind::Run | JobKind::Creep => &["cases"],
    }
}

/// One entry read into its type and written back as the document will hold it: (index, JSON).
fn typed(kind: JobKind, list: &str, v: &serde_json::Value) -> Result<(u64, String), String> {
    fn read<T: Entry>(v: &serde_json::Value) -> Result<(u64, String), String> {
        let e: T = serde_path_to_error::deserialize(v).map_err(|e| {
            let at = e.path().to_string();
            let at = if at == "." {
                String::new()
            } else {
                format!("{at}: ")
            };
            format!("{at}{}", e.inner())
        })?;
        let text = serde_json::to_string(&e).map_err(|e| e.to_string())?;
        Ok((e.index() as u64, text))
    }
    match (kind, list) {
        (JobKind::Liftoff, "points") => read::<LiftoffPoint>(v),
        (JobKind::Liftoff, _) => read::<BeyondValidity>(v),
        (JobKind::Sounds, _) => read::<SoundLiftoff>(v),
        (JobKind::Run, _) => read::<RunCase>(v),
        (JobKind::Creep, _) => read::<CreepCase>(v),
    }
}

/// What the lines hold together.
#[derive(Default)]
struct Lines {
    /// The job and the line that first named it.
    job: Option<(JobId, String)>,
    /// The count of entries the lines agree on.
    total: Total,
    /// Per list: index -> (the entry as JSON, the line it came from).
    lists: BTreeMap<String, BTreeMap<u64, (String, String)>>,
}

impl Lines {
    /// Takes one line.
    fn take(&mut self, origin: &str, line: &str) -> Result<(), ShardError> {
        let err = |m: String| ShardError(format!("{origin}: {m}"));
        let v: serde_json::Value = serde_json::from_str(line)
            .map_err(|e| err(format!("not a JSON line of a --shard run: {e}")))?;
        let obj = v
            .as_object()
            .ok_or_else(|| err("expected a JSON object: a line of a --shard run".into()))?;
        let job: JobId = match obj.get("job") {
            Some(j) => serde_json::from_value(j.clone()).map_err(|e| {
                err(format!(
                    "\"job\": {e} (expected {{\"kind\": \"liftoff\" | \"sounds\" | \"run\" | \"creep\", \"sha256\": \"...\"}})"
                ))
            })?,
            None => {
                return Err(err(
                    "no \"job\": not a line of a --shard run of this rwsim (run the shard again)"
                        .into(),
                ))
            }
        };
        match &self.job {
            Some((first, at)) if *first != job => {
                return Err(err(format!(
                    "a shard of another job than {at}'s (another subcommand, scenario, --set or sweep: job {} {} against {} {}); merge the shards of one job",
                    kind_name(job.kind), short(&job.sha256), kind_name(first.kind), short(&first.sha256)
                )))
            }
            Some(_) => {}
            None => self.job = Some((job.clone(), origin.to_string())),
        }
        let total = obj
            .get("total")
            .and_then(serde_json::Value::as_u64)
            .ok_or_else(|| err("\"total\" is missing or not a count".into()))?;
        self.total.agree(origin, total, "entries")?;
        let allowed = lists(job.kind);
        for k in obj.keys() {
            if k != "job" && k != "total" && !allowed.contains(&k.as_str()) {
                return Err(err(format!(
                    "\"{k}\" is not a list of a {} shard (it has {})",
                    kind_name(job.kind),
                    allowed.join(", ")
                )));
            }
        }
        for list in allowed {
            let Some(arr) = obj.get(*list) else { continue };
            let arr = arr
                .as_array()
                .ok_or_else(|| err(format!("\"{list}\" is not a list")))?;
            for (i, entry) in arr.iter().enumerate() {
                let (index, text) =
                    typed(job.kind, list, entry).map_err(|m| err(format!("{list}[{i}]: {m}")))?;
                if index >= total {
                    return Err(err(format!(
                        "{list}[{i}]: index {index} in a job of {total} entries (indices 0 to {})",
                        total.saturating_sub(1)
                    )));
                }
                let held = self.lists.entry(list.to_string()).or_default();
                match held.get(&index) {
                    Some((same, _)) if *same == text => {}
                    Some((_, at)) => {
                        return Err(err(format!(
                            "{list}[{i}]: entry {index} differs from the one in {at} (two different runs of one shard)"
                        )))
                    }
                    None => {
                        held.insert(index, (text, origin.to_string()));
                    }
                }
            }
        }
        Ok(())
    }
}

/// The job's name in messages.
fn kind_name(k: JobKind) -> &'static str {
    match k {
        JobKind::Liftoff => "liftoff",
        JobKind::Sounds => "liftoff (sounds)",
        JobKind::Run => "run",
        JobKind::Creep => "creep",
    }
}

/// The first 12 characters of a hash, for messages.
fn short(h: &str) -> &str {
    h.get(..12).unwrap_or(h)
}

/// Joins the lines of the shards of one lift-off, run or creep job (each with its origin,
/// file:line) into the job's `--json` document: `{"points": [...]}` (and
/// `"beyond_validity"` where there are such points), `{"sounds": [...]}` or `{"cases":
/// [...]}`, entries ordered by index (module doc for what is refused).
pub fn merge_lines<'a>(
    lines: impl Iterator<Item = (String, &'a str)>,
) -> Result<serde_json::Value, ShardError> {
    let mut l = Lines::default();
    for (origin, line) in content(lines) {
        l.take(&origin, line)?;
    }
    let Some((job, _)) = l.job else {
        return Err(ShardError("no JSON lines to merge".into()));
    };
    let total = l.total.get().unwrap_or(0);
    let have: std::collections::BTreeSet<u64> =
        l.lists.values().flat_map(|m| m.keys().copied()).collect();
    let allowed = lists(job.kind);
    check_complete(&have, total, allowed[0])?;
    let mut out = serde_json::Map::new();
    for (k, list) in allowed.iter().enumerate() {
        let entries = l.lists.remove(*list).unwrap_or_default();
        // The first list always (the document of a job with no such entries holds it empty).
        if k > 0 && entries.is_empty() {
            continue;
        }
        let values = entries
            .into_values()
            .map(|(text, _)| serde_json::from_str(&text).expect("written from a typed entry"))
            .collect();
        out.insert(list.to_string(), serde_json::Value::Array(values));
    }
    Ok(serde_json::Value::Object(out))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn case(index: usize) -> serde_json::Value {
        let mut c = serde_json::to_value(CreepCase {
            index,
            label: format!("c{index}"),
            preload_n: 1e-3,
            c_su_n_per_m: 10.0,
            frequencies_hz: vec![1000.0],
            probes: Vec::new(),
            contact_force_start_n: 1e-3,
            contact_force_end_n: 0.8e-3,
            drop_percent: 20.0,
            t_end_s: 10.0,
            steps: 100,
            method: "bdf".into(),
            recording: None,
        })
        .unwrap();
        c["index"] = index.into();
        c
    }

    fn line(entries: &[serde_json::Value], total: u64, sha: &str) -> String {
        serde_json::json!({
            "cases": entries, "total": total, "job": {"kind": "creep", "sha256": sha}
        })
        .to_string()
    }

    fn merge(lines: &[String]) -> Result<serde_json::Value, ShardError> {
        merge_lines(
            lines
                .iter()
                .enumerate()
                .map(|(i, l)| (format!("f:{}", i + 1), l.as_str())),
        )
    }

    #[test]
    fn entries_are_ordered_by_index_and_a_repeated_shard_is_taken_once() {
        let lines = [
            line(&[case(2)], 3, "a"),
            line(&[case(0), case(1)], 3, "a"),
            line(&[case(2)], 3, "a"),
        ];
        let v = merge(&lines).unwrap();
        let idx: Vec<u64> = v["cases"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["index"].as_u64().unwrap())
            .collect();
        assert_eq!(idx, [0, 1, 2]);
    }

    #[test]
    fn shards_of_two_jobs_or_two_copies_that_differ_are_refused() {
        let e = merge(&[line(&[case(0)], 2, "a"), line(&[case(1)], 2, "b")]).unwrap_err();
        assert!(
            e.0.starts_with("f:2: a shard of another job than f:1's"),
            "{e}"
        );
        let mut other = case(0);
        other["steps"] = 101.into();
        let e = merge(&[line(&[case(0)], 1, "a"), line(&[other], 1, "a")]).unwrap_err();
        assert!(
            e.0.contains("f:2: cases[0]: entry 0 differs from the one in f:1"),
            "{e}"
        );
        let e = merge(&[line(&[case(0)], 2, "a"), line(&[case(1)], 3, "a")]).unwrap_err();
        assert!(
            e.0.contains("f:2") && e.0.contains("3 entries mixed with one of 2"),
            "{e}"
        );
    }

    #[test]
    fn an_entry_of_the_wrong_type_or_beyond_the_total_is_refused_with_its_line() {
        let mut bad = case(0);
        bad["drop_percent"] = "x".into();
        let e = merge(&[line(&[bad], 1, "a")]).unwrap_err();
        assert!(
            e.0.starts_with("f:1: cases[0]: drop_percent: invalid type: string"),
            "{e}"
        );
        let mut missing = case(0);
        missing.as_object_mut().unwrap().remove("steps");
        let e = merge(&[line(&[missing], 1, "a")]).unwrap_err();
        assert!(e.0.contains("missing field `steps`"), "{e}");
        let mut huge = case(0);
        huge["index"] = serde_json::json!(1_000_000_000_000_000_000u64);
        let e = merge(&[line(&[huge], 2, "a")]).unwrap_err();
        assert!(
            e.0.starts_with("f:1: cases[0]: index 1000000000000000000 in a job of 2"),
            "{e}"
        );
        let old = serde_json::json!({"cases": [case(0)], "total": 1}).to_string();
        let e = merge(&[old]).unwrap_err();
        assert!(e.0.contains("no \"job\""), "{e}");
    }

    #[test]
    fn a_missing_shard_is_refused_with_its_indices() {
        let e = merge(&[line(&[case(0)], 4, "a"), line(&[case(2)], 4, "a")]).unwrap_err();
        assert!(
            e.0.contains("2 of 4 cases are missing (indices 1, 3)"),
            "{e}"
        );
    }
}
