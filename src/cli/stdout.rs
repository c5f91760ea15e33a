//! Standard output, written so that it never panics and never hides an error: every report of
//! every subcommand goes through [`write`] (the `outln!` and `out!` macros).
//!
//! - **A write error** (a full disk, `/dev/full`, EIO): the first one is kept, nothing more is
//!   written to stdout, the command finishes its other outputs, and `main` then exits 1 with one
//!   line on stderr naming standard output and the OS error ([`error`]).
//! - **A closed pipe** (`rwsim freq x.toml --json | head -1`): the reader wanted no more, which
//!   is no failure. The rest of the report is dropped, the command still writes its files and
//!   exits with its own status, quietly: 0 when everything else succeeded. This is ripgrep's
//!   convention (exit 0, no message on a broken pipe) rather than the coreutils' death by
//!   SIGPIPE (141), which would kill the process in the middle of writing a recording or a CSV
//!   and make the status depend on how much of the report the pipe's buffer happened to take.
//!   SIGPIPE therefore keeps Rust's default disposition (ignored), and EPIPE is handled here.
use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

/// Set once stdout is found closed (EPIPE) or broken: nothing more is written.
static STOPPED: AtomicBool = AtomicBool::new(false);

/// The first write error on stdout other than a closed pipe.
static ERROR: Mutex<Option<String>> = Mutex::new(None);

/// Writes `text` to stdout and flushes it. A closed pipe stops all further output quietly; any
/// other error is kept for [`error`] and stops further output too.
pub fn write(text: &str) {
    if STOPPED.load(Ordering::SeqCst) {
        return;
    }
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        STOPPED.store(true, Ordering::SeqCst);
        if e.kind() != std::io::ErrorKind::BrokenPipe {
            let mut first = ERROR.lock().unwrap_or_else(|p| p.into_inner());
            first.get_or_insert_with(|| e.to_string());
        }
    }
}

/// The first write error on stdout (not a closed pipe), as `main` reports it.
pub fn error() -> Option<String> {
    ERROR.lock().unwrap_or_else(|p| p.into_inner()).clone()
}

/// Whether `e` is a closed pipe: what clap's own help and version printing may meet.
pub fn is_closed_pipe(e: &std::io::Error) -> bool {
    e.kind() == std::io::ErrorKind::BrokenPipe
}

/// Prints a line on stdout through [`write`] (in place of `outln!`, which panics on a write
/// error).
macro_rules! outln {
    () => {
        $crate::cli::stdout::write("\n")
    };
    ($($arg:tt)*) => {
        $crate::cli::stdout::write(&format!("{}\n", format_args!($($arg)*)))
    };
}

/// Prints on stdout through [`write`] (in place of `out!`).
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::cli::stdout::write(&format!($($arg)*))
    };
}
