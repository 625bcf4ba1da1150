//! Solving and reading trajectories.

use crate::guard::{deref, or, status, Failure, Outcome};
use crate::*;
use omnisynth::Trajectory;

/// An exact time-optimal trajectory (opaque): constant-control segments run
/// one after another from its start pose. Created by [`omnisynth_solve`] or
/// [`omnisynth_table_solve`], freed by
/// [`omnisynth_trajectory_free`]. Immutable: safe to read from many threads.
pub struct omnisynth_trajectory {
    pub(crate) inner: Trajectory,
}

/// Box `t` and hand it to C through `out`.
///
/// # Safety
/// `out` is non-NULL and writable.
pub(crate) unsafe fn hand_out(t: Trajectory, out: *mut *mut omnisynth_trajectory) {
    let raw = Box::into_raw(Box::new(omnisynth_trajectory { inner: t }));
    // SAFETY: the caller checked `out` and guarantees it is writable.
    unsafe { out.write(raw) };
}

/// Check `out` for NULL and clear `*out`, so that it is NULL on every failure.
///
/// # Safety
/// `out` is NULL or writable.
pub(crate) unsafe fn clear_out<T>(out: *mut *mut T) -> Outcome {
    if out.is_null() {
        return Err(Failure::null("out"));
    }
    // SAFETY: non-NULL and writable by the caller's contract.
    unsafe { out.write(std::ptr::null_mut()) };
    Ok(())
}

/// The globally time-optimal trajectory from `start` to `goal`.
///
/// On success `*out` holds a new trajectory (free it with
/// [`omnisynth_trajectory_free`]); on failure `*out` is NULL (when `out` is
/// not) and the status says why: [`OMNISYNTH_ERR_NULL`] (`out` is NULL),
/// [`OMNISYNTH_ERR_NON_FINITE`] (a NaN or infinite coordinate),
/// [`OMNISYNTH_ERR_TOO_FAR`] (goal more than 1e6 model units away).
///
/// # Safety
/// `out` is NULL or points to writable storage for one pointer.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_solve(
    start: omnisynth_pose,
    goal: omnisynth_pose,
    out: *mut *mut omnisynth_trajectory,
) -> c_int {
    status(|| {
        // SAFETY: forwarded caller contract on `out`.
        unsafe { clear_out(out)? };
        let t = omnisynth::solve(&start.into(), &goal.into())?;
        // SAFETY: checked above.
        unsafe { hand_out(t, out) };
        Ok(())
    })
}

/// The trajectory's total time (model units), or NaN when `t` is NULL.
///
/// # Safety
/// `t` is NULL or a live trajectory from this library.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_trajectory_time(t: *const omnisynth_trajectory) -> f64 {
    // SAFETY: forwarded caller contract.
    or(|| Ok(unsafe { deref(t, "t") }?.inner.time()), f64::NAN)
}

/// The number of segments, or 0 when `t` is NULL (a zero-length trajectory
/// also has 0 segments; [`omnisynth_last_error`] tells the cases apart).
///
/// # Safety
/// `t` is NULL or a live trajectory from this library.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_trajectory_segment_count(
    t: *const omnisynth_trajectory,
) -> usize {
    // SAFETY: forwarded caller contract.
    or(|| Ok(unsafe { deref(t, "t") }?.inner.segments().len()), 0)
}

/// Copy the segments into `out`: [`OMNISYNTH_SEGMENT_DOUBLES`] (4) doubles per
/// segment, the wheel speeds `v1, v2, v3` then the duration.
///
/// `cap` is the capacity of `out` in segments (so `out` holds `4 * cap`
/// doubles). When `cap` is less than the segment count nothing is written and
/// the status is [`OMNISYNTH_ERR_BUFFER_TOO_SMALL`]. `out` may be NULL only
/// when `cap` is 0.
///
/// # Safety
/// `t` is NULL or a live trajectory; `out` is NULL or writable for `4 * cap` doubles.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_trajectory_segments(
    t: *const omnisynth_trajectory,
    out: *mut f64,
    cap: usize,
) -> c_int {
    // SAFETY: forwarded caller contract.
    unsafe {
        segment_rows(t, out, cap, |s| {
            let v = s.controls();
            [v[0], v[1], v[2], s.duration()]
        })
    }
}

/// Copy the segments' body twists into `out`: [`OMNISYNTH_SEGMENT_DOUBLES`]
/// (4) doubles per segment, `ux, uy, ω` (model units) then the duration —
/// for a trajectory of any wheel layout. Buffer rules as
/// [`omnisynth_trajectory_segments`]'.
///
/// # Safety
/// `t` is NULL or a live trajectory; `out` is NULL or writable for `4 * cap` doubles.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_trajectory_twists(
    t: *const omnisynth_trajectory,
    out: *mut f64,
    cap: usize,
) -> c_int {
    // SAFETY: forwarded caller contract.
    unsafe {
        segment_rows(t, out, cap, |s| {
            let w = s.twist();
            [w.ux, w.uy, w.omega, s.duration()]
        })
    }
}

/// One row of [`OMNISYNTH_SEGMENT_DOUBLES`] doubles per segment of `t`,
/// written into `out` under the buffer rules of
/// [`omnisynth_trajectory_segments`].
///
/// # Safety
/// `t` is NULL or a live trajectory; `out` is NULL or writable for `4 * cap` doubles.
unsafe fn segment_rows(
    t: *const omnisynth_trajectory,
    out: *mut f64,
    cap: usize,
    row: impl Fn(&omnisynth::Segment) -> [f64; OMNISYNTH_SEGMENT_DOUBLES],
) -> c_int {
    status(|| {
        // SAFETY: forwarded caller contract.
        let t = unsafe { deref(t, "t") }?;
        let segs = t.inner.segments();
        // SAFETY: forwarded caller contract on `out`.
        let dst = unsafe { rows_out(out, cap, segs.len(), OMNISYNTH_SEGMENT_DOUBLES)? };
        for (chunk, s) in dst.chunks_exact_mut(OMNISYNTH_SEGMENT_DOUBLES).zip(segs) {
            chunk.copy_from_slice(&row(s));
        }
        Ok(())
    })
}

/// The first `len * width` doubles of `out` (capacity `cap` rows of
/// `width`), after the checks every row-copying entry point makes: `out`
/// non-NULL when `cap > 0`, `cap ≥ len` ([`OMNISYNTH_ERR_BUFFER_TOO_SMALL`]).
///
/// # Safety
/// `out` is NULL or writable for `width * cap` doubles.
pub(crate) unsafe fn rows_out<'a>(
    out: *mut f64,
    cap: usize,
    len: usize,
    width: usize,
) -> Outcome<&'a mut [f64]> {
    if cap > 0 && out.is_null() {
        return Err(Failure::null("out"));
    }
    if cap < len {
        return Err(Failure::new(
            OMNISYNTH_ERR_BUFFER_TOO_SMALL,
            format!("the trajectory has {len} segments but the buffer holds {cap}"),
        ));
    }
    if len == 0 {
        return Ok(&mut []);
    }
    // SAFETY: `out` is non-NULL (cap ≥ len > 0) and writable for
    // width * cap ≥ width * len doubles by the caller's contract.
    Ok(unsafe { std::slice::from_raw_parts_mut(out, width * len) })
}

/// The pose at `time` along the trajectory, clamped to `[0, total time]`,
/// integrated in closed form. A NaN `time` is [`OMNISYNTH_ERR_NON_FINITE`]
/// (±infinity clamps to an end).
///
/// # Safety
/// `t` is NULL or a live trajectory; `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_trajectory_sample(
    t: *const omnisynth_trajectory,
    time: f64,
    out: *mut omnisynth_pose,
) -> c_int {
    status(|| {
        // SAFETY: forwarded caller contract.
        let t = unsafe { deref(t, "t") }?;
        if out.is_null() {
            return Err(Failure::null("out"));
        }
        if time.is_nan() {
            return Err(Failure::new(OMNISYNTH_ERR_NON_FINITE, "sample time is NaN"));
        }
        let pose = t.inner.sample(time.min(t.inner.time()));
        // SAFETY: non-NULL and writable by contract.
        unsafe { out.write(pose.into()) };
        Ok(())
    })
}

/// The start pose of the trajectory.
///
/// # Safety
/// `t` is NULL or a live trajectory; `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_trajectory_start(
    t: *const omnisynth_trajectory,
    out: *mut omnisynth_pose,
) -> c_int {
    status(|| {
        // SAFETY: forwarded caller contract.
        let t = unsafe { deref(t, "t") }?;
        if out.is_null() {
            return Err(Failure::null("out"));
        }
        // SAFETY: non-NULL and writable by contract.
        unsafe { out.write(t.inner.start().into()) };
        Ok(())
    })
}

/// The pose at the end of the trajectory (the goal, to within 1e-7, with the
/// heading unwrapped: it may differ from the goal's by a multiple of 2π).
///
/// # Safety
/// `t` is NULL or a live trajectory; `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_trajectory_end_pose(
    t: *const omnisynth_trajectory,
    out: *mut omnisynth_pose,
) -> c_int {
    status(|| {
        // SAFETY: forwarded caller contract.
        let t = unsafe { deref(t, "t") }?;
        if out.is_null() {
            return Err(Failure::null("out"));
        }
        // SAFETY: non-NULL and writable by contract.
        unsafe { out.write(t.inner.end_pose().into()) };
        Ok(())
    })
}

/// The optimal family as a static lower-case string: `"spin"`, `"roll"`,
/// `"shuffle"` or `"tangent"`; NULL when `t` is NULL.
///
/// # Safety
/// `t` is NULL or a live trajectory.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_trajectory_family(
    t: *const omnisynth_trajectory,
) -> *const c_char {
    or(
        || {
            // SAFETY: forwarded caller contract.
            let t = unsafe { deref(t, "t") }?;
            let name: &std::ffi::CStr = match t.inner.family() {
                omnisynth::Family::Spin => c"spin",
                omnisynth::Family::Roll => c"roll",
                omnisynth::Family::Shuffle => c"shuffle",
                omnisynth::Family::Tangent => c"tangent",
            };
            Ok(name.as_ptr())
        },
        std::ptr::null(),
    )
}

/// Write the segment structure (one letter per segment, e.g. `"CPCSC"`) as a
/// NUL-terminated string into `buf` of `cap` bytes. Needs `segment_count + 1`
/// bytes; with less, nothing is written and the status is
/// [`OMNISYNTH_ERR_BUFFER_TOO_SMALL`].
///
/// # Safety
/// `t` is NULL or a live trajectory; `buf` is NULL or writable for `cap` bytes.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_trajectory_structure(
    t: *const omnisynth_trajectory,
    buf: *mut c_char,
    cap: usize,
) -> c_int {
    status(|| {
        // SAFETY: forwarded caller contract.
        let t = unsafe { deref(t, "t") }?;
        if buf.is_null() {
            return Err(Failure::null("buf"));
        }
        let s = t.inner.structure();
        if cap < s.len() + 1 {
            return Err(Failure::new(
                OMNISYNTH_ERR_BUFFER_TOO_SMALL,
                format!("the structure needs {} bytes but the buffer holds {cap}", s.len() + 1),
            ));
        }
        // SAFETY: `buf` is writable for cap ≥ len + 1 bytes.
        let dst = unsafe { std::slice::from_raw_parts_mut(buf.cast::<u8>(), s.len() + 1) };
        dst[..s.len()].copy_from_slice(s.as_bytes());
        dst[s.len()] = 0;
        Ok(())
    })
}

/// Free a trajectory (NULL is a no-op).
///
/// # Safety
/// `t` is NULL or a trajectory from this library not freed before.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_trajectory_free(t: *mut omnisynth_trajectory) {
    let _ = std::panic::catch_unwind(|| {
        if !t.is_null() {
            // SAFETY: `t` came from `Box::into_raw` in `hand_out` and is freed once.
            drop(unsafe { Box::from_raw(t) });
        }
    });
}
