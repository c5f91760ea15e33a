//! `rwsim recover IN OUT`: a complete, indexed recording of everything a truncated or damaged
//! one holds, so that every reader (the PyPI `make_reader`, the TypeScript indexed reader,
//! Foxglove) opens it. The messages that can be read are copied with their schemas and
//! channels, every attachment (the scenario, a sound) and the metadata (plus
//! `recovered_from`), and an event `recovered` at the last time read says where the original
//! was cut.

use super::mcap_file::Compression;
use super::walk::Head;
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

/// The MCAP writer of a recovery, into the fresh file beside the output.
type Out = super::mcap_file::McapFile<std::io::BufWriter<std::fs::File>>;

/// Recovers the recording at `input` into the file `output`, streaming (one chunk at a time):
/// the schemas, channels and messages that can be read, a `recovered` event (and its `/log`
/// line) where the input was cut, every attachment (the scenario, a sound), and the metadata
/// with `recovered_from`, in zstd chunks whatever the input's. The output is written beside its place and renamed over it when
/// whole: a failure or a kill leaves no half-written output and the old file in place.
pub fn recover(
    input: &std::path::Path,
    output: &std::path::Path,
) -> Result<Recovery, RecoverError> {
    let name = input.display().to_string();
    let open = || {
        super::walk::Walker::open(input).map_err(|e| RecoverError {
            file: e.file,
            message: e.message,
        })
    };
    // A first pass for the schemas and channels, which a recording declares at its start
    // and its end (the summary's): all are written first, in id order, as they were.
    let (declared, _) = open()?.finish();
    let walk = open()?;
    let out_name = output.display().to_string();
    let mut done = None;
    crate::files::write_atomic(output, |tmp| {
        let file = std::io::BufWriter::new(std::fs::File::create(tmp)?);
        let (w, recovery) = rebuilt(&name, (&declared, walk), file)?;
        w.into_inner()
            .map_err(std::io::IntoInnerError::into_error)?;
        done = Some(recovery);
        Ok::<(), RebuildError>(())
    })
    .map_err(|e| RecoverError {
        file: out_name.clone(),
        message: e.message,
    })?;
    let mut r = done.expect("a written recovery has its account");
    r.output = out_name;
    Ok(r)
}

/// Why the recovered file could not be written.
#[derive(Debug, thiserror::Error)]
enum RebuildError {
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

/// The recovered recording written to `file`: the channels, every readable message (each
/// channel's sequence counted anew), the `recovered` mark where the input was cut, the
/// attachments and the metadata with `recovered_from`; with the writer, finished, and the
/// account of what was done (its `output` left for the caller).
fn rebuilt<R: std::io::Read>(
    input: &str,
    (declared, walk): (&Head, super::walk::Walker<R>),
    file: std::io::BufWriter<std::fs::File>,
) -> Result<(std::io::BufWriter<std::fs::File>, Recovery), RebuildError> {
    let mut w = Out::new(file, super::committed::CHUNK_BYTES, Compression::Zstd)?;
    let mut copy = Copy {
        ids: BTreeMap::new(),
        schema_ids: BTreeMap::new(),
        sequences: BTreeMap::new(),
    };
    copy.all_channels(&mut w, declared)?;
    let mut last_ns = 0u64;
    let mut messages = 0usize;
    let mut failed: Option<std::io::Error> = None;
    let i = super::inspect::inspect_walk(input, walk, |m, head| {
        if failed.is_some() {
            return;
        }
        last_ns = last_ns.max(m.log_time);
        messages += 1;
        let written = copy
            .channel(&mut w, head, m.channel)
            .and_then(|_| copy.write(&mut w, m.channel, m.log_time, m.data));
        failed = written.err();
    });
    if let Some(e) = failed {
        return Err(e.into());
    }
    let head = &i.head;
    copy.all_channels(&mut w, head)?;
    let cut = i.inspection.truncation.as_deref().unwrap_or("incomplete");
    if !i.inspection.complete {
        let text = format!("recovered by rwsim recover from {input}: {cut}");
        mark_recovered(&mut w, &mut copy, head, last_ns, &text)?;
    }
    for (name, (media_type, data)) in &head.attachments {
        super::committed::attach(&mut w, name, media_type, data)?;
    }
    let mut metadata = i.inspection.metadata.clone();
    if !i.inspection.complete {
        metadata.insert("recovered_from".into(), format!("{input}: {cut}"));
    }
    w.write_metadata(&mcap::records::Metadata {
        name: "rwsim".into(),
        metadata,
    })?;
    let file = w.finish()?;
    let recovery = Recovery {
        input: input.to_string(),
        output: String::new(),
        input_complete: i.inspection.complete,
        cut: i.inspection.truncation.clone(),
        messages,
        last_t_s: last_ns as f64 / 1e9,
        dropped: i.inspection.crc_failures.clone(),
    };
    Ok((file, recovery))
}

/// Messages written to the copy: channel ids mapped (the input's schemas and channels added
/// before its messages, and any other as its first message needs it), each channel counting
/// its own sequence.
struct Copy {
    ids: BTreeMap<u16, u16>,
    schema_ids: BTreeMap<u16, u16>,
    sequences: BTreeMap<u16, u32>,
}

impl Copy {
    /// Channel `id` of the input (and its schema) added to `w`, if it is not yet.
    fn channel(&mut self, w: &mut Out, head: &Head, id: u16) -> std::io::Result<()> {
        if self.ids.contains_key(&id) {
            return Ok(());
        }
        self.add(w, head, id)
    }

    /// Every schema and channel of `head` not added yet, in id order (schemas first).
    fn all_channels(&mut self, w: &mut Out, head: &Head) -> std::io::Result<()> {
        for (id, s) in &head.schemas {
            if !self.schema_ids.contains_key(id) {
                let new = w.add_schema(&s.name, &s.encoding, &s.data)?;
                self.schema_ids.insert(*id, new);
            }
        }
        for id in head.channels.keys() {
            if !self.ids.contains_key(id) {
                self.add(w, head, *id)?;
            }
        }
        Ok(())
    }

    /// Channel `id` of `head` added to `w`, with its schema if that is not added yet (0 for
    /// none).
    fn add(&mut self, w: &mut Out, head: &Head, id: u16) -> std::io::Result<()> {
        let ch = &head.channels[&id];
        let schema = match (
            self.schema_ids.get(&ch.schema_id),
            head.schemas.get(&ch.schema_id),
        ) {
            (Some(s), _) => *s,
            (None, Some(s)) => {
                let new = w.add_schema(&s.name, &s.encoding, &s.data)?;
                self.schema_ids.insert(ch.schema_id, new);
                new
            }
            (None, None) => 0,
        };
        let new = w.add_channel(schema, &ch.topic, &ch.message_encoding, &BTreeMap::new())?;
        self.ids.insert(id, new);
        Ok(())
    }

    fn write(
        &mut self,
        w: &mut Out,
        channel: u16,
        log_time: u64,
        data: &[u8],
    ) -> std::io::Result<()> {
        let seq = self.sequences.entry(channel).or_insert(0);
        *seq += 1;
        w.write_message(self.ids[&channel], *seq, log_time, log_time, data)
    }
}

/// The `recovered` event at the last time read, and its line on `/log` for Foxglove's Log
/// panel (where the input has those channels).
fn mark_recovered(
    w: &mut Out,
    copy: &mut Copy,
    c: &Head,
    last_ns: u64,
    text: &str,
) -> std::io::Result<()> {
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
