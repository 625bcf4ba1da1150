//! The robot's ROS `base_link` frame (REP 103: x forward, y left, z up)
//! relative to the model's heading convention, and its wheel radius.
//!
//! The model measures a pose's heading `θ` to wheel 1 (docs/MATH.md §1);
//! [`Frame::forward`] is the angle from that ray to `base_link`'s +x axis, so
//! a pose's `base_link` yaw is `θ + forward`. The frame's origin is the
//! robot's centre.

use crate::error::{Error, Result};
use crate::model::Pose;

/// The robot's `base_link` frame relative to the model's conventions, and its
/// wheel radius.
///
/// [`Frame::DEFAULT`] (`forward = 0`, no wheel radius) puts `base_link`'s +x
/// axis on the ray to wheel 1, so `base_link` yaws equal the model's `θ`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Frame {
    /// Angle (radians, counter-clockwise) from the ray centre → wheel 1 to
    /// `base_link`'s +x (forward) axis: `yaw = θ + forward`.
    pub forward: f64,
    /// Wheel radius in metres, for wheel speeds in rad/s; `None` when unknown.
    pub wheel_radius: Option<f64>,
}

impl Frame {
    /// `base_link` +x towards wheel 1, no wheel radius.
    pub const DEFAULT: Frame = Frame { forward: 0.0, wheel_radius: None };

    /// A frame with `base_link`'s +x at `forward` radians from wheel 1's ray
    /// and an optional wheel radius (metres).
    ///
    /// Errors: [`Error::InvalidArgument`] when `forward` is not finite or the
    /// radius is not a finite number greater than 0.
    pub fn new(forward: f64, wheel_radius: Option<f64>) -> Result<Frame> {
        let f = Frame { forward, wheel_radius };
        f.check()?;
        Ok(f)
    }

    /// `Ok` when the frame's numbers are usable (see [`Frame::new`]).
    pub fn check(&self) -> Result<()> {
        if !self.forward.is_finite() {
            return Err(Error::invalid(
                "forward",
                format!(
                    "frame angle `forward` (wheel 1's ray to base_link +x, radians) must be finite, got {}",
                    self.forward
                ),
            ));
        }
        if let Some(r) = self.wheel_radius {
            if !(r.is_finite() && r > 0.0) {
                return Err(Error::invalid(
                    "wheel_radius",
                    format!(
                        "wheel radius (metres) must be a finite number greater than 0, got {r}"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The `base_link` yaw of a model heading `θ`: `θ + forward`.
    #[must_use]
    pub fn yaw(&self, theta: f64) -> f64 {
        theta + self.forward
    }

    /// A pose with the model's heading (to wheel 1) as a `base_link` pose
    /// (same centre, yaw `θ + forward`).
    #[must_use]
    pub fn to_base(&self, p: &Pose) -> Pose {
        Pose::new(p.x, p.y, self.yaw(p.theta))
    }

    /// A `base_link` pose (yaw of the +x axis) as a pose with the model's
    /// heading: `θ = yaw − forward`.
    #[must_use]
    pub fn from_base(&self, p: &Pose) -> Pose {
        Pose::new(p.x, p.y, p.theta - self.forward)
    }

    /// The angle of each wheel's ray in `base_link`: `(i − 1)·120° − forward`.
    #[must_use]
    pub fn wheel_angles(&self) -> [f64; 3] {
        crate::model::WHEEL_ANGLES.map(|a| a - self.forward)
    }

    /// A model body twist (x towards wheel 1) rotated into `base_link`.
    #[must_use]
    pub fn rotate(&self, ux: f64, uy: f64) -> (f64, f64) {
        let (s, c) = self.forward.sin_cos();
        (c * ux + s * uy, -s * ux + c * uy)
    }
}

impl Default for Frame {
    fn default() -> Self {
        Frame::DEFAULT
    }
}
