//! Standard output for a command's answer: an answer that cannot be written
//! is an error (exit status 1 with one `error:` line), a closed pipe (`| head`)
//! a quiet failure (status 1, no message).
//!
//! A process started with its standard output closed (`omnisynth solve … >&-`)
//! would otherwise lose its answer silently: the Rust runtime reopens a closed
//! descriptor 1 on `/dev/null` before `main`, so every write "succeeds". On
//! Linux a constructor in `.init_array` (which the C runtime runs before the
//! Rust runtime's `main`) records whether descriptor 1 was open at exec;
//! [`answer_stdout`] refuses to hand out a closed standard output. Elsewhere
//! the check is not made.

use anyhow::{anyhow, Result};
use std::io::{self, Write};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

/// Whether descriptor 1 was closed when the process started.
static STDOUT_CLOSED_AT_START: AtomicBool = AtomicBool::new(false);

/// Run before the Rust runtime's start-up code (which reopens closed standard
/// descriptors on `/dev/null`).
#[cfg(target_os = "linux")]
#[used]
#[link_section = ".init_array"]
static RECORD_STDOUT_AT_START: extern "C" fn() = record_stdout_at_start;

/// Record whether descriptor 1 is open (see [`STDOUT_CLOSED_AT_START`]).
#[cfg(target_os = "linux")]
extern "C" fn record_stdout_at_start() {
    // SAFETY: `fcntl(1, F_GETFD)` only reads descriptor 1's flags; it fails
    // (EBADF) exactly when the descriptor is not open.
    let closed = unsafe { libc::fcntl(1, libc::F_GETFD) } == -1;
    STDOUT_CLOSED_AT_START.store(closed, Ordering::Relaxed);
}

/// Standard output, locked, for a command's answer; an error when the
/// process was started with it closed.
pub fn answer_stdout() -> io::Result<io::StdoutLock<'static>> {
    if STDOUT_CLOSED_AT_START.load(Ordering::Relaxed) {
        return Err(io::Error::other("standard output is closed; the answer was not written"));
    }
    Ok(io::stdout().lock())
}

/// The exit status for a failed write of the answer: a closed pipe is a
/// quiet failure, anything else an error naming the cause.
pub fn write_failure(e: io::Error) -> Result<ExitCode> {
    if e.kind() == io::ErrorKind::BrokenPipe {
        return Ok(ExitCode::FAILURE);
    }
    Err(anyhow!(e).context("writing to stdout"))
}

/// Write a command's answer with `write` on standard output, flush it, and
/// turn the outcome into an exit status (0, or as [`write_failure`]).
pub fn write_answer(
    write: impl FnOnce(&mut io::StdoutLock<'static>) -> io::Result<()>,
) -> Result<ExitCode> {
    let written = answer_stdout().and_then(|mut out| {
        write(&mut out)?;
        out.flush()
    });
    match written {
        Ok(()) => Ok(ExitCode::SUCCESS),
        Err(e) => write_failure(e),
    }
}
