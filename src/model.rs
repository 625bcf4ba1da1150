//! The vehicle model of docs/MATH.md §1: poses in SE(2), wheel controls, body
//! twists and the closed-form motion of a constant-control segment.
//!
//! Conventions: the robot's centre is `(x, y)`, `theta` is the angle of the
//! ray from the centre to wheel 1; wheel `i` sits at `theta + a_i`,
//! `a = (0, 2π/3, 4π/3)`, at distance 1. Wheel speeds are bounded by 1.

use crate::error::{Error, Result};
use glam::DVec2;
use std::f64::consts::{PI, TAU};

/// Angular offsets `a_i` of the three wheels from the heading.
pub const WHEEL_ANGLES: [f64; 3] = [0.0, 2.0 * PI / 3.0, 4.0 * PI / 3.0];

/// `sin a_i` of the wheel offsets.
pub const WHEEL_SIN: [f64; 3] = [0.0, 0.866_025_403_784_438_6, -0.866_025_403_784_438_6];
/// `cos a_i` of the wheel offsets.
pub const WHEEL_COS: [f64; 3] = [1.0, -0.5, -0.5];

/// Wrap an angle to `(-π, π]`. Angles already in range are returned as
/// they are (bit for bit), so tiny angles keep their relative precision.
#[must_use]
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    if a > -PI && a <= PI {
        return a;
    }
    let mut r = a.rem_euclid(TAU);
    if r > PI {
        r -= TAU;
    }
    r
}

/// A configuration `(x, y, θ)` of the robot in SE(2).
#[derive(Clone, Copy, Debug, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Pose {
    /// Centre x.
    pub x: f64,
    /// Centre y.
    pub y: f64,
    /// Heading: the angle of the ray from the centre to wheel 1 (radians).
    pub theta: f64,
}

impl Pose {
    /// The identity pose `(0, 0, 0)`.
    pub const IDENTITY: Pose = Pose { x: 0.0, y: 0.0, theta: 0.0 };

    /// A pose from its coordinates (the heading is kept as given).
    #[must_use]
    pub const fn new(x: f64, y: f64, theta: f64) -> Self {
        Pose { x, y, theta }
    }

    /// The position as a vector.
    #[must_use]
    pub fn position(&self) -> DVec2 {
        DVec2::new(self.x, self.y)
    }

    /// `Ok` when every coordinate is finite, else [`Error::NonFinite`]
    /// naming the first coordinate that is not: the check every entry point
    /// (solver, table, robot, bindings) applies to the poses it is given.
    pub fn check(&self) -> Result<()> {
        for (name, value) in [("x", self.x), ("y", self.y), ("theta", self.theta)] {
            if !value.is_finite() {
                return Err(Error::NonFinite { name, value });
            }
        }
        Ok(())
    }

    /// True when every coordinate is finite.
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.theta.is_finite()
    }

    /// The same pose with the heading wrapped to `(-π, π]`.
    #[must_use]
    pub fn wrapped(&self) -> Pose {
        Pose { theta: wrap_angle(self.theta), ..*self }
    }

    /// Group product `self ∘ other`: `other` expressed in `self`'s frame, mapped to the world.
    #[must_use]
    pub fn compose(&self, other: &Pose) -> Pose {
        let (s, c) = self.theta.sin_cos();
        Pose {
            x: self.x + c * other.x - s * other.y,
            y: self.y + s * other.x + c * other.y,
            theta: self.theta + other.theta,
        }
    }

    /// Group inverse: `self.inverse().compose(self)` is the identity.
    #[must_use]
    pub fn inverse(&self) -> Pose {
        let (s, c) = self.theta.sin_cos();
        Pose { x: -(c * self.x + s * self.y), y: -(-s * self.x + c * self.y), theta: -self.theta }
    }

    /// `goal` seen from `self`: `self⁻¹ ∘ goal` (heading wrapped).
    #[must_use]
    pub fn relative(&self, goal: &Pose) -> Pose {
        self.inverse().compose(goal).wrapped()
    }

    /// Distance between two poses: max of the position gap and the wrapped heading gap.
    #[must_use]
    pub fn distance(&self, other: &Pose) -> f64 {
        let dp = (self.position() - other.position()).length();
        dp.max(wrap_angle(self.theta - other.theta).abs())
    }
}

/// Wheel speeds `(v1, v2, v3)`, each in `[-1, 1]`.
pub type Controls = [f64; 3];

/// Body-frame twist of a constant control: linear velocity `(ux, uy)` and turn rate `omega`.
#[derive(Clone, Copy, Debug, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Twist {
    /// Velocity along the body x axis (towards wheel 1).
    pub ux: f64,
    /// Velocity along the body y axis.
    pub uy: f64,
    /// Turn rate.
    pub omega: f64,
}

impl Twist {
    /// The body twist produced by wheel speeds `v` (docs/MATH.md §1).
    #[inline]
    #[must_use]
    pub fn from_controls(v: &Controls) -> Twist {
        let mut ux = 0.0;
        let mut uy = 0.0;
        for i in 0..3 {
            ux -= 2.0 / 3.0 * WHEEL_SIN[i] * v[i];
            uy += 2.0 / 3.0 * WHEEL_COS[i] * v[i];
        }
        Twist { ux, uy, omega: (v[0] + v[1] + v[2]) / 3.0 }
    }

    /// Wheel speeds that produce this twist (the inverse kinematics).
    #[must_use]
    pub fn to_controls(&self) -> Controls {
        let mut v = [0.0; 3];
        for (i, vi) in v.iter_mut().enumerate() {
            let (s, c) = WHEEL_ANGLES[i].sin_cos();
            *vi = -s * self.ux + c * self.uy + self.omega;
        }
        v
    }

    /// [`Twist::exp`] with `(sin, cos)` of the turn `ω·t`, from one `sin_cos`
    /// (callers that compose many segments rotate their frame with it).
    #[must_use]
    #[inline]
    pub fn exp_trig(&self, t: f64) -> (Pose, f64, f64) {
        let (sa, ca) = (self.omega * t).sin_cos();
        (self.exp_with_trig(t, sa, ca), sa, ca)
    }

    /// [`Twist::exp`] for a turn `ω·t` whose sine and cosine `(sa, ca)` are
    /// known (series below a turn of 1e-4, as `exp`).
    #[must_use]
    #[inline]
    pub fn exp_with_trig(&self, t: f64, sa: f64, ca: f64) -> Pose {
        let a = self.omega * t;
        let (s_over, c_over) = if a.abs() < 1e-4 {
            let a2 = a * a;
            (t * (1.0 - a2 / 6.0 + a2 * a2 / 120.0), t * a * (0.5 - a2 / 24.0 + a2 * a2 / 720.0))
        } else {
            (sa / self.omega, (1.0 - ca) / self.omega)
        };
        Pose {
            x: s_over * self.ux - c_over * self.uy,
            y: c_over * self.ux + s_over * self.uy,
            theta: a,
        }
    }

    /// The SE(2) exponential: the displacement, in the start's frame, after moving for `t`.
    #[must_use]
    pub fn exp(&self, t: f64) -> Pose {
        let a = self.omega * t;
        // sin(a)/ω and (1 - cos a)/ω, with series near zero.
        let (s_over, c_over) = if a.abs() < 1e-4 {
            let a2 = a * a;
            (t * (1.0 - a2 / 6.0 + a2 * a2 / 120.0), t * a * (0.5 - a2 / 24.0 + a2 * a2 / 720.0))
        } else {
            let (s, c) = a.sin_cos();
            (s / self.omega, (1.0 - c) / self.omega)
        };
        Pose {
            x: s_over * self.ux - c_over * self.uy,
            y: c_over * self.ux + s_over * self.uy,
            theta: a,
        }
    }
}

/// The shape of a constant-control motion.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum SegmentKind {
    /// Spin in place (`P`).
    Spin,
    /// Circular arc (`C`).
    Arc,
    /// Straight translation (`S`, or any straight line).
    Line,
}

impl SegmentKind {
    /// The one-letter symbol of trajectory structures (docs/MATH.md §2): `P`, `C`, `S`.
    #[must_use]
    pub fn symbol(&self) -> char {
        match self {
            SegmentKind::Spin => 'P',
            SegmentKind::Arc => 'C',
            SegmentKind::Line => 'S',
        }
    }
}

/// One constant-control piece of a trajectory: a body twist held for a
/// duration. A kiwi segment is given by its three wheel speeds (the twist
/// follows, docs/MATH.md §1); a segment of another wheel layout by its twist
/// ([`Segment::from_twist`]), whose wheel speeds are
/// [`Layout::wheel_speeds`](crate::Layout::wheel_speeds).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Segment {
    /// Wheel speeds during the segment: the kiwi's three; for another
    /// layout, the speeds of its first three wheels.
    pub(crate) controls: Controls,
    /// Duration (non-negative).
    pub(crate) duration: f64,
    /// The body twist (from the kiwi's controls, or given).
    pub(crate) twist: Twist,
}

impl Segment {
    /// A kiwi segment from its wheel speeds and duration.
    #[must_use]
    #[inline]
    pub fn new(controls: Controls, duration: f64) -> Self {
        Segment { controls, duration, twist: Twist::from_controls(&controls) }
    }

    /// A segment of any layout from its body twist and duration; `first3`
    /// are the speeds of the layout's first three wheels (what
    /// [`Segment::controls`] returns).
    #[must_use]
    pub fn from_twist(twist: Twist, first3: Controls, duration: f64) -> Self {
        Segment { controls: first3, duration, twist }
    }

    /// The same segment with another duration.
    #[must_use]
    #[inline]
    pub fn with_duration(&self, duration: f64) -> Self {
        Segment { duration, ..*self }
    }

    /// Wheel speeds during the segment: all three of the kiwi's; for another
    /// layout only its first three wheels' (all of them:
    /// [`Layout::wheel_speeds`](crate::Layout::wheel_speeds)).
    #[must_use]
    pub fn controls(&self) -> Controls {
        self.controls
    }

    /// Duration (non-negative).
    #[must_use]
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The body twist of the segment.
    #[must_use]
    #[inline]
    pub fn twist(&self) -> Twist {
        self.twist
    }

    /// Displacement in the segment's start frame after `t` (clamped to the duration).
    #[must_use]
    pub fn displacement(&self, t: f64) -> Pose {
        self.twist().exp(t.clamp(0.0, self.duration))
    }

    /// Spin, arc or line.
    #[must_use]
    pub fn kind(&self) -> SegmentKind {
        let tw = self.twist();
        let lin = tw.ux.hypot(tw.uy);
        if tw.omega.abs() < 1e-9 {
            SegmentKind::Line
        } else if lin < 1e-9 {
            SegmentKind::Spin
        } else {
            SegmentKind::Arc
        }
    }
}

/// The first-order time of a goal: the optimal time of the linearised problem,
/// where the body twist is any point of the image of the control cube and the
/// heading does not turn the translation. It is the gauge of that
/// parallelepiped, `max_i |v_i|` with `v` the inverse kinematics of the goal
/// at the start's heading (`v_i = −sin a_i·x + cos a_i·y + θ`), i.e. the time
/// of the single constant-control segment that would reach the goal to first
/// order.
///
/// It is homogeneous of degree 1, and `T(s·q)/s → first_order_time(q)` as
/// `s → 0` (the exact time of tiny goals). It is *not* a lower bound at
/// larger scales (arcs beat straight lines).
///
/// ```
/// use omnisynth::internal::model::{first_order_time, Pose};
/// assert_eq!(first_order_time(&Pose::new(0.0, 0.0, 0.5)), 0.5);
/// let t = first_order_time(&Pose::new(1e-7, 0.0, 0.0));
/// assert!((t - 3f64.sqrt() / 2.0 * 1e-7).abs() < 1e-20);
/// ```
#[must_use]
#[inline]
pub fn first_order_time(q: &Pose) -> f64 {
    let mut m: f64 = 0.0;
    for i in 0..3 {
        m = m.max((-WHEEL_SIN[i] * q.x + WHEEL_COS[i] * q.y + q.theta).abs());
    }
    m
}

/// The size of a goal, `max(|p|, |wrap(θ)|)`: the scale every tolerance of
/// the solver is relative to (a goal of size `s` is reached within `1e-10·s`).
#[must_use]
#[inline]
pub fn goal_size(q: &Pose) -> f64 {
    q.x.hypot(q.y).max(wrap_angle(q.theta).abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compose_inverse_roundtrip() {
        let a = Pose::new(1.3, -0.4, 2.2);
        let b = Pose::new(-0.7, 2.0, -1.1);
        let c = a.inverse().compose(&a.compose(&b));
        assert!(c.distance(&b) < 1e-12);
        assert!(a.compose(&a.inverse()).distance(&Pose::IDENTITY) < 1e-12);
    }

    #[test]
    fn twist_matches_world_kinematics() {
        // ẋ = -(2/3) Σ sin θ_i v_i at θ = 0 equals ux.
        let v = [0.3, -0.8, 0.5];
        let tw = Twist::from_controls(&v);
        let back = tw.to_controls();
        for i in 0..3 {
            assert!((back[i] - v[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn arc_radius_is_four_and_speed_four_thirds() {
        let tw = Twist::from_controls(&[-1.0, 1.0, 1.0]);
        let lin = tw.ux.hypot(tw.uy);
        assert!((lin - 4.0 / 3.0).abs() < 1e-12);
        assert!((lin / tw.omega.abs() - 4.0).abs() < 1e-12);
        let s = Twist::from_controls(&[0.0, 1.0, -1.0]);
        assert!((s.ux.hypot(s.uy) - 2.0 / 3f64.sqrt()).abs() < 1e-12);
        assert_eq!(Segment::new([1.0, 1.0, 1.0], 1.0).kind(), SegmentKind::Spin);
    }

    #[test]
    fn exp_series_matches_closed_form() {
        let tw = Twist { ux: 0.7, uy: -0.2, omega: 1e-5 };
        let tw2 = Twist { ux: 0.7, uy: -0.2, omega: 2e-4 };
        let a = tw.exp(3.0);
        let b = tw2.exp(3.0);
        assert!((a.x - b.x).abs() < 1e-3 && (a.y - b.y).abs() < 1e-3);
        // Half a turn around the IC of an arc: the displacement is the diameter.
        let arc = Twist::from_controls(&[-1.0, 1.0, 1.0]);
        let d = arc.exp(3.0 * PI);
        assert!((d.position().length() - 8.0).abs() < 1e-12);
    }

    #[test]
    fn wheel_constants() {
        for i in 0..3 {
            assert!((WHEEL_SIN[i] - WHEEL_ANGLES[i].sin()).abs() < 1e-15);
            assert!((WHEEL_COS[i] - WHEEL_ANGLES[i].cos()).abs() < 1e-15);
        }
    }

    #[test]
    fn wrap_angle_range() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(0.5) - 0.5).abs() < 1e-15);
        // Tiny angles keep their relative precision, negative ones too.
        assert_eq!(wrap_angle(-1e-20), -1e-20);
        assert_eq!(wrap_angle(1e-300), 1e-300);
        assert!((wrap_angle(TAU - 1e-9) + 1e-9).abs() < 1e-15);
    }
}
