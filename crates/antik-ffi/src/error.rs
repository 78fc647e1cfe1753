//! Codes, the per-thread last error, and the guard every entry runs in (no panic
//! crosses the boundary).

use std::ffi::{CString, c_char};

use std::cell::RefCell;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// What a function returns: 0 or more on success, a negative code on failure (the
/// message in [`antik_last_error`]).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AntikCode {
    /// Success.
    Ok = 0,
    /// A bad argument: a NULL pointer, a size that does not fit, an option out of
    /// its range, a pose or seed that is not finite or not rigid.
    InvalidArgument = -1,
    /// A robot, sphere or world file missing, unreadable or malformed.
    BadInput = -2,
    /// No solution within the tolerances (and limits, and timeout): the outputs hold
    /// the best attempt where one exists.
    NoSolution = -3,
    /// The timeout passed before a solution was found.
    Timeout = -4,
    /// Anything else (the GPU, an internal error).
    Failure = -5,
}

thread_local! {
    static LAST_ERROR: RefCell<Option<(AntikCode, CString)>> = const { RefCell::new(None) };
}

/// A failure: its code and message.
pub(crate) struct Fail(pub(crate) AntikCode, pub(crate) String);

impl From<antik::Error> for Fail {
    fn from(e: antik::Error) -> Fail {
        use antik::Error as E;
        let code = match &e {
            E::Parameter { .. } | E::Pose { .. } | E::Trajectory { .. } => {
                AntikCode::InvalidArgument
            }
            E::Robot { .. } | E::RobotField { .. } | E::UnknownRobot { .. } | E::Io { .. } => {
                AntikCode::BadInput
            }
            _ => AntikCode::Failure,
        };
        Fail(code, e.to_string())
    }
}

pub(crate) fn invalid(message: impl Into<String>) -> Fail {
    Fail(AntikCode::InvalidArgument, message.into())
}

pub(crate) fn remember(code: AntikCode, message: &str) {
    let text = CString::new(message.replace('\0', " ")).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = Some((code, text)));
}

/// Runs `f`, catching a panic; a failure's message goes to [`antik_last_error`].
pub(crate) fn guard<T>(f: impl FnOnce() -> Result<T, Fail>) -> Result<T, AntikCode> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(Fail(code, message))) => {
            remember(code, &message);
            Err(code)
        }
        Err(p) => {
            let why = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            remember(
                AntikCode::Failure,
                &format!("internal error (a panic): {why}"),
            );
            Err(AntikCode::Failure)
        }
    }
}

/// The result of `f` as a code.
pub(crate) fn code(f: impl FnOnce() -> Result<(), Fail>) -> i32 {
    match guard(f) {
        Ok(()) => AntikCode::Ok as i32,
        Err(c) => c as i32,
    }
}

/// A handle for `f`'s value, or NULL.
pub(crate) fn handle<T>(f: impl FnOnce() -> Result<T, Fail>) -> *mut T {
    match guard(f) {
        Ok(v) => Box::into_raw(Box::new(v)),
        Err(_) => std::ptr::null_mut(),
    }
}

/// antik's version, `"0.1.0"` (a static string).
#[unsafe(no_mangle)]
pub extern "C" fn antik_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}

/// The message of the calling thread's last failure (or invalid pose), or NULL when
/// none has failed; valid until that thread's next failing call.
#[unsafe(no_mangle)]
pub extern "C" fn antik_last_error() -> *const c_char {
    LAST_ERROR.with(|e| {
        e.borrow()
            .as_ref()
            .map_or(std::ptr::null(), |(_, s)| s.as_ptr())
    })
}

/// The [`AntikCode`] of the calling thread's last failure (what a function that
/// returns a handle, NULL on failure, did not say), or 0 when none has failed.
#[unsafe(no_mangle)]
pub extern "C" fn antik_last_error_code() -> i32 {
    LAST_ERROR.with(|e| e.borrow().as_ref().map_or(0, |(c, _)| *c as i32))
}
