//! Library errors as Python exceptions, and the panic guard at the boundary.

use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::panic::{catch_unwind, AssertUnwindSafe};

pyo3::create_exception!(
    omnisynth,
    TableError,
    PyOSError,
    "A table file is missing, unreadable, corrupt, of an unsupported format version, \
     or a shard that must be merged first; or an output path is not one a table may \
     replace (a symbolic link, directory, FIFO, device or read-only file). A subclass of OSError; `errno` and `filename` \
     are set when the cause was an operating-system error."
);

/// Where in a batch an error happened (`None` for single-pose calls).
pub type Row = Option<usize>;

/// The prefix that names a batch row.
fn row_prefix(row: Row) -> String {
    row.map(|i| format!("row {i}: ")).unwrap_or_default()
}

/// Map a library error to its Python exception: `ValueError` for bad poses and
/// arguments, `TableError` for table files (also an output path a table must
/// not replace), `RuntimeError` for solver failures.
pub fn lib_err(e: omnisynth::Error, row: Row) -> PyErr {
    use omnisynth::Error as E;
    let msg = format!("{}{e}", row_prefix(row));
    match e {
        E::NonFinite { .. }
        | E::TooFar { .. }
        | E::InvalidArgument { .. }
        | E::InvalidLayout(_)
        | E::LayoutMismatch { .. } => PyValueError::new_err(msg),
        E::InvalidTable { .. }
        | E::UnsupportedVersion { .. }
        | E::IsShard { .. }
        | E::IncompleteTable { .. }
        | E::NoSpace { .. }
        | E::OutputRefused { .. } => TableError::new_err(msg),
        E::Io { path, source } => table_io_err(msg, &path, &source, row),
        _ => PyRuntimeError::new_err(msg),
    }
}

/// A `TableError` for an I/O failure: with the OS error number, its text and
/// the file name as `OSError(errno, strerror, filename)` has them when the
/// system gave a number (`[Errno 2] No such file or directory: 'x.omt'`),
/// the library's message otherwise.
pub fn table_io_err(msg: String, path: &str, source: &std::io::Error, row: Row) -> PyErr {
    match source.raw_os_error() {
        Some(n) => {
            let text = source.to_string();
            let suffix = format!(" (os error {n})");
            let text = text.strip_suffix(&suffix).unwrap_or(&text);
            TableError::new_err((n, format!("{}{text}", row_prefix(row)), path.to_string()))
        }
        None => TableError::new_err(msg),
    }
}

/// Run `f`, turning a Rust panic into `RuntimeError` so that no
/// `PanicException` ever reaches Python.
pub fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => Err(PyRuntimeError::new_err(format!(
            "internal error in omnisynth (please report the input): {}",
            panic_message(&*p)
        ))),
    }
}

/// [`guard`] for closures that return library results (usable without the GIL).
pub fn guard_lib<T>(f: impl FnOnce() -> omnisynth::Result<T>) -> Result<T, Failure> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(Failure::Lib(e)),
        Err(p) => Err(Failure::Panic(panic_message(&*p))),
    }
}

/// An error produced where no Python exception can be built (GIL released).
#[derive(Debug)]
pub enum Failure {
    /// A library error.
    Lib(omnisynth::Error),
    /// A panic, with its message.
    Panic(String),
}

impl Failure {
    /// The Python exception, naming the batch row if any.
    pub fn into_py(self, row: Row) -> PyErr {
        match self {
            Failure::Lib(e) => lib_err(e, row),
            Failure::Panic(m) => PyRuntimeError::new_err(format!(
                "{}internal error in omnisynth (please report the input): {m}",
                row_prefix(row)
            )),
        }
    }
}

impl From<omnisynth::Error> for Failure {
    fn from(e: omnisynth::Error) -> Failure {
        Failure::Lib(e)
    }
}

pub use omnisynth::internal::panic_message;
