//! The library's error type.

use std::fmt::{Display, LowerExp};
use thiserror::Error;

/// Everything that can go wrong in omnisynth's library calls.
///
/// Variants carry the values a caller may branch on; their `Display` text is a
/// complete sentence fragment suitable for an `error:` line. New variants may
/// be added in minor releases.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Error {
    /// A pose coordinate was NaN or infinite.
    #[error("pose coordinate `{name}` is not finite ({value})")]
    NonFinite {
        /// Which coordinate (`x`, `y` or `theta`, possibly prefixed by the pose).
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The goal is farther from the start than the solver supports.
    #[error(
        "goal distance {} exceeds the solver's limit of {} model units",
        fmt_num(*distance),
        fmt_num(*limit)
    )]
    TooFar {
        /// Distance from start to goal (model units).
        distance: f64,
        /// The limit, [`MAX_DISTANCE`](crate::MAX_DISTANCE).
        limit: f64,
    },
    /// A parameter (grid size, shard, robot dimension, backend name, …) was
    /// outside the range the operation supports.
    #[error("{message}")]
    InvalidArgument {
        /// The parameter, e.g. `"extent"`, `"xy_cells"`, `"shard"`, `"wheel_distance"`.
        name: &'static str,
        /// What is wrong with it, as a full message.
        message: String,
    },
    /// No candidate family reached the goal (a solver bug: please report the goal).
    #[error(
        "no trajectory found to goal ({}, {}, {}); please report this goal",
        fmt_num(*x),
        fmt_num(*y),
        fmt_num(*theta)
    )]
    NoSolution {
        /// Goal x.
        x: f64,
        /// Goal y.
        y: f64,
        /// Goal heading.
        theta: f64,
    },
    /// A table file (or table bytes) is malformed: bad magic, checksum,
    /// truncation, invalid header or records.
    #[error("{}table file: {message}", path_prefix(path))]
    InvalidTable {
        /// The file, when the table came from one.
        path: Option<String>,
        /// The first problem found.
        message: String,
    },
    /// A table file of a format version this build does not read.
    #[error(
        "{}table file: format version {found} not supported (this build reads versions 1 to {supported})",
        path_prefix(path)
    )]
    UnsupportedVersion {
        /// The file, when the table came from one.
        path: Option<String>,
        /// The version in the file.
        found: u32,
        /// The newest version this build reads and writes (it reads every
        /// version from 1 up).
        supported: u32,
    },
    /// The table is one shard of a larger grid; lookups need the whole grid
    /// (merge the shards first: docs/format.md).
    #[error(
        "table is a shard (nodes {first_node}..{} of {total}); merge all shards into one table before lookups",
        first_node + node_count
    )]
    IsShard {
        /// First node the shard holds.
        first_node: u64,
        /// How many nodes it holds.
        node_count: u64,
        /// Nodes in the whole grid.
        total: u64,
    },
    /// A table [`Backend`](crate::table::Backend) failed (no GPU adapter,
    /// a device error, a build without GPU support).
    #[error("{message}")]
    Backend {
        /// The backend, e.g. `"gpu"`.
        backend: String,
        /// What went wrong, as a full message.
        message: String,
    },
    /// A table file was not written because the output path holds something
    /// a table must not replace (see [`OutputRefusal`]); the path is left as
    /// it was.
    #[error("{path}: {kind}")]
    OutputRefused {
        /// The output path.
        path: String,
        /// What is there.
        kind: OutputRefusal,
    },
    /// A table file that a build is still writing, or that an interrupted
    /// build left behind: it is not a table until the build finishes
    /// (docs/format.md, "Partial files").
    #[error(
        "{}incomplete table file: a build that has not finished wrote it (it was interrupted, or is still running); rerun the same build command with --resume to finish it, or delete it",
        path_prefix(path)
    )]
    IncompleteTable {
        /// The file, when the table came from one.
        path: Option<String>,
    },
    /// A table file does not fit in the free space of its file system
    /// (checked before a build starts, and reported when the disk fills up
    /// during one: the build's work so far is kept for `--resume`).
    #[error(
        "{path}: not enough disk space: the table file needs {} more and the file system has {} free ({needed} bytes needed, {available} free); free some space and rerun (a build that was started resumes with --resume), or write the table elsewhere",
        fmt_bytes(*needed),
        fmt_bytes(*available)
    )]
    NoSpace {
        /// The file being written.
        path: String,
        /// Bytes the file still needs.
        needed: u64,
        /// Bytes free on its file system.
        available: u64,
    },
    /// A table was asked about a wheel layout other than its own
    /// ([`Table::check_layout`](crate::table::Table::check_layout)).
    #[error("the table is for the layout {table}, not {given}")]
    LayoutMismatch {
        /// The table's layout.
        table: String,
        /// The layout asked about.
        given: String,
    },
    /// A wheel layout is not valid (too few or too many wheels, a row that is
    /// not finite or zero, rows that leave some twist unbounded).
    #[error("invalid wheel layout: {0}")]
    InvalidLayout(LayoutError),
    /// An I/O error, with the path involved.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
}

/// Why an output path was refused ([`Error::OutputRefused`]): a table is
/// written only to a new path or over a writable regular file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum OutputRefusal {
    /// A symbolic link (neither it nor its target is replaced).
    #[error("it is a symbolic link; refusing to replace it (give the link's target, or remove the link first)")]
    Symlink,
    /// A directory.
    #[error("it is a directory; refusing to replace it")]
    Directory,
    /// A named pipe.
    #[error("it is a named pipe (FIFO), not a regular file; refusing to replace it")]
    Fifo,
    /// A Unix socket.
    #[error("it is a socket, not a regular file; refusing to replace it")]
    Socket,
    /// A character device node.
    #[error("it is a character device, not a regular file; refusing to replace it")]
    CharDevice,
    /// A block device node.
    #[error("it is a block device, not a regular file; refusing to replace it")]
    BlockDevice,
    /// Another kind of file that is not a regular file.
    #[error("it is not a regular file; refusing to replace it")]
    NotRegular,
    /// A regular file without write permission.
    #[error("it is read-only (mode {mode:04o}); refusing to replace it (make it writable, or remove it first)")]
    ReadOnly {
        /// Its permission bits.
        mode: u32,
    },
}

/// A number for a message: as Rust writes it (the shortest decimal that reads
/// back to the same value) between 1e-4 and 1e9 in magnitude, in exponent
/// form (`1e300`, `-2.5e-7`, also shortest) beyond, `0` for both zeros. Never
/// hundreds of digits, and two different values never print the same.
#[must_use]
pub fn fmt_num<T: Copy + Into<f64> + Display + LowerExp>(v: T) -> String {
    let x: f64 = v.into();
    if x == 0.0 {
        "0".into()
    } else if !x.is_finite() || (1e-4..1e9).contains(&x.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// A byte count for a message, in decimal units: `512 B`, `6.8 MB`, `16.0 GB`.
#[must_use]
pub fn fmt_bytes(b: u64) -> String {
    const UNITS: [&str; 5] = ["kB", "MB", "GB", "TB", "PB"];
    if b < 1000 {
        return format!("{b} B");
    }
    let mut v = b as f64 / 1000.0;
    let mut u = 0;
    while v >= 999.95 && u + 1 < UNITS.len() {
        v /= 1000.0;
        u += 1;
    }
    format!("{v:.1} {}", UNITS[u])
}

fn path_prefix(path: &Option<String>) -> String {
    path.as_ref().map(|p| format!("{p}: ")).unwrap_or_default()
}

impl Error {
    /// An [`Error::InvalidArgument`] for parameter `name`.
    pub(crate) fn invalid(name: &'static str, message: impl Into<String>) -> Error {
        Error::InvalidArgument { name, message: message.into() }
    }

    /// An [`Error::InvalidTable`] without a path (the reader adds it).
    pub(crate) fn table(message: impl Into<String>) -> Error {
        Error::InvalidTable { path: None, message: message.into() }
    }

    /// The same error with the table's file path attached (table errors only).
    pub(crate) fn with_path(self, p: &std::path::Path) -> Error {
        let p = Some(p.display().to_string());
        match self {
            Error::InvalidTable { path: None, message } => Error::InvalidTable { path: p, message },
            Error::UnsupportedVersion { path: None, found, supported } => {
                Error::UnsupportedVersion { path: p, found, supported }
            }
            Error::IncompleteTable { path: None } => Error::IncompleteTable { path: p },
            other => other,
        }
    }
}

/// The message of a caught panic's payload (`panic!` with a literal or a
/// formatted message; "unknown panic" otherwise), for the bindings and the
/// GPU crate, which turn panics into errors at their boundaries.
#[must_use]
pub fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "unknown panic".into())
}

/// Result alias.
pub type Result<T, E = Error> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_distinct() {
        assert_eq!(fmt_num(1e300), "1e300");
        assert_eq!(fmt_num(-1e-300), "-1e-300");
        assert_eq!(fmt_num(0.5), "0.5");
        assert_eq!(fmt_num(-0.0), "0");
        assert_eq!(fmt_num(1e6), "1000000");
        assert_eq!(fmt_num(1_000_000.000_1), "1000000.0001");
        assert_eq!(fmt_num(f64::NAN), "NaN");
        assert_eq!(fmt_num(f64::NEG_INFINITY), "-inf");
        assert_eq!(fmt_num(-3.0e38_f32), "-3e38");
        assert_eq!(fmt_num(0.1_f32), "0.1");
        assert_eq!(fmt_num(f64::MIN_POSITIVE), "2.2250738585072014e-308");
    }

    /// A distance just beyond the limit does not read as equal to it, and
    /// huge values stay short.
    #[test]
    fn too_far_reads_as_beyond() {
        let e = Error::TooFar { distance: 1_000_000.000_1, limit: 1e6 };
        assert_eq!(
            e.to_string(),
            "goal distance 1000000.0001 exceeds the solver's limit of 1000000 model units"
        );
        let e = Error::NoSolution { x: 1e300, y: -1e-300, theta: 0.5 };
        assert_eq!(
            e.to_string(),
            "no trajectory found to goal (1e300, -1e-300, 0.5); please report this goal"
        );
    }

    #[test]
    fn byte_counts_read_short() {
        assert_eq!(fmt_bytes(0), "0 B");
        assert_eq!(fmt_bytes(999), "999 B");
        assert_eq!(fmt_bytes(6_848_576), "6.8 MB");
        assert_eq!(fmt_bytes(16_000_000_000), "16.0 GB");
        assert_eq!(fmt_bytes(999_960), "1.0 MB");
        assert_eq!(fmt_bytes(u64::MAX), "18446.7 PB");
    }

    #[test]
    fn table_errors_name_their_file() {
        let e = Error::table("bad magic").with_path(std::path::Path::new("/x/t.omt"));
        assert_eq!(e.to_string(), "/x/t.omt: table file: bad magic");
        let e = Error::UnsupportedVersion { path: None, found: 3, supported: 2 };
        assert_eq!(
            e.to_string(),
            "table file: format version 3 not supported (this build reads versions 1 to 2)"
        );
    }
}

/// Why a set of wheel rows is not a layout ([`Error::InvalidLayout`]).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LayoutError {
    /// Fewer wheels than a layout needs (`omnisynth::MIN_WHEELS`).
    #[error("a layout needs at least {min} wheels, got {wheels}")]
    TooFewWheels {
        /// How many were given.
        wheels: usize,
        /// The least a layout may have.
        min: usize,
    },
    /// More wheels than a layout may have (`omnisynth::MAX_WHEELS`).
    #[error("a layout has at most {max} wheels, got {wheels}")]
    TooManyWheels {
        /// How many were given.
        wheels: usize,
        /// The most a layout may have.
        max: usize,
    },
    /// A row entry or a wheel angle is NaN or infinite.
    #[error("wheel {wheel}: entry {entry} is not finite ({value})")]
    NonFinite {
        /// The wheel (1-based).
        wheel: usize,
        /// Which entry (`ux`, `uy`, `omega`, or a parameter name).
        entry: &'static str,
        /// Its value.
        value: f64,
    },
    /// A wheel whose row is zero bounds nothing.
    #[error("wheel {wheel} has a zero row: it bounds no twist")]
    ZeroRow {
        /// The wheel (1-based).
        wheel: usize,
    },
    /// `M` has rank below 3: some twist is not bounded by any wheel, so the
    /// polytope of admissible twists is unbounded.
    #[error(
        "the wheel rows have rank {rank} < 3: the twist {direction:?} is not bounded by any wheel (the set of admissible twists is unbounded)"
    )]
    Unbounded {
        /// The rank found.
        rank: usize,
        /// A twist `(ux, uy, ω)` that no wheel bounds (unit length).
        direction: [f64; 3],
    },
    /// A geometric parameter is out of range (e.g. mecanum `a + b ≤ 0`).
    #[error("{name} = {value}: {why}")]
    BadParameter {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        why: &'static str,
    },
}

impl From<LayoutError> for Error {
    fn from(e: LayoutError) -> Error {
        Error::InvalidLayout(e)
    }
}
