//! The boundary: status codes, the thread-local last error, and the unwind
//! guard every entry point runs its body in.

use crate::*;
use std::cell::RefCell;
use std::ffi::CString;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// An error on its way to C: a status code and a message.
#[derive(Debug)]
pub(crate) struct Failure {
    pub(crate) code: c_int,
    pub(crate) message: String,
}

impl Failure {
    /// A failure with `code` and `message`.
    pub(crate) fn new(code: c_int, message: impl Into<String>) -> Failure {
        Failure { code, message: message.into() }
    }

    /// A NULL pointer passed for argument `name`.
    pub(crate) fn null(name: &str) -> Failure {
        Failure::new(OMNISYNTH_ERR_NULL, format!("argument `{name}` is NULL"))
    }

    /// The same failure with `context` prepended to its message.
    pub(crate) fn context(self, context: impl std::fmt::Display) -> Failure {
        Failure { code: self.code, message: format!("{context}: {}", self.message) }
    }
}

impl From<omnisynth::Error> for Failure {
    fn from(e: omnisynth::Error) -> Failure {
        use omnisynth::Error as E;
        let code = match &e {
            E::NonFinite { .. } => OMNISYNTH_ERR_NON_FINITE,
            E::TooFar { .. } => OMNISYNTH_ERR_TOO_FAR,
            E::InvalidArgument { .. } => OMNISYNTH_ERR_INVALID_ARGUMENT,
            E::NoSolution { .. } => OMNISYNTH_ERR_NO_SOLUTION,
            E::InvalidTable { .. } => OMNISYNTH_ERR_INVALID_TABLE,
            E::UnsupportedVersion { .. } => OMNISYNTH_ERR_UNSUPPORTED_VERSION,
            E::IsShard { .. } => OMNISYNTH_ERR_IS_SHARD,
            E::Io { .. } => OMNISYNTH_ERR_IO,
            E::InvalidLayout(_) => OMNISYNTH_ERR_INVALID_LAYOUT,
            _ => OMNISYNTH_ERR_OTHER,
        };
        Failure::new(code, e.to_string())
    }
}

/// Result of an entry point's body.
pub(crate) type Outcome<T = ()> = Result<T, Failure>;

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

/// Record `message` as this thread's last error (interior NULs become spaces).
pub(crate) fn set_last_error(message: &str) {
    let c = CString::new(message.replace('\0', " ")).unwrap_or_default();
    // `try_with`: during thread teardown the slot may be gone; then there is
    // nobody left to read the message.
    let _ = LAST_ERROR.try_with(|slot| *slot.borrow_mut() = c);
}

/// The text of a caught panic payload.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    let what = omnisynth::internal::panic_message(payload);
    format!("internal error (Rust panic caught at the C boundary): {what}")
}

/// Run `body`, catching unwinds; on failure record the message and return its code.
pub(crate) fn status(body: impl FnOnce() -> Outcome) -> c_int {
    match run(body) {
        Ok(()) => OMNISYNTH_OK,
        Err(code) => code,
    }
}

/// Run `body`, catching unwinds; on failure record the message and return `Err(code)`.
pub(crate) fn run<T>(body: impl FnOnce() -> Outcome<T>) -> Result<T, c_int> {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(f)) => {
            set_last_error(&f.message);
            Err(f.code)
        }
        Err(payload) => {
            set_last_error(&panic_message(payload.as_ref()));
            Err(OMNISYNTH_ERR_PANIC)
        }
    }
}

/// Run `body` for an entry point that returns a plain value, `fallback` on failure.
pub(crate) fn or<T: Copy>(body: impl FnOnce() -> Outcome<T>, fallback: T) -> T {
    run(body).unwrap_or(fallback)
}

/// Reference to `*p`, or a NULL failure naming `name`.
///
/// # Safety
/// `p` is NULL or points to a valid, live `T`.
pub(crate) unsafe fn deref<'a, T>(p: *const T, name: &str) -> Outcome<&'a T> {
    // SAFETY: the caller guarantees `p` is NULL or valid; NULL is handled.
    unsafe { p.as_ref() }.ok_or_else(|| Failure::null(name))
}

/// The message of the last failed call on the calling thread.
///
/// The string is owned by the library and stays valid until the next failing
/// call on the same thread; successful calls leave it unchanged. It is the
/// empty string before the first failure. Never NULL.
#[no_mangle]
pub extern "C" fn omnisynth_last_error() -> *const c_char {
    let p = catch_unwind(|| LAST_ERROR.try_with(|slot| slot.borrow().as_ptr()).ok());
    match p {
        Ok(Some(p)) => p,
        _ => c"".as_ptr(),
    }
}

/// A static, human-readable name of a status code, e.g. `"OMNISYNTH_ERR_NULL"`
/// (`"unknown status"` for codes this build does not define). Never NULL.
#[no_mangle]
pub extern "C" fn omnisynth_status_string(status: c_int) -> *const c_char {
    let s: &std::ffi::CStr = match status {
        OMNISYNTH_OK => c"OMNISYNTH_OK",
        OMNISYNTH_ERR_NULL => c"OMNISYNTH_ERR_NULL",
        OMNISYNTH_ERR_NON_FINITE => c"OMNISYNTH_ERR_NON_FINITE",
        OMNISYNTH_ERR_TOO_FAR => c"OMNISYNTH_ERR_TOO_FAR",
        OMNISYNTH_ERR_INVALID_ARGUMENT => c"OMNISYNTH_ERR_INVALID_ARGUMENT",
        OMNISYNTH_ERR_NO_SOLUTION => c"OMNISYNTH_ERR_NO_SOLUTION",
        OMNISYNTH_ERR_INVALID_TABLE => c"OMNISYNTH_ERR_INVALID_TABLE",
        OMNISYNTH_ERR_UNSUPPORTED_VERSION => c"OMNISYNTH_ERR_UNSUPPORTED_VERSION",
        OMNISYNTH_ERR_IS_SHARD => c"OMNISYNTH_ERR_IS_SHARD",
        OMNISYNTH_ERR_IO => c"OMNISYNTH_ERR_IO",
        OMNISYNTH_ERR_BUFFER_TOO_SMALL => c"OMNISYNTH_ERR_BUFFER_TOO_SMALL",
        OMNISYNTH_ERR_PANIC => c"OMNISYNTH_ERR_PANIC",
        OMNISYNTH_ERR_OTHER => c"OMNISYNTH_ERR_OTHER",
        OMNISYNTH_ERR_INVALID_LAYOUT => c"OMNISYNTH_ERR_INVALID_LAYOUT",
        _ => c"unknown status",
    };
    s.as_ptr()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CStr;

    fn last() -> String {
        // SAFETY: omnisynth_last_error never returns NULL and the string lives
        // until the next failure on this thread.
        unsafe { CStr::from_ptr(omnisynth_last_error()) }.to_string_lossy().into_owned()
    }

    #[test]
    fn a_panic_becomes_a_status_and_a_message() {
        let code = status(|| panic!("boom {}", 7));
        assert_eq!(code, OMNISYNTH_ERR_PANIC);
        assert!(last().contains("boom 7"), "{}", last());
        assert_eq!(or(|| -> Outcome<f64> { panic!("static str") }, -1.0), -1.0);
        assert!(last().contains("static str"));
    }

    #[test]
    fn failures_set_the_message_and_successes_keep_it() {
        assert_eq!(status(|| Err(Failure::null("out"))), OMNISYNTH_ERR_NULL);
        assert_eq!(last(), "argument `out` is NULL");
        assert_eq!(status(|| Ok(())), OMNISYNTH_OK);
        assert_eq!(last(), "argument `out` is NULL");
        assert_eq!(status(|| Err(Failure::new(OMNISYNTH_ERR_OTHER, "a\0b"))), OMNISYNTH_ERR_OTHER);
        assert_eq!(last(), "a b");
    }

    #[test]
    fn the_last_error_is_per_thread() {
        assert_eq!(status(|| Err(Failure::new(OMNISYNTH_ERR_IO, "here"))), OMNISYNTH_ERR_IO);
        let there = std::thread::spawn(last).join().unwrap();
        assert_eq!(there, "");
        assert_eq!(last(), "here");
    }

    #[test]
    fn every_status_has_a_name() {
        for code in OMNISYNTH_OK..=OMNISYNTH_ERR_OTHER {
            // SAFETY: static NUL-terminated strings.
            let name = unsafe { CStr::from_ptr(omnisynth_status_string(code)) };
            assert!(name.to_str().unwrap().starts_with("OMNISYNTH_"), "{code}");
        }
        // SAFETY: as above.
        let unknown = unsafe { CStr::from_ptr(omnisynth_status_string(99)) };
        assert_eq!(unknown.to_str().unwrap(), "unknown status");
    }
}
