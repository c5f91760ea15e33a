//! Reading a recording back (`rwsim inspect`): channels, message counts, time ranges, events
//! and the summary, also from a truncated file (a killed run).
//!
//! An MCAP file is the magic `\x89MCAP0\r\n`, then records `[opcode: u8][length: u64 LE][body]`,
//! then the magic again. A killed writer leaves a file that stops inside a record. The record
//! framing is walked first to find the end of the last whole record; messages are then read
//! from that prefix, so everything in finished chunks is recovered and at most the chunk being
//! written is lost.

use serde::Serialize;
use std::collections::BTreeMap;

const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

/// One channel of a recording.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ChannelInfo {
    /// Topic.
    pub topic: String,
    /// Schema name.
    pub schema: String,
    /// Messages read.
    pub message_count: u64,
    /// First log time \[s\].
    pub first_t_s: f64,
    /// Last log time \[s\].
    pub last_t_s: f64,
}

/// What a recording holds.
#[derive(Debug, Clone, Serialize)]
pub struct Inspection {
    /// File.
    pub file: String,
    /// File size \[bytes\].
    pub file_bytes: u64,
    /// Whether the file ends properly (end magic and a readable summary section).
    pub complete: bool,
    /// Bytes up to the end of the last whole record (all of them when complete).
    pub recovered_bytes: u64,
    /// Why the rest could not be read, for a truncated file.
    pub truncation: Option<String>,
    /// Channels by topic, with what was read from them.
    pub channels: Vec<ChannelInfo>,
    /// Total messages read.
    pub message_count: u64,
    /// Time range of all messages \[s\].
    pub t_range_s: Option<[f64; 2]>,
    /// The `/events` messages.
    pub events: Vec<serde_json::Value>,
    /// The `/summary` message, if the run got to write it.
    pub summary: Option<serde_json::Value>,
}

/// Why a file cannot be inspected at all.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {message}")]
pub struct InspectError {
    /// File.
    pub file: String,
    /// Reason.
    pub message: String,
}

/// End of the last whole record in `bytes` (after the leading magic), and whether the file
/// ends with the closing magic right after a whole record.
fn whole_records_end(bytes: &[u8]) -> (usize, bool) {
    let mut pos = MAGIC.len();
    loop {
        if bytes.len() - pos == MAGIC.len() && &bytes[pos..] == MAGIC {
            return (bytes.len(), true);
        }
        if bytes.len() - pos < 9 {
            return (pos, false);
        }
        let len = u64::from_le_bytes(bytes[pos + 1..pos + 9].try_into().expect("8 bytes"));
        let end = (pos as u64 + 9).saturating_add(len);
        if end > bytes.len() as u64 {
            return (pos, false);
        }
        pos = end as usize;
    }
}

/// Inspects the recording `bytes` read from `file`.
pub fn inspect(file: &str, bytes: &[u8]) -> Result<Inspection, InspectError> {
    let err = |m: String| InspectError {
        file: file.to_string(),
        message: m,
    };
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Err(err("not an MCAP file (no MCAP magic at the start)".into()));
    }
    let (end, ends_with_magic) = whole_records_end(bytes);
    let complete = ends_with_magic && matches!(mcap::Summary::read(bytes), Ok(Some(_)));
    let mut truncation = (!complete).then(|| {
        format!(
            "the file stops inside a record at byte {end} of {} ({} bytes unreadable)",
            bytes.len(),
            bytes.len() - end
        )
    });
    let prefix = &bytes[..end];
    let options = if complete {
        enumset::EnumSet::empty()
    } else {
        mcap::read::Options::IgnoreEndMagic.into()
    };
    let stream = mcap::MessageStream::new_with_options(prefix, options)
        .map_err(|e| err(format!("cannot read: {e}")))?;
    let mut channels: BTreeMap<String, ChannelInfo> = BTreeMap::new();
    let mut events = Vec::new();
    let mut summary = None;
    let mut count = 0u64;
    let mut range: Option<[f64; 2]> = None;
    for m in stream {
        let m = match m {
            Ok(m) => m,
            Err(e) => {
                // A truncated file has no data-end record: the stream stops at the cut.
                if complete {
                    return Err(err(format!("corrupt recording: {e}")));
                }
                truncation.get_or_insert_with(|| format!("read stopped: {e}"));
                break;
            }
        };
        let t = m.log_time as f64 * 1e-9;
        count += 1;
        range = Some(range.map_or([t, t], |[a, b]| [a.min(t), b.max(t)]));
        let c = channels
            .entry(m.channel.topic.clone())
            .or_insert_with(|| ChannelInfo {
                topic: m.channel.topic.clone(),
                schema: m
                    .channel
                    .schema
                    .as_ref()
                    .map_or(String::new(), |s| s.name.clone()),
                message_count: 0,
                first_t_s: t,
                last_t_s: t,
            });
        c.message_count += 1;
        c.first_t_s = c.first_t_s.min(t);
        c.last_t_s = c.last_t_s.max(t);
        match m.channel.topic.as_str() {
            "/events" => events.push(serde_json::from_slice(&m.data).unwrap_or_default()),
            "/summary" => summary = serde_json::from_slice(&m.data).ok(),
            _ => {}
        }
    }
    Ok(Inspection {
        file: file.to_string(),
        file_bytes: bytes.len() as u64,
        complete,
        recovered_bytes: end as u64,
        truncation,
        channels: channels.into_values().collect(),
        message_count: count,
        t_range_s: range,
        events,
        summary,
    })
}

/// A human-readable report.
pub fn report(i: &Inspection) -> String {
    let mut s = String::new();
    let state = if i.complete {
        "complete".to_string()
    } else {
        format!(
            "TRUNCATED: recovered {} messages from the first {} of {} bytes; {}",
            i.message_count,
            i.recovered_bytes,
            i.file_bytes,
            i.truncation.as_deref().unwrap_or("")
        )
    };
    s += &format!("{}: {}\n", i.file, state);
    if let Some([a, b]) = i.t_range_s {
        s += &format!("  time range   {a:.9} s .. {b:.9} s\n");
    }
    s += &format!("  messages     {}\n", i.message_count);
    for c in &i.channels {
        s += &format!(
            "  {:<12} {:>8} messages  {:.9} .. {:.9} s  ({})\n",
            c.topic, c.message_count, c.first_t_s, c.last_t_s, c.schema
        );
    }
    let mut kinds: BTreeMap<String, usize> = BTreeMap::new();
    for e in &i.events {
        let k = format!(
            "{} {}",
            e["kind"].as_str().unwrap_or("?"),
            e["contact"].as_str().unwrap_or("")
        );
        *kinds.entry(k).or_default() += 1;
    }
    s += &format!("  events       {}\n", i.events.len());
    for (k, n) in &kinds {
        s += &format!("    {k:<24} {n}\n");
    }
    for e in i
        .events
        .iter()
        .filter(|e| e["t_s"].as_f64().is_some())
        .take(6)
    {
        s += &format!(
            "    t = {:.9} s  {} {}\n",
            e["t_s"].as_f64().unwrap_or(f64::NAN),
            e["kind"].as_str().unwrap_or("?"),
            e["contact"].as_str().unwrap_or("")
        );
    }
    if i.events.len() > 6 {
        s += &format!("    ... ({} more)\n", i.events.len() - 6);
    }
    match &i.summary {
        Some(_) => s += "  summary      present\n",
        None => s += "  summary      absent (the run did not finish)\n",
    }
    s
}
