//! A recording's channels as tables, one column per field, built as the messages stream past
//! ([`super::walk`]): what the Python `read_recording` hands to numpy, holding about the size
//! of the arrays it returns rather than a multiple of the file.
//!
//! A column is a list of numbers (8 bytes a value) while every message of its channel has
//! the field as a number; otherwise (a string, a list, a nested message, a field some
//! messages lack, a non-finite double, which decodes as null) a list of JSON values, with
//! null where a message lacks the field. Columns come in the order their fields first
//! appear, `t_s` first.

use super::walk::{Head, Walker};
use serde_json::Value;
use std::collections::BTreeMap;

/// One column.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    /// Every value a number.
    Numbers(Vec<f64>),
    /// Anything else (null where a message lacks the field).
    Values(Vec<Value>),
}

impl Column {
    /// Its length.
    pub fn len(&self) -> usize {
        match self {
            Self::Numbers(v) => v.len(),
            Self::Values(v) => v.len(),
        }
    }

    /// Whether it is empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// `v` appended, the column turned into values if `v` is no number; the bytes it adds.
    fn push(&mut self, v: Value) -> usize {
        match (&mut *self, v.as_f64()) {
            (Self::Numbers(n), Some(x)) if !v.is_boolean() => {
                grow(n);
                n.push(x);
                8
            }
            (Self::Numbers(n), _) => {
                let mut values: Vec<Value> = n.iter().map(|x| number(*x)).collect();
                let added = value_bytes(&v) + values.len() * (VALUE_BYTES - 8);
                values.push(v);
                *self = Self::Values(values);
                added
            }
            (Self::Values(values), _) => {
                let added = value_bytes(&v);
                grow(values);
                values.push(v);
                added
            }
        }
    }
}

/// Room for the next value of a full column: a quarter more (at least 1024 values), not
/// Vec's doubling, so that the columns hold at most about 1.25 times their values (with
/// doubling, a read held up to twice the arrays it returns; glibc grows a large block in
/// place, by remapping).
fn grow<T>(v: &mut Vec<T>) {
    if v.len() == v.capacity() {
        v.reserve_exact((v.len() / 4).max(1024));
    }
}

/// A finite number as JSON (numbers columns hold only finite ones).
fn number(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

/// The size of a JSON value in memory \[bytes\].
const VALUE_BYTES: usize = std::mem::size_of::<Value>();

/// About the bytes `v` holds in memory.
fn value_bytes(v: &Value) -> usize {
    VALUE_BYTES
        + match v {
            Value::String(s) => s.len(),
            Value::Array(a) => a.iter().map(value_bytes).sum(),
            Value::Object(o) => o.iter().map(|(k, v)| k.len() + 32 + value_bytes(v)).sum(),
            _ => 0,
        }
}

/// One channel's table.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    /// Its schema's name.
    pub schema: String,
    /// Each message's log time \[ns\].
    pub log_time_ns: Vec<u64>,
    /// The columns, in the order their fields first appear, `t_s` first.
    pub columns: Vec<(String, Column)>,
    /// Each field's column index.
    index: BTreeMap<String, usize>,
}

impl Table {
    /// One message's fields appended (a non-object is the single field `value`); the bytes
    /// it adds.
    fn push(&mut self, log_time: u64, message: Value) -> usize {
        let rows = self.log_time_ns.len();
        grow(&mut self.log_time_ns);
        self.log_time_ns.push(log_time);
        let fields = match message {
            Value::Object(o) => o,
            other => serde_json::Map::from_iter([("value".to_string(), other)]),
        };
        let mut added = 8;
        let mut seen = vec![false; self.columns.len()];
        for (k, v) in fields {
            match self.index.get(&k) {
                Some(&i) => {
                    seen[i] = true;
                    added += self.columns[i].1.push(v);
                }
                None => {
                    let mut c = if rows == 0 {
                        Column::Numbers(Vec::new())
                    } else {
                        Column::Values(vec![Value::Null; rows])
                    };
                    added += rows * VALUE_BYTES + c.push(v) + k.len();
                    let at = if k == "t_s" { 0 } else { self.columns.len() };
                    self.columns.insert(at, (k, c));
                    seen.insert(at, true);
                    self.reindex();
                }
            }
        }
        for (i, s) in seen.iter().enumerate() {
            if !s {
                added += self.columns[i].1.push(Value::Null);
            }
        }
        added
    }

    fn reindex(&mut self) {
        self.index = self
            .columns
            .iter()
            .enumerate()
            .map(|(i, (k, _))| (k.clone(), i))
            .collect();
    }
}

/// What to read.
#[derive(Debug, Clone)]
pub struct Selection {
    /// Only these topics (all without).
    pub topics: Option<Vec<String>>,
    /// Only messages with simulated times in this closed range \[s\] (all without).
    pub time_range_s: Option<(f64, f64)>,
    /// The most bytes the tables may hold: reading stops with [`ColumnsError::TooLarge`]
    /// past it.
    pub max_bytes: u64,
}

/// Why the tables were not made.
#[derive(Debug, thiserror::Error)]
pub enum ColumnsError {
    /// The file cannot be opened, or is no MCAP file (bad input).
    #[error(transparent)]
    Refused(#[from] crate::files::FileError),
    /// The tables would hold more than the selection allows (bad input: read less).
    #[error("{file}: its tables would hold more than {max_bytes} bytes ({messages} messages read by log time {at_s:.6} s); read fewer topics (topics=) or a time range (time_range_s=)")]
    TooLarge {
        /// The recording.
        file: String,
        /// The bound \[bytes\].
        max_bytes: u64,
        /// Messages read when it was reached.
        messages: u64,
        /// Their last log time \[s\].
        at_s: f64,
    },
    /// A message does not decode under its channel's schema (bad input).
    #[error("{file}: a message on {topic} cannot be read: {why}")]
    Undecodable {
        /// The recording.
        file: String,
        /// Its channel.
        topic: String,
        /// Why.
        #[source]
        why: super::decode::DecodeError,
    },
    /// The flag was raised.
    #[error("interrupted")]
    Interrupted,
}

impl crate::failure::Classify for ColumnsError {
    /// An interruption, else bad input (a recording that cannot be read as asked).
    fn kind(&self) -> crate::failure::FailureKind {
        match self {
            Self::Interrupted => crate::failure::FailureKind::Interrupted,
            _ => crate::failure::FailureKind::Input,
        }
    }
}

/// The tables of a recording, with what else it holds and how its reading ended.
#[derive(Debug)]
pub struct Tables {
    /// By topic.
    pub tables: BTreeMap<String, Table>,
    /// Its schemas, channels, metadata and attachments.
    pub head: Head,
    /// How the walk ended.
    pub end: super::walk::End,
}

/// The tables of the recording at `path`, as `selection` asks, checking `interrupt` at every
/// message. A time range is simulated time, the log time less the recording's
/// `start_time_unix_s` (from its metadata, which a first pass reads).
pub fn read(
    path: &std::path::Path,
    selection: &Selection,
    interrupt: crate::interrupt::Interrupt<'_>,
) -> Result<Tables, ColumnsError> {
    let file = path.display().to_string();
    let open = || Walker::open(path).map_err(ColumnsError::Refused);
    let range_ns = match selection.time_range_s {
        None => None,
        Some((a, b)) => {
            let (head, _) = open()?.finish();
            let start = head
                .metadata
                .get("rwsim")
                .and_then(|m| m.get("start_time_unix_s"))
                .and_then(|s| s.parse::<u64>().ok())
                .map_or(0, |s| s.saturating_mul(1_000_000_000));
            let ns = |t: f64| start.saturating_add((t.max(0.0) * 1e9).round() as u64);
            Some((ns(a), ns(b)))
        }
    };
    let mut walk = open()?;
    let mut decoder = super::decode::Decoder::default();
    let mut tables: BTreeMap<String, Table> = BTreeMap::new();
    let (mut held, mut messages) = (0u64, 0u64);
    while let Some((m, head)) = walk.next() {
        if interrupt.raised() {
            return Err(ColumnsError::Interrupted);
        }
        let topic = head.topic(m.channel);
        let wanted = selection
            .topics
            .as_ref()
            .is_none_or(|t| t.iter().any(|w| w == topic));
        let in_range = range_ns.is_none_or(|(a, b)| (a..=b).contains(&m.log_time));
        if !wanted || !in_range {
            continue;
        }
        let value = decoder
            .json_streamed(head, m.channel, m.data)
            .map_err(|why| ColumnsError::Undecodable {
                file: file.clone(),
                topic: topic.to_string(),
                why,
            })?;
        if !tables.contains_key(topic) {
            let t = Table {
                schema: head.schema_name(m.channel).to_string(),
                ..Table::default()
            };
            tables.insert(topic.to_string(), t);
        }
        let table = tables.get_mut(topic).expect("just inserted");
        held += table.push(m.log_time, value) as u64;
        messages += 1;
        if held > selection.max_bytes {
            return Err(ColumnsError::TooLarge {
                file,
                max_bytes: selection.max_bytes,
                messages,
                at_s: m.log_time as f64 / 1e9,
            });
        }
    }
    let (head, end) = walk.finish();
    Ok(Tables { tables, head, end })
}

/// The memory available to new allocations \[bytes\] (`MemAvailable` of `/proc/meminfo`; 4
/// GiB where it cannot be read).
pub fn available_memory_bytes() -> u64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|m| {
            let line = m.lines().find(|l| l.starts_with("MemAvailable:"))?;
            let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
            Some(kb.saturating_mul(1024))
        })
        .unwrap_or(4 << 30)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn table(messages: &[Value]) -> Table {
        let mut t = Table::default();
        for (i, m) in messages.iter().enumerate() {
            t.push(i as u64, m.clone());
        }
        t
    }

    #[test]
    fn numbers_stay_numbers_and_anything_else_becomes_values() {
        let t = table(&[
            json!({"a": 1.5, "t_s": 0.0, "s": "x"}),
            json!({"a": 2, "t_s": 1e-3, "s": "y", "late": 3.0}),
            json!({"t_s": 2e-3, "s": "z", "late": 4.0, "b": true}),
        ]);
        let names: Vec<&str> = t.columns.iter().map(|(k, _)| k.as_str()).collect();
        assert_eq!(names, ["t_s", "a", "s", "late", "b"]);
        assert_eq!(t.columns[0].1, Column::Numbers(vec![0.0, 1e-3, 2e-3]));
        // `a` is missing in the third message: null there, the column values.
        assert_eq!(
            t.columns[1].1,
            Column::Values(vec![json!(1.5), json!(2.0), Value::Null])
        );
        assert_eq!(
            t.columns[2].1,
            Column::Values(vec![json!("x"), json!("y"), json!("z")])
        );
        // A field that first appears later has nulls before it.
        assert_eq!(
            t.columns[3].1,
            Column::Values(vec![Value::Null, json!(3.0), json!(4.0)])
        );
        // A boolean is no number.
        assert_eq!(
            t.columns[4].1,
            Column::Values(vec![Value::Null, Value::Null, json!(true)])
        );
        assert_eq!(t.log_time_ns, [0, 1, 2]);
        assert!(t.columns.iter().all(|(_, c)| c.len() == 3));
    }

    #[test]
    fn a_number_column_costs_eight_bytes_a_value() {
        let mut t = Table::default();
        let first = t.push(0, json!({"x": 1.0}));
        let second = t.push(1, json!({"x": 2.0}));
        assert_eq!(second, 16, "8 for the log time, 8 for x");
        assert!(first >= 16);
    }
}
