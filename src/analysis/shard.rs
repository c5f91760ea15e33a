//! Sweeps beyond one machine: `--shard K/N` selects a deterministic subset of a job's points,
//! each printed as one JSON line (`{"points": [..]}` or `{"cases": [..]}`), and
//! [`merge_lines`] joins the shards' lines into the job's `--json` result, ordered by index.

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

/// The entries of the untyped shard lines, by list.
#[derive(Default)]
struct Entries {
    /// The list's key, "points" or "cases", once a line named it.
    key: Option<String>,
    /// Its entries.
    items: Vec<serde_json::Value>,
    /// Lift-off points beyond the model's validity (lines of their own).
    beyond: Vec<serde_json::Value>,
    /// The count the lines agree on.
    total: Total,
}

impl Entries {
    /// Takes one line.
    fn take(&mut self, origin: &str, line: &str) -> Result<(), ShardError> {
        let v: serde_json::Value = serde_json::from_str(line)
            .map_err(|e| format!("{origin}: not a JSON line of a --shard run: {e}"))?;
        let obj = v
            .as_object()
            .filter(|o| o.keys().filter(|k| *k != "total").count() == 1)
            .ok_or_else(|| {
                format!("{origin}: expected {{\"points\": [...]}} or {{\"cases\": [...]}}")
            })?;
        if let Some(t) = obj.get("total") {
            let t = t
                .as_u64()
                .ok_or_else(|| format!("{origin}: \"total\" is not a count"))?;
            self.total.agree(origin, t, "entries")?;
        }
        let (k, arr) = obj
            .iter()
            .find(|(k, _)| *k != "total")
            .expect("one list key");
        let arr = arr
            .as_array()
            .ok_or_else(|| format!("{origin}: \"{k}\" is not a list"))?;
        let into = if k == "beyond_validity" {
            &mut self.beyond
        } else {
            match &self.key {
                Some(prev) if prev != k => {
                    return Err(ShardError(format!(
                        "{origin}: \"{k}\" lines mixed with \"{prev}\" lines"
                    )))
                }
                _ => self.key = Some(k.clone()),
            }
            &mut self.items
        };
        for it in arr {
            if it["index"].as_u64().is_none() {
                return Err(ShardError(format!("{origin}: an entry without an index")));
            }
            into.push(it.clone());
        }
        Ok(())
    }
}

/// Joins JSON lines of shards (each `{"points": [...], "total": T}` or `{"cases": [...],
/// "total": T}`) into one object with the entries ordered by their `index` and duplicates
/// dropped. Every index from 0 to T - 1 must be there: a missing shard is an error that names
/// the missing indices (lines without `total` are checked for gaps below their largest index).
/// Each line comes with its origin (file:line), which errors name.
pub fn merge_lines<'a>(
    lines: impl Iterator<Item = (String, &'a str)>,
) -> Result<serde_json::Value, ShardError> {
    let mut e = Entries::default();
    for (origin, line) in content(lines) {
        e.take(&origin, line)?;
    }
    let key = match e.key {
        Some(k) => k,
        None if !e.beyond.is_empty() => "points".to_string(),
        None => return Err(ShardError("no JSON lines to merge".into())),
    };
    let (mut items, mut beyond) = (e.items, e.beyond);
    for list in [&mut items, &mut beyond] {
        list.sort_by_key(|v| v["index"].as_u64());
        list.dedup_by_key(|v| v["index"].as_u64());
    }
    let have: std::collections::BTreeSet<u64> = items
        .iter()
        .chain(&beyond)
        .filter_map(|v| v["index"].as_u64())
        .collect();
    let expected = e
        .total
        .get()
        .unwrap_or_else(|| have.last().map_or(0, |m| m + 1));
    check_complete(&have, expected, &key)?;
    let mut out = serde_json::json!({ key: items });
    if !beyond.is_empty() {
        out["beyond_validity"] = serde_json::Value::Array(beyond);
    }
    Ok(out)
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

    #[test]
    fn merging_orders_by_index_and_refuses_mixtures() {
        let lines = [
            r#"{"points": [{"index": 2, "x": 1}]}"#,
            r#"{"points": [{"index": 0}, {"index": 1}]}"#,
            r#"{"points": [{"index": 2, "x": 1}]}"#,
        ];
        let v = merge_lines(lines.iter().enumerate().map(|(i, l)| (format!("l{i}"), *l))).unwrap();
        let idx: Vec<u64> = v["points"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["index"].as_u64().unwrap())
            .collect();
        assert_eq!(idx, vec![0, 1, 2]);
        let mixed = [
            r#"{"points": [{"index": 0}]}"#,
            r#"{"cases": [{"index": 1}]}"#,
        ];
        assert!(merge_lines(mixed.iter().map(|l| ("f".to_string(), *l))).is_err());
        assert!(merge_lines(["nope"].iter().map(|l| ("f".to_string(), *l))).is_err());
    }

    #[test]
    fn a_missing_shard_is_refused_with_its_indices() {
        let lines = [
            r#"{"points": [{"index": 0}], "total": 4}"#,
            r#"{"points": [{"index": 2}], "total": 4}"#,
        ];
        let e = merge_lines(lines.iter().map(|l| ("f".to_string(), *l))).unwrap_err();
        assert!(
            e.0.contains("2 of 4 points are missing (indices 1, 3)"),
            "{e}"
        );
        let gap = [
            r#"{"cases": [{"index": 0}]}"#,
            r#"{"cases": [{"index": 2}]}"#,
        ];
        let e = merge_lines(gap.iter().map(|l| ("f".to_string(), *l))).unwrap_err();
        assert!(e.0.contains("indices 1)"), "{e}");
    }
}
