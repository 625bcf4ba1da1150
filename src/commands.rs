//! Velocity commands in ROS conventions: the robot's `base_link` frame
//! (REP 103: x forward, y left, z up), body twists `(v_x, v_y, ω)` and wheel
//! speeds of a physical trajectory, at any time and sampled at a control rate.
//!
//! The model measures a pose's heading `θ` to wheel 1 (docs/MATH.md §1).
//! A real robot's `base_link` has its own forward axis: [`Frame::forward`] is
//! the angle from the ray centre → wheel 1 to `base_link`'s +x axis
//! (counter-clockwise, radians), so the `base_link` yaw of a pose is
//! `θ + forward`. Its origin is the robot's centre. Wheel `i` (1, 2, 3) then
//! sits at angle `(i − 1)·120° − forward` in `base_link`.
//!
//! An optimal trajectory is piecewise constant: each segment holds one body
//! twist. [`Robot::commands`] samples it at a control period `dt` **and** at
//! every switch time, so no sample straddles a switch: every sample carries
//! the index of the segment in force and how long to hold it, and the last
//! sample (at the trajectory's end) stops the robot.
//!
//! ```
//! use omnisynth::{Frame, Pose, Robot};
//! // Wheels 15 cm from the centre, rims at most 1 m/s, base_link's x axis
//! // pointing between wheels 2 and 3 (opposite wheel 1), 3 cm wheels.
//! let robot = Robot::new(0.15, 1.0)?.with_frame(Frame::new(std::f64::consts::PI, Some(0.03))?)?;
//! let traj = robot.solve_base(&Pose::IDENTITY, &Pose::new(0.4, 0.1, 0.5))?;
//! let cmds = robot.commands(&traj, 0.02)?; // 50 Hz, plus the switch times
//! assert_eq!(cmds.last().unwrap().twist.vx, 0.0); // the last sample stops
//! for c in &cmds {
//!     // geometry_msgs/Twist: linear.x = c.twist.vx, linear.y = c.twist.vy,
//!     // angular.z = c.twist.omega; hold it for c.duration seconds.
//!     assert!(c.wheel_speeds.iter().all(|v| v.abs() <= 1.0 + 1e-12));
//! }
//! # Ok::<(), omnisynth::Error>(())
//! ```

use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::model::{Controls, Pose, Twist};
use crate::robot::Robot;
use crate::trajectory::Trajectory;

/// The most samples [`Robot::commands`] returns; a finer request is an
/// [`Error::InvalidArgument`].
pub const MAX_COMMANDS: f64 = 1.0e7;

/// Grid sample times closer than this fraction of `dt` to a switch time are
/// merged into the switch sample (no slivers of a few ulps).
const MERGE_FRACTION: f64 = 1e-9;

/// A body twist in `base_link`, SI units: what a `geometry_msgs/Twist`
/// carries (`linear.x`, `linear.y`, `angular.z`).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct BaseTwist {
    /// Velocity of the centre along `base_link` +x (m/s).
    pub vx: f64,
    /// Velocity of the centre along `base_link` +y (m/s).
    pub vy: f64,
    /// Turn rate about +z (rad/s, counter-clockwise positive).
    pub omega: f64,
}

/// One velocity command of a trajectory, in force from `t` for `duration`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    /// Time from the trajectory's start (s).
    pub t: f64,
    /// How long this command holds: until the next sample (s); 0 for the
    /// final stop.
    pub duration: f64,
    /// Index of the segment in force (the number of segments for the final
    /// stop sample).
    pub segment: usize,
    /// The body twist in `base_link`.
    pub twist: BaseTwist,
    /// Each wheel's rim speed (m/s; positive drives the robot counter-clockwise
    /// about its centre, docs/MATH.md §1).
    pub wheel_speeds: [f64; 3],
    /// Each wheel's angular speed (rad/s, same sign as `wheel_speeds`), when
    /// the frame has a wheel radius.
    pub wheel_rates: Option<[f64; 3]>,
}

impl Robot {
    /// The same robot with `base_link` frame `frame` (the size and speed are kept).
    ///
    /// Errors: those of [`Frame::check`].
    pub fn with_frame(self, frame: Frame) -> Result<Robot> {
        frame.check()?;
        Ok(Robot { frame, ..self })
    }

    /// The `base_link` twist (m/s, rad/s) of normalised wheel speeds `controls`.
    #[must_use]
    pub fn base_twist(&self, controls: &Controls) -> BaseTwist {
        let tw = Twist::from_controls(controls);
        let (vx, vy) = self.frame.rotate(tw.ux * self.rim_speed, tw.uy * self.rim_speed);
        BaseTwist { vx, vy, omega: tw.omega * self.rim_speed / self.wheel_distance }
    }

    /// The wheels' rim speeds (m/s) of normalised wheel speeds `controls`.
    #[must_use]
    pub fn wheel_speeds(&self, controls: &Controls) -> [f64; 3] {
        controls.map(|c| c * self.rim_speed)
    }

    /// The wheels' angular speeds (rad/s) of `controls`, when the frame has a
    /// wheel radius.
    #[must_use]
    pub fn wheel_rates(&self, controls: &Controls) -> Option<[f64; 3]> {
        let r = self.frame.wheel_radius?;
        Some(controls.map(|c| c * self.rim_speed / r))
    }

    /// The time-optimal trajectory between two `base_link` poses (metres;
    /// yaw of `base_link`'s +x axis): [`Robot::solve`] after
    /// [`Frame::from_base`]. The trajectory's start keeps the model's heading
    /// (to wheel 1), like every [`Trajectory`].
    ///
    /// Errors: those of [`Robot::solve`].
    pub fn solve_base(&self, start: &Pose, goal: &Pose) -> Result<Trajectory> {
        self.solve(&self.frame.from_base(start), &self.frame.from_base(goal))
    }

    /// The `base_link` pose (metres, yaw) of a physical trajectory at time `t`
    /// seconds (clamped to its duration).
    #[must_use]
    pub fn base_sample(&self, traj: &Trajectory, t: f64) -> Pose {
        self.frame.to_base(&self.sample(traj, t))
    }

    /// The times (s) at which a physical trajectory switches from one segment
    /// to the next: `n − 1` running sums of the durations of its `n` segments.
    #[must_use]
    pub fn switch_times(&self, traj: &Trajectory) -> Vec<f64> {
        let segs = traj.segments();
        let mut t = 0.0;
        let mut out = Vec::with_capacity(segs.len().saturating_sub(1));
        for s in segs.iter().take(segs.len().saturating_sub(1)) {
            t += s.duration();
            out.push(t);
        }
        out
    }

    /// The command in force at time `t` (seconds) of a physical trajectory
    /// (from [`Robot::solve`]): the segment that starts at or before `t`,
    /// held until that segment ends. At a switch time the new segment is in
    /// force; from the end on (and for a trajectory without segments) the
    /// command is the stop. Times before 0 are clamped to 0.
    ///
    /// Errors: [`Error::NonFinite`] for a NaN `t`.
    pub fn command_at(&self, traj: &Trajectory, t: f64) -> Result<Command> {
        if t.is_nan() {
            return Err(Error::NonFinite { name: "t", value: t });
        }
        let t = t.max(0.0);
        let mut end = 0.0;
        for (i, s) in traj.segments().iter().enumerate() {
            end += s.duration();
            if t < end {
                return Ok(self.command(t, end - t, i, Some(&s.controls())));
            }
        }
        Ok(self.command(t, 0.0, traj.segments().len(), None))
    }

    /// The trajectory's commands sampled every `dt` seconds **and** at every
    /// switch time, in time order, ending with a stop at the end time.
    ///
    /// Sample `k` holds from its `t` for its `duration` (up to the next
    /// sample); one segment is in force throughout. The grid times are
    /// `k·dt`; a grid time within `1e-9·dt` of a switch is merged into the
    /// switch sample. Holding each sample's twist for its duration
    /// reproduces the trajectory exactly (up to rounding).
    ///
    /// Errors: [`Error::InvalidArgument`] when `dt` is not a finite number
    /// greater than 0 or would give more than [`MAX_COMMANDS`] samples.
    pub fn commands(&self, traj: &Trajectory, dt: f64) -> Result<Vec<Command>> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::invalid(
                "dt",
                format!(
                    "command period dt must be a finite number of seconds greater than 0, got {dt}"
                ),
            ));
        }
        let total = traj.time();
        if !total.is_finite() {
            return Err(Error::invalid(
                "trajectory",
                format!("the trajectory's duration is not finite ({total} s)"),
            ));
        }
        if total / dt > MAX_COMMANDS {
            return Err(Error::invalid(
                "dt",
                format!(
                    "command period dt = {dt} s gives more than {MAX_COMMANDS:.0} samples for a trajectory of {total} s"
                ),
            ));
        }
        let segs = traj.segments();
        let merge = MERGE_FRACTION * dt;
        let mut out: Vec<Command> = Vec::new();
        let mut start = 0.0;
        let mut k: u64 = 0;
        for (i, s) in segs.iter().enumerate() {
            let end = start + s.duration();
            let controls = s.controls();
            // The segment's own start (a switch time, or 0).
            let mut times = vec![start];
            loop {
                let g = k as f64 * dt;
                if g >= end - merge {
                    break;
                }
                if g > start + merge {
                    times.push(g);
                }
                k += 1;
            }
            for (j, &t) in times.iter().enumerate() {
                let next = times.get(j + 1).copied().unwrap_or(end);
                out.push(self.command(t, next - t, i, Some(&controls)));
            }
            start = end;
        }
        out.push(self.command(start, 0.0, segs.len(), None));
        Ok(out)
    }

    /// One command: `controls` in force (or the stop for `None`).
    fn command(
        &self,
        t: f64,
        duration: f64,
        segment: usize,
        controls: Option<&Controls>,
    ) -> Command {
        let c = controls.copied().unwrap_or([0.0; 3]);
        let twist = if controls.is_some() { self.base_twist(&c) } else { BaseTwist::default() };
        Command {
            t,
            duration,
            segment,
            twist,
            wheel_speeds: self.wheel_speeds(&c).map(|v| v + 0.0),
            wheel_rates: self.wheel_rates(&c).map(|w| w.map(|v| v + 0.0)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Segment;
    use crate::trajectory::Family;

    fn robot() -> Robot {
        Robot::new(0.15, 1.0).unwrap().with_frame(Frame::new(0.7, Some(0.03)).unwrap()).unwrap()
    }

    fn two_segments() -> Trajectory {
        Trajectory::new(
            Pose::new(0.1, -0.2, 0.3),
            vec![Segment::new([-1.0, 1.0, 1.0], 0.25), Segment::new([0.0, 1.0, -1.0], 0.1)],
            Family::Tangent,
            None,
        )
    }

    #[test]
    fn twist_is_rotated_and_scaled() {
        let r = robot();
        // A pure spin: ω = V/L, no translation.
        let spin = r.base_twist(&[1.0, 1.0, 1.0]);
        assert!((spin.omega - 1.0 / 0.15).abs() < 1e-12 && spin.vx.abs() < 1e-15);
        // The translation along wheel 1's ray (wheel 1 at rest) is along
        // base_link's direction -forward.
        let s = r.base_twist(&[0.0, -1.0, 1.0]);
        let speed = 2.0 / 3f64.sqrt();
        assert!((s.vx - speed * 0.7f64.cos()).abs() < 1e-12, "{s:?}");
        assert!((s.vy + speed * 0.7f64.sin()).abs() < 1e-12, "{s:?}");
        assert_eq!(r.wheel_rates(&[1.0, -0.5, 0.0]), Some([1.0 / 0.03, -0.5 / 0.03, 0.0]));
        assert_eq!(Robot::UNIT.wheel_rates(&[1.0, 0.0, 0.0]), None);
    }

    #[test]
    fn samples_include_every_switch() {
        let r = robot();
        let t = two_segments();
        let c = r.commands(&t, 0.1).unwrap();
        let times: Vec<f64> = c.iter().map(|c| c.t).collect();
        assert_eq!(times.len(), 6, "{times:?}");
        assert_eq!(c.iter().map(|c| c.segment).collect::<Vec<_>>(), [0, 0, 0, 1, 1, 2]);
        assert!((times[3] - 0.25).abs() < 1e-15 && (times[4] - 0.3).abs() < 1e-15);
        assert!((times[5] - 0.35).abs() < 1e-15 && c[5].duration == 0.0);
        for w in c.windows(2) {
            assert!((w[0].t + w[0].duration - w[1].t).abs() < 1e-15);
        }
        assert_eq!(r.switch_times(&t), vec![0.25]);
        assert_eq!(r.command_at(&t, 0.25).unwrap().segment, 1);
        assert_eq!(r.command_at(&t, 1.0).unwrap().twist, BaseTwist::default());
        assert!((r.command_at(&t, 0.2).unwrap().duration - 0.05).abs() < 1e-15);
    }

    #[test]
    fn bad_arguments_are_errors() {
        let r = robot();
        let t = two_segments();
        for dt in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e-12] {
            assert!(matches!(r.commands(&t, dt), Err(Error::InvalidArgument { .. })), "dt {dt}");
        }
        assert!(r.command_at(&t, f64::NAN).is_err());
        for (f, w) in [(f64::NAN, None), (0.0, Some(0.0)), (0.0, Some(-1.0)), (0.0, Some(f64::NAN))]
        {
            assert!(Frame::new(f, w).is_err(), "{f} {w:?}");
            assert!(Robot::UNIT.with_frame(Frame { forward: f, wheel_radius: w }).is_err());
        }
        let empty = Trajectory::new(Pose::IDENTITY, vec![], Family::Spin, None);
        let c = r.commands(&empty, 0.1).unwrap();
        assert_eq!(c.len(), 1);
        assert_eq!((c[0].t, c[0].segment), (0.0, 0));
    }

    #[test]
    fn base_poses_round_trip() {
        let f = Frame::new(-2.0, None).unwrap();
        let p = Pose::new(1.0, 2.0, 0.5);
        assert_eq!(f.from_base(&f.to_base(&p)), p);
        assert!((f.to_base(&p).theta - -1.5).abs() < 1e-15);
        assert_eq!(Frame::default(), Frame::DEFAULT);
        assert!((f.wheel_angles()[1] - (2.0 * std::f64::consts::PI / 3.0 + 2.0)).abs() < 1e-15);
    }
}
