//! The caller's pointers, checked: text, arrays and handles.

use crate::error::*;
use std::ffi::{CStr, c_char};

/// The text at `p` (UTF-8), named `what` in errors.
///
/// # Safety
/// `p` is NULL or a NUL-terminated string.
pub(crate) unsafe fn text<'a>(p: *const c_char, what: &str) -> Result<&'a str, Fail> {
    if p.is_null() {
        return Err(invalid(format!("{what}: NULL")));
    }
    // SAFETY: the caller passes a NUL-terminated string.
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .map_err(|_| invalid(format!("{what}: not UTF-8")))
}

/// The optional text at `p` (NULL: none).
///
/// # Safety
/// As [`text`].
pub(crate) unsafe fn optional<'a>(p: *const c_char, what: &str) -> Result<Option<&'a str>, Fail> {
    if p.is_null() {
        Ok(None)
    } else {
        // SAFETY: as the caller's.
        unsafe { text(p, what) }.map(Some)
    }
}

/// The `len` values at `p`, named `what` in errors.
///
/// # Safety
/// `p` is NULL or points to `len` readable values.
pub(crate) unsafe fn slice<'a, T>(p: *const T, len: usize, what: &str) -> Result<&'a [T], Fail> {
    if p.is_null() {
        return Err(invalid(format!("{what}: NULL")));
    }
    fits::<T>(len, what)?;
    // SAFETY: the caller passes `len` readable values.
    Ok(unsafe { std::slice::from_raw_parts(p, len) })
}

/// The `len` values at `p`, to be written.
///
/// # Safety
/// `p` is NULL or points to `len` writable values.
pub(crate) unsafe fn slice_mut<'a, T>(
    p: *mut T,
    len: usize,
    what: &str,
) -> Result<&'a mut [T], Fail> {
    if p.is_null() {
        return Err(invalid(format!("{what}: NULL")));
    }
    fits::<T>(len, what)?;
    // SAFETY: the caller passes `len` writable values.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, len) })
}

/// Whether `len` values of `T` can be one array (at most `isize::MAX` bytes).
pub(crate) fn fits<T>(len: usize, what: &str) -> Result<(), Fail> {
    len.checked_mul(std::mem::size_of::<T>())
        .filter(|&b| b <= isize::MAX as usize)
        .map(|_| ())
        .ok_or_else(|| {
            invalid(format!(
                "{what}: {len} values are more than one array can hold"
            ))
        })
}

/// The handle at `p`, named `what` in errors.
///
/// # Safety
/// `p` is NULL or a live handle of its type.
pub(crate) unsafe fn borrow<'a, T>(p: *const T, what: &str) -> Result<&'a T, Fail> {
    // SAFETY: the caller passes a live handle or NULL.
    unsafe { p.as_ref() }.ok_or_else(|| invalid(format!("{what}: NULL")))
}
