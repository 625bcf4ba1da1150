//! Wheel layouts (docs/MATH.md §11): a handle built from a preset, wheel
//! angles or rows, solved with [`omnisynth_solve_with`].

use crate::commands::{omnisynth_robot, robot_of};
use crate::guard::{deref, or, status, Failure, Outcome};
use crate::trajectory::{clear_out, hand_out};
use crate::*;
use omnisynth::Layout;

/// A wheel layout (opaque): wheel `i` bounds `|m_i · (ux, uy, ω)| ≤ 1`.
/// Created by `omnisynth_layout_kiwi`, `_xdrive`, `_mecanum`, `_omni` or
/// `_rows`, freed by [`omnisynth_layout_free`]. Immutable: safe to use
/// from many threads.
pub struct omnisynth_layout {
    inner: Layout,
}

/// Box `l` (or its error) and hand it to C through `out`.
///
/// # Safety
/// `out` is NULL or writable.
unsafe fn make(
    l: impl FnOnce() -> omnisynth::Result<Layout>,
    out: *mut *mut omnisynth_layout,
) -> c_int {
    status(|| {
        // SAFETY: forwarded caller contract on `out`.
        unsafe { clear_out(out)? };
        let raw = Box::into_raw(Box::new(omnisynth_layout { inner: l()? }));
        // SAFETY: checked above.
        unsafe { out.write(raw) };
        Ok(())
    })
}

/// The kiwi (three omniwheels at 0°, 120°, 240°): [`omnisynth_solve`]'s model.
///
/// # Safety
/// `out` is NULL or points to writable storage for one pointer.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_layout_kiwi(out: *mut *mut omnisynth_layout) -> c_int {
    // SAFETY: forwarded caller contract.
    unsafe { make(|| Ok(Layout::kiwi()), out) }
}

/// Four omniwheels at 45°, 135°, 225°, 315° (the X drive).
///
/// # Safety
/// `out` is NULL or points to writable storage for one pointer.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_layout_xdrive(out: *mut *mut omnisynth_layout) -> c_int {
    // SAFETY: forwarded caller contract.
    unsafe { make(|| Ok(Layout::xdrive()), out) }
}

/// Four mecanum wheels at `(±a, ±b)` with 45° rollers; `a`, `b` finite,
/// non-negative, `a + b > 0`, else [`OMNISYNTH_ERR_INVALID_LAYOUT`].
///
/// # Safety
/// `out` is NULL or points to writable storage for one pointer.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_layout_mecanum(
    a: f64,
    b: f64,
    out: *mut *mut omnisynth_layout,
) -> c_int {
    // SAFETY: forwarded caller contract.
    unsafe { make(|| Layout::mecanum(a, b), out) }
}

/// `n` omniwheels at the angles `degrees[0..n]` (degrees from the body x
/// axis) at distance 1, driving tangentially. Fewer than 3 or more than 16
/// wheels, non-finite angles or a rank below 3 are
/// [`OMNISYNTH_ERR_INVALID_LAYOUT`]; `degrees` may be NULL only when `n` is 0.
///
/// # Safety
/// `degrees` is NULL or readable for `n` doubles; `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_layout_omni(
    degrees: *const f64,
    n: usize,
    out: *mut *mut omnisynth_layout,
) -> c_int {
    // SAFETY: forwarded caller contract.
    let d = match unsafe { doubles(degrees, n, "degrees") } {
        Ok(d) => d,
        Err(f) => return status(|| Err(f)),
    };
    // SAFETY: forwarded caller contract.
    unsafe { make(|| Layout::omni(&d), out) }
}

/// A layout from `n` rows `m_i = (m_x, m_y, m_ω)`, read as `3 n` doubles
/// from `rows`. Errors as [`omnisynth_layout_omni`]'s (and a zero row).
///
/// # Safety
/// `rows` is NULL or readable for `3 n` doubles; `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_layout_rows(
    rows: *const f64,
    n: usize,
    out: *mut *mut omnisynth_layout,
) -> c_int {
    let Some(len) = n.checked_mul(3) else {
        return status(|| Err(Failure::new(OMNISYNTH_ERR_INVALID_LAYOUT, "too many rows")));
    };
    // SAFETY: forwarded caller contract.
    let d = match unsafe { doubles(rows, len, "rows") } {
        Ok(d) => d,
        Err(f) => return status(|| Err(f)),
    };
    let r: Vec<[f64; 3]> = d.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    // SAFETY: forwarded caller contract.
    unsafe { make(|| Layout::rows(&r), out) }
}

/// One wheel of a physical base, in metres and radians in the body frame
/// (+x forward, +y left), as the library's `Wheel`: its contact point, the
/// direction its rim drives the contact point, and the angle of its
/// rollers' normal from that direction (0 for an omniwheel, ±π/4 for a 45°
/// mecanum wheel).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct omnisynth_wheel {
    /// Contact point x (m).
    pub x: f64,
    /// Contact point y (m).
    pub y: f64,
    /// Drive direction (rad from body +x, counter-clockwise).
    pub drive: f64,
    /// Roller angle `γ` (rad from the drive direction).
    pub roller: f64,
}

/// The layout of a base with the `n` wheels `wheels[0..n]` (metres), each
/// rim speed bounded by `robot.rim_speed`, in `robot`'s model units
/// (lengths in `robot.wheel_distance`): wheel `i` has the row
/// `(e_x, e_y, (c × e)/L) / cos γ` (docs/MATH.md §11.1). Solve it with
/// [`omnisynth_solve_with`] on poses divided by `L` (times come in units of
/// `L / rim_speed`). Omniwheels on a circle of radius `L` driving
/// tangentially give `omnisynth_layout_omni`'s layout.
///
/// Errors: [`OMNISYNTH_ERR_NULL`] (`out`, or `wheels` with `n > 0`),
/// [`OMNISYNTH_ERR_INVALID_ARGUMENT`] (a bad robot; a wheel with a
/// non-finite entry or rollers parallel to its rim, named in the message),
/// [`OMNISYNTH_ERR_INVALID_LAYOUT`] (fewer than 3 or more than 16 wheels,
/// a rank below 3).
///
/// # Safety
/// `wheels` is NULL or readable for `n` wheels; `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_robot_layout(
    robot: omnisynth_robot,
    wheels: *const omnisynth_wheel,
    n: usize,
    out: *mut *mut omnisynth_layout,
) -> c_int {
    status(|| {
        // SAFETY: forwarded caller contract on `out`.
        unsafe { clear_out(out)? };
        let r = robot_of(&robot)?;
        if n > MAX_LAYOUT_DOUBLES {
            return Err(Failure::new(
                OMNISYNTH_ERR_INVALID_LAYOUT,
                format!("{n} wheels: a layout has at most 16 wheels"),
            ));
        }
        if n > 0 && wheels.is_null() {
            return Err(Failure::null("wheels"));
        }
        let w: Vec<omnisynth::Wheel> = if n == 0 {
            Vec::new()
        } else {
            // SAFETY: non-NULL and readable for n wheels by the caller's contract.
            unsafe { std::slice::from_raw_parts(wheels, n) }
                .iter()
                .map(|w| omnisynth::Wheel { x: w.x, y: w.y, drive: w.drive, roller: w.roller })
                .collect()
        };
        let raw = Box::into_raw(Box::new(omnisynth_layout { inner: r.layout(&w)? }));
        // SAFETY: checked above.
        unsafe { out.write(raw) };
        Ok(())
    })
}

/// `n` doubles from `p` (which may be NULL only when `n` is 0).
///
/// # Safety
/// `p` is NULL or readable for `n` doubles.
unsafe fn doubles(p: *const f64, n: usize, name: &str) -> Outcome<Vec<f64>> {
    if n == 0 {
        return Ok(Vec::new());
    }
    if p.is_null() {
        return Err(Failure::null(name));
    }
    if n > MAX_LAYOUT_DOUBLES {
        return Err(Failure::new(
            OMNISYNTH_ERR_INVALID_LAYOUT,
            format!("{n} values for `{name}`: a layout has at most 16 wheels"),
        ));
    }
    // SAFETY: non-NULL and readable for n doubles by the caller's contract.
    Ok(unsafe { std::slice::from_raw_parts(p, n) }.to_vec())
}

/// More doubles than this are refused before reading (16 wheels of 3 entries
/// and some: the library names the real limit).
const MAX_LAYOUT_DOUBLES: usize = 4096;

/// Free a layout (NULL is a no-op).
///
/// # Safety
/// `l` is NULL or a layout from this library not yet freed.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_layout_free(l: *mut omnisynth_layout) {
    if !l.is_null() {
        // SAFETY: from Box::into_raw in `make`, not freed before (caller contract).
        drop(unsafe { Box::from_raw(l) });
    }
}

/// The number of wheels, or 0 when `l` is NULL.
///
/// # Safety
/// `l` is NULL or a live layout.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_layout_wheels(l: *const omnisynth_layout) -> usize {
    // SAFETY: forwarded caller contract.
    or(|| Ok(unsafe { deref(l, "l") }?.inner.wheels()), 0)
}

/// The globally time-optimal trajectory from `start` to `goal` for the
/// wheel layout `l` (model units); the kiwi layout gives exactly
/// [`omnisynth_solve`]'s answer. Errors as [`omnisynth_solve`]'s, and
/// [`OMNISYNTH_ERR_NULL`] for a NULL `l`. Read its segments with
/// [`omnisynth_trajectory_twists`] and [`omnisynth_layout_wheel_speeds`]
/// ([`omnisynth_trajectory_segments`] gives three wheels' speeds only).
///
/// # Safety
/// `l` is NULL or a live layout; `out` is NULL or writable for one pointer.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_solve_with(
    l: *const omnisynth_layout,
    start: omnisynth_pose,
    goal: omnisynth_pose,
    out: *mut *mut omnisynth_trajectory,
) -> c_int {
    status(|| {
        // SAFETY: forwarded caller contract on `out`.
        unsafe { clear_out(out)? };
        // SAFETY: forwarded caller contract.
        let l = unsafe { deref(l, "l") }?;
        let t = if l.inner.is_kiwi() {
            omnisynth::solve(&start.into(), &goal.into())?
        } else {
            omnisynth::solve_with(&l.inner, &start.into(), &goal.into())?
        };
        // SAFETY: checked above.
        unsafe { hand_out(t, out) };
        Ok(())
    })
}

/// Copy every wheel's speed per segment of `t` (a trajectory of `l`) into
/// `out`: `wheels` doubles per segment (fractions of the rim-speed bound,
/// in `[-1, 1]`). `cap` is the capacity of `out` in segments; when it is
/// less than the segment count nothing is written and the status is
/// [`OMNISYNTH_ERR_BUFFER_TOO_SMALL`]. `out` may be NULL only when `cap` is 0.
///
/// # Safety
/// `l`, `t` are NULL or live; `out` is NULL or writable for `wheels * cap` doubles.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_layout_wheel_speeds(
    l: *const omnisynth_layout,
    t: *const omnisynth_trajectory,
    out: *mut f64,
    cap: usize,
) -> c_int {
    status(|| {
        // SAFETY: forwarded caller contract.
        let (l, t) = unsafe { (deref(l, "l")?, deref(t, "t")?) };
        let segs = t.inner.segments();
        let n = l.inner.wheels();
        // SAFETY: forwarded caller contract on `out`.
        let dst = unsafe { crate::trajectory::rows_out(out, cap, segs.len(), n)? };
        for (chunk, s) in dst.chunks_exact_mut(n).zip(segs) {
            chunk.copy_from_slice(&l.inner.wheel_speeds(s));
        }
        Ok(())
    })
}

/// The largest violation of the maximum principle's support condition along
/// `t` (from its start) under the costate that certifies it as an extremal
/// of `l` (0 for an exact one; docs/MATH.md §11.2), or NaN when `l` or `t`
/// is NULL.
///
/// # Safety
/// `l`, `t` are NULL or live.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_layout_certificate_gap(
    l: *const omnisynth_layout,
    t: *const omnisynth_trajectory,
) -> f64 {
    // SAFETY: forwarded caller contract.
    or(
        || {
            let (l, t) = unsafe { (deref(l, "l")?, deref(t, "t")?) };
            Ok(l.inner.certificate(&t.inner).gap)
        },
        f64::NAN,
    )
}
