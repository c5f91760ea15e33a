//! The file of a recording: opened through the output guard and locked ([`open_writer`]),
//! written a finished chunk at a time ([`Committed`]), so that a killed run leaves a file that
//! readers can read up to its last chunk.

use crate::files::FileError;
use std::fs::File;
use std::io::{Seek, SeekFrom, Write};

/// Chunk size \[bytes of uncompressed messages\]: each chunk is finished and flushed to the
/// file when it reaches this size, so a killed run loses at most the chunk being written (and
/// the samples queued for the writer, `mcap_writer::IN_FLIGHT`).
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
pub(super) fn open_writer(
    path: &std::path::Path,
) -> Result<mcap::Writer<Committed<File>>, FileError> {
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

/// The file of a recording being written: what was written since the last flush is held in
/// memory and reaches the file at the next flush, which the recorder calls once a chunk is
/// finished (every [`CHUNK_BYTES`]), in one write. No chunk whose length field still holds
/// the writer's placeholder (u64::MAX) ever reaches the file, which stream readers would take
/// for a 16-EiB record and fail on instead of reading up to it: a killed run leaves a file
/// that ends after its last finished chunk, or, killed during that write, inside it with its
/// true length.
pub(super) struct Committed<W: Write> {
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
