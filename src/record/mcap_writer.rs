//! The MCAP recorder, an [`Observer`] of the transient driver.

use crate::system::{state, TimeModel};
use crate::transient::{Event, Observer, Sample};
use mcap::records::MessageHeader;
use serde_json::json;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;

/// Absolute positions on `/state`, beside the state vector's deviations \[m\].
const ABSOLUTE_NAMES: [&str; 5] = ["y_mi_m", "y_s_m", "y_cf_m", "y_h_m", "y_sm_m"];

/// Chunk size \[bytes of uncompressed messages\]: each chunk is finished and flushed to the
/// file when it reaches this size, so a killed run loses at most the chunk being written.
pub const CHUNK_BYTES: usize = 64 * 1024;

/// Why a recording failed.
#[derive(Debug, thiserror::Error)]
#[error("recording {file}: {message}")]
pub struct RecordError {
    /// File.
    pub file: String,
    /// Reason.
    pub message: String,
}

/// Writes samples and events to an MCAP file.
pub struct McapRecorder {
    file: String,
    writer: Option<mcap::Writer<BufWriter<File>>>,
    channels: BTreeMap<&'static str, u16>,
    sequence: u32,
    error: Option<String>,
    tm: TimeModel,
    /// Message buffer, reused for every message.
    buf: Vec<u8>,
    /// Message bytes written since the last chunk was flushed.
    unflushed: usize,
    /// `/contact` field names per contact: (mode, lambda, gap, in_contact).
    contact_keys: Vec<[String; 4]>,
}

/// A flat JSON object: `t_s`, then string fields, then number fields, serialized without
/// building a map.
struct Flat<'a> {
    t_s: f64,
    strings: &'a [(&'a str, &'a str)],
    fields: &'a [(&'a str, f64)],
}

impl serde::Serialize for Flat<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(self.fields.len() + self.strings.len() + 1))?;
        m.serialize_entry("t_s", &self.t_s)?;
        for (k, v) in self.strings {
            m.serialize_entry(k, v)?;
        }
        for (k, v) in self.fields {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

fn number() -> serde_json::Value {
    json!({"type": "number"})
}

fn schema(props: &[(&str, serde_json::Value)]) -> Vec<u8> {
    let p: serde_json::Map<String, serde_json::Value> = props
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect();
    serde_json::to_vec(&json!({"type": "object", "properties": p})).expect("schema encodes")
}

impl McapRecorder {
    /// Creates the file, its schemas and channels, the scenario attachment and the metadata.
    pub fn create(
        path: &std::path::Path,
        tm: &TimeModel,
        scenario_text: &str,
        metadata: BTreeMap<String, String>,
    ) -> Result<Self, RecordError> {
        let file = path.display().to_string();
        let e = |m: &dyn std::fmt::Display| RecordError {
            file: file.clone(),
            message: m.to_string(),
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|x| e(&x))?;
        }
        let f = File::create(path).map_err(|x| e(&x))?;
        let mut w = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            // zstd's fastest level: at the default level compression took most of a run's time.
            .compression_level(1)
            // Chunks are closed by `write` (every CHUNK_BYTES), which also flushes them.
            .chunk_size(None)
            .profile("")
            .create(BufWriter::new(f))
            .map_err(|x| e(&x))?;
        let mut state_props: Vec<(&str, serde_json::Value)> = vec![("t_s", number())];
        state_props.extend(state::NAMES.iter().map(|n| (*n, number())));
        state_props.extend(ABSOLUTE_NAMES.map(|n| (n, number())));
        let contact_keys: Vec<[String; 4]> = tm
            .contact_defs()
            .iter()
            .map(|c| ["mode", "lambda_n", "gap_m", "in_contact"].map(|k| format!("{}_{k}", c.name)))
            .collect();
        let mut contact_props: Vec<(&str, serde_json::Value)> = vec![("t_s", number())];
        for [mode, lambda, gap, closed] in &contact_keys {
            contact_props.push((mode, json!({"type": "string"})));
            contact_props.push((lambda, number()));
            contact_props.push((gap, number()));
            contact_props.push((closed, number()));
        }
        let defs: [(&'static str, &str, Vec<u8>); 5] = [
            ("/state", "rwsim.State", schema(&state_props)),
            ("/contact", "rwsim.Contact", schema(&contact_props)),
            (
                "/excitation",
                "rwsim.Excitation",
                schema(&[("t_s", number()), ("fe_n", number())]),
            ),
            (
                "/events",
                "rwsim.Event",
                schema(&[
                    ("t_s", number()),
                    ("kind", json!({"type": "string"})),
                    ("contact", json!({"type": "string"})),
                    (
                        "velocities_before_m_per_s",
                        json!({"type": "array", "items": number()}),
                    ),
                    (
                        "velocities_after_m_per_s",
                        json!({"type": "array", "items": number()}),
                    ),
                    ("message", json!({"type": "string"})),
                ]),
            ),
            ("/summary", "rwsim.Summary", schema(&[])),
        ];
        let mut channels = BTreeMap::new();
        for (topic, name, data) in defs {
            let sid = w.add_schema(name, "jsonschema", &data).map_err(|x| e(&x))?;
            let cid = w
                .add_channel(sid, topic, "json", &BTreeMap::new())
                .map_err(|x| e(&x))?;
            channels.insert(topic, cid);
        }
        w.attach(&mcap::Attachment {
            log_time: 0,
            create_time: 0,
            name: "scenario.toml".into(),
            media_type: "application/toml".into(),
            data: std::borrow::Cow::Borrowed(scenario_text.as_bytes()),
        })
        .map_err(|x| e(&x))?;
        w.write_metadata(&mcap::records::Metadata {
            name: "rwsim".into(),
            metadata,
        })
        .map_err(|x| e(&x))?;
        Ok(Self {
            file,
            writer: Some(w),
            channels,
            sequence: 0,
            error: None,
            tm: tm.clone(),
            buf: Vec::with_capacity(1024),
            unflushed: 0,
            contact_keys,
        })
    }

    fn write(&mut self, topic: &str, t_s: f64, value: &impl serde::Serialize) {
        if self.error.is_some() {
            return;
        }
        let Some(w) = self.writer.as_mut() else {
            return;
        };
        let log_time = (t_s * 1e9).round().max(0.0) as u64;
        self.sequence += 1;
        let header = MessageHeader {
            channel_id: self.channels[topic],
            sequence: self.sequence,
            log_time,
            publish_time: log_time,
        };
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, value).expect("message encodes");
        if let Err(x) = w.write_to_known_channel(&header, &self.buf) {
            self.error = Some(x.to_string());
            return;
        }
        self.unflushed += self.buf.len();
        if self.unflushed >= CHUNK_BYTES {
            self.unflushed = 0;
            if let Err(x) = w.flush() {
                self.error = Some(x.to_string());
            }
        }
    }

    /// Records a failure on `/events` (kind "error", with the message) at the time of failure.
    pub fn error(&mut self, t_s: f64, message: &str) {
        let v = json!({"t_s": t_s, "kind": "error", "contact": "", "message": message});
        self.write("/events", t_s, &v);
    }

    /// Records an interruption (Ctrl-C) on `/events` (kind "interrupted") at the time reached.
    pub fn interrupted(&mut self, t_s: f64) {
        let v = json!({"t_s": t_s, "kind": "interrupted", "contact": "", "message": "interrupted by the user"});
        self.write("/events", t_s, &v);
    }

    /// Writes the summary message and closes the file properly.
    pub fn finish(mut self, t_end_s: f64, summary: &serde_json::Value) -> Result<(), RecordError> {
        self.write("/summary", t_end_s, summary);
        let e = |m: String| RecordError {
            file: self.file.clone(),
            message: m,
        };
        if let Some(m) = self.error.take() {
            return Err(e(m));
        }
        if let Some(mut w) = self.writer.take() {
            w.finish().map_err(|x| e(x.to_string()))?;
        }
        Ok(())
    }
}

/// An `/excitation` message.
#[derive(serde::Serialize)]
struct ExcitationMsg {
    t_s: f64,
    fe_n: f64,
}

impl Observer<{ state::N }> for McapRecorder {
    fn sample(&mut self, s: &Sample<{ state::N }>) {
        let [y_mi, y_cf, y_h, y_sm] = self.tm.absolute(&s.x);
        let absolute = [y_mi, y_cf / self.tm.model.ear.i_h, y_cf, y_h, y_sm];
        let mut fields = [("", 0.0); state::N + 5];
        let names = state::NAMES.iter().chain(ABSOLUTE_NAMES.iter());
        for (f, (name, v)) in fields
            .iter_mut()
            .zip(names.zip(s.x.into_iter().chain(absolute)))
        {
            *f = (name, v);
        }
        self.write(
            "/state",
            s.t_s,
            &Flat {
                t_s: s.t_s,
                strings: &[],
                fields: &fields,
            },
        );
        let keys = std::mem::take(&mut self.contact_keys);
        let mut strings = [("", ""); crate::system::MAX_CONTACTS];
        let mut numbers = [("", 0.0); 3 * crate::system::MAX_CONTACTS];
        for (i, (c, [mode, lambda, gap, closed])) in s.contacts().iter().zip(&keys).enumerate() {
            strings[i] = (mode, c.mode.as_str());
            numbers[3 * i] = (lambda, c.lambda_n);
            numbers[3 * i + 1] = (gap, c.gap_m);
            numbers[3 * i + 2] = (closed, f64::from(c.mode == crate::system::Mode::Contact));
        }
        let n = keys.len();
        self.write(
            "/contact",
            s.t_s,
            &Flat {
                t_s: s.t_s,
                strings: &strings[..n],
                fields: &numbers[..3 * n],
            },
        );
        self.contact_keys = keys;
        self.write(
            "/excitation",
            s.t_s,
            &ExcitationMsg {
                t_s: s.t_s,
                fe_n: s.input_n,
            },
        );
    }

    fn event(&mut self, e: &Event) {
        self.write("/events", e.t_s, e);
    }
}
