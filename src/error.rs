//! The library's error type.

use thiserror::Error;

/// Everything that can go wrong in omnisynth's library calls.
#[derive(Debug, Error)]
pub enum Error {
    /// A pose coordinate was NaN or infinite.
    #[error("pose coordinate `{name}` is not finite ({value})")]
    NonFinite {
        /// Which coordinate.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// A value was out of the range the operation supports.
    #[error("{0}")]
    OutOfRange(String),
    /// No candidate family reached the goal (a solver bug: please report the goal).
    #[error("no trajectory found to goal ({x}, {y}, {theta}); please report this goal")]
    NoSolution {
        /// Goal x.
        x: f64,
        /// Goal y.
        y: f64,
        /// Goal heading.
        theta: f64,
    },
    /// A table file is malformed.
    #[error("table file: {0}")]
    Table(String),
    /// An I/O error, with the path involved.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The GPU backend could not run.
    #[error("gpu: {0}")]
    Gpu(String),
}

/// Result alias.
pub type Result<T, E = Error> = std::result::Result<T, E>;
