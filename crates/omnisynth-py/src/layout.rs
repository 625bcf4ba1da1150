//! `omnisynth.Layout`: a base given by its wheels (docs/MATH.md §11), for
//! the `layout=` argument of `solve` and `solve_batch`.

use crate::errors::{guard, lib_err};
use omnisynth::{Layout, Pose, Trajectory};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::sync::Arc;

/// A wheel layout: wheel ``i`` bounds ``|m_i · (ux, uy, omega)| <= 1`` (its
/// rim speed over its bound), in the kiwi's normalised units. Build one with
/// :meth:`kiwi`, :meth:`xdrive`, :meth:`mecanum`, :meth:`omni` or
/// :meth:`rows`; bad input (non-finite entries, rank below 3, fewer than 3 or
/// more than 16 wheels, mecanum ``a + b <= 0``) raises ``ValueError``.
#[pyclass(frozen, name = "Layout", module = "omnisynth")]
#[derive(Clone)]
pub struct PyLayout {
    /// The library's layout (shared: batches read it from every thread).
    pub inner: Arc<Layout>,
}

/// A layout constructor's result as a Python value or `ValueError`.
fn made(r: omnisynth::Result<Layout>) -> PyResult<PyLayout> {
    guard(|| r.map(|l| PyLayout { inner: Arc::new(l) }).map_err(|e| lib_err(e, None)))
}

#[pymethods]
impl PyLayout {
    /// The kiwi: three omniwheels at 0°, 120°, 240° (the default everywhere).
    #[staticmethod]
    fn kiwi() -> PyLayout {
        PyLayout { inner: Arc::new(Layout::kiwi()) }
    }

    /// Four omniwheels at 45°, 135°, 225°, 315° (the X drive).
    #[staticmethod]
    fn xdrive() -> PyLayout {
        PyLayout { inner: Arc::new(Layout::xdrive()) }
    }

    /// Four mecanum wheels at ``(±a, ±b)`` with 45° rollers.
    #[staticmethod]
    fn mecanum(a: f64, b: f64) -> PyResult<PyLayout> {
        made(Layout::mecanum(a, b))
    }

    /// Omniwheels at the given angles (degrees from the body x axis), at
    /// distance 1, driving tangentially.
    #[staticmethod]
    fn omni(degrees: Vec<f64>) -> PyResult<PyLayout> {
        made(Layout::omni(&degrees))
    }

    /// A layout from its rows ``(m_x, m_y, m_omega)``, one per wheel: any
    /// sequence of three-number sequences (tuples, lists, an ``(n, 3)`` array).
    #[staticmethod]
    fn rows(rows: Vec<Vec<f64>>) -> PyResult<PyLayout> {
        let r = rows
            .iter()
            .enumerate()
            .map(|(i, row)| {
                <[f64; 3]>::try_from(row.as_slice()).map_err(|_| {
                    PyValueError::new_err(format!(
                        "row {} has {} entries; a wheel row has length 3: (m_x, m_y, m_omega)",
                        i + 1,
                        row.len()
                    ))
                })
            })
            .collect::<PyResult<Vec<[f64; 3]>>>()?;
        made(Layout::rows(&r))
    }

    /// The number of wheels.
    #[getter]
    fn wheels(&self) -> usize {
        self.inner.wheels()
    }

    /// The rows ``m_i`` as ``(m_x, m_y, m_omega)`` tuples.
    #[getter]
    fn matrix(&self) -> Vec<(f64, f64, f64)> {
        self.inner.rows_of_m().iter().map(|m| (m[0], m[1], m[2])).collect()
    }

    /// The vertices ``(ux, uy, omega)`` of the polytope of admissible twists.
    #[getter]
    fn vertices(&self) -> Vec<(f64, f64, f64)> {
        self.inner.vertices().iter().map(|v| (v[0], v[1], v[2])).collect()
    }

    /// The fastest turn rate over admissible twists.
    #[getter]
    fn max_spin(&self) -> f64 {
        self.inner.max_spin()
    }

    /// The fastest linear speed over admissible twists.
    #[getter]
    fn max_speed(&self) -> f64 {
        self.inner.max_speed()
    }

    /// True for the kiwi's polytope (solved by the kiwi solver).
    #[getter]
    fn is_kiwi(&self) -> bool {
        self.inner.is_kiwi()
    }

    fn __repr__(&self) -> String {
        format!("Layout({})", self.inner.spec())
    }
}

/// The exact optimum of one query on `layout` (the kiwi through
/// `omnisynth::solve` itself, bit for bit).
pub fn solve_row_on(
    layout: &Layout,
    start: Option<&Pose>,
    goal: &Pose,
) -> omnisynth::Result<Trajectory> {
    if layout.is_kiwi() {
        return crate::batch::solve_row(start, goal);
    }
    omnisynth::solve_with(layout, start.unwrap_or(&Pose::IDENTITY), goal)
}
