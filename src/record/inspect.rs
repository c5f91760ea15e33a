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
    /// Message encoding: `protobuf` or `json`.
    pub encoding: String,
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
    /// Why the rest could not be read, for a truncated file; for a damaged one, what was
    /// skipped.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub truncation: Option<String>,
    /// The chunks and attachments skipped because their CRC failed, and sections whose CRC
    /// does not match (empty for an intact file).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub crc_failures: Vec<String>,
    /// Channels by topic, with what was read from them.
    pub channels: Vec<ChannelInfo>,
    /// Total messages read.
    pub message_count: u64,
    /// Time range of all messages \[s\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub t_range_s: Option<[f64; 2]>,
    /// The `/events` messages.
    pub events: Vec<serde_json::Value>,
    /// The `/summary` message, if the run got to write it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub summary: Option<serde_json::Value>,
    /// The recording's `rwsim` metadata (version, revision, solver, tolerances, case, the
    /// scenario file and the `--set` arguments); empty for a file rwsim did not write.
    pub metadata: BTreeMap<String, String>,
    /// The attached scenario text, if any.
    #[serde(skip)]
    pub scenario: Option<String>,
    /// The attached sound files by the name the scenario gives them (attachments
    /// `sound/<name>`).
    #[serde(skip)]
    pub sounds: BTreeMap<String, std::sync::Arc<Vec<u8>>>,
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

/// Opcode of a chunk record.
const OP_CHUNK: u8 = 0x06;

/// The largest uncompressed size a chunk of `compressed` bytes may claim: rwsim's chunks hold
/// 64 KiB of messages, and zstd or lz4 do not expand 1 byte into more than about 1000 here;
/// a larger claim is a damaged length field (which readers would try to allocate).
fn max_uncompressed_bytes(compressed: u64) -> u64 {
    compressed
        .saturating_mul(1024)
        .saturating_add(1 << 20)
        .min(1 << 30)
}

/// Why the chunk record `body` cannot be trusted, if it cannot: its header's lengths must fit
/// in the record and its uncompressed size must be plausible.
fn damaged_chunk(body: &[u8]) -> Option<String> {
    let u64_at = |i: usize| {
        body.get(i..i + 8)
            .map(|b| u64::from_le_bytes(b.try_into().expect("8")))
    };
    let u32_at = |i: usize| {
        body.get(i..i + 4)
            .map(|b| u32::from_le_bytes(b.try_into().expect("4")))
    };
    // start time, end time, uncompressed size, uncompressed CRC, compression, records.
    let uncompressed = u64_at(16)?;
    let name_len = u32_at(28)? as usize;
    let records_at = 32usize.checked_add(name_len)?;
    let Some(records_len) = u64_at(records_at) else {
        return Some("a chunk header longer than its record".into());
    };
    let room = (body.len() as u64).saturating_sub(records_at as u64 + 8);
    if records_len > room {
        return Some(format!(
            "a chunk claims {records_len} bytes of records in {room} bytes"
        ));
    }
    let compressed = &body[32..records_at];
    if compressed.is_empty() && uncompressed != records_len {
        return Some(format!(
            "an uncompressed chunk claims {uncompressed} bytes for {records_len}"
        ));
    }
    if uncompressed > max_uncompressed_bytes(records_len) {
        return Some(format!(
            "a chunk claims {uncompressed} bytes uncompressed from {records_len}"
        ));
    }
    None
}

/// End of the last whole, plausible record in `bytes` (after the leading magic), whether the
/// file ends with the closing magic right after a whole record, and, where a record's lengths
/// are damaged, what is wrong (reading stops before it).
fn whole_records_end(bytes: &[u8]) -> (usize, bool, Option<String>) {
    let mut pos = MAGIC.len();
    loop {
        if bytes.len() - pos == MAGIC.len() && &bytes[pos..] == MAGIC {
            return (bytes.len(), true, None);
        }
        if bytes.len() - pos < 9 {
            return (pos, false, None);
        }
        let len = u64::from_le_bytes(bytes[pos + 1..pos + 9].try_into().expect("8 bytes"));
        let end = (pos as u64 + 9).saturating_add(len);
        if end > bytes.len() as u64 {
            return (pos, false, None);
        }
        if bytes[pos] == OP_CHUNK {
            if let Some(why) = damaged_chunk(&bytes[pos + 9..end as usize]) {
                return (pos, false, Some(format!("damaged at byte {pos}: {why}")));
            }
        }
        pos = end as usize;
    }
}

/// Inspects the recording `bytes` read from `file`.
pub fn inspect(file: &str, bytes: &[u8]) -> Result<Inspection, InspectError> {
    inspect_contents(file, bytes).map(|(i, _)| i)
}

/// [`inspect`], with everything that was read (for [`super::recover`]).
pub fn inspect_contents(
    file: &str,
    bytes: &[u8],
) -> Result<(Inspection, super::read::Contents), InspectError> {
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Err(InspectError {
            file: file.to_string(),
            message: "not an MCAP file (no MCAP magic at the start)".into(),
        });
    }
    let (end, ends_with_magic, damage) = whole_records_end(bytes);
    let complete = ends_with_magic && matches!(mcap::Summary::read(bytes), Ok(Some(_)));
    let mut truncation = (!complete).then(|| cut_note(bytes.len(), end, damage.as_deref()));
    let (contents, stopped) = super::read::contents(&bytes[..end], !complete, |_| true);
    // A truncated file has no data-end record: the reading stops at the cut. In a file that
    // ends properly, a stop is damage inside it: what came before is still reported. A chunk
    // or attachment whose CRC fails was skipped: the rest is reported, the file is damaged.
    let complete = complete && stopped.is_none() && contents.crc_failures.is_empty();
    if let Some(e) = stopped {
        truncation.get_or_insert_with(|| format!("damaged: the reading stopped: {e}"));
    }
    if !contents.crc_failures.is_empty() {
        let crc = format!(
            "damaged: {} CRC failure(s), skipped: {}",
            contents.crc_failures.len(),
            contents.crc_failures.join("; ")
        );
        truncation = Some(truncation.map_or(crc.clone(), |t| format!("{crc}; {t}")));
    }
    let read = MessagesRead::of(&contents);
    let inspection = Inspection {
        file: file.to_string(),
        file_bytes: bytes.len() as u64,
        complete,
        recovered_bytes: end as u64,
        truncation,
        crc_failures: contents.crc_failures.clone(),
        channels: read.channels.into_values().collect(),
        message_count: read.count,
        t_range_s: read.range,
        events: read.events,
        summary: read.summary,
        metadata: contents.metadata.get("rwsim").cloned().unwrap_or_default(),
        scenario: contents
            .attachments
            .get("scenario.toml")
            .and_then(|(_, d)| String::from_utf8(d.clone()).ok()),
        sounds: contents
            .attachments
            .iter()
            .filter_map(|(name, (_, data))| {
                let file = name.strip_prefix("sound/")?;
                Some((file.to_string(), std::sync::Arc::new(data.clone())))
            })
            .collect(),
    };
    Ok((inspection, contents))
}

/// Where and why a file that does not end properly stops.
fn cut_note(len: usize, end: usize, damage: Option<&str>) -> String {
    match damage {
        Some(d) => format!("{d}; {} bytes after it unread", len - end),
        None if end == len => format!(
            "the file ends after its last whole record, at byte {end}, without its summary section (the writer was stopped)"
        ),
        None => format!(
            "the file stops inside a record at byte {end} of {len} ({} bytes unreadable)",
            len - end
        ),
    }
}

/// What the messages of a recording say: per channel, the events, the summary, the count and
/// the time range (simulated time: log_time less the recording's start time).
struct MessagesRead {
    channels: BTreeMap<String, ChannelInfo>,
    events: Vec<serde_json::Value>,
    summary: Option<serde_json::Value>,
    count: u64,
    range: Option<[f64; 2]>,
}

impl MessagesRead {
    fn of(contents: &super::read::Contents) -> Self {
        let start_ns: u64 = contents
            .metadata
            .get("rwsim")
            .and_then(|m| m.get("start_time_unix_s"))
            .and_then(|s| s.parse::<u64>().ok())
            .map_or(0, |s| s.saturating_mul(1_000_000_000));
        let mut r = Self {
            channels: BTreeMap::new(),
            events: Vec::new(),
            summary: None,
            count: 0,
            range: None,
        };
        for (channel, m) in &contents.messages {
            let t = m.log_time.saturating_sub(start_ns) as f64 / 1e9;
            r.count += 1;
            r.range = Some(r.range.map_or([t, t], |[a, b]| [a.min(t), b.max(t)]));
            let c = r
                .channels
                .entry(m.topic.clone())
                .or_insert_with(|| ChannelInfo {
                    topic: m.topic.clone(),
                    schema: m.schema.clone(),
                    encoding: contents
                        .channels
                        .get(channel)
                        .map_or(String::new(), |c| c.message_encoding.clone()),
                    message_count: 0,
                    first_t_s: t,
                    last_t_s: t,
                });
            c.message_count += 1;
            c.first_t_s = c.first_t_s.min(t);
            c.last_t_s = c.last_t_s.max(t);
            match m.topic.as_str() {
                "/events" => r
                    .events
                    .push(serde_json::from_slice(&m.data).unwrap_or_default()),
                "/summary" => r.summary = serde_json::from_slice(&m.data).ok(),
                _ => {}
            }
        }
        r
    }
}

/// A human-readable report.
pub fn report(i: &Inspection) -> String {
    let mut s = String::new();
    let state = if i.complete {
        "complete".to_string()
    } else {
        format!(
            "TRUNCATED OR DAMAGED: recovered {} messages from the first {} of {} bytes; {}",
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
            "  {:<12} {:>8} messages  {:.9} .. {:.9} s  ({}, {})\n",
            c.topic, c.message_count, c.first_t_s, c.last_t_s, c.schema, c.encoding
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
