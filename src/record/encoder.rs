//! The writer thread's side of a recording: the channels registered, each sample, event and
//! the summary encoded and written in log-time order (dense channels through
//! [`super::dense`], `/scene` through [`super::scene`]).

use super::committed::{attach, with_sources, Committed};
use super::dense::{Cell, Dense, MAX_CELLS};
use super::mcap_file::{Compression, McapFile};
use super::open::{open_writer, RecordingFile};
use super::proto::Encoding;
use super::schema::{channels, ChannelDef, Channels};
use super::summary::Summary;
use crate::files::FileError;
use crate::system::{state, TimeModel};
use crate::transient::{Event, Sample};
use serde_json::json;
use std::collections::BTreeMap;

/// A file a recording carries besides its scenario (the sound of an audio run), so that its
/// rerun needs nothing outside the recording.
#[derive(Debug, Clone, PartialEq)]
pub struct Attachment {
    /// Its name in the recording (e.g. `sound/speech.wav`).
    pub name: String,
    /// Media type (e.g. `audio/wav`).
    pub media_type: String,
    /// Its bytes.
    pub data: std::sync::Arc<Vec<u8>>,
}

/// What a recording holds beyond the trajectory, and its time axis.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RecordOptions {
    /// log_time of t = 0 \[ns\] (0: log_time is the simulated time).
    pub start_ns: u64,
    /// The `/scene` channel, if wanted.
    pub scene: Option<SceneOptions>,
    /// The encoding of the dense channels (`/state`, `/contact`, `/excitation`, `/display`) and
    /// of `/scene`.
    pub encoding: Encoding,
    /// How the chunks are stored: zstd, or uncompressed.
    pub compression: Compression,
}

/// How `/scene` is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneOptions {
    /// A frame every this many recorded grid samples (and at every event).
    pub every: u64,
    /// Magnification of the displacements \[-\].
    pub exaggeration: f64,
}

/// Adds each channel with its schema, a flat channel's in `encoding`, the others' as JSON;
/// their ids by topic.
fn register(
    w: &mut McapFile<Committed<RecordingFile>>,
    defs: &[ChannelDef],
    encoding: Encoding,
) -> std::io::Result<BTreeMap<&'static str, u16>> {
    let mut channels = BTreeMap::new();
    for d in defs {
        let cid = match (&d.flat, encoding) {
            (Some(f), Encoding::Protobuf) => {
                let sid = w.add_schema(d.schema_name, "protobuf", &f.descriptor_set())?;
                w.add_channel(sid, d.topic, "protobuf", &BTreeMap::new())?
            }
            _ => {
                let sid = w.add_schema(d.schema_name, "jsonschema", &d.json_schema)?;
                w.add_channel(sid, d.topic, "json", &BTreeMap::new())?
            }
        };
        channels.insert(d.topic, cid);
    }
    Ok(channels)
}

/// Adds `/scene` (`foxglove.SceneUpdate`, Foxglove's official schema in `encoding`: the
/// Foxglove SDK's descriptor set, or the vendored JSON schema) and its `/tf`
/// (`foxglove.FrameTransform`, JSON, one message with each frame); their ids.
fn register_scene(
    w: &mut McapFile<Committed<RecordingFile>>,
    encoding: Encoding,
) -> std::io::Result<(u16, u16)> {
    use foxglove::Encode;
    let descriptors = foxglove::messages::SceneUpdate::get_schema()
        .expect("the SDK names the schema of its messages")
        .data;
    let (schema_encoding, schema, message_encoding) = match encoding {
        Encoding::Protobuf => ("protobuf", descriptors.as_ref(), "protobuf"),
        Encoding::Json => ("jsonschema", super::scene::SCHEMA, "json"),
    };
    let sid = w.add_schema("foxglove.SceneUpdate", schema_encoding, schema)?;
    let scene = w.add_channel(sid, "/scene", message_encoding, &BTreeMap::new())?;
    let sid = w.add_schema("foxglove.FrameTransform", "jsonschema", super::tf::SCHEMA)?;
    let tf = w.add_channel(sid, "/tf", "json", &BTreeMap::new())?;
    Ok((scene, tf))
}

/// Encodes samples and events into the MCAP file (on the writer thread).
pub(super) struct Encoder {
    pub(super) file: String,
    /// Latest time written \[s\].
    pub(super) last_t_s: f64,
    writer: Option<McapFile<Committed<RecordingFile>>>,
    channels: BTreeMap<&'static str, u16>,
    /// The last sequence number per channel, at its id (each channel counts its own
    /// messages).
    sequence: Vec<u32>,
    error: Option<String>,
    tm: TimeModel,
    /// Indices of the states on `/state`.
    recorded: Vec<usize>,
    /// The writers of the dense channels (`/display` only with the scene), with their
    /// topics and channel ids.
    dense: Vec<(Quantities, &'static str, u16, Dense)>,
    options: RecordOptions,
}

impl Encoder {
    /// Creates the file, its schemas and channels, the scenario attachment, the other
    /// `attachments` and the metadata.
    pub(super) fn create(
        path: &std::path::Path,
        tm: &TimeModel,
        (scenario_text, attachments): (&str, &[Attachment]),
        metadata: BTreeMap<String, String>,
        options: RecordOptions,
    ) -> Result<Self, FileError> {
        let file = path.display().to_string();
        let e = |m: &dyn std::fmt::Display| FileError {
            file: file.clone(),
            message: m.to_string(),
            refused: false,
        };
        let mut w = open_writer(path, options.compression)?;
        let Channels { mut defs, recorded } = channels(tm);
        let mut channels =
            register(&mut w, &defs, options.encoding).map_err(|x| e(&with_sources(&x)))?;
        if options.scene.is_some() {
            let (scene, tf) =
                register_scene(&mut w, options.encoding).map_err(|x| e(&with_sources(&x)))?;
            channels.insert("/scene", scene);
            channels.insert("/tf", tf);
            let names: Vec<&str> = tm.contact_defs().iter().map(|c| c.name).collect();
            let display = super::display::channel(&names, super::schema::TIME);
            channels.extend(
                register(&mut w, std::slice::from_ref(&display), options.encoding)
                    .map_err(|x| e(&with_sources(&x)))?,
            );
            defs.push(display);
        }
        let dense = defs
            .iter()
            .filter_map(|d| {
                Some((
                    Quantities::of(d.topic)?,
                    d.topic,
                    channels[d.topic],
                    Dense::of(d.flat.as_ref()?),
                ))
            })
            .collect();
        attach(
            &mut w,
            "scenario.toml",
            "application/toml",
            scenario_text.as_bytes(),
        )
        .map_err(|x| e(&with_sources(&x)))?;
        for a in attachments {
            attach(&mut w, &a.name, &a.media_type, &a.data).map_err(|x| e(&with_sources(&x)))?;
        }
        w.write_metadata(&mcap::records::Metadata {
            name: "rwsim".into(),
            metadata,
        })
        .map_err(|x| e(&with_sources(&x)))?;
        // The header, schemas, attachments and metadata reach the file before any sample.
        w.flush().map_err(|x| e(&with_sources(&x)))?;
        Ok(Self {
            file,
            last_t_s: 0.0,
            writer: Some(w),
            channels,
            sequence: Vec::new(),
            error: None,
            tm: tm.clone(),
            recorded,
            dense,
            options,
        })
    }

    /// log_time of simulated time `t_s` \[ns\]: the start time plus `t_s`.
    fn log_time_ns(&self, t_s: f64) -> u64 {
        self.options.start_ns + (t_s * 1e9).round().max(0.0) as u64
    }

    /// Writes `value` on `topic` as JSON.
    fn write(&mut self, topic: &str, t_s: f64, value: &impl serde::Serialize) {
        self.encode(topic, t_s, |buf| {
            serde_json::to_writer(buf, value).expect("message encodes")
        });
    }

    /// Writes on `topic` the message that `fill` appends.
    fn encode(&mut self, topic: &str, t_s: f64, fill: impl FnOnce(&mut Vec<u8>)) {
        let channel_id = self.channels[topic];
        self.encode_on(channel_id, t_s, fill);
    }

    /// Writes on channel `channel_id` the message that `fill` appends (straight into the
    /// file's open chunk, [`McapFile::write_message_with`]).
    fn encode_on(&mut self, channel_id: u16, t_s: f64, fill: impl FnOnce(&mut Vec<u8>)) {
        if self.error.is_some() {
            return;
        }
        let log_time = self.log_time_ns(t_s);
        let Some(w) = self.writer.as_mut() else {
            return;
        };
        self.last_t_s = self.last_t_s.max(t_s);
        let slot = usize::from(channel_id);
        if self.sequence.len() <= slot {
            self.sequence.resize(slot + 1, 0);
        }
        self.sequence[slot] += 1;
        let sequence = self.sequence[slot];
        if let Err(x) = w.write_message_with(channel_id, sequence, log_time, log_time, fill) {
            self.error = Some(with_sources(&x));
        }
    }

    /// Syncs what the file holds so far (its finished chunks; the open one is written at the
    /// end), to shorten the sync at [`Self::finish`]; a failure stops the recording like a
    /// failed write.
    pub(super) fn sync_written(&mut self) {
        if self.error.is_some() {
            return;
        }
        if let Some(w) = self.writer.as_ref() {
            if let Err(x) = w.get_ref().sync_written() {
                self.error = Some(unsynced(&x));
            }
        }
    }

    /// Records a failure on `/events` (kind "error", with the message) at the time of failure.
    pub(super) fn error(&mut self, t_s: f64, message: &str) {
        let v = json!({"t_s": t_s, "kind": "error", "contact": "", "message": message});
        self.write("/events", t_s, &v);
        let l = super::log::message(self.log_time_ns(t_s), super::log::ERROR, "rwsim", message);
        self.write("/log", t_s, &l);
    }

    /// Records an interruption (Ctrl-C) on `/events` (kind "interrupted") at the time reached.
    pub(super) fn interrupted(&mut self, t_s: f64) {
        let v = json!({"t_s": t_s, "kind": "interrupted", "contact": "", "message": "interrupted by the user"});
        self.write("/events", t_s, &v);
        let text = format!("interrupted by the user at t = {t_s:.9} s");
        let l = super::log::message(self.log_time_ns(t_s), super::log::WARNING, "rwsim", &text);
        self.write("/log", t_s, &l);
    }

    /// Writes the summary message (if any) and closes the file properly.
    pub(super) fn finish(
        mut self,
        t_end_s: f64,
        summary: Option<&Summary>,
    ) -> Result<(), FileError> {
        let file = self.file.clone();
        let e = |m: String| FileError {
            file: file.clone(),
            message: m,
            refused: false,
        };
        if let (Some(s), Some(w)) = (summary, self.writer.as_mut()) {
            // The summary's channel is made here: its schema depends on how the run ended.
            let sid = w
                .add_schema(s.schema_name, "jsonschema", &s.schema)
                .map_err(|x| e(with_sources(&x)))?;
            let cid = w
                .add_channel(sid, "/summary", "json", &BTreeMap::new())
                .map_err(|x| e(with_sources(&x)))?;
            self.channels.insert("/summary", cid);
            self.encode("/summary", t_end_s, |buf| buf.extend_from_slice(&s.json));
        }
        if let Some(m) = self.error.take() {
            return Err(e(m));
        }
        if let Some(w) = self.writer.take() {
            let committed = w.finish().map_err(|x| e(with_sources(&x)))?;
            committed.sync().map_err(|x| e(unsynced(&x)))?;
        }
        Ok(())
    }
}

/// The message of a recording that could not be synced (the words of every other output's,
/// [`crate::files::FileError::io`]).
fn unsynced(x: &std::io::Error) -> String {
    format!("cannot flush to disk: {}", with_sources(x))
}

/// What a dense channel carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Quantities {
    /// `/state`: the recorded states, then the absolute positions.
    State,
    /// `/contact`: per contact its mode, force, gap and closed flag.
    Contact,
    /// `/excitation`: F_e.
    Excitation,
    /// `/display`: the plotted quantities in µN and nm.
    Display,
}

impl Quantities {
    /// The quantities of the dense channel `topic`; None for another channel.
    fn of(topic: &str) -> Option<Self> {
        Some(match topic {
            "/state" => Self::State,
            "/contact" => Self::Contact,
            "/excitation" => Self::Excitation,
            "/display" => Self::Display,
            _ => return None,
        })
    }
}

impl Encoder {
    pub(super) fn sample(&mut self, s: &Sample<{ state::N }>) {
        let [y_mi, y_cf, y_h, y_sm] = self.tm.absolute(&s.x);
        let absolute = [y_mi, y_cf / self.tm.model.ear.chain.i_h, y_cf, y_h, y_sm];
        let dense = std::mem::take(&mut self.dense);
        let mut cells = [Cell::Num(0.0); MAX_CELLS];
        for (what, topic, channel_id, d) in &dense {
            let n = self.cells(*what, s, &absolute, &mut cells);
            debug_assert_eq!(n, d.len(), "{topic}");
            let encoding = self.options.encoding;
            self.encode_on(*channel_id, s.t_s, |b| {
                d.encode(encoding, s.t_s, &cells[..n], b)
            });
        }
        self.dense = dense;
        if let Some(sc) = self.options.scene {
            if s.grid_index.is_none_or(|k| k.is_multiple_of(sc.every)) {
                let modes: Vec<crate::system::Mode> = s.contacts().iter().map(|c| c.mode).collect();
                let f = super::scene::frame(
                    &self.tm,
                    s.t_s,
                    self.log_time_ns(s.t_s),
                    &s.x,
                    &modes,
                    sc.exaggeration,
                );
                // The frame is static, but a viewer that seeks looks for a transform near the
                // time it seeks to (one at t = 0 is not found at the end): one with each frame.
                let tf = super::tf::transform(self.log_time_ns(s.t_s));
                self.write("/tf", s.t_s, &tf);
                match self.options.encoding {
                    Encoding::Json => self.write("/scene", s.t_s, &super::scene::json(&f)),
                    // The SDK's message is a prost message: its wire form, which a growing
                    // Vec always takes (`encode` would only add a capacity check).
                    Encoding::Protobuf => {
                        self.encode("/scene", s.t_s, |b| prost::Message::encode_raw(&f, b))
                    }
                }
            }
        }
    }

    /// The cells of a dense channel for sample `s` (the absolute positions `absolute` of
    /// `/state`), in its schema's order ([`super::schema`], [`super::display`]); how many.
    fn cells(
        &self,
        what: Quantities,
        s: &Sample<{ state::N }>,
        absolute: &[f64; 5],
        cells: &mut [Cell; MAX_CELLS],
    ) -> usize {
        let mut n = 0;
        let mut push = |c: Cell| {
            cells[n] = c;
            n += 1;
        };
        match what {
            Quantities::State => {
                self.recorded.iter().for_each(|&i| push(Cell::Num(s.x[i])));
                absolute.iter().for_each(|&v| push(Cell::Num(v)));
            }
            Quantities::Contact => {
                for c in s.contacts() {
                    let closed = f64::from(c.mode == crate::system::Mode::Contact);
                    push(Cell::Text(c.mode.as_str()));
                    push(Cell::Num(c.lambda_n));
                    push(Cell::Num(c.gap_m));
                    push(Cell::Num(closed));
                }
            }
            Quantities::Excitation => push(Cell::Num(s.input_n)),
            Quantities::Display => {
                let mut contacts = [(0.0, 0.0); crate::system::MAX_CONTACTS];
                for (d, c) in contacts.iter_mut().zip(s.contacts()) {
                    *d = (c.lambda_n, c.gap_m);
                }
                let k = s.contacts().len();
                let (v, m) = super::display::values(&contacts[..k], s.input_n, absolute);
                v[..m].iter().for_each(|&x| push(Cell::Num(x)));
            }
        }
        n
    }

    pub(super) fn event(&mut self, e: &Event) {
        self.write("/events", e.t_s, e);
        let l = super::log::event_message(e, self.log_time_ns(e.t_s));
        self.write("/log", e.t_s, &l);
    }
}
