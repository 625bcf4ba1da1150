//! Velocity commands for a physical robot in ROS conventions (REP 103
//! `base_link`: x forward, y left, z up): the C face of the library's
//! `Robot::commands`.

use crate::guard::{deref, status, Failure};
use crate::*;
use omnisynth::{Frame, Pose, Robot};

/// A physical robot and its `base_link` frame (passed by value).
///
/// `wheel_distance` (m, centre to each wheel) and `rim_speed` (m/s, the
/// wheels' speed bound) must be finite and positive; `forward` is the angle
/// (radians, counter-clockwise) from the ray centre → wheel 1 to `base_link`'s
/// +x axis, so a `base_link` yaw is the model's heading plus `forward`;
/// `wheel_radius` (m) gives wheel rates in rad/s, and 0 means unknown (the
/// rates are then NaN).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct omnisynth_robot {
    /// Centre-to-wheel distance `L` (m).
    pub wheel_distance: f64,
    /// Rim-speed bound `V` (m/s).
    pub rim_speed: f64,
    /// Angle from wheel 1's ray to `base_link` +x (rad).
    pub forward: f64,
    /// Wheel radius (m), or 0 when unknown.
    pub wheel_radius: f64,
}

/// One velocity command: in force from `t` for `duration` seconds.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct omnisynth_command {
    /// Seconds from the trajectory's start.
    pub t: f64,
    /// How long the command holds (until the next sample; 0 for the final stop).
    pub duration: f64,
    /// The segment in force (the segment count for the final stop).
    pub segment: usize,
    /// `base_link` velocity along +x (m/s): `geometry_msgs/Twist` `linear.x`.
    pub vx: f64,
    /// `base_link` velocity along +y (m/s): `linear.y`.
    pub vy: f64,
    /// Turn rate (rad/s, counter-clockwise): `angular.z`.
    pub omega: f64,
    /// The wheels' rim speeds (m/s; positive pushes the robot counter-clockwise).
    pub wheel_speed: [f64; 3],
    /// The wheels' rates (rad/s), NaN without a wheel radius.
    pub wheel_rate: [f64; 3],
}

/// The library's robot of `r`, or the failure naming the bad field.
pub(crate) fn robot_of(r: &omnisynth_robot) -> Result<Robot, Failure> {
    let radius = if r.wheel_radius == 0.0 { None } else { Some(r.wheel_radius) };
    Ok(Robot::new(r.wheel_distance, r.rim_speed)?.with_frame(Frame::new(r.forward, radius)?)?)
}

/// A `base_link` pose of `robot` (metres; yaw of `base_link`'s +x axis) in
/// the model units of [`omnisynth_solve`]: `(x / L, y / L, yaw − forward)`.
///
/// Errors: [`OMNISYNTH_ERR_NULL`] (`out`), [`OMNISYNTH_ERR_INVALID_ARGUMENT`]
/// (a bad robot), [`OMNISYNTH_ERR_NON_FINITE`] (a NaN or infinite coordinate).
///
/// # Safety
/// `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_robot_model_pose(
    robot: omnisynth_robot,
    base: omnisynth_pose,
    out: *mut omnisynth_pose,
) -> c_int {
    status(|| {
        if out.is_null() {
            return Err(Failure::null("out"));
        }
        let r = robot_of(&robot)?;
        let p = Pose::from(base);
        p.check()?;
        let m = r.to_model(&r.frame.from_base(&p));
        if !m.is_finite() {
            return Err(Failure::new(
                OMNISYNTH_ERR_NON_FINITE,
                "the pose overflows in model units (positions divided by the wheel distance)",
            ));
        }
        // SAFETY: non-NULL and writable by contract.
        unsafe { out.write(m.into()) };
        Ok(())
    })
}

/// The velocity commands of trajectory `t` (model units, from
/// [`omnisynth_solve`]) driven by `robot`, sampled every `dt` seconds **and**
/// at every switch time, ending with a stop at the end time: no sample
/// straddles a switch, and holding each command for its `duration`
/// reproduces the trajectory.
///
/// `*count` receives the number of commands. When `cap` (the capacity of
/// `out`, in commands) is smaller, nothing is written to `out` and the status
/// is [`OMNISYNTH_ERR_BUFFER_TOO_SMALL`]: call once with `out = NULL, cap =
/// 0` for the count, then with a buffer that large.
///
/// Errors: [`OMNISYNTH_ERR_NULL`] (`t`, `count`, or `out` with `cap > 0`),
/// [`OMNISYNTH_ERR_INVALID_ARGUMENT`] (a bad robot, `dt` not a finite
/// positive number or more than 1e7 samples), [`OMNISYNTH_ERR_BUFFER_TOO_SMALL`].
///
/// # Safety
/// `t` is NULL or a live trajectory; `out` is NULL or writable for `cap`
/// commands; `count` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_trajectory_commands(
    t: *const omnisynth_trajectory,
    robot: omnisynth_robot,
    dt: f64,
    out: *mut omnisynth_command,
    cap: usize,
    count: *mut usize,
) -> c_int {
    status(|| {
        // SAFETY: forwarded caller contract.
        let t = unsafe { deref(t, "t") }?;
        if count.is_null() {
            return Err(Failure::null("count"));
        }
        if cap > 0 && out.is_null() {
            return Err(Failure::null("out"));
        }
        let r = robot_of(&robot)?;
        let cmds = r.commands(&r.trajectory_from_model(&t.inner), dt)?;
        // SAFETY: non-NULL and writable by contract.
        unsafe { count.write(cmds.len()) };
        if cap < cmds.len() {
            return Err(Failure::new(
                OMNISYNTH_ERR_BUFFER_TOO_SMALL,
                format!("the trajectory has {} commands but the buffer holds {cap}", cmds.len()),
            ));
        }
        // SAFETY: `out` is non-NULL (cap ≥ len > 0; a stop is always there)
        // and writable for cap ≥ len commands by the caller's contract.
        let dst = unsafe { std::slice::from_raw_parts_mut(out, cmds.len()) };
        for (d, c) in dst.iter_mut().zip(&cmds) {
            *d = omnisynth_command {
                t: c.t,
                duration: c.duration,
                segment: c.segment,
                vx: c.twist.vx,
                vy: c.twist.vy,
                omega: c.twist.omega,
                wheel_speed: c.wheel_speeds,
                wheel_rate: c.wheel_rates.unwrap_or([f64::NAN; 3]),
            };
        }
        Ok(())
    })
}
