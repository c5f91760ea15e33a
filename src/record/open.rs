//! The file of a new recording ([`open_for_recording`]): through the output guard of every
//! output, locked against a second writer, and, where a recording is already there, replacing
//! it instead of emptying it.
//!
//! Emptying a file frees its blocks inside the call. On this project's machine (ext4 mounted
//! with `discard`) `ftruncate` took 1.1 ms for the default run's 0.54 MB recording and 4.3 ms
//! for the x10 run's 4.9 MB, before the first sample, on the run's critical path. So a
//! recording that replaces another is a fresh file beside it, renamed over it: the path names a
//! whole file at every moment, the old one or the new one. The old file stays open, locked,
//! until the new one is locked at the path, and is then closed on a thread of its own while the
//! run integrates: its blocks are freed there. The new file takes the old one's mode, as every
//! replaced output does ([`crate::files::write_atomic`]).

use super::committed::{with_sources, Committed, Disk, CHUNK_BYTES};
use super::mcap_file::{Compression, McapFile};
use crate::files::{FileError, Kind};
use std::cell::Cell;
use std::fs::File;
use std::io::Write;
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};
use std::thread::JoinHandle;

/// Opens at most this many times a path that another process keeps replacing between the open
/// and the lock, then refuses it.
const ATTEMPTS: usize = 8;

/// A recording's file, with what its name needs: the folder whose entry names it (synced with
/// the file's first sync, for a created or replaced name) and the thread that closes the
/// recording it replaced (joined there).
pub(super) struct RecordingFile {
    file: File,
    /// The folder of the path.
    folder: PathBuf,
    /// Whether the folder has been synced.
    folder_synced: Cell<bool>,
    /// The thread that closes the replaced recording.
    release: Cell<Option<JoinHandle<()>>>,
}

impl RecordingFile {
    fn new(file: File, path: &Path, replaced: Option<File>) -> Self {
        let folder = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        // Should no thread start, the old file is closed here (the closure is dropped).
        let release = replaced.and_then(|old| {
            std::thread::Builder::new()
                .name("old-recording".into())
                .spawn(move || drop(old))
                .ok()
        });
        Self {
            file,
            folder,
            folder_synced: Cell::new(false),
            release: Cell::new(release),
        }
    }
}

impl Write for RecordingFile {
    fn write(&mut self, data: &[u8]) -> std::io::Result<usize> {
        self.file.write(data)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

impl Disk for RecordingFile {
    fn start_writeback(&self, from: u64, to: u64) {
        self.file.start_writeback(from, to);
    }
    /// The file's data, then (once) its name: the folder is synced as after every atomic
    /// write, its errors left out as there (some file systems cannot sync a folder).
    fn sync(&self) -> std::io::Result<()> {
        self.file.sync()?;
        if let Some(release) = self.release.take() {
            let _ = release.join();
        }
        if !self.folder_synced.replace(true) {
            let _ = File::open(&self.folder).and_then(|d| d.sync_all());
        }
        Ok(())
    }
}

/// The MCAP file of a new recording at `path` (its folder made where missing): chunks of
/// CHUNK_BYTES assembled in memory and stored with `compression` (zstd at its fastest level,
/// compressed in one call on the writer thread), each flushed once written ([`McapFile`]; the
/// level and the chunk size are measured in docs/PERFORMANCE.md).
pub(super) fn open_writer(
    path: &Path,
    compression: Compression,
) -> Result<McapFile<Committed<RecordingFile>>, FileError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|x| FileError::io(path, "cannot create its folder", &x))?;
    }
    let f = open_for_recording(path)?;
    McapFile::new(Committed::new(f), CHUNK_BYTES, compression)
        .map_err(|x| FileError::failed(path, with_sources(&x)))
}

/// Opens `path` for a recording, through the output guard of every output
/// ([`crate::files::check_output`]: never a symbolic link, never a file that is not an MCAP
/// recording), and refused when another process is writing it (an exclusive lock on the open
/// file, released by the kernel when the writer ends, also when it is killed). An empty or new
/// file is taken as it is; a recording there is replaced ([`replace`]) once its lock is held.
/// In a folder that takes no new file (but lets this one be written) it is emptied in place
/// instead. A refusal is bad input (exit 2); a folder or file that cannot be created is an
/// output that could not be written (exit 1), as for every output.
fn open_for_recording(path: &Path) -> Result<RecordingFile, FileError> {
    for _ in 0..ATTEMPTS {
        crate::files::check_output(path, Kind::Mcap, &[])?;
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
            Err(std::fs::TryLockError::Error(x)) => {
                return Err(FileError::io(path, "cannot lock", &x))
            }
        }
        // Locked, but replaced at the path since it was opened: open the path again.
        if !is_at(&f, path) {
            continue;
        }
        let len = f
            .metadata()
            .map_err(|x| FileError::io(path, "cannot read", &x))?
            .len();
        if len == 0 {
            return Ok(RecordingFile::new(f, path, None));
        }
        return match replace(path, &f) {
            Ok(new) => Ok(RecordingFile::new(new, path, Some(f))),
            Err(x) if x.kind() == std::io::ErrorKind::PermissionDenied => {
                f.set_len(0)
                    .map_err(|x| FileError::io(path, "cannot truncate", &x))?;
                Ok(RecordingFile::new(f, path, None))
            }
            Err(x) => Err(FileError::io(path, "cannot replace", &x)),
        };
    }
    Err(FileError::refused(
        path,
        "is replaced again and again by another process; choose another --out",
    ))
}

/// Whether `path` names the file `f` (the same device and inode, not through a link).
fn is_at(f: &File, path: &Path) -> bool {
    match (std::fs::symlink_metadata(path), f.metadata()) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

/// A fresh file beside `path` with `old`'s mode, locked, then renamed over `path` (which
/// `old` is, locked by this process: a second writer that opened `path` before the rename
/// finds `old` locked, one that opens it after finds the new file locked).
fn replace(path: &Path, old: &File) -> std::io::Result<File> {
    let (tmp, new) = crate::files::create_beside(path)?;
    let placed = new
        .set_permissions(old.metadata()?.permissions())
        .and_then(|()| {
            new.try_lock().map_err(|e| match e {
                std::fs::TryLockError::Error(x) => x,
                std::fs::TryLockError::WouldBlock => {
                    std::io::Error::other("a file just created is locked")
                }
            })
        })
        .and_then(|()| std::fs::rename(&tmp, path));
    match placed {
        Ok(()) => Ok(new),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::PermissionsExt;

    fn folder(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("rwsim-open-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// The names of the files in `d`.
    fn names(d: &Path) -> Vec<String> {
        std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect()
    }

    /// A recording there is replaced by a new file at the same path with its mode, while a
    /// reader that had the old one open still reads it whole; the new file is locked.
    #[test]
    fn a_recording_there_is_replaced_not_emptied() {
        let d = folder("replace");
        let path = d.join("r.mcap");
        let old: Vec<u8> = [&b"\x89MCAP0\r\n"[..], &[7u8; 100_000][..]].concat();
        std::fs::write(&path, &old).unwrap();
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o640)).unwrap();
        let reader = File::open(&path).unwrap();
        let before = std::fs::metadata(&path).unwrap().ino();
        let mut rec = open_for_recording(&path).unwrap();
        rec.write_all(b"\x89MCAP0\r\nnew").unwrap();
        rec.sync().unwrap();
        let meta = std::fs::metadata(&path).unwrap();
        assert_ne!(meta.ino(), before);
        assert_eq!(meta.permissions().mode() & 0o777, 0o640);
        assert_eq!(std::fs::read(&path).unwrap(), b"\x89MCAP0\r\nnew");
        assert_eq!(reader.metadata().unwrap().len(), old.len() as u64);
        // The new file is locked: a second recording to the path is refused.
        let e = open_for_recording(&path).err().unwrap();
        assert!(e.refused && e.message.contains("another process"), "{e}");
        drop(rec);
        // No file left beside it.
        assert_eq!(names(&d), ["r.mcap"]);
        std::fs::remove_dir_all(&d).unwrap();
    }

    /// An empty file and a missing one are taken as they are (the same inode for the empty one).
    #[test]
    fn an_empty_or_missing_file_is_taken() {
        let d = folder("empty");
        let path = d.join("e.mcap");
        std::fs::write(&path, b"").unwrap();
        let before = std::fs::metadata(&path).unwrap().ino();
        let rec = open_for_recording(&path).unwrap();
        assert_eq!(std::fs::metadata(&path).unwrap().ino(), before);
        drop(rec);
        let missing = d.join("m.mcap");
        let mut rec = open_for_recording(&missing).unwrap();
        rec.write_all(b"x").unwrap();
        rec.sync().unwrap();
        assert_eq!(std::fs::read(&missing).unwrap(), b"x");
        std::fs::remove_dir_all(&d).unwrap();
    }

    /// Eight writers racing to replace one recording (each open file description holds its
    /// own lock, so threads of one process race as processes do): exactly one holds the path,
    /// the others are refused as a second writer, and no fresh file is left beside it.
    #[test]
    fn racing_writers_leave_one_recording_and_no_stray_file() {
        let d = folder("race");
        let path = d.join("r.mcap");
        for round in 0..20 {
            std::fs::write(
                &path,
                [&b"\x89MCAP0\r\n"[..], &[round as u8; 5000][..]].concat(),
            )
            .unwrap();
            let barrier = std::sync::Barrier::new(8);
            let results: Vec<Result<RecordingFile, FileError>> = std::thread::scope(|s| {
                let hs: Vec<_> = (0..8)
                    .map(|_| {
                        s.spawn(|| {
                            barrier.wait();
                            let r = open_for_recording(&path);
                            // Everyone holds what they got until all have tried.
                            barrier.wait();
                            r
                        })
                    })
                    .collect();
                hs.into_iter().map(|h| h.join().unwrap()).collect()
            });
            let won: Vec<&RecordingFile> = results.iter().filter_map(|r| r.as_ref().ok()).collect();
            assert_eq!(won.len(), 1, "round {round}");
            assert!(is_at(&won[0].file, &path), "round {round}");
            for e in results.iter().filter_map(|r| r.as_ref().err()) {
                assert!(e.refused && e.message.contains("another process"), "{e}");
            }
            drop(results);
            assert_eq!(names(&d), ["r.mcap"], "round {round}");
        }
        std::fs::remove_dir_all(&d).unwrap();
    }

    /// A file that is not a recording is still refused, and stays as it was.
    #[test]
    fn a_file_that_is_not_a_recording_is_refused() {
        let d = folder("other");
        let path = d.join("notes.mcap");
        std::fs::write(&path, b"my notes").unwrap();
        let e = open_for_recording(&path).err().unwrap();
        assert!(e.refused, "{e}");
        assert_eq!(std::fs::read(&path).unwrap(), b"my notes");
        std::fs::remove_dir_all(&d).unwrap();
    }
}
