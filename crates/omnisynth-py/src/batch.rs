//! Batch evaluation: one row function over many poses, on all cores, with
//! the first failing row reported (the lowest index, whatever the schedule),
//! in rounds that Ctrl-C interrupts ([`crate::rounds`]).

use crate::errors::{panic_message, Failure};
use crate::poses::Rows;
use crate::rounds::{in_rounds, Rows as RoundRows};
use omnisynth::internal::fmt_num;
use omnisynth::table::Table;
use omnisynth::{Error, Pose, Robot, Trajectory};
use pyo3::prelude::*;
use std::ops::Range;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};

/// Cheap batches with at most this many rows run on the calling thread (the
/// rayon hand-off costs more than the work).
pub const SERIAL_MAX: usize = 4096;

/// Rows in the first block of a number batch: cheap lookups (nanoseconds)
/// grow from here by time, exact solves outside a table's extent (tens to
/// hundreds of microseconds) keep a block well inside a round.
const FIRST_BLOCK: usize = 64;

/// A failing row: its index and what went wrong.
pub type RowFailure = (usize, Failure);

/// A per-query function returning a number, NaN when the query needs the
/// checked path (a bad pose, a failed solve).
pub trait FastFn: Fn(Option<&Pose>, &Pose) -> f64 + Sync {}
impl<F: Fn(Option<&Pose>, &Pose) -> f64 + Sync> FastFn for F {}

/// The checked per-query function: the number or the library's error.
pub trait SlowFn: Fn(Option<&Pose>, &Pose) -> omnisynth::Result<f64> + Sync {}
impl<F: Fn(Option<&Pose>, &Pose) -> omnisynth::Result<f64> + Sync> SlowFn for F {}

/// `fast` over rows `first..first + out.len()`; the failure at `first` if it panicked.
#[inline(always)]
fn fill_block(
    out: &mut [f64],
    first: usize,
    goal: impl Fn(usize) -> Pose,
    start: impl Fn(usize) -> Option<Pose>,
    fast: &impl FastFn,
) -> Option<RowFailure> {
    catch_unwind(AssertUnwindSafe(|| {
        for (k, o) in out.iter_mut().enumerate() {
            let i = first + k;
            *o = fast(start(i).as_ref(), &goal(i));
        }
    }))
    .err()
    .map(|p| (first, Failure::Panic(panic_message(&*p))))
}

/// One number per row of `goals` (and `starts`): `fast` on all rows in
/// parallel blocks, then `slow` on the rows where `fast` gave NaN, in order,
/// so the first failing row is the one reported. `fast` must equal `slow`
/// wherever `slow` succeeds: then a batch equals the single-query calls
/// (which use `slow`) element for element.
///
/// `bulk`, when given, replaces `fast` for goals without starts in batches of
/// more than [`SERIAL_MAX`] rows: the library's own slice loop (e.g.
/// `Table::cost_slice`), run on a C-contiguous float64 array in place, on a
/// copy of each block of other layouts.
///
/// The rows run in rounds ([`in_rounds`]): Ctrl-C (any exception a signal
/// handler raises) ends the batch between rounds, as the outer `Err`.
pub fn map_f64(
    py: Python<'_>,
    goals: &Rows,
    starts: Option<&Rows>,
    n: usize,
    fast: impl FastFn,
    slow: impl SlowFn,
    bulk: Option<BulkFn<'_>>,
) -> PyResult<Result<Vec<f64>, RowFailure>> {
    // The library's slice loop spreads each block over the pool: for blocks
    // on every thread; a small batch's blocks on the calling thread run the
    // same per-row function without that hand-off.
    let parallel = n > SERIAL_MAX;
    let bulk = bulk.filter(|_| starts.is_none() && parallel);
    // In place when the array is laid out as poses.
    let in_place = match (bulk, goals) {
        (Some(_), Rows::Flat(a)) => as_poses(a),
        _ => None,
    };
    // One monomorphised loop per input layout.
    let block = |r: Range<usize>, stop: &AtomicBool| -> (Vec<f64>, Option<RowFailure>) {
        let mut out = vec![0.0; r.len()];
        let first = r.start;
        let panicked = match (bulk, goals, starts) {
            (Some(bulk), ..) => {
                let copied: Vec<Pose>;
                let poses = match in_place {
                    Some(p) => &p[r],
                    None => {
                        copied = r.map(|i| goals.get(i)).collect();
                        &copied
                    }
                };
                catch_unwind(AssertUnwindSafe(|| bulk(poses, &mut out)))
                    .err()
                    .map(|p| (first, Failure::Panic(panic_message(&*p))))
            }
            (None, Rows::Flat(a), None) => fill_block(
                &mut out,
                first,
                |i| Pose::new(a[3 * i], a[3 * i + 1], a[3 * i + 2]),
                |_| None,
                &fast,
            ),
            (None, g, None) => fill_block(&mut out, first, |i| g.get(i), |_| None, &fast),
            (None, g, Some(s)) => {
                fill_block(&mut out, first, |i| g.get(i), |i| Some(s.get(i)), &fast)
            }
        };
        if panicked.is_some() {
            stop.store(true, Ordering::Relaxed);
        }
        (out, panicked)
    };
    let mut out = Vec::with_capacity(n);
    let rows = RoundRows { n, parallel, first_block: FIRST_BLOCK };
    let done = in_rounds(py, rows, block, |_, blocks| {
        for (first, (values, panicked)) in blocks {
            if let Some(f) = panicked {
                return Err(f);
            }
            debug_assert_eq!(out.len(), first, "the blocks of a round are in row order");
            out.extend(values);
            checked_pass(&mut out, first, goals, starts, &slow)?;
        }
        Ok(())
    })?;
    Ok(done.map(|()| out))
}

/// The checked path where the fast one had no answer (NaN: bad rows, failed
/// solves), for rows `first..` of `out`, in row order.
fn checked_pass(
    out: &mut [f64],
    first: usize,
    goals: &Rows,
    starts: Option<&Rows>,
    slow: &impl SlowFn,
) -> Result<(), RowFailure> {
    for i in first..out.len() {
        if out[i].is_nan() {
            let g = goals.get(i);
            let s = starts.map(|s| s.get(i));
            match catch_unwind(AssertUnwindSafe(|| slow(s.as_ref(), &g))) {
                Ok(Ok(v)) => out[i] = v,
                Ok(Err(e)) => return Err((i, Failure::Lib(e))),
                Err(p) => return Err((i, Failure::Panic(panic_message(&*p)))),
            }
        }
    }
    Ok(())
}

/// A whole-slice function (the library's own batch loop, e.g.
/// `Table::cost_slice`) writing one number per pose.
pub type BulkFn<'a> = &'a (dyn Fn(&[Pose], &mut [f64]) + Sync);

/// A flat `x0, y0, θ0, x1, …` slice seen as poses, in place, when `Pose` is
/// laid out as three consecutive f64 (checked here, at compile time in
/// effect) and the slice is aligned for it.
fn as_poses(flat: &[f64]) -> Option<&[Pose]> {
    use std::mem::{align_of, offset_of, size_of};
    let layout_ok = size_of::<Pose>() == 3 * size_of::<f64>()
        && align_of::<Pose>() == align_of::<f64>()
        && offset_of!(Pose, x) == 0
        && offset_of!(Pose, y) == size_of::<f64>()
        && offset_of!(Pose, theta) == 2 * size_of::<f64>();
    if !layout_ok
        || !flat.len().is_multiple_of(3)
        || !(flat.as_ptr() as usize).is_multiple_of(align_of::<Pose>())
    {
        return None;
    }
    // SAFETY: `Pose` is three f64 at offsets 0, 8, 16 with size 24 and the
    // alignment of f64 (checked above), every bit pattern is a valid f64,
    // the pointer is aligned for `Pose`, and `len / 3` poses cover exactly
    // the slice's memory, borrowed for the same lifetime.
    Some(unsafe { std::slice::from_raw_parts(flat.as_ptr().cast::<Pose>(), flat.len() / 3) })
}

/// `f(i)` for `i in 0..n` on all cores (for expensive rows), in rounds
/// ([`in_rounds`]: Ctrl-C ends the batch as the outer `Err`); the first
/// failing row ends the batch (the lowest index, whatever the schedule).
pub fn map_each<T, F>(py: Python<'_>, n: usize, f: F) -> PyResult<Result<Vec<T>, RowFailure>>
where
    T: Send,
    F: Fn(usize) -> Result<T, Failure> + Sync,
{
    let block = |r: Range<usize>, stop: &AtomicBool| -> Vec<Result<T, Failure>> {
        let v: Vec<Result<T, Failure>> = r
            .map(|i| match catch_unwind(AssertUnwindSafe(|| f(i))) {
                Ok(r) => r,
                Err(p) => Err(Failure::Panic(panic_message(&*p))),
            })
            .collect();
        if v.iter().any(Result::is_err) {
            stop.store(true, Ordering::Relaxed);
        }
        v
    };
    let mut out = Vec::with_capacity(n);
    let rows = RoundRows { n, parallel: n > 1, first_block: 1 };
    let done = in_rounds(py, rows, block, |_, blocks| {
        for (first, results) in blocks {
            for (k, r) in results.into_iter().enumerate() {
                match r {
                    Ok(v) => out.push(v),
                    Err(e) => return Err((first + k, e)),
                }
            }
        }
        Ok(())
    })?;
    Ok(done.map(|()| out))
}

/// Start and goal of row `i` (`None` start: the origin facing θ = 0).
#[inline]
pub fn pair(starts: Option<&Rows>, goals: &Rows, i: usize) -> (Option<Pose>, Pose) {
    (starts.map(|s| s.get(i)), goals.get(i))
}

/// The table cost of one query, as `Table::cost` defines it (interpolated
/// inside the extent, exact outside); from the origin without the start
/// transform, as `Table::cost_slice` does.
#[inline]
pub fn cost_row(t: &Table, start: Option<&Pose>, goal: &Pose) -> omnisynth::Result<f64> {
    match start {
        Some(s) => t.cost(s, goal),
        None => {
            // `cost_relative` is NaN exactly when the goal is not finite or,
            // outside the extent, the exact solver failed: then the checked
            // path names the error.
            let v = t.cost_relative(goal);
            if !v.is_nan() {
                return Ok(v);
            }
            goal.check()?;
            Ok(omnisynth::solve_relative(goal)?.time())
        }
    }
}

/// [`cost_row`] without the error: NaN where it fails (the batch fast path).
#[inline]
pub fn cost_fast(t: &Table, start: Option<&Pose>, goal: &Pose) -> f64 {
    match start {
        None => t.cost_relative(goal),
        Some(s) => t.cost(s, goal).unwrap_or(f64::NAN),
    }
}

/// [`lower_bound_row`] without the error: NaN where it fails
/// (`lower_bound_relative` is NaN beyond the solver's limit).
#[inline]
pub fn lower_bound_fast(t: &Table, start: Option<&Pose>, goal: &Pose) -> f64 {
    match start {
        None if goal.is_finite() => t.lower_bound_relative(goal),
        None => f64::NAN,
        Some(s) => t.lower_bound(s, goal).unwrap_or(f64::NAN),
    }
}

/// The admissible lower bound of one query, as `Table::lower_bound` defines
/// it, refusing what it refuses (from the origin without the start
/// transform, as [`lower_bound_fast`] does).
#[inline]
pub fn lower_bound_row(t: &Table, start: Option<&Pose>, goal: &Pose) -> omnisynth::Result<f64> {
    match start {
        Some(s) => t.lower_bound(s, goal),
        None => {
            let v = lower_bound_fast(t, None, goal);
            if !v.is_nan() {
                return Ok(v);
            }
            t.lower_bound(&Pose::IDENTITY, goal)
        }
    }
}

/// The exact optimum of one query (`omnisynth::solve`).
pub fn solve_row(start: Option<&Pose>, goal: &Pose) -> omnisynth::Result<Trajectory> {
    omnisynth::solve(start.unwrap_or(&Pose::IDENTITY), goal)
}

/// A physical pose (metres, radians) in model units, refused when not finite
/// there (the same checks as `Robot::solve`).
pub fn to_model(robot: &Robot, p: &Pose) -> omnisynth::Result<Pose> {
    p.check()?;
    let m = robot.to_model(p);
    if !m.is_finite() {
        return Err(Error::InvalidArgument {
            name: "pose",
            message: format!(
                "pose ({}, {}) out of range for a robot with wheel distance {} m",
                fmt_num(p.x),
                fmt_num(p.y),
                fmt_num(robot.wheel_distance)
            ),
        });
    }
    Ok(m)
}

/// A physical query in model units.
pub fn pair_to_model(
    robot: &Robot,
    start: Option<&Pose>,
    goal: &Pose,
) -> omnisynth::Result<(Option<Pose>, Pose)> {
    let s = start.map(|s| to_model(robot, s)).transpose()?;
    Ok((s, to_model(robot, goal)?))
}
