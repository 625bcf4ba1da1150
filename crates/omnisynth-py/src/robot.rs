//! The Python `Robot`: the same calls in physical units.

use crate::batch::{cost_row, lower_bound_row, pair_to_model};
use crate::errors::{guard, lib_err};
use crate::layout::PyLayout;
use crate::poses::{pose_tuple, Poses};
use crate::query::{numbers, solve_many, solve_one};
use crate::table::PyTable;
use crate::traj::PyTrajectory;
use crate::units::PyRobot;
use numpy::ndarray::Array2;
use numpy::{PyArray2, ToPyArray};
use omnisynth::table::Table;
use omnisynth::{Frame, Pose, Robot, Wheel};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::sync::Arc;

/// The table a robot query uses: the given one or the embedded default.
fn table_of<'a>(table: &'a Option<PyRef<'a, PyTable>>) -> PyResult<&'a Table> {
    match table {
        Some(t) => Ok(t.table()),
        None => PyTable::embedded_ref(),
    }
}

#[pymethods]
impl PyRobot {
    #[new]
    #[pyo3(signature = (wheel_distance, rim_speed, *, forward = 0.0, wheel_radius = None))]
    fn new(
        wheel_distance: f64,
        rim_speed: f64,
        forward: f64,
        wheel_radius: Option<f64>,
    ) -> PyResult<PyRobot> {
        Robot::new(wheel_distance, rim_speed)
            .and_then(|r| r.with_frame(Frame::new(forward, wheel_radius)?))
            .map(PyRobot::from)
            .map_err(|e| lib_err(e, None))
    }

    /// The angle (radians, counter-clockwise) from wheel 1's ray to
    /// ``base_link``'s +x axis: a ``base_link`` yaw is ``theta + forward``.
    #[getter]
    fn forward(&self) -> f64 {
        self.r.frame.forward
    }

    /// The wheel radius in metres (for wheel rates in rad/s), or ``None``.
    #[getter]
    fn wheel_radius(&self) -> Option<f64> {
        self.r.frame.wheel_radius
    }

    /// :meth:`solve` between ``base_link`` poses ``(x, y, yaw)``: the yaw of
    /// ``base_link``'s +x axis instead of the heading to wheel 1.
    #[pyo3(signature = (goal, start = None))]
    fn solve_base(
        &self,
        py: Python<'_>,
        goal: &Bound<'_, PyAny>,
        start: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyTrajectory> {
        let r = self.r;
        let t = solve_one(py, goal, start, |s, g| r.solve_base(s.unwrap_or(&Pose::IDENTITY), g))?;
        Ok(PyTrajectory::physical(t, r))
    }

    /// Centre-to-wheel distance ``L`` in metres.
    #[getter]
    fn wheel_distance(&self) -> f64 {
        self.r.wheel_distance
    }

    /// Rim-speed bound ``V`` in metres per second.
    #[getter]
    fn rim_speed(&self) -> f64 {
        self.r.rim_speed
    }

    /// Seconds per model time unit, ``L / V``.
    #[getter]
    fn time_scale(&self) -> f64 {
        self.r.time_scale()
    }

    /// The time-optimal trajectory from ``start`` (default: the origin facing
    /// θ = 0) to ``goal``, in metres and seconds, for the wheel ``layout``
    /// (default: the kiwi; in this robot's model units, e.g. from
    /// :meth:`layout`).
    #[pyo3(signature = (goal, start = None, *, layout = None))]
    fn solve(
        &self,
        py: Python<'_>,
        goal: &Bound<'_, PyAny>,
        start: Option<&Bound<'_, PyAny>>,
        layout: Option<PyRef<'_, PyLayout>>,
    ) -> PyResult<PyTrajectory> {
        let r = self.r;
        match layout {
            Some(l) => {
                let l = Arc::clone(&l.inner);
                let t = solve_one(py, goal, start, |s, g| {
                    r.solve_with(&l, s.unwrap_or(&Pose::IDENTITY), g)
                })?;
                Ok(PyTrajectory::physical_on(t, r, &l))
            }
            None => {
                let t =
                    solve_one(py, goal, start, |s, g| r.solve(s.unwrap_or(&Pose::IDENTITY), g))?;
                Ok(PyTrajectory::physical(t, r))
            }
        }
    }

    /// The layout of a base whose wheels are given in metres, each wheel's
    /// rim speed bounded by ``rim_speed``, in this robot's model units:
    /// ``wheels`` is a sequence of ``(x, y, drive, roller)`` — the contact
    /// point (metres, body frame), the rim's drive direction and the angle
    /// of the rollers' normal from it (radians; 0 for an omniwheel, ±π/4 for
    /// 45° mecanum). Bad wheels raise ``ValueError`` naming the wheel.
    fn layout(&self, wheels: Vec<Vec<f64>>) -> PyResult<PyLayout> {
        let w = wheels
            .iter()
            .enumerate()
            .map(|(i, w)| match w.as_slice() {
                &[x, y, drive, roller] => Ok(Wheel { x, y, drive, roller }),
                _ => Err(PyValueError::new_err(format!(
                    "wheel {} has {} entries; a wheel is (x, y, drive, roller)",
                    i + 1,
                    w.len()
                ))),
            })
            .collect::<PyResult<Vec<Wheel>>>()?;
        guard(|| {
            self.r.layout(&w).map(|l| PyLayout { inner: Arc::new(l) }).map_err(|e| lib_err(e, None))
        })
    }

    /// :func:`omnisynth.solve_batch` in physical units: a list of
    /// trajectories, or with ``times=True`` an ``(n,)`` array of seconds.
    #[pyo3(signature = (goals, starts = None, *, times = false))]
    fn solve_batch<'py>(
        &self,
        py: Python<'py>,
        goals: &Bound<'py, PyAny>,
        starts: Option<&Bound<'py, PyAny>>,
        times: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let r = self.r;
        solve_many(
            py,
            goals,
            starts,
            times,
            |s, g| r.solve(s.unwrap_or(&Pose::IDENTITY), g),
            |t| PyTrajectory::physical(t, r),
        )
    }

    /// :meth:`Table.cost` in physical units (seconds), with ``table`` (default:
    /// the embedded one).
    #[pyo3(signature = (goals, starts = None, table = None))]
    fn cost<'py>(
        &self,
        py: Python<'py>,
        goals: &Bound<'py, PyAny>,
        starts: Option<&Bound<'py, PyAny>>,
        table: Option<PyRef<'py, PyTable>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let t = table_of(&table)?;
        let r = self.r;
        let scale = r.time_scale();
        let slow = |s: Option<&Pose>, g: &Pose| {
            let (ms, mg) = pair_to_model(&r, s, g)?;
            Ok(scale * cost_row(t, ms.as_ref(), &mg)?)
        };
        numbers(
            py,
            goals,
            starts,
            |s, g| slow(s, g).unwrap_or(f64::NAN),
            slow,
            None,
            |s, g| {
                pair_to_model(&r, s, g)
                    .is_ok_and(|(ms, mg)| t.covers(&ms.map_or(mg, |ms| ms.relative(&mg))))
            },
        )
    }

    /// :meth:`Table.lower_bound` in physical units (seconds).
    #[pyo3(signature = (goals, starts = None, table = None))]
    fn lower_bound<'py>(
        &self,
        py: Python<'py>,
        goals: &Bound<'py, PyAny>,
        starts: Option<&Bound<'py, PyAny>>,
        table: Option<PyRef<'py, PyTable>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let t = table_of(&table)?;
        let r = self.r;
        let scale = r.time_scale();
        let slow = |s: Option<&Pose>, g: &Pose| {
            let (ms, mg) = pair_to_model(&r, s, g)?;
            Ok(scale * lower_bound_row(t, ms.as_ref(), &mg)?)
        };
        numbers(py, goals, starts, |s, g| slow(s, g).unwrap_or(f64::NAN), slow, None, |_, _| true)
    }

    /// Poses in metres expressed in model units (positions divided by ``L``):
    /// a tuple for one pose, an ``(n, 3)`` array for many.
    #[pyo3(name = "to_model")]
    fn py_to_model<'py>(
        &self,
        py: Python<'py>,
        poses: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let r = self.r;
        map_poses(py, poses, |p| r.to_model(p))
    }

    /// Poses in model units expressed in metres (positions multiplied by ``L``).
    #[pyo3(name = "from_model")]
    fn py_from_model<'py>(
        &self,
        py: Python<'py>,
        poses: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let r = self.r;
        map_poses(py, poses, |p| r.from_model(p))
    }

    fn __repr__(&self) -> String {
        let mut s = format!(
            "Robot(wheel_distance={}, rim_speed={}",
            self.r.wheel_distance, self.r.rim_speed
        );
        if self.r.frame != Frame::DEFAULT {
            s.push_str(&format!(", forward={:?}", self.r.frame.forward));
            if let Some(w) = self.r.frame.wheel_radius {
                s.push_str(&format!(", wheel_radius={w:?}"));
            }
        }
        s + ")"
    }
}

/// `f` over one pose (a tuple) or an `(n, 3)` array (a new array).
fn map_poses<'py>(
    py: Python<'py>,
    poses: &Bound<'py, PyAny>,
    f: impl Fn(&Pose) -> Pose,
) -> PyResult<Bound<'py, PyAny>> {
    let p = Poses::parse(poses, "poses")?;
    let rows = p.rows();
    match rows.len() {
        None => Ok(pose_tuple(&f(&rows.get(0))).into_pyobject(py)?.into_any()),
        Some(n) => {
            let mut a = Array2::zeros((n, 3));
            for i in 0..n {
                let q = f(&rows.get(i));
                a[[i, 0]] = q.x;
                a[[i, 1]] = q.y;
                a[[i, 2]] = q.theta;
            }
            let out: Bound<'py, PyArray2<f64>> = a.to_pyarray(py);
            Ok(out.into_any())
        }
    }
}
