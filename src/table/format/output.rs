//! Where a table file is written: which existing paths may be replaced, the
//! temporary file a writer fills before renaming it over the target, and the
//! removal of temporary files that dead writers left behind.
//!
//! Every table writer goes through here ([`write_atomic`](super::write_atomic),
//! and so `Built::write`, the CLI's `build` and `merge`, Python's
//! `build_table`); a writer that streams into its temporary file (or resumes
//! one) should too:
//!
//! * [`check_target`]: the target is a new path or an existing regular file
//!   that is writable and not a symbolic link; anything else (a directory,
//!   FIFO, socket, device node, symbolic link, read-only file) is refused
//!   with [`Error::OutputRefused`] and never replaced. An existing file's
//!   permission bits are returned, for the replacement to keep.
//! * [`temp_path`] / [`parse_temp_name`]: a writer of `DIR/NAME` with process
//!   id `PID` writes `DIR/.NAME.PID.N.tmp`, `N` a per-process counter.
//! * [`create_temp`]: the next such file of this process, created exclusively.
//! * [`remove_stale_temps`]: the temporary files of `DIR/NAME` whose process
//!   is gone (on Linux: `/proc/PID` does not exist; without `/proc`: not
//!   modified for [`STALE_TEMP_AGE`]), removed when a new write starts.
//!
//! A process id is only unique on one machine and in one PID namespace: two
//! machines writing the same target over a network file system, or two
//! containers with separate PID namespaces sharing a directory, may see each
//! other's live temporary files as stale. The policy is documented for users
//! in `crates/omnisynth-cli/README.md` (`build --out`).

use crate::error::{Error, OutputRefusal, Result};
use std::ffi::{OsStr, OsString};
use std::fs::{File, Permissions};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, SystemTime};

/// Without a process table to ask (no `/proc`), a temporary file not
/// modified for this long counts as left by a dead writer.
pub const STALE_TEMP_AGE: Duration = Duration::from_secs(24 * 60 * 60);

/// The suffix of every temporary table file.
const TEMP_SUFFIX: &str = ".tmp";

/// The per-process counter of temporary files (the `N` of [`temp_path`]).
static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

fn io_err(path: &Path, source: std::io::Error) -> Error {
    Error::Io { path: path.display().to_string(), source }
}

/// The directory and file name of a target path (`.` for a bare name).
/// Errors: [`Error::Io`] (`InvalidInput`) when the path has no file name.
pub fn split_target(path: &Path) -> Result<(PathBuf, OsString)> {
    let name = path.file_name().ok_or_else(|| {
        io_err(
            path,
            std::io::Error::new(std::io::ErrorKind::InvalidInput, "table path has no file name"),
        )
    })?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok((dir, name.to_os_string()))
}

/// Whether `path` may be written: `Ok(None)` for a path where nothing
/// exists, `Ok(Some(permissions))` for a writable regular file (which the
/// replacement keeps), [`Error::OutputRefused`] for anything else, or
/// [`Error::Io`] when the path cannot be examined.
pub fn check_target(path: &Path) -> Result<Option<Permissions>> {
    let refuse = |kind| Error::OutputRefused { path: path.display().to_string(), kind };
    let meta = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(io_err(path, e)),
    };
    let ft = meta.file_type();
    if ft.is_symlink() {
        return Err(refuse(OutputRefusal::Symlink));
    }
    if ft.is_dir() {
        return Err(refuse(OutputRefusal::Directory));
    }
    if !ft.is_file() {
        return Err(refuse(special_kind(&ft)));
    }
    if meta.permissions().readonly() {
        return Err(refuse(OutputRefusal::ReadOnly { mode: mode_bits(&meta.permissions()) }));
    }
    Ok(Some(meta.permissions()))
}

/// What kind of special file (neither regular file, directory nor link) `ft` is.
#[cfg(unix)]
fn special_kind(ft: &std::fs::FileType) -> OutputRefusal {
    use std::os::unix::fs::FileTypeExt;
    if ft.is_fifo() {
        OutputRefusal::Fifo
    } else if ft.is_socket() {
        OutputRefusal::Socket
    } else if ft.is_char_device() {
        OutputRefusal::CharDevice
    } else if ft.is_block_device() {
        OutputRefusal::BlockDevice
    } else {
        OutputRefusal::NotRegular
    }
}

/// What kind of special file `ft` is (no finer kinds off Unix).
#[cfg(not(unix))]
fn special_kind(_: &std::fs::FileType) -> OutputRefusal {
    OutputRefusal::NotRegular
}

/// The permission bits of `p` (`0o777` part on Unix; 0o444 or 0o666 elsewhere).
fn mode_bits(p: &Permissions) -> u32 {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        p.mode() & 0o7777
    }
    #[cfg(not(unix))]
    {
        if p.readonly() {
            0o444
        } else {
            0o666
        }
    }
}

/// The temporary file of the writer with process id `pid` and counter `n`
/// for the target `dir/name`: `dir/.name.pid.n.tmp`.
#[must_use]
pub fn temp_path(dir: &Path, name: &OsStr, pid: u32, n: u64) -> PathBuf {
    let mut file = OsString::from(".");
    file.push(name);
    file.push(format!(".{pid}.{n}{TEMP_SUFFIX}"));
    dir.join(file)
}

/// The `(pid, n)` of a temporary file name of target `name` ([`temp_path`]),
/// or `None` when `file` is not one.
#[must_use]
pub fn parse_temp_name(file: &OsStr, name: &OsStr) -> Option<(u32, u64)> {
    let file = file.to_str()?;
    let name = name.to_str()?;
    let rest = file.strip_prefix('.')?.strip_prefix(name)?.strip_prefix('.')?;
    let rest = rest.strip_suffix(TEMP_SUFFIX)?;
    let (pid, n) = rest.split_once('.')?;
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    if !digits(pid) || !digits(n) {
        return None;
    }
    Some((pid.parse().ok()?, n.parse().ok()?))
}

/// How many counter values [`create_temp`] tries past names that exist.
const TEMP_ATTEMPTS: u32 = 64;

/// Create this process's next temporary file for the target `dir/name`,
/// exclusively: a file of that name that exists (left by an earlier process
/// that had this process id) is never reused; the next counter value is
/// tried instead. Errors: [`Error::Io`] with the temporary file's path.
pub fn create_temp(dir: &Path, name: &OsStr) -> Result<(PathBuf, File)> {
    let mut attempt = 0;
    loop {
        let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
        let tmp = temp_path(dir, name, std::process::id(), n);
        match File::options().write(true).create_new(true).open(&tmp) {
            Ok(file) => return Ok((tmp, file)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && attempt < TEMP_ATTEMPTS => {
                attempt += 1;
            }
            Err(e) => return Err(io_err(&tmp, e)),
        }
    }
}

/// Whether the process `pid` may still be running: `Some(false)` when the
/// process table says it is gone, `None` where there is no process table to
/// ask (no `/proc`).
fn process_alive(pid: u32) -> Option<bool> {
    let proc = Path::new("/proc");
    if !cfg!(target_os = "linux") || !proc.join("self").exists() {
        return None;
    }
    Some(pid == std::process::id() || proc.join(pid.to_string()).exists())
}

/// Whether the temporary file `path` of process `pid` was left by a writer
/// that is gone: its process is not running (Linux), or, where that cannot
/// be asked, it has not been modified for [`STALE_TEMP_AGE`].
fn is_stale(path: &Path, pid: u32) -> bool {
    match process_alive(pid) {
        Some(alive) => !alive,
        None => std::fs::symlink_metadata(path)
            .and_then(|m| m.modified())
            .ok()
            .and_then(|t| SystemTime::now().duration_since(t).ok())
            .is_some_and(|age| age >= STALE_TEMP_AGE),
    }
}

/// Remove the temporary files of the target `path` ([`temp_path`], in its
/// directory) left by writers that are gone (see the module doc); returns the
/// files removed. Best effort: a directory that cannot be listed, or a file
/// that cannot be removed, is left as it is. Only regular files are removed.
pub fn remove_stale_temps(path: &Path) -> Vec<PathBuf> {
    let Ok((dir, name)) = split_target(path) else { return Vec::new() };
    let Ok(entries) = std::fs::read_dir(&dir) else { return Vec::new() };
    let mut removed = Vec::new();
    for entry in entries.flatten() {
        let file = entry.file_name();
        let Some((pid, _)) = parse_temp_name(&file, &name) else { continue };
        let tmp = entry.path();
        let regular = entry.file_type().is_ok_and(|t| t.is_file());
        if regular && is_stale(&tmp, pid) && std::fs::remove_file(&tmp).is_ok() {
            removed.push(tmp);
        }
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temp_names_round_trip() {
        let p = temp_path(Path::new("d"), OsStr::new("t.omt"), 4242, 7);
        assert_eq!(p, Path::new("d/.t.omt.4242.7.tmp"));
        let file = p.file_name().unwrap();
        assert_eq!(parse_temp_name(file, OsStr::new("t.omt")), Some((4242, 7)));
        assert_eq!(parse_temp_name(file, OsStr::new("t.om")), None);
        assert_eq!(parse_temp_name(file, OsStr::new("u.omt")), None);
        for bad in
            [".t.omt.12.tmp", ".t.omt.a.1.tmp", ".t.omt.1..tmp", "t.omt.1.2.tmp", ".t.omt.1.2"]
        {
            assert_eq!(parse_temp_name(OsStr::new(bad), OsStr::new("t.omt")), None, "{bad}");
        }
    }

    /// Names left by an earlier process with this process id are skipped,
    /// not reused and not an error.
    #[test]
    fn temporaries_skip_names_that_exist() {
        let d = std::env::temp_dir().join(format!("omnisynth-temp-skip-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        let name = OsStr::new("t.omt");
        let next = TEMP_COUNTER.load(Ordering::Relaxed);
        let taken: Vec<PathBuf> =
            (next..next + 3).map(|n| temp_path(&d, name, std::process::id(), n)).collect();
        for t in &taken {
            std::fs::write(t, b"old").unwrap();
        }
        let (tmp, _file) = create_temp(&d, name).unwrap();
        assert!(!taken.contains(&tmp), "{tmp:?}");
        for t in &taken {
            assert_eq!(std::fs::read(t).unwrap(), b"old");
        }
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn split_targets() {
        assert_eq!(split_target(Path::new("t.omt")).unwrap(), (".".into(), "t.omt".into()));
        assert_eq!(split_target(Path::new("a/b/t.omt")).unwrap(), ("a/b".into(), "t.omt".into()));
        assert!(matches!(split_target(Path::new("/")), Err(Error::Io { .. })));
    }
}
