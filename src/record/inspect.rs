//! Reading a recording back (`rwsim inspect`): channels, message counts, time ranges, events
//! and the summary, also from a truncated file (a killed run).
//!
//! The file is streamed through the one record walker ([`super::walk`]), which holds a chunk
//! at a time. A killed writer leaves a file that stops inside a record: everything in finished
//! chunks is read, and at most the chunk being written is lost.

use serde::Serialize;
use std::collections::BTreeMap;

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

/// Inspects the recording `bytes` read from `file`.
pub fn inspect(file: &str, bytes: &[u8]) -> Result<Inspection, InspectError> {
    let w = super::walk::Walker::new(bytes, bytes.len() as u64).map_err(|e| InspectError {
        file: file.to_string(),
        message: e.to_string(),
    })?;
    Ok(inspect_walk(file, w, |_, _| {}).inspection)
}

/// Inspects the recording at `path`, streaming it (it holds one chunk at a time, not the
/// file); a path that is no regular file, or a file that is no MCAP file, is an error.
pub fn inspect_file(path: &std::path::Path) -> Result<Inspection, InspectError> {
    let w = super::walk::Walker::open(path).map_err(|e| InspectError {
        file: e.file,
        message: e.message,
    })?;
    Ok(inspect_walk(&path.display().to_string(), w, |_, _| {}).inspection)
}

/// A finished inspection, with everything but the messages that the walk read.
#[derive(Debug)]
pub struct Walked {
    /// What the file holds.
    pub inspection: Inspection,
    /// Its schemas, channels, metadata and attachments.
    pub head: super::walk::Head,
}

/// Inspects what the walk `w` over `file` reads, handing each message to `each` as it passes
/// (for [`super::recover`], which copies them).
pub fn inspect_walk<R: std::io::Read>(
    file: &str,
    mut w: super::walk::Walker<R>,
    mut each: impl FnMut(super::walk::Message<'_>, &super::walk::Head),
) -> Walked {
    let mut read = MessagesRead::default();
    while let Some((m, head)) = w.next() {
        read.add(&m, head);
        each(m, head);
    }
    let (head, end) = w.finish();
    Walked {
        inspection: inspection(file, &head, end, read),
        head,
    }
}

/// The inspection of a finished walk.
fn inspection(
    file: &str,
    head: &super::walk::Head,
    end: super::walk::End,
    read: MessagesRead,
) -> Inspection {
    // A chunk or attachment whose CRC fails was skipped: the rest is reported, the file is
    // damaged.
    let mut truncation = end.cut.clone();
    if !head.crc_failures.is_empty() {
        let crc = format!(
            "damaged: {} CRC failure(s), skipped: {}",
            head.crc_failures.len(),
            head.crc_failures.join("; ")
        );
        truncation = Some(truncation.map_or(crc.clone(), |t| format!("{crc}; {t}")));
    }
    let metadata = head.metadata.get("rwsim").cloned().unwrap_or_default();
    let start_ns: u64 = metadata
        .get("start_time_unix_s")
        .and_then(|s| s.parse::<u64>().ok())
        .map_or(0, |s| s.saturating_mul(1_000_000_000));
    let t = |ns: u64| ns.saturating_sub(start_ns) as f64 / 1e9;
    let channels = read
        .channels
        .into_iter()
        .map(|(topic, c)| ChannelInfo {
            topic,
            schema: c.schema,
            encoding: c.encoding,
            message_count: c.count,
            first_t_s: t(c.first_ns),
            last_t_s: t(c.last_ns),
        })
        .collect();
    Inspection {
        file: file.to_string(),
        file_bytes: end.file_bytes,
        complete: end.complete && head.crc_failures.is_empty(),
        recovered_bytes: end.whole_bytes,
        truncation,
        crc_failures: head.crc_failures.clone(),
        channels,
        message_count: read.count,
        t_range_s: read.range_ns.map(|[a, b]| [t(a), t(b)]),
        events: read.events,
        summary: read.summary,
        metadata,
        scenario: head
            .attachments
            .get("scenario.toml")
            .and_then(|(_, d)| String::from_utf8(d.clone()).ok()),
        sounds: head
            .attachments
            .iter()
            .filter_map(|(name, (_, data))| {
                let file = name.strip_prefix("sound/")?;
                Some((file.to_string(), std::sync::Arc::new(data.clone())))
            })
            .collect(),
    }
}

/// What one channel's messages say so far (log times in ns).
struct ChannelRead {
    schema: String,
    encoding: String,
    count: u64,
    first_ns: u64,
    last_ns: u64,
}

/// What the messages of a recording say, gathered as they pass: per channel, the events, the
/// summary, the count and the time range (log times; simulated time is log_time less the
/// recording's start time, known from its metadata at the end).
#[derive(Default)]
struct MessagesRead {
    channels: BTreeMap<String, ChannelRead>,
    events: Vec<serde_json::Value>,
    summary: Option<serde_json::Value>,
    count: u64,
    range_ns: Option<[u64; 2]>,
}

impl MessagesRead {
    fn add(&mut self, m: &super::walk::Message<'_>, head: &super::walk::Head) {
        let ns = m.log_time;
        self.count += 1;
        self.range_ns = Some(
            self.range_ns
                .map_or([ns, ns], |[a, b]| [a.min(ns), b.max(ns)]),
        );
        let topic = head.topic(m.channel);
        if !self.channels.contains_key(topic) {
            let c = ChannelRead {
                schema: head.schema_name(m.channel).to_string(),
                encoding: head
                    .channels
                    .get(&m.channel)
                    .map_or(String::new(), |c| c.message_encoding.clone()),
                count: 0,
                first_ns: ns,
                last_ns: ns,
            };
            self.channels.insert(topic.to_string(), c);
        }
        let c = self.channels.get_mut(topic).expect("just inserted");
        c.count += 1;
        c.first_ns = c.first_ns.min(ns);
        c.last_ns = c.last_ns.max(ns);
        match topic {
            "/events" => self
                .events
                .push(serde_json::from_slice(m.data).unwrap_or_default()),
            "/summary" => self.summary = serde_json::from_slice(m.data).ok(),
            _ => {}
        }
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
