//! The shape-polymorphic calls: one pose in, a float out; an `(n, 3)` array
//! in, an `(n,)` array out (computed with the GIL released, in rounds that
//! Ctrl-C interrupts).

use crate::batch::{self, pair, FastFn, SlowFn};
use crate::errors::{guard, guard_lib, Failure};
use crate::poses::{batch_len, Poses, Rows};
use crate::traj::PyTrajectory;
use numpy::PyArray1;
use omnisynth::{Pose, Trajectory};
use pyo3::prelude::*;
use pyo3::types::PyList;

/// Evaluate `slow` on `goals` (and `starts`): a float for one query, an
/// array for a batch (where `fast` answers and `slow` only where `fast` is
/// NaN; see [`batch::map_f64`]).
///
/// `cheap(start, goal)` says whether a single query may run with the GIL
/// held (nanosecond lookups); otherwise it is released.
pub fn numbers<'py>(
    py: Python<'py>,
    goals: &Bound<'py, PyAny>,
    starts: Option<&Bound<'py, PyAny>>,
    fast: impl FastFn,
    slow: impl SlowFn,
    bulk: Option<batch::BulkFn<'_>>,
    cheap: impl Fn(Option<&Pose>, &Pose) -> bool,
) -> PyResult<Bound<'py, PyAny>> {
    let g = Poses::parse(goals, "goals")?;
    let s = Poses::parse_opt(starts, "starts")?;
    let (gr, sr) = (g.rows(), s.as_ref().map(Poses::rows));
    match batch_len(&gr, sr.as_ref())? {
        None => {
            let (s0, g0) = pair(sr.as_ref(), &gr, 0);
            let run = || guard_lib(|| slow(s0.as_ref(), &g0));
            let v = if cheap(s0.as_ref(), &g0) { run() } else { py.detach(run) };
            let v = v.map_err(|e| e.into_py(None))?;
            Ok(v.into_pyobject(py)?.into_any())
        }
        Some(n) => {
            let out = batch::map_f64(py, &gr, sr.as_ref(), n, &fast, &slow, bulk)?;
            let v = out.map_err(|(row, e)| e.into_py(Some(row)))?;
            Ok(PyArray1::from_vec(py, v).into_any())
        }
    }
}

/// Solve every row of `goals` with `f` on all cores: a list of
/// trajectories, or with `times` only their times as an `(n,)` array.
pub fn solve_many<'py>(
    py: Python<'py>,
    goals: &Bound<'py, PyAny>,
    starts: Option<&Bound<'py, PyAny>>,
    times: bool,
    f: impl Fn(Option<&Pose>, &Pose) -> omnisynth::Result<Trajectory> + Sync,
    wrap: impl Fn(Trajectory) -> PyTrajectory,
) -> PyResult<Bound<'py, PyAny>> {
    let g = Poses::parse(goals, "goals")?;
    let s = Poses::parse_opt(starts, "starts")?;
    let (gr, sr) = (g.rows(), s.as_ref().map(Poses::rows));
    let n = batch_len(&gr, sr.as_ref())?.unwrap_or(1);
    let run = |i: usize, rows: (&Rows, Option<&Rows>)| {
        let (s, g) = pair(rows.1, rows.0, i);
        f(s.as_ref(), &g).map_err(Failure::Lib)
    };
    if times {
        let out = batch::map_each(py, n, |i| run(i, (&gr, sr.as_ref())).map(|t| t.time()))?;
        let v = out.map_err(|(row, e)| e.into_py(Some(row)))?;
        return Ok(PyArray1::from_vec(py, v).into_any());
    }
    let out = batch::map_each(py, n, |i| run(i, (&gr, sr.as_ref())))?;
    let v = out.map_err(|(row, e)| e.into_py(Some(row)))?;
    let items = v.into_iter().map(|t| Py::new(py, wrap(t))).collect::<PyResult<Vec<_>>>()?;
    Ok(PyList::new(py, items)?.into_any())
}

/// One exact solve with the GIL released.
pub fn solve_one(
    py: Python<'_>,
    goal: &Bound<'_, PyAny>,
    start: Option<&Bound<'_, PyAny>>,
    f: impl Fn(Option<&Pose>, &Pose) -> omnisynth::Result<Trajectory> + Send,
) -> PyResult<Trajectory> {
    let (s, g) = single(goal, start)?;
    py.detach(move || guard_lib(|| f(s.as_ref(), &g))).map_err(|e| e.into_py(None))
}

/// One pose (and optional start), refusing batches.
pub fn single(
    goal: &Bound<'_, PyAny>,
    start: Option<&Bound<'_, PyAny>>,
) -> PyResult<(Option<Pose>, Pose)> {
    let g = one_pose(goal, "goal")?;
    let s = match start {
        Some(s) if !s.is_none() => Some(one_pose(s, "start")?),
        _ => None,
    };
    Ok((s, g))
}

/// Exactly one pose.
fn one_pose(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Pose> {
    guard(|| match Poses::parse(obj, what)? {
        Poses::One(p) => Ok(p),
        _ => Err(pyo3::exceptions::PyValueError::new_err(format!(
            "{what} must be one pose (x, y, theta), not an (n, 3) array (use the batch call)"
        ))),
    })
}
