//! The MCAP recorder, an [`Observer`] of the transient driver.

pub use super::committed::CHUNK_BYTES;
use super::encoder::Encoder;
pub use super::encoder::{Attachment, RecordOptions, SceneOptions};
use super::summary::Summary;
use crate::files::FileError;
use crate::system::{state, TimeModel};
use crate::transient::{Event, Observer, Sample};
use std::collections::BTreeMap;

/// Samples per message batch handed to the writer thread. Each batch that finds the writer
/// asleep wakes it (a futex wake, an inter-processor interrupt on a virtual machine): with
/// batches of 256 instead of 32 the default run switches context 8 times instead of 80, x10
/// 89 instead of 504, the audio run 70 instead of 295 (docs/PERFORMANCE.md, "The queue to the
/// writer").
const BATCH: usize = 256;

/// Batches queued for the writer thread at most, beside the one it encodes: the integration
/// runs ahead while the writer compresses a finished chunk (with one batch in flight the two
/// threads waited for each other: docs/PERFORMANCE.md, "The queue to the writer"), and a
/// killed run (SIGKILL; Ctrl-C and SIGTERM finish the file) loses at most these and the batch
/// being filled, about 1 300 samples, besides the chunk being written.
const IN_FLIGHT: usize = 4;

/// What the observer hands to the writer thread.
enum Msg {
    Sample(Sample<{ state::N }>),
    Event(Event),
    Error(f64, String),
    Interrupted(f64),
    /// The integration has ended: sync what the file holds, while the caller analyses.
    Ended,
    /// The end time \[s\] and the summary (taken by the writer thread).
    Finish(f64, Option<Box<Summary>>),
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
                for mut batch in rx {
                    // By reference: a sample is not copied out of its batch.
                    for m in batch.iter_mut() {
                        match m {
                            Msg::Sample(s) => enc.sample(s),
                            Msg::Event(e) => enc.event(e),
                            Msg::Error(t, m) => enc.error(*t, m),
                            Msg::Interrupted(t) => enc.interrupted(*t),
                            Msg::Ended => enc.sync_written(),
                            Msg::Finish(t, v) => summary = v.take().map(|v| (*t, v)),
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

    /// Says that the integration has ended: the writer writes what it was handed and syncs
    /// the file so far while the caller analyses the run, so that the sync of [`Self::finish`]
    /// waits only for the summary and the indexes (the device's flush takes 1-7 ms here,
    /// docs/PERFORMANCE.md, "a sixth stop").
    pub fn ended(&mut self) {
        self.batch.push(Msg::Ended);
        self.send();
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
        self.batch
            .push(Msg::Finish(t_end_s, Some(Box::new(summary))));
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
