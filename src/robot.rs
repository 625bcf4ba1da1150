//! Physical units: a robot description and the scaling of docs/MATH.md §1.
//!
//! The solver works in a normalised model: the distance from the robot's
//! centre to each wheel is 1 and every wheel's rim speed is bounded by 1. A
//! real robot with centre-to-wheel distance `L` (metres) and rim-speed bound
//! `V` (metres per second) is the same system with lengths scaled by `L` and
//! time scaled by `L/V`:
//!
//! ```text
//! T_phys(x, y, θ) = (L/V) · T(x/L, y/L, θ)
//! ```
//!
//! Headings are angles and are not scaled. Wheel controls stay normalised:
//! a control of `1.0` means "the wheel's rim turns at the full speed `V`".
//!
//! ```
//! use omnisynth::{Pose, Robot};
//! let robot = Robot::new(0.2, 0.5).unwrap(); // wheels 20 cm from the centre, rims at most 0.5 m/s
//! let traj = robot.solve(&Pose::IDENTITY, &Pose::new(0.0, 0.0, 0.3)).unwrap();
//! // A pure rotation of 0.3 rad takes 0.3 model time units, i.e. 0.3 · 0.4 s.
//! assert!((traj.time() - 0.12).abs() < 1e-12);
//! ```

use crate::error::{fmt_num, Error, Result};
use crate::frame::Frame;
use crate::layout::Layout;
use crate::model::Pose;
use crate::trajectory::{SwitchingLine, Trajectory};

/// Smallest `|cos γ|` of a wheel's roller angle `γ` accepted by
/// [`Robot::layout`]: rollers nearer to parallel with the rim than
/// about 89.9° leave the wheel unable to push the base along its drive.
pub const MIN_ROLLER_COS: f64 = 1e-3;

/// One wheel of a base in physical units, for [`Robot::layout`]: where it
/// touches the ground, which way its rim drives, and its rollers.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Wheel {
    /// Contact point, metres, in the body frame (+x forward, +y left).
    pub x: f64,
    /// Contact point, metres, in the body frame.
    pub y: f64,
    /// Direction the rim drives the contact point, radians from the body +x
    /// axis (counter-clockwise).
    pub drive: f64,
    /// Angle `γ` of the rollers' normal `e` from the drive direction,
    /// radians, counter-clockwise: 0 for an omniwheel (rollers across the
    /// rim), ±π/4 for a 45° mecanum wheel.
    pub roller: f64,
}

/// A physical three-omniwheel robot: its size and the speed limit of its wheels.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Robot {
    /// Distance from the robot's centre to the contact point of each wheel, in metres (`L`).
    pub wheel_distance: f64,
    /// Largest rim (ground-contact) speed of any wheel, in metres per second (`V`).
    pub rim_speed: f64,
    /// The ROS `base_link` frame and wheel radius, for velocity commands
    /// (`src/commands.rs`; [`Frame::DEFAULT`] unless set with [`Robot::with_frame`]).
    #[serde(default)]
    pub frame: Frame,
}

impl Robot {
    /// The normalised robot of the model: `L = 1`, `V = 1` (physical units equal model units).
    pub const UNIT: Robot = Robot { wheel_distance: 1.0, rim_speed: 1.0, frame: Frame::DEFAULT };

    /// A robot with centre-to-wheel distance `wheel_distance` (m) and rim-speed
    /// bound `rim_speed` (m/s), with the default frame ([`Frame::DEFAULT`]:
    /// `base_link` +x towards wheel 1, no wheel radius).
    ///
    /// Both must be finite and strictly positive; otherwise
    /// [`Error::InvalidArgument`] names the offending parameter.
    pub fn new(wheel_distance: f64, rim_speed: f64) -> Result<Robot> {
        check_positive(
            "wheel_distance",
            "wheel distance (centre to wheel, metres)",
            wheel_distance,
        )?;
        check_positive("rim_speed", "rim speed (wheel speed bound, metres per second)", rim_speed)?;
        let r = Robot { wheel_distance, rim_speed, frame: Frame::DEFAULT };
        let s = r.time_scale();
        if !(s.is_finite() && s > 0.0) {
            let (l, v) = (fmt_num(wheel_distance), fmt_num(rim_speed));
            return Err(Error::invalid(
                "time_scale",
                format!("time scale wheel distance / rim speed = {l} / {v} is not a positive finite number"),
            ));
        }
        Ok(r)
    }

    /// Seconds per model time unit: `L / V`.
    pub fn time_scale(&self) -> f64 {
        self.wheel_distance / self.rim_speed
    }

    /// A pose in metres (heading in radians) expressed in model units: positions divided by `L`.
    pub fn to_model(&self, p: &Pose) -> Pose {
        Pose::new(p.x / self.wheel_distance, p.y / self.wheel_distance, p.theta)
    }

    /// A pose in model units expressed in metres: positions multiplied by `L`.
    pub fn from_model(&self, p: &Pose) -> Pose {
        Pose::new(p.x * self.wheel_distance, p.y * self.wheel_distance, p.theta)
    }

    /// The time-optimal trajectory from `start` to `goal`, both in metres and radians
    /// (world frame).
    ///
    /// The result is in physical units: `start` is the given start (metres),
    /// each segment's duration is in seconds, and the controls are the model's
    /// normalised wheel speeds in `[-1, 1]`, i.e. fractions of the rim-speed bound.
    /// The switching line's offset `y0`, when present, is in metres.
    ///
    /// Note that [`Trajectory::sample`] and [`Trajectory::end_pose`] integrate
    /// the unit-robot kinematics; for a physical trajectory use
    /// [`Robot::sample`] and [`Robot::end_pose`].
    ///
    /// Errors: those of [`crate::solve()`] (non-finite coordinates, goals the
    /// solver does not support).
    pub fn solve(&self, start: &Pose, goal: &Pose) -> Result<Trajectory> {
        let (ms, mg) = self.model_poses(start, goal)?;
        let t = crate::solver::solve::solve(&ms, &mg)?;
        Ok(self.trajectory_from_model(&t))
    }

    /// [`Robot::solve`] for a base with wheel layout `layout` (model units:
    /// lengths in `wheel_distance`, rim speeds in `rim_speed`; build it in
    /// metres with [`Robot::layout`]). The kiwi gives [`Robot::solve`]'s answer.
    ///
    /// ```
    /// use omnisynth::{Layout, Pose, Robot};
    /// let robot = Robot::new(0.25, 2.0).unwrap();
    /// let x = Layout::xdrive();
    /// let t = robot.solve_with(&x, &Pose::IDENTITY, &Pose::new(0.5, 0.0, 0.0)).unwrap();
    /// // The X drive translates along its body x axis at √2 (model units).
    /// assert!((t.time() - 0.125 * 2.0 / 2f64.sqrt()).abs() < 1e-9);
    /// ```
    ///
    /// Errors: those of [`crate::solve_with()`].
    pub fn solve_with(&self, layout: &Layout, start: &Pose, goal: &Pose) -> Result<Trajectory> {
        let (ms, mg) = self.model_poses(start, goal)?;
        let t = crate::solver::layouts::solve_with(layout, &ms, &mg)?;
        Ok(self.trajectory_from_model(&t))
    }

    /// The layout of a base with the given wheels in metres, each wheel's
    /// rim speed bounded by this robot's `rim_speed`, in the model units of
    /// this robot (lengths in `wheel_distance`): wheel `i` at contact point
    /// `c`, roller normal `e` at angle `γ` from its drive direction, has the
    /// row `m = (e_x, e_y, (c × e)/L) / cos γ` (docs/MATH.md §11.1; its rim
    /// speed is the contact point's velocity along `e` over `cos γ`).
    ///
    /// Omniwheels at angles `a` on a circle of radius `L`, driving
    /// tangentially, give [`Layout::omni`]; mecanum wheels at `(±a, ±b)`
    /// metres with rollers at `γ = −π/4, π/4, π/4, −π/4` (front-left,
    /// front-right, rear-left, rear-right) give `Layout::mecanum(a/L, b/L)`.
    ///
    /// Errors: [`Error::InvalidArgument`] naming the wheel for a non-finite
    /// entry or a roller angle with `|cos γ|` below [`MIN_ROLLER_COS`]; then
    /// those of [`Layout::rows`] (too few or too many wheels, a polytope
    /// that is not bounded).
    pub fn layout(&self, wheels: &[Wheel]) -> Result<Layout> {
        let mut rows = Vec::with_capacity(wheels.len());
        for (i, w) in wheels.iter().enumerate() {
            let entries = [("x", w.x), ("y", w.y), ("drive", w.drive), ("roller", w.roller)];
            if let Some((name, v)) = entries.iter().find(|e| !e.1.is_finite()) {
                return Err(Error::invalid(
                    "wheels",
                    format!("wheel {}: {name} must be finite, got {}", i + 1, fmt_num(*v)),
                ));
            }
            let cos_g = w.roller.cos();
            if cos_g.abs() < MIN_ROLLER_COS {
                return Err(Error::invalid(
                    "wheels",
                    format!(
                        "wheel {}: roller angle {} rad leaves the rollers parallel to the rim \
                         (|cos| = {} < {MIN_ROLLER_COS}): the wheel cannot drive the base",
                        i + 1,
                        fmt_num(w.roller),
                        fmt_num(cos_g.abs())
                    ),
                ));
            }
            let (se, ce) = (w.drive + w.roller).sin_cos();
            let cross = (w.x * se - w.y * ce) / self.wheel_distance;
            rows.push([ce / cos_g, se / cos_g, cross / cos_g]);
        }
        Layout::rows(&rows)
    }

    /// Both poses checked and expressed in model units.
    fn model_poses(&self, start: &Pose, goal: &Pose) -> Result<(Pose, Pose)> {
        start.check()?;
        goal.check()?;
        let ms = self.to_model(start);
        let mg = self.to_model(goal);
        if !ms.is_finite() || !mg.is_finite() {
            return Err(Error::invalid("pose", format!(
                "pose out of range for a robot with wheel distance {} m: start ({}, {}), goal ({}, {})",
                fmt_num(self.wheel_distance),
                fmt_num(start.x),
                fmt_num(start.y),
                fmt_num(goal.x),
                fmt_num(goal.y)
            )));
        }
        Ok((ms, mg))
    }

    /// Convert a model-unit trajectory into physical units (start in metres,
    /// durations in seconds, switching-line offset in metres; controls unchanged).
    pub fn trajectory_from_model(&self, t: &Trajectory) -> Trajectory {
        let s = self.time_scale();
        Trajectory {
            start: self.from_model(&t.start),
            segments: t.segments.iter().map(|seg| seg.with_duration(seg.duration * s)).collect(),
            family: t.family,
            line: t
                .line
                .map(|l| SwitchingLine { theta0: l.theta0, y0: l.y0 * self.wheel_distance }),
        }
    }

    /// Convert a physical trajectory (as returned by [`Robot::solve`]) back to model units.
    pub fn trajectory_to_model(&self, t: &Trajectory) -> Trajectory {
        let s = self.time_scale();
        Trajectory {
            start: self.to_model(&t.start),
            segments: t.segments.iter().map(|seg| seg.with_duration(seg.duration / s)).collect(),
            family: t.family,
            line: t
                .line
                .map(|l| SwitchingLine { theta0: l.theta0, y0: l.y0 / self.wheel_distance }),
        }
    }

    /// The pose (metres, radians) of a physical trajectory at time `t` seconds,
    /// clamped to the trajectory's duration.
    pub fn sample(&self, traj: &Trajectory, t: f64) -> Pose {
        let m = self.trajectory_to_model(traj);
        self.from_model(&m.sample(t / self.time_scale()))
    }

    /// The pose (metres, radians) reached at the end of a physical trajectory.
    pub fn end_pose(&self, traj: &Trajectory) -> Pose {
        self.from_model(&self.trajectory_to_model(traj).end_pose())
    }
}

impl Default for Robot {
    fn default() -> Self {
        Robot::UNIT
    }
}

fn check_positive(name: &'static str, what: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            name,
            format!("{what} must be a finite number greater than 0, got {}", fmt_num(v)),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOALS: [(f64, f64, f64); 4] = [
        (0.0, 0.0, 0.3),
        (0.0, 0.0, -2.5),
        (3.49, -5.91, 1.14),
        (1.0, 1.732_050_807_568_877_2, 0.0),
    ];

    #[test]
    fn scaling_law_holds() {
        for &(l, v) in &[(0.2, 0.5), (1.0, 1.0), (0.07, 3.0), (2.5, 0.1)] {
            let r = Robot::new(l, v).unwrap();
            assert!((r.time_scale() - l / v).abs() < 1e-15);
            for &(x, y, th) in &GOALS {
                let model = crate::solver::solve(&Pose::IDENTITY, &Pose::new(x, y, th)).unwrap();
                let phys = r.solve(&Pose::IDENTITY, &Pose::new(x * l, y * l, th)).unwrap();
                let want = l / v * model.time();
                assert!(
                    (phys.time() - want).abs() <= 1e-9 * want.max(1.0),
                    "L={l} V={v} goal ({x},{y},{th})"
                );
                assert_eq!(phys.family, model.family);
                assert_eq!(phys.segments.len(), model.segments.len());
                for (a, b) in phys.segments.iter().zip(&model.segments) {
                    assert_eq!(a.controls, b.controls);
                }
                let end = r.end_pose(&phys);
                let goal = Pose::new(x * l, y * l, th);
                assert!(end.distance(&goal) < 1e-7 * l.max(1.0), "end {end:?} goal {goal:?}");
            }
        }
    }

    #[test]
    fn start_is_kept_in_metres() {
        let r = Robot::new(0.2, 0.5).unwrap();
        let start = Pose::new(0.4, -0.2, 0.5);
        let goal = Pose::new(0.4, -0.2, 1.0);
        let t = r.solve(&start, &goal).unwrap();
        assert_eq!(t.start, start);
        assert!((t.time() - 0.5 * 0.4).abs() < 1e-12);
        assert!(r.end_pose(&t).distance(&goal) < 1e-12);
        assert!(r.sample(&t, 0.1).distance(&Pose::new(0.4, -0.2, 0.75)) < 1e-12);
    }

    #[test]
    fn unit_robot_is_identity() {
        let r = Robot::UNIT;
        assert_eq!(Robot::default(), r);
        let p = Pose::new(1.5, -2.0, 0.7);
        assert_eq!(r.to_model(&p), p);
        assert_eq!(r.from_model(&p), p);
        let a = r.solve(&Pose::IDENTITY, &Pose::new(3.49, -5.91, 1.14)).unwrap();
        let b = crate::solver::solve(&Pose::IDENTITY, &Pose::new(3.49, -5.91, 1.14)).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn model_roundtrip() {
        let r = Robot::new(0.3, 2.0).unwrap();
        let p = Pose::new(0.9, -0.6, 2.0);
        assert!(r.from_model(&r.to_model(&p)).distance(&p) < 1e-15);
        assert!((r.to_model(&p).x - 3.0).abs() < 1e-12);
    }

    #[test]
    fn bad_parameters_are_rejected() {
        for (l, v) in [
            (0.0, 1.0),
            (1.0, 0.0),
            (-0.2, 0.5),
            (0.2, -0.5),
            (f64::NAN, 1.0),
            (1.0, f64::NAN),
            (f64::INFINITY, 1.0),
            (1.0, f64::INFINITY),
            (-0.0, 1.0),
            (1e-300, 1e300), // time scale underflows to 0
        ] {
            match Robot::new(l, v) {
                Err(Error::InvalidArgument { message, .. }) => assert!(!message.is_empty()),
                other => panic!("Robot::new({l}, {v}) gave {other:?}"),
            }
        }
        let msg = Robot::new(0.0, 1.0).unwrap_err().to_string();
        assert!(msg.contains("wheel distance"), "{msg}");
        let msg = Robot::new(1.0, f64::NAN).unwrap_err().to_string();
        assert!(msg.contains("rim speed"), "{msg}");
    }

    #[test]
    fn non_finite_poses_are_errors() {
        let r = Robot::new(0.2, 0.5).unwrap();
        assert!(r.solve(&Pose::IDENTITY, &Pose::new(f64::NAN, 0.0, 0.0)).is_err());
        assert!(r.solve(&Pose::new(0.0, f64::INFINITY, 0.0), &Pose::IDENTITY).is_err());
        // Finite in metres but overflowing in model units.
        let tiny = Robot::new(1e-300, 1e-300).unwrap();
        assert!(tiny.solve(&Pose::IDENTITY, &Pose::new(1e300, 0.0, 0.0)).is_err());
    }
    fn assert_rows_eq(a: &Layout, b: &Layout) {
        assert_eq!(a.wheels(), b.wheels());
        for (ra, rb) in a.rows_of_m().iter().zip(b.rows_of_m()) {
            for c in 0..3 {
                assert!((ra[c] - rb[c]).abs() < 1e-12, "{ra:?} vs {rb:?}");
            }
        }
    }

    #[test]
    fn wheels_in_metres_give_the_preset_rows() {
        let r = Robot::new(0.2, 0.5).unwrap();
        let omni = |deg: &[f64]| -> Vec<Wheel> {
            deg.iter()
                .map(|d| {
                    let a = d.to_radians();
                    let (s, c) = a.sin_cos();
                    Wheel {
                        x: 0.2 * c,
                        y: 0.2 * s,
                        drive: a + std::f64::consts::FRAC_PI_2,
                        roller: 0.0,
                    }
                })
                .collect()
        };
        assert_rows_eq(&r.layout(&omni(&[0.0, 120.0, 240.0])).unwrap(), &Layout::kiwi());
        assert_rows_eq(&r.layout(&omni(&[45.0, 135.0, 225.0, 315.0])).unwrap(), &Layout::xdrive());
        let (a, b, q) = (0.15, 0.12, std::f64::consts::FRAC_PI_4);
        let mec = [(a, b, -q), (a, -b, q), (-a, b, q), (-a, -b, -q)].map(|(x, y, roller)| Wheel {
            x,
            y,
            drive: 0.0,
            roller,
        });
        let want = Layout::mecanum(a / 0.2, b / 0.2).unwrap();
        assert_rows_eq(&r.layout(&mec).unwrap(), &want);
    }

    #[test]
    fn solve_with_scales_like_solve() {
        let (l, v) = (0.3, 1.5);
        let r = Robot::new(l, v).unwrap();
        for layout in [Layout::kiwi(), Layout::xdrive(), Layout::mecanum(0.5, 0.4).unwrap()] {
            for &(x, y, th) in &GOALS {
                let model =
                    crate::solve_with(&layout, &Pose::IDENTITY, &Pose::new(x, y, th)).unwrap();
                let goal = Pose::new(x * l, y * l, th);
                let phys = r.solve_with(&layout, &Pose::IDENTITY, &goal).unwrap();
                let want = l / v * model.time();
                assert!(
                    (phys.time() - want).abs() <= 1e-12 * want,
                    "{:?} ({x},{y},{th})",
                    layout.spec()
                );
                assert!(
                    r.end_pose(&phys).distance(&goal) < 1e-8,
                    "{:?} ({x},{y},{th})",
                    layout.spec()
                );
            }
        }
        let kiwi =
            r.solve_with(&Layout::kiwi(), &Pose::IDENTITY, &Pose::new(1.0, 0.5, 2.0)).unwrap();
        assert_eq!(kiwi, r.solve(&Pose::IDENTITY, &Pose::new(1.0, 0.5, 2.0)).unwrap());
        assert!(r
            .solve_with(&Layout::xdrive(), &Pose::IDENTITY, &Pose::new(f64::NAN, 0.0, 0.0))
            .is_err());
    }

    #[test]
    fn bad_wheels_are_named() {
        let r = Robot::new(0.2, 0.5).unwrap();
        let w = Wheel { x: 0.2, y: 0.0, drive: 1.0, roller: 0.0 };
        let msg = r.layout(&[w, w, Wheel { y: f64::NAN, ..w }]).unwrap_err().to_string();
        assert!(msg.contains("wheel 3") && msg.contains("y must be finite"), "{msg}");
        let side = Wheel { roller: std::f64::consts::FRAC_PI_2, ..w };
        let msg = r.layout(&[w, side, w]).unwrap_err().to_string();
        assert!(msg.contains("wheel 2") && msg.contains("parallel"), "{msg}");
        // Three wheels driving the same way cannot turn the base sideways.
        assert!(r.layout(&[w, w, w]).is_err());
    }
}
