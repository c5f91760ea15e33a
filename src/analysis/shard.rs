//! Sweeps beyond one machine: `--shard K/N` selects a deterministic subset of a job's points,
//! each printed as one JSON line (`{"points": [..]}` or `{"cases": [..]}`), and
//! [`crate::analysis::merge::merge_lines`] joins the shards' lines into the job's `--json` result, ordered by index.

/// The job a shard line comes from: all lines of one merge must name the same one.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct JobId {
    /// The job.
    pub kind: JobKind,
    /// SHA-256 (hex) of what the results depend on ([`JobId::of`]).
    pub sha256: String,
}

/// The jobs whose `--shard` lines `rwsim merge` joins (besides the population's, which carry
/// their scenario whole).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JobKind {
    /// `rwsim liftoff`: lift-off points (`points`, `beyond_validity`).
    Liftoff,
    /// `rwsim liftoff` of an audio scenario: each sound's lift-off level (`sounds`).
    Sounds,
    /// `rwsim run`: cases (`cases`).
    Run,
    /// `rwsim creep`: cases (`cases`).
    Creep,
}

impl JobId {
    /// The job `kind` of `set` over `sweep` (lift-off's frequencies \[Hz\], else empty): the
    /// SHA-256 of the JSON of every case's index, label and merged scenario (the `--set`
    /// arguments applied, the file's name left out), each case's sound's SHA-256, and the
    /// sweep's numbers.
    pub fn of(kind: JobKind, set: &crate::scenario::ScenarioSet, sweep: &[f64]) -> Self {
        use sha2::Digest;
        let cases: Vec<serde_json::Value> = set
            .cases
            .iter()
            .map(|c| {
                serde_json::json!({
                    "index": c.index,
                    "label": c.label,
                    "scenario": c.scenario,
                    "sound_sha256": c.validated.sound.as_ref().map(|s| s.sha256.clone()),
                })
            })
            .collect();
        let what = serde_json::json!({ "kind": kind, "cases": cases, "sweep": sweep });
        let bytes = serde_json::to_vec(&what).expect("a scenario encodes as JSON");
        let digest = sha2::Sha256::digest(&bytes);
        Self {
            kind,
            sha256: digest.iter().map(|b| format!("{b:02x}")).collect(),
        }
    }
}

/// A deterministic subset of a job's points (or cases) for cluster job arrays: shard K of N
/// (1-based) takes those whose index i has i mod N = K - 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// K, 1..=N.
    pub k: usize,
    /// N >= 1.
    pub n: usize,
}

impl std::str::FromStr for Shard {
    type Err = ShardError;
    fn from_str(s: &str) -> Result<Self, ShardError> {
        let bad = || {
            ShardError(format!(
                "--shard {s:?}: expected K/N with 1 <= K <= N, e.g. 3/8"
            ))
        };
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, n): (usize, usize) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if n == 0 || k == 0 || k > n {
            return Err(bad());
        }
        Ok(Self { k, n })
    }
}

impl Shard {
    /// Whether point `index` belongs to this shard.
    pub fn takes(&self, index: usize) -> bool {
        index % self.n == self.k - 1
    }
}

/// A `--shard` argument that is not K/N, or shard lines that cannot be merged (bad input:
/// exit 2); the message names the argument, or the file and line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct ShardError(pub String);

impl From<String> for ShardError {
    fn from(m: String) -> Self {
        Self(m)
    }
}

/// The entries' count the shards of one job agree on (each line may state it as `total`).
#[derive(Debug, Default, Clone, Copy)]
pub struct Total(Option<u64>);

impl Total {
    /// Takes the count `t` that the line `origin` states; an error when an earlier line stated
    /// another (`what` names the entries, e.g. "entries" or "ears").
    pub fn agree(&mut self, origin: &str, t: u64, what: &str) -> Result<(), ShardError> {
        if let Some(prev) = self.0.filter(|prev| *prev != t) {
            return Err(ShardError(format!(
                "{origin}: a shard of a job with {t} {what} mixed with one of {prev}"
            )));
        }
        self.0 = Some(t);
        Ok(())
    }

    /// The count stated, if any line stated one.
    pub fn get(self) -> Option<u64> {
        self.0
    }
}

/// The lines that hold something, with their origins (blank lines are skipped).
pub fn content<'a>(
    lines: impl Iterator<Item = (String, &'a str)>,
) -> impl Iterator<Item = (String, &'a str)> {
    lines.filter(|(_, l)| !l.trim().is_empty())
}

/// Checks that the indices `have` are exactly 0 to `expected` - 1: an index beyond is an error,
/// and so are missing ones, the first 20 named (found without walking a huge claimed total).
pub fn check_complete(
    have: &std::collections::BTreeSet<u64>,
    expected: u64,
    what: &str,
) -> Result<(), ShardError> {
    if let Some(beyond_total) = have.iter().find(|i| **i >= expected) {
        return Err(ShardError(format!(
            "an entry with index {beyond_total} in a job of {expected} {what} (indices 0 to {})",
            expected.saturating_sub(1)
        )));
    }
    // Every index is below `expected`, so expected - have.len() are missing.
    let missing = expected - have.len() as u64;
    if missing > 0 {
        let shown: Vec<String> = (0..expected)
            .filter(|i| !have.contains(i))
            .take(20)
            .map(|i| i.to_string())
            .collect();
        return Err(ShardError(format!(
            "{missing} of {expected} {what} are missing (indices {}{}): a shard's output is not among the files",
            shown.join(", "),
            if missing > 20 { ", ..." } else { "" }
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_points() {
        let shards: Vec<Shard> = (1..=3).map(|k| format!("{k}/3").parse().unwrap()).collect();
        for i in 0..20 {
            assert_eq!(shards.iter().filter(|s| s.takes(i)).count(), 1);
        }
        assert!("0/3".parse::<Shard>().is_err());
        assert!("4/3".parse::<Shard>().is_err());
        assert!("x".parse::<Shard>().is_err());
    }
}
