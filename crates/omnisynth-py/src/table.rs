//! The Python `Table`, `GridSpec` and `build_table`.

use crate::batch::{cost_fast, cost_row, lower_bound_fast, lower_bound_row};
use crate::errors::{guard, lib_err, panic_message, TableError};
use crate::query::{numbers, single, solve_one};
use crate::traj::PyTrajectory;
use omnisynth::table::{BackendChoice, GridSpec, InnerGrid, Table, TableBuilder};
use omnisynth::Pose;
use omnisynth_gpu::resolve;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// A table: the embedded default one or one loaded from a file.
enum TableRef {
    Embedded(&'static Table),
    Loaded(Box<Table>),
}

impl std::ops::Deref for TableRef {
    type Target = Table;
    fn deref(&self) -> &Table {
        match self {
            TableRef::Embedded(t) => t,
            TableRef::Loaded(t) => t,
        }
    }
}

/// A synthesis table of optimal times over a region around the start:
/// nanosecond interpolated costs, an admissible lower bound and a seeded
/// exact solve (the heuristic and steering function of sampling planners).
///
/// Queries outside the table's extent are answered exactly by the solver
/// (tens of microseconds instead of nanoseconds).
#[pyclass(frozen, name = "Table", module = "omnisynth")]
pub struct PyTable {
    table: TableRef,
    path: Option<String>,
}

impl PyTable {
    /// The library table.
    pub fn table(&self) -> &Table {
        &self.table
    }

    /// The embedded default table.
    pub fn embedded_ref() -> PyResult<&'static Table> {
        guard(|| Ok(Table::embedded()))
    }

    /// Load `path` (errors as `TableError`).
    fn load_path(py: Python<'_>, path: PathBuf) -> PyResult<PyTable> {
        let shown = path.display().to_string();
        let t = py.detach(|| crate::errors::guard_lib(|| Table::load(&path)));
        let t = t.map_err(|e| e.into_py(None))?;
        Ok(PyTable { table: TableRef::Loaded(Box::new(t)), path: Some(shown) })
    }
}

/// Whether a query is answered by interpolation (nanoseconds: no need to
/// release the GIL).
fn covered(t: &Table, start: Option<&Pose>, goal: &Pose) -> bool {
    let g = match start {
        Some(s) => s.relative(goal),
        None => *goal,
    };
    t.covers(&g)
}

#[pymethods]
impl PyTable {
    /// The default table embedded in the package (no file access).
    #[staticmethod]
    fn embedded() -> PyResult<PyTable> {
        Ok(PyTable { table: TableRef::Embedded(PyTable::embedded_ref()?), path: None })
    }

    /// Load and validate a ``.omt`` table file.
    ///
    /// Raises ``TableError`` (an ``OSError``) when the file is missing or
    /// unreadable, corrupt, of an unsupported format version, or a shard.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<PyTable> {
        PyTable::load_path(py, path)
    }

    /// Interpolated optimal time from ``starts`` (default: the origin facing
    /// θ = 0) to ``goals``; exact outside the extent.
    ///
    /// ``goals`` and ``starts`` are one pose ``(x, y, theta)`` or an ``(n, 3)``
    /// array (float64 or float32, any strides; one start is used for every
    /// goal). Returns a float for one query, an ``(n,)`` float64 array for a
    /// batch (computed on all cores with the GIL released). Raises
    /// ``ValueError`` for non-finite or out-of-range poses, naming the row.
    #[pyo3(signature = (goals, starts = None))]
    fn cost<'py>(
        &self,
        py: Python<'py>,
        goals: &Bound<'py, PyAny>,
        starts: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let t: &Table = &self.table;
        numbers(
            py,
            goals,
            starts,
            |s, g| cost_fast(t, s, g),
            |s, g| cost_row(t, s, g),
            Some(&|g: &[Pose], out: &mut [f64]| t.cost_slice(g, out)),
            |s, g| covered(t, s, g),
        )
    }

    /// A lower bound on the exact optimal time (admissible for A*), for one
    /// query or an ``(n, 3)`` batch like :meth:`cost`.
    #[pyo3(signature = (goals, starts = None))]
    fn lower_bound<'py>(
        &self,
        py: Python<'py>,
        goals: &Bound<'py, PyAny>,
        starts: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let t: &Table = &self.table;
        numbers(
            py,
            goals,
            starts,
            |s, g| lower_bound_fast(t, s, g),
            |s, g| lower_bound_row(t, s, g),
            None,
            |_, _| true,
        )
    }

    /// The exact optimal trajectory from ``start`` to ``goal``, seeded from
    /// the table (falls back to the full solver).
    #[pyo3(signature = (goal, start = None))]
    fn solve(
        &self,
        py: Python<'_>,
        goal: &Bound<'_, PyAny>,
        start: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyTrajectory> {
        let t: &Table = &self.table;
        let traj = solve_one(py, goal, start, |s, g| t.solve(s.unwrap_or(&Pose::IDENTITY), g))?;
        Ok(PyTrajectory::model(traj))
    }

    /// The optimal family stored at the node nearest the goal (seen from
    /// ``start``), or ``None`` outside the extent.
    #[pyo3(signature = (goal, start = None))]
    fn family_at(
        &self,
        goal: &Bound<'_, PyAny>,
        start: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Option<&'static str>> {
        let (s, g) = checked_single(goal, start)?;
        let rel = s.unwrap_or(Pose::IDENTITY).relative(&g);
        guard(|| Ok(self.table.family_at(&rel).map(|f| f.name())))
    }

    /// True when the goal (seen from ``start``) is inside the extent, where
    /// :meth:`cost` interpolates.
    #[pyo3(signature = (goal, start = None))]
    fn covers(&self, goal: &Bound<'_, PyAny>, start: Option<&Bound<'_, PyAny>>) -> PyResult<bool> {
        let (s, g) = checked_single(goal, start)?;
        Ok(self.table.covers(&s.unwrap_or(Pose::IDENTITY).relative(&g)))
    }

    /// The largest distance ``|p|`` (model units) the table interpolates.
    #[getter]
    fn extent(&self) -> f64 {
        self.table.spec().extent
    }

    /// The grid: extent, cells and node count.
    #[getter]
    fn spec(&self) -> PyGridSpec {
        PyGridSpec(*self.table.spec())
    }

    /// The finer grid near the start (``None`` if the table has none); the
    /// lookups use it for ``|p|`` up to its extent.
    #[getter]
    fn inner_spec(&self) -> Option<PyGridSpec> {
        self.table.grids().inner.map(PyGridSpec)
    }

    /// The file the table was loaded from, or ``None`` for the embedded table.
    #[getter]
    fn path(&self) -> Option<String> {
        self.path.clone()
    }

    /// How the table was built (the header's backend, e.g. ``"cpu"``).
    #[getter]
    fn backend(&self) -> String {
        self.table.data().header.provenance.backend.clone()
    }

    fn __repr__(&self) -> String {
        let s = self.table.spec();
        let from = self.path.as_deref().map_or("embedded".to_string(), |p| format!("{p:?}"));
        format!(
            "Table({from}, extent={}, xy_cells={}, theta_cells={}, nodes={})",
            s.extent,
            s.xy_cells,
            s.theta_cells,
            self.table.grids().node_count()
        )
    }
}

/// One pose (and start), with the library's finiteness check.
fn checked_single(
    goal: &Bound<'_, PyAny>,
    start: Option<&Bound<'_, PyAny>>,
) -> PyResult<(Option<Pose>, Pose)> {
    let (s, g) = single(goal, start)?;
    for p in s.iter().chain(std::iter::once(&g)) {
        p.check().map_err(|e| lib_err(e, None))?;
    }
    Ok((s, g))
}

/// The grid of a table: extent ``R`` (model units), ``xy_cells`` across
/// ``[0, R]``, ``theta_cells`` over the full turn.
#[pyclass(frozen, eq, name = "GridSpec", module = "omnisynth")]
#[derive(PartialEq)]
pub struct PyGridSpec(GridSpec);

#[pymethods]
impl PyGridSpec {
    /// The largest distance ``|p|`` covered (model units).
    #[getter]
    fn extent(&self) -> f64 {
        self.0.extent
    }
    /// Cells across ``[0, extent]``.
    #[getter]
    fn xy_cells(&self) -> u32 {
        self.0.xy_cells
    }
    /// Heading cells over ``2π``.
    #[getter]
    fn theta_cells(&self) -> u32 {
        self.0.theta_cells
    }
    /// Nodes in the grid.
    #[getter]
    fn node_count(&self) -> u64 {
        self.0.node_count()
    }
    /// Node spacing in x and y, ``extent / xy_cells``.
    #[getter]
    fn cell_size(&self) -> f64 {
        self.0.h()
    }
    /// Heading spacing, ``2π / theta_cells``.
    #[getter]
    fn heading_step(&self) -> f64 {
        self.0.dtheta()
    }
    fn __repr__(&self) -> String {
        format!(
            "GridSpec(extent={}, xy_cells={}, theta_cells={}, node_count={})",
            self.0.extent,
            self.0.xy_cells,
            self.0.theta_cells,
            self.0.node_count()
        )
    }
}

/// `ENOENT`, the OS error number of a missing file or directory (POSIX).
const ENOENT: i32 = 2;

/// Progress reports at most this often.
const PROGRESS_EVERY: Duration = Duration::from_millis(250);

/// The progress reporter of a build: a bar on stderr, a Python callable, or nothing.
struct Progress {
    total: u64,
    done: AtomicU64,
    last: Mutex<Instant>,
    bar: bool,
    callback: Option<Py<PyAny>>,
    /// The first exception the callback raised (the build is stopped).
    error: Mutex<Option<PyErr>>,
}

/// The unwind payload that stops a build whose progress callback raised.
struct Cancelled;

impl Progress {
    fn tick(&self, n: u64) {
        let done = self.done.fetch_add(n, Ordering::Relaxed) + n;
        let finished = done >= self.total;
        let Ok(mut last) = (if finished {
            self.last.lock().map_err(|_| ())
        } else {
            self.last.try_lock().map_err(|_| ())
        }) else {
            return;
        };
        if !finished && last.elapsed() < PROGRESS_EVERY {
            return;
        }
        *last = Instant::now();
        if self.bar {
            let pct = 100.0 * done as f64 / self.total.max(1) as f64;
            eprint!("\rbuilding table: {done}/{} nodes ({pct:.1}%)", self.total);
            if finished {
                eprintln!();
            }
        }
        if let Some(cb) = &self.callback {
            let r = Python::attach(|py| cb.bind(py).call1((done, self.total)).map(|_| ()));
            if let Err(e) = r {
                if let Ok(mut slot) = self.error.lock() {
                    slot.get_or_insert(e);
                }
                drop(last);
                // Stop the build: unwinds through rayon to the caller's
                // catch_unwind without running the panic hook.
                std::panic::resume_unwind(Box::new(Cancelled));
            }
        }
    }
}

/// Build a table by solving every node exactly, write it atomically to
/// ``path`` and return it loaded.
///
/// ``extent`` is the largest ``|p|`` covered (model units), ``xy_cells`` the
/// cells across ``[0, extent]`` and ``theta_cells`` those over the full turn.
/// ``inner`` is the finer grid near the start: ``"auto"`` (extent ``6h``
/// with spacing ``h/4`` and the same headings, none for fewer than 16 xy
/// cells; also what ``None`` means), ``"none"`` (no inner grid), or
/// ``(extent, xy_cells, theta_cells)``.
/// ``backend`` is ``"cpu"`` (exact, all cores), ``"gpu"`` (the WGSL kernels,
/// suspect nodes re-solved exactly) or ``"auto"`` (a GPU adapter if one is
/// found, the CPU otherwise). ``progress`` is ``True`` (a line on stderr),
/// ``False``, or a callable ``progress(done, total)``; an exception it raises
/// stops the build and is re-raised.
///
/// Raises ``ValueError`` for an invalid grid or backend name, ``TableError``
/// when the file cannot be written, ``RuntimeError`` when the GPU fails.
#[pyfunction]
#[pyo3(
    signature = (path, extent, xy_cells, theta_cells, backend = "auto", progress = None, inner = None),
    text_signature = "(path, extent, xy_cells, theta_cells, backend='auto', progress=True, inner='auto')"
)]
#[allow(clippy::too_many_arguments)]
pub fn build_table(
    py: Python<'_>,
    path: PathBuf,
    extent: f64,
    xy_cells: i64,
    theta_cells: i64,
    backend: &str,
    progress: Option<&Bound<'_, PyAny>>,
    inner: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyTable> {
    let cells = |name: &str, v: i64| {
        u32::try_from(v).map_err(|_| {
            PyValueError::new_err(format!(
                "grid {name} must be in 1..={} (got {v})",
                omnisynth::internal::table::grid::MAX_CELLS
            ))
        })
    };
    let spec =
        GridSpec::new(extent, cells("xy_cells", xy_cells)?, cells("theta_cells", theta_cells)?)
            .map_err(|e| lib_err(e, None))?;
    let inner = inner_grid(inner, &cells)?;
    let grids = inner.grids(spec).map_err(|e| lib_err(e, None))?;
    let choice: BackendChoice = backend.parse().map_err(|e| lib_err(e, None))?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        if !dir.is_dir() {
            let shown = path.display().to_string();
            return Err(TableError::new_err((
                ENOENT,
                format!("directory {} does not exist", dir.display()),
                shown,
            )));
        }
    }
    let (bar, callback) = match progress {
        None => (true, None),
        Some(p) if p.is_callable() => (false, Some(p.clone().unbind())),
        Some(p) => match p.extract::<bool>() {
            Ok(b) => (b, None),
            Err(_) => {
                return Err(PyTypeError::new_err(
                    "progress must be True, False or a callable(done, total)",
                ))
            }
        },
    };
    let prog = Progress {
        total: grids.node_count(),
        done: AtomicU64::new(0),
        last: Mutex::new(Instant::now()),
        bar,
        callback,
        error: Mutex::new(None),
    };
    let resolved = py.detach(|| resolve(choice)).map_err(|e| lib_err(e, None))?;
    // The provenance names the backend kind, not the adapter.
    let kind = if resolved.backend.name() == "cpu" { "cpu" } else { "gpu" };
    let command = format!(
        "omnisynth.build_table({:?}, {}, {}, {}, backend={:?}, inner={})",
        path.display().to_string(),
        extent,
        xy_cells,
        theta_cells,
        kind,
        grids.inner.map_or("None".to_string(), |g| format!(
            "({}, {}, {})",
            g.extent, g.xy_cells, g.theta_cells
        ))
    );
    let result = py.detach(|| {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let tick = |n: u64| prog.tick(n);
            TableBuilder::new(spec)
                .inner(inner)
                .command(command)
                .progress(&tick)
                .build(resolved.backend.as_ref())?
                .write(&path)
        }))
    });
    if let Some(e) = prog.error.lock().ok().and_then(|mut s| s.take()) {
        return Err(e);
    }
    match result {
        Ok(Ok(())) => PyTable::load_path(py, path),
        Ok(Err(e)) => Err(lib_err(e, None)),
        Err(p) => Err(PyRuntimeError::new_err(format!(
            "internal error in omnisynth while building a table: {}",
            panic_message(&*p)
        ))),
    }
}

/// The inner grid `build_table`'s ``inner`` asks for: ``None`` or a string
/// in the library's syntax (``"auto"``, ``"none"``, ``"R/N/M"``), or a tuple
/// ``(extent, xy_cells, theta_cells)``.
fn inner_grid(
    inner: Option<&Bound<'_, PyAny>>,
    cells: &dyn Fn(&str, i64) -> PyResult<u32>,
) -> PyResult<InnerGrid> {
    let usage = "inner must be \"auto\" (or None), \"none\" or (extent, xy_cells, theta_cells)";
    let Some(v) = inner.filter(|v| !v.is_none()) else { return Ok(InnerGrid::Auto) };
    if let Ok(name) = v.extract::<String>() {
        return name
            .parse::<InnerGrid>()
            .map_err(|e| PyValueError::new_err(format!("{usage} (got {name:?}: {e})")));
    }
    let (r, n, m) = v
        .extract::<(f64, i64, i64)>()
        .map_err(|_| PyTypeError::new_err(format!("{usage} (got {})", type_name(v))))?;
    Ok(InnerGrid::Grid(GridSpec {
        extent: r,
        xy_cells: cells("inner xy_cells", n)?,
        theta_cells: cells("inner theta_cells", m)?,
    }))
}

/// A Python value's type name, for error messages.
fn type_name(v: &Bound<'_, PyAny>) -> String {
    v.get_type().name().map_or_else(|_| "?".to_string(), |n| n.to_string())
}
