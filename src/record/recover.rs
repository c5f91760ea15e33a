//! `rwsim recover IN OUT`: a complete, indexed recording of everything a truncated or damaged
//! one holds, so that every reader (the PyPI `make_reader`, the TypeScript indexed reader,
//! Foxglove) opens it. The messages that can be read are copied with their schemas and
//! channels, every attachment (the scenario, a sound) and the metadata (plus
//! `recovered_from`), and an event `recovered` at the last time read says where the original
//! was cut.

use super::inspect::{inspect_contents, Inspection};
use super::read::Contents;
use mcap::records::MessageHeader;
use serde::Serialize;
use std::collections::BTreeMap;

/// What a recovery did.
#[derive(Debug, Clone, Serialize)]
pub struct Recovery {
    /// The damaged recording.
    pub input: String,
    /// The complete one written.
    pub output: String,
    /// Whether the input was complete already (then the output is a plain copy of its
    /// messages).
    pub input_complete: bool,
    /// Where and why the input stops, if it does.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cut: Option<String>,
    /// Messages copied.
    pub messages: usize,
    /// The last time recovered \[s\].
    pub last_t_s: f64,
    /// What was left out because its CRC failed (chunks with their messages, attachments).
    pub dropped: Vec<String>,
}

/// Why a recovery failed (the input is no recording, or the output cannot be written).
#[derive(Debug, thiserror::Error)]
#[error("{file}: {message}")]
pub struct RecoverError {
    /// The file concerned.
    pub file: String,
    /// Why.
    pub message: String,
}

/// The MCAP writer of a recovery, in memory until it is written atomically.
type Out = mcap::Writer<std::io::Cursor<Vec<u8>>>;

/// The recovered recording's bytes: the channels, every readable message (each channel's
/// sequence counted anew), the `recovered` mark where the input was cut, the attachments and
/// the metadata with `recovered_from`; with the last message's log time \[ns\].
fn rebuilt(input: &str, i: &Inspection, c: &Contents) -> mcap::McapResult<(Vec<u8>, u64)> {
    let mut w = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .profile("")
        .create(std::io::Cursor::new(Vec::new()))?;
    let mut copy = Copy {
        ids: channels(&mut w, c)?,
        sequences: BTreeMap::new(),
    };
    let mut last_ns = 0u64;
    for (channel, m) in &c.messages {
        last_ns = last_ns.max(m.log_time);
        copy.write(&mut w, *channel, m.log_time, &m.data)?;
    }
    let cut = i.truncation.as_deref().unwrap_or("incomplete");
    if !i.complete {
        let text = format!("recovered by rwsim recover from {input}: {cut}");
        mark_recovered(&mut w, &mut copy, c, last_ns, &text)?;
    }
    for (name, (media_type, data)) in &c.attachments {
        super::mcap_writer::attach(&mut w, name, media_type, data)?;
    }
    let mut metadata = i.metadata.clone();
    if !i.complete {
        metadata.insert("recovered_from".into(), format!("{input}: {cut}"));
    }
    w.write_metadata(&mcap::records::Metadata {
        name: "rwsim".into(),
        metadata,
    })?;
    w.finish()?;
    Ok((w.into_inner().into_inner(), last_ns))
}

/// Recovers `bytes` (read from `input`) into the file `output`: the schemas, channels and
/// messages that can be read, a `recovered` event (and its `/log` line) where the input was
/// cut, every attachment (the scenario, a sound), and the metadata with `recovered_from`.
pub fn recover(
    input: &str,
    bytes: &[u8],
    output: &std::path::Path,
) -> Result<Recovery, RecoverError> {
    let (i, c) = inspect_contents(input, bytes).map_err(|e| RecoverError {
        file: input.to_string(),
        message: e.message,
    })?;
    let out_name = output.display().to_string();
    let oe = |m: String| RecoverError {
        file: out_name.clone(),
        message: m,
    };
    let (bytes, last_ns) = rebuilt(input, &i, &c).map_err(|e| oe(e.to_string()))?;
    // Written in memory, then to the file atomically: a kill leaves no half-written output.
    crate::files::write_atomic_bytes(output, &bytes).map_err(|e| oe(e.message))?;
    Ok(Recovery {
        input: input.to_string(),
        output: out_name,
        input_complete: i.complete,
        cut: i.truncation.clone(),
        messages: c.messages.len(),
        last_t_s: last_ns as f64 / 1e9,
        dropped: c.crc_failures.clone(),
    })
}

/// The input's schemas and channels added to `w`: the new id of each input channel id.
fn channels(w: &mut Out, c: &Contents) -> mcap::McapResult<BTreeMap<u16, u16>> {
    let mut schema_ids = BTreeMap::new();
    for (id, s) in &c.schemas {
        schema_ids.insert(*id, w.add_schema(&s.name, &s.encoding, &s.data)?);
    }
    let mut ids = BTreeMap::new();
    for (id, ch) in &c.channels {
        let schema = schema_ids.get(&ch.schema_id).copied().unwrap_or(0);
        let new = w.add_channel(schema, &ch.topic, &ch.message_encoding, &BTreeMap::new())?;
        ids.insert(*id, new);
    }
    Ok(ids)
}

/// Messages written to the copy: channel ids mapped, each channel counting its own sequence.
struct Copy {
    ids: BTreeMap<u16, u16>,
    sequences: BTreeMap<u16, u32>,
}

impl Copy {
    fn write(
        &mut self,
        w: &mut Out,
        channel: u16,
        log_time: u64,
        data: &[u8],
    ) -> mcap::McapResult<()> {
        let seq = self.sequences.entry(channel).or_insert(0);
        *seq += 1;
        let header = MessageHeader {
            channel_id: self.ids[&channel],
            sequence: *seq,
            log_time,
            publish_time: log_time,
        };
        w.write_to_known_channel(&header, data)
    }
}

/// The `recovered` event at the last time read, and its line on `/log` for Foxglove's Log
/// panel (where the input has those channels).
fn mark_recovered(
    w: &mut Out,
    copy: &mut Copy,
    c: &Contents,
    last_ns: u64,
    text: &str,
) -> mcap::McapResult<()> {
    let channel = |topic: &str| {
        c.channels
            .iter()
            .find(|(_, ch)| ch.topic == topic)
            .map(|(id, _)| *id)
    };
    let Some(events) = channel("/events") else {
        return Ok(());
    };
    let event = serde_json::json!({
        "t_s": last_ns as f64 / 1e9,
        "kind": "recovered",
        "contact": "",
        "velocities_before_m_per_s": [0.0, 0.0],
        "velocities_after_m_per_s": [0.0, 0.0],
        "message": text,
    });
    copy.write(
        w,
        events,
        last_ns,
        &serde_json::to_vec(&event).expect("an event encodes"),
    )?;
    if let Some(log) = channel("/log") {
        let l = super::log::message(last_ns, super::log::WARNING, "rwsim recover", text);
        copy.write(
            w,
            log,
            last_ns,
            &serde_json::to_vec(&l).expect("a log line encodes"),
        )?;
    }
    Ok(())
}
