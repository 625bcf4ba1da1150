//! The Python `Trajectory`: an exact optimal trajectory, in model or physical units.

use crate::errors::guard;
use crate::poses::pose_tuple;
use numpy::ndarray::Array2;
use numpy::{PyArray2, ToPyArray};
use omnisynth::{Pose, Robot, Trajectory};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// Most poses `sample_many` returns (a larger request is a `ValueError`).
pub const MAX_SAMPLES: f64 = 1.0e7;

/// An exact time-optimal trajectory: constant-wheel-speed segments run one
/// after another from `start`.
///
/// Times are in model units (or seconds for trajectories returned by a
/// `Robot`); poses are `(x, y, theta)` tuples (metres for a `Robot`).
#[pyclass(frozen, name = "Trajectory", module = "omnisynth")]
pub struct PyTrajectory {
    inner: Trajectory,
    robot: Option<Robot>,
}

impl PyTrajectory {
    /// A model-unit trajectory.
    pub fn model(inner: Trajectory) -> PyTrajectory {
        PyTrajectory { inner, robot: None }
    }

    /// A physical trajectory of `robot` (durations in seconds, start in metres).
    pub fn physical(inner: Trajectory, robot: Robot) -> PyTrajectory {
        PyTrajectory { inner, robot: Some(robot) }
    }

    /// The pose at time `t` in the trajectory's own units.
    fn pose_at(&self, t: f64) -> Pose {
        match &self.robot {
            Some(r) => r.sample(&self.inner, t),
            None => self.inner.sample(t),
        }
    }
}

#[pymethods]
impl PyTrajectory {
    /// Total duration (model time units, or seconds for a `Robot`'s trajectory).
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// The optimal family: ``"spin"``, ``"roll"``, ``"shuffle"`` or ``"tangent"``.
    #[getter]
    fn family(&self) -> &'static str {
        self.inner.family().name()
    }

    /// The segment structure as letters, e.g. ``"CPCSC"`` (C: turn about a
    /// wheel's contact, P: pivot, S: straight translation, …).
    #[getter]
    fn structure(&self) -> String {
        self.inner.structure()
    }

    /// The segments as an ``(n, 4)`` float64 array: wheel speeds ``v1, v2, v3``
    /// (fractions of the speed bound, in ``[-1, 1]``) and the duration.
    #[getter]
    fn segments<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let s = &self.inner.segments();
        let mut a = Array2::zeros((s.len(), 4));
        for (i, seg) in s.iter().enumerate() {
            a[[i, 0]] = seg.controls()[0];
            a[[i, 1]] = seg.controls()[1];
            a[[i, 2]] = seg.controls()[2];
            a[[i, 3]] = seg.duration();
        }
        a.to_pyarray(py)
    }

    /// Number of control switches (segments minus one).
    #[getter]
    fn switches(&self) -> usize {
        self.inner.switches()
    }

    /// The start pose ``(x, y, theta)``.
    #[getter]
    fn start(&self) -> (f64, f64, f64) {
        pose_tuple(&self.inner.start())
    }

    /// The pose ``(x, y, theta)`` reached at the end, integrated in closed form.
    #[getter]
    fn end_pose(&self) -> PyResult<(f64, f64, f64)> {
        guard(|| {
            let p = match &self.robot {
                Some(r) => r.end_pose(&self.inner),
                None => self.inner.end_pose(),
            };
            Ok(pose_tuple(&p))
        })
    }

    /// The switching line ``(theta0, y0)`` of the extremal seen from the start,
    /// or ``None`` (spins).
    #[getter]
    fn switching_line(&self) -> Option<(f64, f64)> {
        self.inner.line().map(|l| (l.theta0, l.y0))
    }

    /// The robot whose physical units this trajectory is in, or ``None`` for model units.
    #[getter]
    fn robot(&self) -> Option<crate::units::PyRobot> {
        self.robot.map(crate::units::PyRobot::from)
    }

    /// The pose ``(x, y, theta)`` at time ``t``, clamped to ``[0, time]``.
    ///
    /// Raises ``ValueError`` when ``t`` is not finite.
    fn sample(&self, t: f64) -> PyResult<(f64, f64, f64)> {
        if !t.is_finite() {
            return Err(PyValueError::new_err(format!("sample time must be finite (got {t})")));
        }
        guard(|| Ok(pose_tuple(&self.pose_at(t))))
    }

    /// Poses every ``dt`` from the start to the end (both included) as a
    /// ``(k, 3)`` float64 array.
    ///
    /// Raises ``ValueError`` when ``dt`` is not a finite positive number or
    /// would give more than ten million poses.
    fn sample_many<'py>(&self, py: Python<'py>, dt: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(PyValueError::new_err(format!(
                "sample_many step dt must be a finite number greater than 0 (got {dt})"
            )));
        }
        let total = self.inner.time();
        if total / dt > MAX_SAMPLES {
            return Err(PyValueError::new_err(format!(
                "sample_many step dt = {dt} gives more than {MAX_SAMPLES:.0} poses for a trajectory of {total}"
            )));
        }
        let poses = py.detach(|| {
            guard(|| {
                Ok(match &self.robot {
                    Some(r) => {
                        let m = r.trajectory_to_model(&self.inner);
                        m.sample_many(dt / r.time_scale())
                            .iter()
                            .map(|p| r.from_model(p))
                            .collect::<Vec<_>>()
                    }
                    None => self.inner.sample_many(dt),
                })
            })
        })?;
        let mut a = Array2::zeros((poses.len(), 3));
        for (i, p) in poses.iter().enumerate() {
            a[[i, 0]] = p.x;
            a[[i, 1]] = p.y;
            a[[i, 2]] = p.theta;
        }
        Ok(a.to_pyarray(py))
    }

    fn __repr__(&self) -> String {
        let unit = if self.robot.is_some() { " s" } else { "" };
        format!(
            "Trajectory(time={:.6}{unit}, family='{}', structure='{}', segments={})",
            self.inner.time(),
            self.inner.family().name(),
            self.inner.structure(),
            self.inner.segments().len()
        )
    }
}
