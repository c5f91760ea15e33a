//! Files in and out, with every file treated as untrusted: inputs are read only when they are
//! regular files (a FIFO or a device is refused instead of blocking the job), and outputs go
//! through one guard and are written atomically.
//!
//! The output guard ([`check_outputs`]) holds for every file that any job writes:
//! - never an input of the same command (compared by device and inode, so `a/../b` and hard
//!   links are caught too);
//! - never a symbolic link;
//! - never an existing file that is not of the kind being written (an MCAP recording replaces
//!   only an MCAP file, a WAV only a WAV, a PNG only a PNG, a CSV only a `.csv` text file or one
//!   that starts with a CSV header, an SVG only an SVG; empty files count as any kind);
//! - never two outputs of one command on one path.
//!
//! [`write_atomic`] writes beside the target under a fresh name (created with `O_EXCL`),
//! flushes it to disk with `fsync`, then renames it over the target: a reader, or a process
//! killed at any moment, sees the old file whole or the new file whole, never a mixture.

use std::fs::File;
use std::io::Read;
use std::os::unix::fs::{MetadataExt, OpenOptionsExt};
use std::path::{Path, PathBuf};

/// Why a file could not be read or written; the message names the file and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {message}")]
pub struct FileError {
    /// The file.
    pub file: String,
    /// What is wrong, and what is allowed.
    pub message: String,
    /// Whether the path itself was refused (bad input, exit 2) rather than an I/O failure.
    pub refused: bool,
}

impl FileError {
    /// The path `path` refused (bad input, exit 2).
    pub(crate) fn refused(path: &Path, message: impl Into<String>) -> Self {
        Self {
            file: path.display().to_string(),
            message: message.into(),
            refused: true,
        }
    }
    /// A failure to write `path` (exit 1).
    pub(crate) fn failed(path: &Path, message: impl Into<String>) -> Self {
        Self {
            file: path.display().to_string(),
            message: message.into(),
            refused: false,
        }
    }
    /// The OS error `e` of `what` was done to `path` (exit 1).
    pub(crate) fn io(path: &Path, what: &str, e: &std::io::Error) -> Self {
        Self {
            file: path.display().to_string(),
            message: format!("{what}: {e}"),
            refused: false,
        }
    }
}

/// Opens `path` for reading if it is a regular file. The open does not block (a FIFO is opened
/// with `O_NONBLOCK` and then refused); a missing file says that it does not exist.
pub fn open_input(path: &Path) -> Result<(File, u64), FileError> {
    let f = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => FileError::refused(path, "does not exist"),
            _ => FileError::refused(path, format!("cannot open: {e}")),
        })?;
    let meta = f
        .metadata()
        .map_err(|e| FileError::refused(path, format!("cannot read: {e}")))?;
    if !meta.is_file() {
        use std::os::unix::fs::FileTypeExt;
        let kind = if meta.is_dir() {
            "a folder"
        } else if meta.file_type().is_fifo() || meta.file_type().is_socket() {
            "a FIFO or socket"
        } else {
            "not a regular file"
        };
        return Err(FileError::refused(
            path,
            format!("is {kind}; only regular files are read"),
        ));
    }
    Ok((f, meta.len()))
}

/// The bytes of the regular file `path`, at most `max_bytes` of them (a larger file is
/// refused, naming the limit).
pub fn read_input(path: &Path, max_bytes: u64) -> Result<Vec<u8>, FileError> {
    let (f, len) = open_input(path)?;
    if len > max_bytes {
        return Err(FileError::refused(
            path,
            format!("is {len} bytes; at most {max_bytes} bytes are read"),
        ));
    }
    let mut bytes = Vec::with_capacity(len as usize);
    f.take(max_bytes + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| FileError::refused(path, format!("cannot read: {e}")))?;
    if bytes.len() as u64 > max_bytes {
        return Err(FileError::refused(
            path,
            format!("grew past {max_bytes} bytes while being read"),
        ));
    }
    Ok(bytes)
}

/// The text of the regular file `path` (UTF-8; otherwise refused with the byte offset).
pub fn read_input_text(path: &Path, max_bytes: u64) -> Result<String, FileError> {
    let bytes = read_input(path, max_bytes)?;
    String::from_utf8(bytes).map_err(|e| {
        FileError::refused(
            path,
            format!(
                "is not UTF-8 text (invalid byte at offset {}); save it as UTF-8",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

/// The largest text input (scenario, CSV, shard lines) read \[bytes\]: 1 GiB.
pub const MAX_TEXT_BYTES: u64 = 1 << 30;

/// The largest binary input (recording, WAV) read \[bytes\]: 4 GiB.
pub const MAX_BINARY_BYTES: u64 = 4 << 30;

/// What an output file holds; an existing file is replaced only by one of its own kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// An MCAP recording (magic `\x89MCAP0\r\n`).
    Mcap,
    /// A RIFF/WAVE sound.
    Wav,
    /// An SVG drawing (`.svg`, text starting with `<`).
    Svg,
    /// A PNG image (PNG magic).
    Png,
    /// A CSV table (`.csv`).
    Csv,
    /// A JSON document (`.json`).
    Json,
    /// An XML report (`.xml`, e.g. JUnit).
    Xml,
    /// JSON lines (`.jsonl`).
    JsonLines,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Mcap => "an MCAP recording",
            Kind::Wav => "a WAV file",
            Kind::Svg => "an SVG drawing",
            Kind::Png => "a PNG image",
            Kind::Csv => "a CSV file (.csv)",
            Kind::Json => "a JSON file (.json)",
            Kind::Xml => "an XML file (.xml)",
            Kind::JsonLines => "a JSON-lines file (.jsonl)",
        }
    }

    /// Whether an existing file with these first bytes and this name may be replaced.
    fn accepts(self, path: &Path, head: &[u8]) -> bool {
        let ext = |e: &[&str]| {
            path.extension()
                .and_then(|x| x.to_str())
                .is_some_and(|x| e.iter().any(|e| x.eq_ignore_ascii_case(e)))
        };
        let text_start = || {
            head.iter()
                .copied()
                .find(|b| !b.is_ascii_whitespace() && *b != 0xEF && *b != 0xBB && *b != 0xBF)
        };
        match self {
            Kind::Mcap => head.starts_with(b"\x89MCAP0\r\n"),
            Kind::Wav => head.len() >= 12 && &head[..4] == b"RIFF" && &head[8..12] == b"WAVE",
            Kind::Png => head.starts_with(b"\x89PNG\r\n\x1a\n"),
            // The text kinds by what they start with (so that a command run twice replaces its
            // own output whatever its name), and SVG and XML by name too.
            Kind::Svg => head.starts_with(b"<svg") || (ext(&["svg"]) && text_start() == Some(b'<')),
            Kind::Xml => {
                head.starts_with(b"<?xml") || (ext(&["xml"]) && text_start() == Some(b'<'))
            }
            Kind::Json | Kind::JsonLines => text_start() == Some(b'{'),
            Kind::Csv => {
                let text =
                    std::str::from_utf8(head).map_or_else(|e| e.error_len().is_none(), |_| true);
                text && (ext(&["csv"]) || csv_header(head))
            }
        }
    }
}

/// Whether `head` starts with a line like the header of a CSV that rwsim writes: at least two
/// comma-separated column names (letters, digits and `_ @ . [ ] -`), nothing else. A comment,
/// a TOML line or prose has spaces or `=` and is not one.
fn csv_header(head: &[u8]) -> bool {
    let line = head.split(|b| *b == b'\n').next().unwrap_or(&[]);
    let line = line.strip_suffix(b"\r").unwrap_or(line);
    let fields: Vec<&[u8]> = line.split(|b| *b == b',').collect();
    fields.len() >= 2
        && fields.iter().all(|f| {
            !f.is_empty()
                && f.iter()
                    .all(|c| c.is_ascii_alphanumeric() || b"_@.[]-".contains(c))
        })
}

/// The identity of an existing file: (device, inode).
fn identity(path: &Path) -> Option<(u64, u64)> {
    std::fs::metadata(path).ok().map(|m| (m.dev(), m.ino()))
}

/// Checks one output path: not a symbolic link, not one of `inputs`, and, if it exists, a
/// regular file of `kind` (module doc).
pub fn check_output(path: &Path, kind: Kind, inputs: &[&Path]) -> Result<(), FileError> {
    let meta = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(_) => return Ok(()),
    };
    if meta.file_type().is_symlink() {
        return Err(FileError::refused(
            path,
            "is a symbolic link; outputs are written only to regular files",
        ));
    }
    if !meta.is_file() {
        return Err(FileError::refused(
            path,
            "exists and is not a regular file; choose another output path",
        ));
    }
    let id = (meta.dev(), meta.ino());
    if inputs.iter().any(|i| identity(i) == Some(id)) {
        return Err(FileError::refused(
            path,
            "is an input of this command; refusing to overwrite it",
        ));
    }
    if meta.len() > 0 {
        // The head and the length of the file opened, which another process may have put at
        // the path since (a recording being replaced is empty until its header is written).
        let mut head = [0u8; 64];
        let (n, len) = open_input(path).map_or((0, meta.len()), |(mut f, len)| {
            (f.read(&mut head).unwrap_or(0), len)
        });
        if len > 0 && !kind.accepts(path, &head[..n]) {
            return Err(FileError::refused(
                path,
                format!(
                    "exists and is not {}; refusing to overwrite it (choose another output path)",
                    kind.name()
                ),
            ));
        }
    }
    Ok(())
}

/// Checks every output of one command ([`check_output`]) and that no two of them share a path
/// (by name after resolving `.`/`..` of the folder, or by inode for existing files).
pub fn check_outputs(outputs: &[(&Path, Kind)], inputs: &[&Path]) -> Result<(), FileError> {
    let keys: Vec<PathBuf> = outputs.iter().map(|(p, _)| normalized(p)).collect();
    for i in 0..outputs.len() {
        for j in 0..i {
            let same_id = identity(outputs[i].0).is_some_and(|a| identity(outputs[j].0) == Some(a));
            if keys[i] == keys[j] || same_id {
                return Err(FileError::refused(
                    outputs[i].0,
                    format!(
                        "is also given as another output ({}); two outputs of one command need two paths",
                        outputs[j].0.display()
                    ),
                ));
            }
        }
    }
    for (p, k) in outputs {
        check_output(p, *k, inputs)?;
    }
    Ok(())
}

/// `path` with its folder made absolute and resolved (the file itself need not exist).
fn normalized(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
    let dir = dir.map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    std::fs::canonicalize(&dir).unwrap_or(dir).join(name)
}

/// A fresh, empty regular file beside `target` (same folder, so a rename is atomic), created
/// with `O_EXCL` and mode 0600.
fn temp_beside(target: &Path) -> Result<PathBuf, FileError> {
    create_beside(target)
        .map(|(tmp, _)| tmp)
        .map_err(|e| FileError::io(target, "cannot create a file beside it", &e))
}

/// [`temp_beside`] with the new file open for writing, and the OS error of a folder that
/// takes no new file.
pub(crate) fn create_beside(target: &Path) -> std::io::Result<(PathBuf, File)> {
    let dir = target
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = target
        .file_name()
        .map_or("out".into(), |n| n.to_string_lossy().into_owned());
    for attempt in 0u32..100 {
        let nonce = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        let tmp = dir.join(format!(
            ".{name}.rwsim-{}-{nonce:x}-{attempt}.tmp",
            std::process::id()
        ));
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .mode(0o600)
            .open(&tmp)
        {
            Ok(f) => return Ok((tmp, f)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
    Err(std::io::Error::other("100 names taken"))
}

/// Writes `target` atomically: `write` fills a fresh file beside it (given its path; it may
/// create it anew, as a library's own writer does), which is then flushed to disk and renamed
/// over `target`. On any failure the fresh file is removed and `target` is untouched. A replaced
/// file keeps its mode; a new file gets 0644.
pub fn write_atomic<E: std::fmt::Display>(
    target: &Path,
    write: impl FnOnce(&Path) -> Result<(), E>,
) -> Result<(), FileError> {
    let tmp = temp_beside(target)?;
    let cleanup = |e: FileError| {
        let _ = std::fs::remove_file(&tmp);
        e
    };
    if let Err(e) = write(&tmp) {
        return Err(cleanup(FileError {
            file: target.display().to_string(),
            message: format!("cannot write: {e}"),
            refused: false,
        }));
    }
    let mode = std::fs::metadata(target).map_or(0o644, |m| m.mode() & 0o7777);
    let synced = File::options()
        .write(true)
        .open(&tmp)
        .and_then(|f| {
            use std::os::unix::fs::PermissionsExt;
            f.set_permissions(std::fs::Permissions::from_mode(mode))?;
            f.sync_all()
        })
        .map_err(|e| FileError::io(target, "cannot flush to disk", &e));
    synced.map_err(cleanup)?;
    std::fs::rename(&tmp, target)
        .map_err(|e| FileError::io(target, "cannot replace", &e))
        .map_err(cleanup)?;
    if let Some(dir) = target.parent().filter(|d| !d.as_os_str().is_empty()) {
        let _ = File::open(dir).and_then(|d| d.sync_all());
    }
    Ok(())
}

/// [`write_atomic`] through a buffered writer: `write` fills it, then the buffer is flushed
/// and checked, so an error of the last bytes (a full disk, a file-size limit) fails the write
/// too and the old `target` stays. (A `BufWriter` dropped unflushed drops its error: the
/// rename would then put a truncated file in place of the old one.)
pub fn write_atomic_buffered(
    target: &Path,
    write: impl FnOnce(&mut std::io::BufWriter<File>) -> std::io::Result<()>,
) -> Result<(), FileError> {
    write_atomic(target, |tmp| {
        let mut w = std::io::BufWriter::new(File::create(tmp)?);
        write(&mut w)?;
        w.into_inner()
            .map_err(std::io::IntoInnerError::into_error)?;
        Ok::<(), std::io::Error>(())
    })
}

/// [`write_atomic`] of bytes made in memory.
pub fn write_atomic_bytes(target: &Path, bytes: &[u8]) -> Result<(), FileError> {
    write_atomic(target, |tmp| std::fs::write(tmp, bytes))
}

/// A private folder for scratch files (mode 0700, made with `mkdtemp(3)` semantics: a fresh
/// name that did not exist, so nothing planted there is followed), removed with its contents
/// when dropped.
#[derive(Debug)]
pub struct ScratchDir {
    path: PathBuf,
}

impl ScratchDir {
    /// Makes `rwsim-<what>-XXXXXX` in the system's temporary folder.
    pub fn new(what: &str) -> Result<Self, FileError> {
        let base = std::env::temp_dir();
        let template = base.join(format!("rwsim-{what}-XXXXXX"));
        let mut bytes = std::os::unix::ffi::OsStrExt::as_bytes(template.as_os_str()).to_vec();
        bytes.push(0);
        // SAFETY: `bytes` is a NUL-terminated, writable buffer ending in "XXXXXX", as
        // mkdtemp(3) requires; it only rewrites those six bytes.
        let made = unsafe { libc::mkdtemp(bytes.as_mut_ptr().cast()) };
        if made.is_null() {
            return Err(FileError::io(
                &template,
                "cannot make a private temporary folder",
                &std::io::Error::last_os_error(),
            ));
        }
        bytes.pop();
        let path =
            PathBuf::from(<std::ffi::OsStr as std::os::unix::ffi::OsStrExt>::from_bytes(&bytes));
        Ok(Self { path })
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for ScratchDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.path);
    }
}

/// Why a path does not stay inside its folder.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum OutsideFolder {
    /// No name at all.
    #[error("an empty path")]
    Empty,
    /// A `..` component.
    #[error("\"{0}\" leaves its folder (..)")]
    Parent(String),
    /// A root or a prefix.
    #[error("\"{0}\" is absolute")]
    Absolute(String),
}

/// A relative path that stays inside its folder: no root, no `..`, no empty name.
pub(crate) fn inside_folder(path: &str) -> Result<&Path, OutsideFolder> {
    let p = Path::new(path);
    if path.is_empty() {
        return Err(OutsideFolder::Empty);
    }
    for c in p.components() {
        match c {
            std::path::Component::Normal(_) | std::path::Component::CurDir => {}
            std::path::Component::ParentDir => return Err(OutsideFolder::Parent(path.into())),
            _ => return Err(OutsideFolder::Absolute(path.into())),
        }
    }
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir() -> ScratchDir {
        ScratchDir::new("files-test").unwrap()
    }

    #[test]
    fn a_fifo_is_refused_without_blocking() {
        let d = dir();
        let fifo = d.path().join("f");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        // SAFETY: a valid NUL-terminated path.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        let e = read_input(&fifo, 10).unwrap_err();
        assert!(e.message.contains("FIFO"), "{e}");
        let e = read_input(&d.path().join("missing"), 10).unwrap_err();
        assert!(e.message.contains("does not exist"), "{e}");
    }

    #[test]
    fn reads_are_bounded_and_text_must_be_utf8() {
        let d = dir();
        let p = d.path().join("a.csv");
        std::fs::write(&p, b"12345").unwrap();
        assert_eq!(read_input(&p, 5).unwrap(), b"12345");
        assert!(read_input(&p, 4).unwrap_err().message.contains("at most 4"));
        std::fs::write(&p, b"ok\xff").unwrap();
        let e = read_input_text(&p, 10).unwrap_err();
        assert!(e.message.contains("offset 2"), "{e}");
    }

    #[test]
    fn outputs_never_replace_inputs_links_other_kinds_or_each_other() {
        let d = dir();
        let s = d.path().join("s.toml");
        std::fs::write(&s, "preload_n = 1e-3\n").unwrap();
        // An input, also by another name.
        let other_name = d.path().join(".").join("s.toml");
        assert!(check_output(&other_name, Kind::Csv, &[&s]).is_err());
        // A file of another kind.
        let notes = d.path().join("notes.txt");
        std::fs::write(&notes, "mine").unwrap();
        let e = check_output(&notes, Kind::Mcap, &[]).unwrap_err();
        assert!(e.message.contains("not an MCAP recording"), "{e}");
        assert!(check_output(&s, Kind::Wav, &[]).is_err());
        // A link.
        let link = d.path().join("p.png");
        std::os::unix::fs::symlink(&notes, &link).unwrap();
        assert!(check_output(&link, Kind::Png, &[]).unwrap_err().refused);
        // A new file, an empty one and one of the same kind are fine.
        assert!(check_output(&d.path().join("new.svg"), Kind::Svg, &[]).is_ok());
        let csv = d.path().join("t.csv");
        std::fs::write(&csv, "a,b\n").unwrap();
        assert!(check_output(&csv, Kind::Csv, &[]).is_ok());
        // A command run twice replaces its own output whatever its name; a comment line or
        // prose with commas is no CSV header.
        let own = d.path().join("out.txt");
        std::fs::write(&own, "f_hz,l_eq_max_db@500\n1,2\n").unwrap();
        assert!(check_output(&own, Kind::Csv, &[]).is_ok());
        std::fs::write(&own, "# notes, mine\npreload_n = 1e-3\n").unwrap();
        assert!(check_output(&own, Kind::Csv, &[]).is_err());
        std::fs::write(&own, "<svg width=\"1\">").unwrap();
        assert!(check_output(&own, Kind::Svg, &[]).is_ok());
        assert!(check_output(&notes, Kind::Json, &[]).is_err());
        // Two outputs on one path.
        let a = d.path().join("x.mcap");
        let b = d.path().join("./x.mcap");
        let e = check_outputs(&[(&a, Kind::Mcap), (&b, Kind::Wav)], &[]).unwrap_err();
        assert!(e.message.contains("two outputs"), "{e}");
    }

    #[test]
    fn an_atomic_write_replaces_whole_or_not_at_all() {
        let d = dir();
        let p = d.path().join("t.csv");
        std::fs::write(&p, "old").unwrap();
        let failed = write_atomic(&p, |tmp| {
            std::fs::write(tmp, "half")?;
            Err::<(), _>(std::io::Error::other("disk full"))
        });
        assert!(failed.unwrap_err().message.contains("disk full"));
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
        write_atomic_bytes(&p, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
        // No temporary file is left beside it.
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
    }

    #[test]
    fn scratch_folders_are_private_fresh_and_removed() {
        let a = dir();
        let b = dir();
        assert_ne!(a.path(), b.path());
        let mode = std::fs::metadata(a.path()).unwrap().mode() & 0o777;
        assert_eq!(mode, 0o700);
        let kept = a.path().to_path_buf();
        drop(a);
        assert!(!kept.exists());
    }

    #[test]
    fn attached_paths_must_stay_inside_their_folder() {
        assert!(inside_folder("sounds/speech.wav").is_ok());
        assert!(inside_folder("/etc/passwd")
            .unwrap_err()
            .to_string()
            .contains("absolute"));
        assert!(inside_folder("../x.wav")
            .unwrap_err()
            .to_string()
            .contains(".."));
        assert!(inside_folder("a/../../x.wav").is_err());
        assert!(inside_folder("").is_err());
    }
}
