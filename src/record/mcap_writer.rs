//! The MCAP recorder, an [`Observer`] of the transient driver.

use super::dense::{Cell, Dense, MAX_CELLS};
use super::proto::Encoding;
use super::schema::{channels, ChannelDef, Channels};
use super::summary::Summary;
use crate::files::FileError;
use crate::system::{state, TimeModel};
use crate::transient::{Event, Observer, Sample};
use mcap::records::MessageHeader;
use serde_json::json;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{Seek, SeekFrom, Write};

/// Chunk size \[bytes of uncompressed messages\]: each chunk is finished and flushed to the
/// file when it reaches this size, so a killed run loses at most the chunk being written (and
/// the samples queued for the writer, `IN_FLIGHT`).
pub const CHUNK_BYTES: usize = 64 * 1024;

/// Opens `path` for a recording, through the output guard of every output
/// ([`crate::files::check_output`]: never a symbolic link, never a file that is not an MCAP
/// recording), and refused when another process is writing it (an exclusive lock on the open
/// file, released by the kernel when the writer ends, also when it is killed). The file is
/// emptied only once the lock is held. A refusal is bad input (exit 2); a folder or file that
/// cannot be created is an output that could not be written (exit 1), as for every output.
fn open_for_recording(path: &std::path::Path) -> Result<File, FileError> {
    crate::files::check_output(path, crate::files::Kind::Mcap, &[])?;
    let f = std::fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map_err(|x| FileError::io(path, "cannot create", &x))?;
    match f.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            return Err(FileError::refused(
                path,
                "another process is writing this recording; choose another --out",
            ))
        }
        Err(std::fs::TryLockError::Error(x)) => return Err(FileError::io(path, "cannot lock", &x)),
    }
    f.set_len(0)
        .map_err(|x| FileError::io(path, "cannot truncate", &x))?;
    Ok(f)
}

/// An error's message followed by those of its sources (`a: b: c`): the mcap crate's I/O error
/// says only "I/O error from writing", its source which OS error it was (a full disk, a file
/// too large).
pub(super) fn with_sources(e: &(dyn std::error::Error + 'static)) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        let more = s.to_string();
        if !text.ends_with(&more) {
            text.push_str(": ");
            text.push_str(&more);
        }
        source = s.source();
    }
    text
}

/// The MCAP writer of a new recording at `path` (its folder made where missing): zstd at its
/// fastest level, single-threaded on the writer thread (compression is most of the
/// recording's cost; the level, the chunk size and the threads are measured in
/// docs/PERFORMANCE.md); chunks closed by `Encoder::write` every CHUNK_BYTES, which also
/// flushes them.
fn open_writer(path: &std::path::Path) -> Result<mcap::Writer<Committed<File>>, FileError> {
    let e = |m: &dyn std::fmt::Display| FileError::failed(path, m.to_string());
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|x| FileError::io(path, "cannot create its folder", &x))?;
    }
    let f = open_for_recording(path)?;
    mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .compression_level(1)
        .compression_threads(0)
        .chunk_size(None)
        .profile("")
        .create(Committed::new(f))
        .map_err(|x| e(&with_sources(&x)))
}

/// Attaches `data` as `name` (logged at time 0).
pub(super) fn attach<W: std::io::Write + std::io::Seek>(
    w: &mut mcap::Writer<W>,
    name: &str,
    media_type: &str,
    data: &[u8],
) -> Result<(), mcap::McapError> {
    w.attach(&mcap::Attachment {
        log_time: 0,
        create_time: 0,
        name: name.into(),
        media_type: media_type.into(),
        data: std::borrow::Cow::Borrowed(data),
    })
}

/// Adds each channel with its schema, a flat channel's in `encoding`, the others' as JSON;
/// their ids by topic.
fn register(
    w: &mut mcap::Writer<Committed<File>>,
    defs: &[ChannelDef],
    encoding: Encoding,
) -> Result<BTreeMap<&'static str, u16>, mcap::McapError> {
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
    w: &mut mcap::Writer<Committed<File>>,
    encoding: Encoding,
) -> Result<(u16, u16), mcap::McapError> {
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

/// The file of a recording being written: what was written since the last flush is held in
/// memory and reaches the file at the next flush, which the recorder calls once a chunk is
/// finished (every [`CHUNK_BYTES`]), in one write. No chunk whose length field still holds
/// the writer's placeholder (u64::MAX) ever reaches the file, which stream readers would take
/// for a 16-EiB record and fail on instead of reading up to it: a killed run leaves a file
/// that ends after its last finished chunk, or, killed during that write, inside it with its
/// true length.
struct Committed<W: Write> {
    inner: W,
    /// File offset of `pending[0]` (all before it is in the file).
    base: u64,
    /// Bytes written since the last flush.
    pending: Vec<u8>,
    /// The write position, as a file offset (at least `base`).
    pos: u64,
}

impl<W: Write> Committed<W> {
    fn new(inner: W) -> Self {
        Self {
            inner,
            base: 0,
            pending: Vec::with_capacity(2 * CHUNK_BYTES),
            pos: 0,
        }
    }
}

impl<W: Write> Write for Committed<W> {
    fn write(&mut self, data: &[u8]) -> std::io::Result<usize> {
        let at = (self.pos - self.base) as usize;
        let end = at + data.len();
        if end > self.pending.len() {
            self.pending.resize(end, 0);
        }
        self.pending[at..end].copy_from_slice(data);
        self.pos += data.len() as u64;
        Ok(data.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.write_all(&self.pending)?;
        self.inner.flush()?;
        self.base += self.pending.len() as u64;
        self.pos = self.base;
        self.pending.clear();
        Ok(())
    }
}

impl<W: Write> Seek for Committed<W> {
    fn seek(&mut self, to: SeekFrom) -> std::io::Result<u64> {
        let end = self.base as i128 + self.pending.len() as i128;
        let target = match to {
            SeekFrom::Start(p) => p as i128,
            SeekFrom::End(d) => end + d as i128,
            SeekFrom::Current(d) => self.pos as i128 + d as i128,
        };
        if target < self.base as i128 || target > end {
            return Err(std::io::Error::other(format!(
                "a seek to {target} outside the unflushed bytes {}..{end}",
                self.base
            )));
        }
        self.pos = target as u64;
        Ok(self.pos)
    }
}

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

/// Encodes samples and events into the MCAP file (on the writer thread).
struct Encoder {
    file: String,
    /// Latest time written \[s\].
    last_t_s: f64,
    writer: Option<mcap::Writer<Committed<File>>>,
    channels: BTreeMap<&'static str, u16>,
    /// The last sequence number per channel id (each channel counts its own messages).
    sequence: BTreeMap<u16, u32>,
    error: Option<String>,
    tm: TimeModel,
    /// Message buffer, reused for every message.
    buf: Vec<u8>,
    /// Message bytes written since the last chunk was flushed.
    unflushed: usize,
    /// Indices of the states on `/state`.
    recorded: Vec<usize>,
    /// The writers of the dense channels (`/display` only with the scene).
    dense: Vec<(Quantities, &'static str, Dense)>,
    options: RecordOptions,
}

/// What a recording holds beyond the trajectory, and its time axis.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RecordOptions {
    /// log_time of t = 0 \[ns\] (0: log_time is the simulated time).
    pub start_ns: u64,
    /// The `/scene` channel, if wanted.
    pub scene: Option<SceneOptions>,
    /// The encoding of `/state`, `/contact`, `/excitation` and `/scene`.
    pub encoding: Encoding,
}

/// How `/scene` is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneOptions {
    /// A frame every this many recorded grid samples (and at every event).
    pub every: u64,
    /// Magnification of the displacements \[-\].
    pub exaggeration: f64,
}

impl Encoder {
    /// Creates the file, its schemas and channels, the scenario attachment, the other
    /// `attachments` and the metadata.
    fn create(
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
        let mut w = open_writer(path)?;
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
            sequence: BTreeMap::new(),
            error: None,
            tm: tm.clone(),
            buf: Vec::with_capacity(1024),
            unflushed: 0,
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
        self.encode(topic, t_s, |_, buf| {
            serde_json::to_writer(buf, value).expect("message encodes")
        });
    }

    /// Writes on `topic` the message that `fill` encodes into the (emptied) message buffer.
    fn encode(&mut self, topic: &str, t_s: f64, fill: impl FnOnce(&Self, &mut Vec<u8>)) {
        let mut buf = std::mem::take(&mut self.buf);
        buf.clear();
        fill(self, &mut buf);
        self.put(topic, t_s, buf);
    }

    /// Writes the encoded message `buf` on `topic` (and keeps it as the next message buffer).
    fn put(&mut self, topic: &str, t_s: f64, buf: Vec<u8>) {
        self.buf = buf;
        if self.error.is_some() {
            return;
        }
        let log_time = self.log_time_ns(t_s);
        let Some(w) = self.writer.as_mut() else {
            return;
        };
        self.last_t_s = self.last_t_s.max(t_s);
        let channel_id = self.channels[topic];
        let sequence = self.sequence.entry(channel_id).or_insert(0);
        *sequence += 1;
        let header = MessageHeader {
            channel_id,
            sequence: *sequence,
            log_time,
            publish_time: log_time,
        };
        if let Err(x) = w.write_to_known_channel(&header, &self.buf) {
            self.error = Some(with_sources(&x));
            return;
        }
        self.unflushed += self.buf.len();
        if self.unflushed >= CHUNK_BYTES {
            self.unflushed = 0;
            if let Err(x) = w.flush() {
                self.error = Some(with_sources(&x));
            }
        }
    }

    /// Records a failure on `/events` (kind "error", with the message) at the time of failure.
    fn error(&mut self, t_s: f64, message: &str) {
        let v = json!({"t_s": t_s, "kind": "error", "contact": "", "message": message});
        self.write("/events", t_s, &v);
        let l = super::log::message(self.log_time_ns(t_s), super::log::ERROR, "rwsim", message);
        self.write("/log", t_s, &l);
    }

    /// Records an interruption (Ctrl-C) on `/events` (kind "interrupted") at the time reached.
    fn interrupted(&mut self, t_s: f64) {
        let v = json!({"t_s": t_s, "kind": "interrupted", "contact": "", "message": "interrupted by the user"});
        self.write("/events", t_s, &v);
        let text = format!("interrupted by the user at t = {t_s:.9} s");
        let l = super::log::message(self.log_time_ns(t_s), super::log::WARNING, "rwsim", &text);
        self.write("/log", t_s, &l);
    }

    /// Writes the summary message (if any) and closes the file properly.
    fn finish(mut self, t_end_s: f64, summary: Option<&Summary>) -> Result<(), FileError> {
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
            self.write("/summary", t_end_s, &s.value);
        }
        if let Some(m) = self.error.take() {
            return Err(e(m));
        }
        if let Some(mut w) = self.writer.take() {
            w.finish().map_err(|x| e(with_sources(&x)))?;
        }
        Ok(())
    }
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
    fn sample(&mut self, s: &Sample<{ state::N }>) {
        let [y_mi, y_cf, y_h, y_sm] = self.tm.absolute(&s.x);
        let absolute = [y_mi, y_cf / self.tm.model.ear.i_h, y_cf, y_h, y_sm];
        let dense = std::mem::take(&mut self.dense);
        let mut cells = [Cell::Num(0.0); MAX_CELLS];
        for (what, topic, d) in &dense {
            let n = self.cells(*what, s, &absolute, &mut cells);
            debug_assert_eq!(n, d.len(), "{topic}");
            let encoding = self.options.encoding;
            self.encode(topic, s.t_s, |_, b| {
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
                        self.encode("/scene", s.t_s, |_, b| prost::Message::encode_raw(&f, b))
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

    fn event(&mut self, e: &Event) {
        self.write("/events", e.t_s, e);
        let l = super::log::event_message(e, self.log_time_ns(e.t_s));
        self.write("/log", e.t_s, &l);
    }
}

/// Samples per message batch handed to the writer thread (about half a chunk of JSON).
const BATCH: usize = 32;

/// Batches queued for the writer thread at most, beside the one it encodes: the integration
/// runs ahead while the writer compresses a finished chunk (with one batch in flight the two
/// threads waited for each other: docs/PERFORMANCE.md, "The queue to the writer"), and a
/// killed run loses at most these, about 300 samples, besides the chunk being written.
const IN_FLIGHT: usize = 8;

/// What the observer hands to the writer thread.
enum Msg {
    Sample(Sample<{ state::N }>),
    Event(Event),
    Error(f64, String),
    Interrupted(f64),
    Finish(f64, Box<Summary>),
}

/// Writes samples and events to an MCAP file: an [`Observer`] that hands the trajectory in
/// small batches to a writer thread, which encodes, compresses and writes it, so that
/// recording and integration run on two cores. The file is finished properly by
/// [`Self::finish`], and also when the recorder is dropped unfinished (a panic): everything
/// handed over is written.
pub struct McapRecorder {
    file: String,
    record_every: u64,
    tx: Option<std::sync::mpsc::SyncSender<Vec<Msg>>>,
    batch: Vec<Msg>,
    handle: Option<std::thread::JoinHandle<Result<(), FileError>>>,
}

impl McapRecorder {
    /// Creates the file, its schemas and channels, the scenario attachment, the other
    /// `attachments` and the metadata, and starts the writer thread.
    /// Of the fixed-time samples only every `record_every`-th is recorded (the analyses may
    /// sample more densely than the recording); samples at events always are.
    pub fn create(
        path: &std::path::Path,
        tm: &TimeModel,
        scenario: (&str, &[Attachment]),
        metadata: BTreeMap<String, String>,
        record_every: u64,
        options: RecordOptions,
    ) -> Result<Self, FileError> {
        let mut enc = Encoder::create(path, tm, scenario, metadata, options)?;
        let file = enc.file.clone();
        let (tx, rx) = std::sync::mpsc::sync_channel::<Vec<Msg>>(IN_FLIGHT);
        let handle = std::thread::Builder::new()
            .name("mcap-writer".into())
            .spawn(move || {
                let mut summary = None;
                for batch in rx {
                    for m in batch {
                        match m {
                            Msg::Sample(s) => enc.sample(&s),
                            Msg::Event(e) => enc.event(&e),
                            Msg::Error(t, m) => enc.error(t, &m),
                            Msg::Interrupted(t) => enc.interrupted(t),
                            Msg::Finish(t, v) => summary = Some((t, v)),
                        }
                    }
                }
                match summary {
                    Some((t, v)) => enc.finish(t, Some(&*v)),
                    None => {
                        let t = enc.last_t_s;
                        enc.finish(t, None)
                    }
                }
            })
            .map_err(|x| FileError {
                file: file.clone(),
                message: format!("cannot start the writer thread: {x}"),
                refused: false,
            })?;
        Ok(Self {
            file,
            record_every: record_every.max(1),
            tx: Some(tx),
            batch: Vec::with_capacity(BATCH + 8),
            handle: Some(handle),
        })
    }

    fn push(&mut self, m: Msg) {
        self.batch.push(m);
        if self.batch.len() >= BATCH {
            self.send();
        }
    }

    fn send(&mut self) {
        let batch = std::mem::replace(&mut self.batch, Vec::with_capacity(BATCH + 8));
        if let Some(tx) = &self.tx {
            // A closed channel means the writer stopped on an error, which finish reports.
            let _ = tx.send(batch);
        }
    }

    /// Records a failure on `/events` (kind "error", with the message) at the time of failure.
    pub fn error(&mut self, t_s: f64, message: &str) {
        self.push(Msg::Error(t_s, message.to_string()));
    }

    /// Records an interruption (Ctrl-C) on `/events` (kind "interrupted") at the time reached.
    pub fn interrupted(&mut self, t_s: f64) {
        self.push(Msg::Interrupted(t_s));
    }

    fn close(&mut self) -> Result<(), FileError> {
        self.send();
        self.tx = None;
        match self.handle.take().map(|h| h.join()) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err(FileError {
                file: self.file.clone(),
                message: "the writer thread panicked".into(),
                refused: false,
            }),
            None => Ok(()),
        }
    }

    /// Writes the summary message, waits for the writer and closes the file properly.
    pub fn finish(mut self, t_end_s: f64, summary: Summary) -> Result<(), FileError> {
        self.batch.push(Msg::Finish(t_end_s, Box::new(summary)));
        self.close()
    }
}

impl Drop for McapRecorder {
    fn drop(&mut self) {
        if self.handle.is_some() {
            let _ = self.close();
        }
    }
}

impl Observer<{ state::N }> for McapRecorder {
    fn sample(&mut self, s: &Sample<{ state::N }>) {
        if s.grid_index.is_none_or(|k| k % self.record_every == 0) {
            self.push(Msg::Sample(*s));
        }
    }
    fn event(&mut self, e: &Event) {
        self.push(Msg::Event(*e));
    }
}
