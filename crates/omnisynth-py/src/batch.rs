//! Batch evaluation: one row function over many poses, on all cores, with
//! the first failing row reported (the lowest index, whatever the schedule).

use crate::errors::{panic_message, Failure};
use crate::poses::Rows;
use omnisynth::table::Table;
use omnisynth::{Error, Pose, Robot, Trajectory};
use rayon::prelude::*;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Rows handed to one rayon task by the cheap (table) batches.
pub const CHUNK: usize = 4096;

/// Cheap batches with fewer rows than this run on the calling thread (the
/// rayon hand-off costs more than the work).
pub const SERIAL_MAX: usize = 4096;

/// A failing row: its index and what went wrong.
pub type RowFailure = (usize, Failure);

/// A per-query function returning a number, NaN when the query needs the
/// checked path (a bad pose, a failed solve).
pub trait FastFn: Fn(Option<&Pose>, &Pose) -> f64 + Sync {}
impl<F: Fn(Option<&Pose>, &Pose) -> f64 + Sync> FastFn for F {}

/// The checked per-query function: the number or the library's error.
pub trait SlowFn: Fn(Option<&Pose>, &Pose) -> omnisynth::Result<f64> + Sync {}
impl<F: Fn(Option<&Pose>, &Pose) -> omnisynth::Result<f64> + Sync> SlowFn for F {}

/// `fast` over rows `first..first + out.len()`; `Err(first)` if it panicked.
#[inline(always)]
fn fill_chunk(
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
/// parallel chunks, then `slow` on the rows where `fast` gave NaN, in order,
/// so the first failing row is the one reported. `fast` must equal `slow`
/// wherever `slow` succeeds: then a batch equals the single-query calls
/// (which use `slow`) element for element.
///
/// `bulk`, when given, replaces `fast` for goals without starts: the
/// library's own slice loop (e.g. `Table::cost_slice`), run on a C-contiguous
/// float64 array in place, on a copy of other layouts.
pub fn map_f64(
    goals: &Rows,
    starts: Option<&Rows>,
    n: usize,
    fast: impl FastFn,
    slow: impl SlowFn,
    bulk: Option<BulkFn<'_>>,
) -> Result<Vec<f64>, RowFailure> {
    let mut out = vec![0.0; n];
    if let (Some(bulk), None) = (bulk, starts) {
        // In place when the array is laid out as poses, else copied once
        // (a pass over memory costs less than the generic per-row loop).
        let copied: Vec<Pose>;
        let in_place = match goals {
            Rows::Flat(a) => as_poses(a),
            _ => None,
        };
        let poses = match in_place {
            Some(p) => p,
            None => {
                copied = (0..n).into_par_iter().with_min_len(CHUNK).map(|i| goals.get(i)).collect();
                &copied
            }
        };
        let r = catch_unwind(AssertUnwindSafe(|| bulk(poses, &mut out)));
        let panicked = r.err().map(|p| (0, Failure::Panic(panic_message(&*p))));
        return checked_pass(out, goals, starts, panicked, &slow);
    }
    // One monomorphised loop per input layout.
    let chunk = |c: usize, o: &mut [f64]| -> Option<RowFailure> {
        let first = c * CHUNK;
        match (goals, starts) {
            (Rows::Flat(a), None) => fill_chunk(
                o,
                first,
                |i| Pose::new(a[3 * i], a[3 * i + 1], a[3 * i + 2]),
                |_| None,
                &fast,
            ),
            (g, None) => fill_chunk(o, first, |i| g.get(i), |_| None, &fast),
            (g, Some(s)) => fill_chunk(o, first, |i| g.get(i), |i| Some(s.get(i)), &fast),
        }
    };
    let panicked = if n <= SERIAL_MAX {
        out.chunks_mut(CHUNK).enumerate().find_map(|(c, ch)| chunk(c, ch))
    } else {
        out.par_chunks_mut(CHUNK)
            .enumerate()
            .filter_map(|(c, ch)| chunk(c, ch))
            .min_by_key(|(row, _)| *row)
    };
    checked_pass(out, goals, starts, panicked, &slow)
}

/// The checked path where the fast one had no answer (NaN: bad rows, failed
/// solves), in row order; a panic counts from the first row it may concern.
fn checked_pass(
    mut out: Vec<f64>,
    goals: &Rows,
    starts: Option<&Rows>,
    panicked: Option<RowFailure>,
    slow: &impl SlowFn,
) -> Result<Vec<f64>, RowFailure> {
    let stop = panicked.as_ref().map_or(out.len(), |(row, _)| *row);
    for i in 0..stop {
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
    match panicked {
        Some(f) => Err(f),
        None => Ok(out),
    }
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

/// `f(i)` for `i in 0..n`, one row per rayon task (for expensive rows).
pub fn map_each<T, F>(n: usize, f: F) -> Result<Vec<T>, RowFailure>
where
    T: Send,
    F: Fn(usize) -> Result<T, Failure> + Sync,
{
    let results: Vec<Result<T, Failure>> = (0..n)
        .into_par_iter()
        .map(|i| match catch_unwind(AssertUnwindSafe(|| f(i))) {
            Ok(r) => r,
            Err(p) => Err(Failure::Panic(panic_message(&*p))),
        })
        .collect();
    let mut out = Vec::with_capacity(n);
    for (i, r) in results.into_iter().enumerate() {
        match r {
            Ok(v) => out.push(v),
            Err(e) => return Err((i, e)),
        }
    }
    Ok(out)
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

/// [`lower_bound_row`] without the error: NaN where it fails.
#[inline]
pub fn lower_bound_fast(t: &Table, start: Option<&Pose>, goal: &Pose) -> f64 {
    match start {
        None if goal.is_finite() => t.lower_bound_relative(goal),
        None => f64::NAN,
        Some(s) => t.lower_bound(s, goal).unwrap_or(f64::NAN),
    }
}

/// The admissible lower bound of one query, as `Table::lower_bound` defines it.
#[inline]
pub fn lower_bound_row(t: &Table, start: Option<&Pose>, goal: &Pose) -> omnisynth::Result<f64> {
    match start {
        Some(s) => t.lower_bound(s, goal),
        None => {
            goal.check()?;
            Ok(t.lower_bound_relative(goal))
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
                p.x, p.y, robot.wheel_distance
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
