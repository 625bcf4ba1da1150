//! Python bindings of omnisynth (the extension module `omnisynth._omnisynth`,
//! re-exported by the Python package `omnisynth`).
//!
//! Every call validates its input and maps library errors to Python
//! exceptions (`ValueError`, `omnisynth.TableError`, `RuntimeError`); every
//! entry point runs behind a panic guard, so no Rust panic reaches Python as
//! `PanicException`. Batches run on all cores with the GIL released, reading
//! NumPy arrays in place.
#![deny(missing_docs)]

mod batch;
mod bench;
mod compare;
mod errors;
mod layout;
mod poses;
mod query;
mod robot;
mod rounds;
mod table;
mod traj;
mod units;

use batch::solve_row;
use pyo3::prelude::*;
use query::{solve_many, solve_one};
use traj::PyTrajectory;

/// The globally time-optimal trajectory from ``start`` (default: the origin
/// facing θ = 0) to ``goal``, in model units, for the wheel ``layout``
/// (an :class:`omnisynth.Layout`; default: the kiwi).
///
/// Poses are ``(x, y, theta)`` sequences or arrays. Raises ``ValueError`` for
/// non-finite coordinates or goals beyond the solver's range (1e6).
#[pyfunction]
#[pyo3(signature = (goal, start = None, *, layout = None))]
fn solve(
    py: Python<'_>,
    goal: &Bound<'_, PyAny>,
    start: Option<&Bound<'_, PyAny>>,
    layout: Option<PyRef<'_, layout::PyLayout>>,
) -> PyResult<PyTrajectory> {
    match layout {
        None => solve_one(py, goal, start, solve_row).map(PyTrajectory::model),
        Some(l) => {
            let l = std::sync::Arc::clone(&l.inner);
            let t = solve_one(py, goal, start, |s, g| layout::solve_row_on(&l, s, g))?;
            Ok(PyTrajectory::on_layout(t, &l))
        }
    }
}

/// :func:`solve` for every row of an ``(n, 3)`` array of goals (and of
/// ``starts``: one pose for all, or one per goal), on all cores with the GIL
/// released, for the wheel ``layout`` (default: the kiwi).
///
/// Returns a list of ``Trajectory``, or with ``times=True`` only their times
/// as an ``(n,)`` float64 array. A bad row raises ``ValueError`` naming it.
#[pyfunction]
#[pyo3(signature = (goals, starts = None, *, times = false, layout = None))]
fn solve_batch<'py>(
    py: Python<'py>,
    goals: &Bound<'py, PyAny>,
    starts: Option<&Bound<'py, PyAny>>,
    times: bool,
    layout: Option<PyRef<'py, layout::PyLayout>>,
) -> PyResult<Bound<'py, PyAny>> {
    match layout {
        None => solve_many(py, goals, starts, times, solve_row, PyTrajectory::model),
        Some(l) => {
            let l = std::sync::Arc::clone(&l.inner);
            solve_many(
                py,
                goals,
                starts,
                times,
                |s, g| layout::solve_row_on(&l, s, g),
                |t| PyTrajectory::on_layout(t, &l),
            )
        }
    }
}

/// The closed-form time of the linearised problem (the limit of
/// ``T(s·q) / s`` as ``s → 0``) for one relative goal.
#[pyfunction]
fn first_order_time(goal: &Bound<'_, PyAny>) -> PyResult<f64> {
    let (_, g) = query::single(goal, None)?;
    g.check().map_err(|e| errors::lib_err(e, None))?;
    errors::guard(|| Ok(omnisynth::internal::model::first_order_time(&g)))
}

/// The GPU adapter ``build_table(backend="gpu")`` would use, or ``None``
/// (always ``None`` in builds without GPU support).
#[pyfunction]
fn gpu_adapter(py: Python<'_>) -> Option<String> {
    py.detach(gpu_adapter_name)
}

/// The adapter name, when this build has the GPU builder.
pub(crate) fn gpu_adapter_name() -> Option<String> {
    std::panic::catch_unwind(omnisynth_gpu::adapter_name).ok().flatten()
}

/// The native module.
#[pymodule]
fn _omnisynth(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(solve, m)?)?;
    m.add_function(wrap_pyfunction!(solve_batch, m)?)?;
    m.add_function(wrap_pyfunction!(first_order_time, m)?)?;
    m.add_function(wrap_pyfunction!(gpu_adapter, m)?)?;
    m.add_function(wrap_pyfunction!(compare::compare, m)?)?;
    m.add_function(wrap_pyfunction!(table::build_table, m)?)?;
    m.add_function(wrap_pyfunction!(bench::_bench_cost_slice, m)?)?;
    m.add_function(wrap_pyfunction!(bench::_bench_cost_scalar, m)?)?;
    m.add_function(wrap_pyfunction!(bench::_bench_solve_batch, m)?)?;
    m.add_class::<PyTrajectory>()?;
    m.add_class::<layout::PyLayout>()?;
    m.add_class::<table::PyTable>()?;
    m.add_class::<table::PyGridSpec>()?;
    m.add_class::<units::PyRobot>()?;
    m.add("TableError", m.py().get_type::<errors::TableError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("GPU_SUPPORT", cfg!(feature = "gpu"))?;
    Ok(())
}
