//! `rwsim recover IN OUT`: a complete, indexed recording of everything a truncated or damaged
//! one holds, so that every reader (the PyPI `make_reader`, the TypeScript indexed reader,
//! Foxglove) opens it. The messages that can be read are copied with their schemas and
//! channels, the scenario attachment and the metadata (plus `recovered_from`), and an event
//! `recovered` at the last time read says where the original was cut.

use super::inspect::inspect_contents;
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

/// The sequence number after the last message of `channel` in `c` (each channel counts its
/// own messages).
fn sequence(c: &super::read::Contents, channel: u16) -> u32 {
    c.messages.iter().filter(|(id, _)| *id == channel).count() as u32 + 1
}

/// Recovers `bytes` (read from `input`) into the file `output`.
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
    // Written in memory, then to the file atomically: a kill leaves no half-written output.
    let mut w = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .profile("")
        .create(std::io::Cursor::new(Vec::new()))
        .map_err(|e| oe(e.to_string()))?;
    let mut schema_ids = BTreeMap::new();
    for (id, s) in &c.schemas {
        let new = w
            .add_schema(&s.name, &s.encoding, &s.data)
            .map_err(|e| oe(e.to_string()))?;
        schema_ids.insert(*id, new);
    }
    let mut channel_ids = BTreeMap::new();
    for (id, ch) in &c.channels {
        let schema = schema_ids.get(&ch.schema_id).copied().unwrap_or(0);
        let new = w
            .add_channel(schema, &ch.topic, &ch.message_encoding, &BTreeMap::new())
            .map_err(|e| oe(e.to_string()))?;
        channel_ids.insert(*id, new);
    }
    let mut last_ns = 0u64;
    let mut counts: BTreeMap<u16, u32> = BTreeMap::new();
    for (channel, m) in &c.messages {
        last_ns = last_ns.max(m.log_time);
        let seq = counts.entry(*channel).or_insert(0);
        *seq += 1;
        let header = MessageHeader {
            channel_id: channel_ids[channel],
            sequence: *seq,
            log_time: m.log_time,
            publish_time: m.log_time,
        };
        w.write_to_known_channel(&header, &m.data)
            .map_err(|e| oe(e.to_string()))?;
    }
    let last_t_s = last_ns as f64 / 1e9;
    if !i.complete {
        if let Some((&id, _)) = c.channels.iter().find(|(_, ch)| ch.topic == "/events") {
            let event = serde_json::json!({
                "t_s": last_t_s,
                "kind": "recovered",
                "contact": "",
                "velocities_before_m_per_s": [0.0, 0.0],
                "velocities_after_m_per_s": [0.0, 0.0],
                "message": format!("recovered by rwsim recover from {input}: {}", i.truncation.as_deref().unwrap_or("incomplete")),
            });
            let data = serde_json::to_vec(&event).expect("an event encodes");
            let header = MessageHeader {
                channel_id: channel_ids[&id],
                sequence: sequence(&c, id),
                log_time: last_ns,
                publish_time: last_ns,
            };
            w.write_to_known_channel(&header, &data)
                .map_err(|e| oe(e.to_string()))?;
            // The same on /log, for Foxglove's Log panel.
            if let Some((&log, _)) = c.channels.iter().find(|(_, ch)| ch.topic == "/log") {
                let text = event["message"].as_str().unwrap_or("recovered");
                let l = super::log::message(last_ns, super::log::WARNING, "rwsim recover", text);
                let header = MessageHeader {
                    channel_id: channel_ids[&log],
                    sequence: sequence(&c, log),
                    log_time: last_ns,
                    publish_time: last_ns,
                };
                let data = serde_json::to_vec(&l).expect("a log line encodes");
                w.write_to_known_channel(&header, &data)
                    .map_err(|e| oe(e.to_string()))?;
            }
        }
    }
    if let Some(text) = &i.scenario {
        w.attach(&mcap::Attachment {
            log_time: 0,
            create_time: 0,
            name: "scenario.toml".into(),
            media_type: "application/toml".into(),
            data: std::borrow::Cow::Borrowed(text.as_bytes()),
        })
        .map_err(|e| oe(e.to_string()))?;
    }
    let mut metadata = i.metadata.clone();
    if !i.complete {
        metadata.insert(
            "recovered_from".into(),
            format!(
                "{input}: {}",
                i.truncation.as_deref().unwrap_or("incomplete")
            ),
        );
    }
    w.write_metadata(&mcap::records::Metadata {
        name: "rwsim".into(),
        metadata,
    })
    .map_err(|e| oe(e.to_string()))?;
    w.finish().map_err(|e| oe(e.to_string()))?;
    let bytes = w.into_inner().into_inner();
    crate::files::write_atomic_bytes(output, &bytes).map_err(|e| oe(e.message))?;
    Ok(Recovery {
        input: input.to_string(),
        output: out_name,
        input_complete: i.complete,
        cut: i.truncation.clone(),
        messages: c.messages.len(),
        last_t_s,
        dropped: c.crc_failures.clone(),
    })
}
