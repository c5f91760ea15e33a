//! The file of a recording: opened through the output guard and locked ([`open_writer`]),
//! written a finished chunk at a time ([`Committed`]), so that a killed run leaves a file that
//! readers can read up to its last chunk.

use super::mcap_file::{Compression, McapFile};
use crate::files::FileError;
use std::fs::File;
use std::io::Write;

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

/// The MCAP file of a new recording at `path` (its folder made where missing): chunks of
/// CHUNK_BYTES assembled in memory and stored with `compression` (zstd at its fastest level,
/// compressed in one call on the writer thread), each flushed once written ([`McapFile`]; the
/// level and the chunk size are measured in docs/PERFORMANCE.md).
pub(super) fn open_writer(
    path: &std::path::Path,
    compression: Compression,
) -> Result<McapFile<Committed<File>>, FileError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|x| FileError::io(path, "cannot create its folder", &x))?;
    }
    let f = open_for_recording(path)?;
    McapFile::new(Committed::new(f), CHUNK_BYTES, compression)
        .map_err(|x| FileError::failed(path, with_sources(&x)))
}

/// Attaches `data` as `name` (logged at time 0).
pub(super) fn attach<W: std::io::Write>(
    w: &mut McapFile<W>,
    name: &str,
    media_type: &str,
    data: &[u8],
) -> std::io::Result<()> {
    w.attach(name, media_type, data, 0, 0)
}

/// The file of a recording being written: what was written since the last flush is held in
/// memory and reaches the file at the next flush, which [`McapFile`] calls once a chunk is
/// written (every [`CHUNK_BYTES`] of messages), in one write: a killed run leaves a file that
/// ends after its last finished chunk (with its message indexes), or, killed during that
/// write, inside it.
pub(super) struct Committed<W: Write> {
    inner: W,
    /// Bytes written since the last flush.
    pending: Vec<u8>,
}

impl<W: Write> Committed<W> {
    pub(super) fn new(inner: W) -> Self {
        Self {
            inner,
            pending: Vec::with_capacity(2 * CHUNK_BYTES),
        }
    }
}

impl<W: Write> Write for Committed<W> {
    fn write(&mut self, data: &[u8]) -> std::io::Result<usize> {
        self.pending.extend_from_slice(data);
        Ok(data.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.write_all(&self.pending)?;
        self.inner.flush()?;
        self.pending.clear();
        Ok(())
    }
}
