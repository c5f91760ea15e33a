//! The file of a recording: opened through the output guard and locked
//! ([`super::open::open_writer`]), written a finished chunk at a time ([`Committed`]), so
//! that a killed run leaves a file that readers can read up to its last chunk, and synced to
//! the device when the run ends.

use super::mcap_file::McapFile;
use std::fs::File;
use std::io::Write;

/// The page size the write-back is started in whole multiples of \[bytes\] (the usual 4 KiB; a
/// larger page only makes the last page's wait possible again, never a wrong file).
const PAGE_BYTES: u64 = 4096;

/// The write-back is started once at least this many bytes of whole pages wait for it: at
/// every finished chunk (35-45 KB compressed), not at the header, which the main thread
/// flushes before the first step (starting its write-back there cost that thread 0.12 ms:
/// ext4 allocates a file's blocks at write-back).
const WRITEBACK_BYTES: u64 = 32 * 1024;

/// Chunk size \[bytes of uncompressed messages\]: each chunk is finished and flushed to the
/// file when it reaches this size, so a killed run loses at most the chunk being written (and
/// the samples queued for the writer, `mcap_writer::IN_FLIGHT`).
pub const CHUNK_BYTES: usize = 64 * 1024;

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
/// write, inside it. Each flush of a chunk also starts the kernel's write-back of the whole
/// pages written so far ([`Disk::start_writeback`], [`WRITEBACK_BYTES`]), so that the syncs at
/// the end ([`Committed::sync_written`], [`Committed::sync`]) wait for little more than the
/// device's flush.
pub(super) struct Committed<W: Write + Disk> {
    inner: W,
    /// Bytes written since the last flush.
    pending: Vec<u8>,
    /// Bytes written to `inner` \[bytes\].
    written: u64,
    /// The end of the range whose write-back has been started \[bytes\].
    started: u64,
}

/// What a recording's file does besides taking bytes: start writing them back, and sync.
pub(super) trait Disk {
    /// Starts the write-back of the bytes `from..to` without waiting for it (Linux's
    /// `sync_file_range(SYNC_FILE_RANGE_WRITE)`; elsewhere nothing): a hint, whose errors the
    /// sync at the end reports.
    fn start_writeback(&self, from: u64, to: u64);
    /// Waits until the file's data is on the device (`fdatasync`).
    fn sync(&self) -> std::io::Result<()>;
}

impl Disk for File {
    fn start_writeback(&self, from: u64, to: u64) {
        #[cfg(target_os = "linux")]
        {
            use std::os::fd::AsRawFd;
            let (Ok(offset), Ok(len)) = (i64::try_from(from), i64::try_from(to - from)) else {
                return;
            };
            // SAFETY: a plain system call on a file descriptor this File owns.
            unsafe {
                libc::sync_file_range(self.as_raw_fd(), offset, len, libc::SYNC_FILE_RANGE_WRITE);
            }
        }
        #[cfg(not(target_os = "linux"))]
        let _ = (from, to);
    }
    fn sync(&self) -> std::io::Result<()> {
        self.sync_data()
    }
}

impl<W: Write + Disk> Committed<W> {
    pub(super) fn new(inner: W) -> Self {
        Self {
            inner,
            pending: Vec::with_capacity(2 * CHUNK_BYTES),
            written: 0,
            started: 0,
        }
    }

    /// Waits until what was flushed so far is on the device (what is pending stays
    /// pending).
    pub(super) fn sync_written(&self) -> std::io::Result<()> {
        self.inner.sync()
    }

    /// Writes what is pending and waits until the file is on the device: a finished
    /// recording is synced like every other output (an error, such as EIO from the device, is
    /// the caller's exit 1 naming the file).
    pub(super) fn sync(mut self) -> std::io::Result<()> {
        self.flush()?;
        self.inner.sync()
    }
}

impl<W: Write + Disk> Write for Committed<W> {
    fn write(&mut self, data: &[u8]) -> std::io::Result<usize> {
        self.pending.extend_from_slice(data);
        Ok(data.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.write_all(&self.pending)?;
        self.inner.flush()?;
        self.written += self.pending.len() as u64;
        self.pending.clear();
        // Whole pages only: a page under write-back that the next write extends makes that
        // write wait for the device (stable pages), which cost the x10 run 15 ms of wall when
        // the whole file was named.
        let upto = self.written / PAGE_BYTES * PAGE_BYTES;
        if upto >= self.started + WRITEBACK_BYTES {
            self.inner.start_writeback(self.started, upto);
            self.started = upto;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    /// A file that takes every byte and whose sync fails (a device error at write-back), and
    /// counts the write-backs started.
    #[derive(Default)]
    struct Failing {
        bytes: Vec<u8>,
        writebacks: Cell<usize>,
    }

    impl Write for Failing {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            self.bytes.extend_from_slice(b);
            Ok(b.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    impl Disk for Failing {
        fn start_writeback(&self, from: u64, to: u64) {
            assert!(from < to && to.is_multiple_of(PAGE_BYTES), "{from}..{to}");
            self.writebacks.set(self.writebacks.get() + 1);
        }
        fn sync(&self) -> std::io::Result<()> {
            Err(std::io::Error::from_raw_os_error(libc::EIO))
        }
    }

    /// A recording whose file cannot be synced fails with the OS error (the sync at the
    /// integration's end and the one at the finish), after its bytes were written; a flush
    /// started the write-back of the whole pages not yet started once they were
    /// `WRITEBACK_BYTES` or more.
    #[test]
    fn a_failed_sync_is_an_error_and_every_flush_starts_a_writeback() {
        let mut c = Committed::new(Failing::default());
        // A header: too little to start.
        c.write_all(&[1; 7000]).unwrap();
        c.flush().unwrap();
        assert_eq!(c.inner.writebacks.get(), 0);
        // A chunk: the pages of both.
        c.write_all(&[2; 40_000]).unwrap();
        c.flush().unwrap();
        assert_eq!(c.inner.writebacks.get(), 1);
        // Less than a page more: nothing new to start.
        c.write_all(&[3; 100]).unwrap();
        c.flush().unwrap();
        c.write_all(&[4; 36_000]).unwrap();
        c.flush().unwrap();
        c.write_all(b"the summary").unwrap();
        assert_eq!(c.inner.writebacks.get(), 2);
        assert_eq!(c.inner.bytes.len(), 83_100);
        let e = c.sync_written().unwrap_err();
        assert_eq!(e.raw_os_error(), Some(libc::EIO), "{e}");
        let e = c.sync().unwrap_err();
        assert_eq!(e.raw_os_error(), Some(libc::EIO), "{e}");
    }

    /// A real file: synced, with every byte in it.
    #[test]
    fn a_file_is_synced_with_every_byte() {
        let dir = std::env::temp_dir().join(format!("rwsim-committed-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("synced.mcap");
        let mut c = Committed::new(File::create(&path).unwrap());
        for k in 0..100 {
            write!(c, "{k:08}").unwrap();
            if k % 10 == 9 {
                c.flush().unwrap();
            }
        }
        write!(c, "end").unwrap();
        c.sync().unwrap();
        let got = std::fs::read(&path).unwrap();
        assert_eq!(got.len(), 803);
        assert!(got.ends_with(b"00000099end"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
