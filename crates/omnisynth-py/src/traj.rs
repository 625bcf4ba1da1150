//! The Python `Trajectory`: an exact optimal trajectory, in model or physical units.

use crate::errors::{guard, lib_err};
use crate::poses::pose_tuple;
use numpy::ndarray::Array2;
use numpy::{PyArray2, ToPyArray};
use omnisynth::{Layout, Pose, Robot, Trajectory};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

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
    /// The wheel layout when not the kiwi.
    layout: Option<Arc<Layout>>,
}

impl PyTrajectory {
    /// A model-unit trajectory.
    pub fn model(inner: Trajectory) -> PyTrajectory {
        PyTrajectory { inner, robot: None, layout: None }
    }

    /// A model-unit trajectory of `layout` (the kiwi's is a plain [`PyTrajectory::model`]).
    pub fn on_layout(inner: Trajectory, layout: &Arc<Layout>) -> PyTrajectory {
        let layout = (!layout.is_kiwi()).then(|| Arc::clone(layout));
        PyTrajectory { inner, robot: None, layout }
    }

    /// The library's trajectory.
    pub fn inner(&self) -> &Trajectory {
        &self.inner
    }

    /// A physical trajectory of `robot` (durations in seconds, start in metres).
    pub fn physical(inner: Trajectory, robot: Robot) -> PyTrajectory {
        PyTrajectory { inner, robot: Some(robot), layout: None }
    }

    /// A physical trajectory of `robot` with wheel layout `layout`.
    pub fn physical_on(inner: Trajectory, robot: Robot, layout: &Arc<Layout>) -> PyTrajectory {
        let layout = (!layout.is_kiwi()).then(|| Arc::clone(layout));
        PyTrajectory { inner, robot: Some(robot), layout }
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
    /// (fractions of the speed bound, in ``[-1, 1]``) and the duration. For
    /// a trajectory of another layout, ``(n, wheels + 1)``: every wheel's
    /// speed, then the duration.
    #[getter]
    fn segments<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let s = &self.inner.segments();
        if let Some(l) = &self.layout {
            let n = l.wheels();
            let mut a = Array2::zeros((s.len(), n + 1));
            for (i, seg) in s.iter().enumerate() {
                for (j, w) in l.wheel_speeds(seg).into_iter().enumerate() {
                    a[[i, j]] = w;
                }
                a[[i, n]] = seg.duration();
            }
            return a.to_pyarray(py);
        }
        let mut a = Array2::zeros((s.len(), 4));
        for (i, seg) in s.iter().enumerate() {
            a[[i, 0]] = seg.controls()[0];
            a[[i, 1]] = seg.controls()[1];
            a[[i, 2]] = seg.controls()[2];
            a[[i, 3]] = seg.duration();
        }
        a.to_pyarray(py)
    }

    /// The segments as an ``(n, 4)`` float64 array of body twists
    /// ``ux, uy, omega`` (model units) and durations, for any layout.
    #[getter]
    fn twists<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let s = &self.inner.segments();
        let mut a = Array2::zeros((s.len(), 4));
        for (i, seg) in s.iter().enumerate() {
            let t = seg.twist();
            a[[i, 0]] = t.ux;
            a[[i, 1]] = t.uy;
            a[[i, 2]] = t.omega;
            a[[i, 3]] = seg.duration();
        }
        a.to_pyarray(py)
    }

    /// The wheel layout of this trajectory (``None`` for the kiwi's).
    #[getter]
    fn layout(&self) -> Option<crate::layout::PyLayout> {
        self.layout.as_ref().map(|l| crate::layout::PyLayout { inner: Arc::clone(l) })
    }

    /// The largest violation of the maximum principle's support condition
    /// along this trajectory (in model units) under the costate that
    /// certifies it as an extremal of its layout (0 for an exact one;
    /// docs/MATH.md §11.2).
    fn certificate_gap(&self) -> PyResult<f64> {
        guard(|| {
            let model = match &self.robot {
                Some(r) => r.trajectory_to_model(&self.inner),
                None => self.inner.clone(),
            };
            let gap = match &self.layout {
                Some(l) => l.certificate(&model).gap,
                None => Layout::kiwi().certificate(&model).gap,
            };
            Ok(gap)
        })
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

    /// The velocity commands every ``dt`` seconds **and** at every switch
    /// time (no sample straddles a switch), ending with a stop at the end
    /// time, as a dict of NumPy arrays with one row per sample:
    ///
    /// * ``t``, ``duration`` -- ``(k,)``: when each sample starts and how long
    ///   it holds (until the next; 0 for the final stop);
    /// * ``segment`` -- ``(k,)`` int64: the segment in force (the number of
    ///   segments for the final stop);
    /// * ``twist`` -- ``(k, 3)``: ``(vx, vy, omega)`` in ``base_link``
    ///   (``geometry_msgs/Twist``'s ``linear.x``, ``linear.y``, ``angular.z``);
    /// * ``wheel_speeds`` -- ``(k, 3)``: rim speeds (m/s);
    /// * ``wheel_rates`` -- ``(k, 3)`` rad/s, or ``None`` without a wheel radius;
    /// * ``switch_times`` -- ``(n - 1,)``: when each segment gives way to the next.
    ///
    /// Units and frame are the robot's (model units and the default frame
    /// for a model-unit trajectory). Raises ``ValueError`` when ``dt`` is not
    /// a finite positive number or gives more than ten million samples.
    fn commands<'py>(&self, py: Python<'py>, dt: f64) -> PyResult<Bound<'py, PyDict>> {
        let robot = self.robot.unwrap_or(Robot::UNIT);
        let cmds =
            py.detach(|| guard(|| robot.commands(&self.inner, dt).map_err(|e| lib_err(e, None))))?;
        let k = cmds.len();
        let (mut twist, mut speeds, mut rates) =
            (Array2::zeros((k, 3)), Array2::zeros((k, 3)), Array2::zeros((k, 3)));
        for (i, c) in cmds.iter().enumerate() {
            let tw = [c.twist.vx, c.twist.vy, c.twist.omega];
            for j in 0..3 {
                twist[[i, j]] = tw[j];
                speeds[[i, j]] = c.wheel_speeds[j];
                rates[[i, j]] = c.wheel_rates.map_or(f64::NAN, |w| w[j]);
            }
        }
        let d = PyDict::new(py);
        d.set_item("t", cmds.iter().map(|c| c.t).collect::<Vec<_>>().to_pyarray(py))?;
        d.set_item("duration", cmds.iter().map(|c| c.duration).collect::<Vec<_>>().to_pyarray(py))?;
        d.set_item(
            "segment",
            cmds.iter().map(|c| c.segment as i64).collect::<Vec<_>>().to_pyarray(py),
        )?;
        d.set_item("twist", twist.to_pyarray(py))?;
        d.set_item("wheel_speeds", speeds.to_pyarray(py))?;
        if robot.frame.wheel_radius.is_some() {
            d.set_item("wheel_rates", rates.to_pyarray(py))?;
        } else {
            d.set_item("wheel_rates", py.None())?;
        }
        d.set_item("switch_times", robot.switch_times(&self.inner).to_pyarray(py))?;
        Ok(d)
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
