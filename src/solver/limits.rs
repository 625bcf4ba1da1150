//! The solver's scales, limits and tolerances, shared by its parts: which
//! goals are refused, which are "no motion" or pure rotations, how close a
//! trajectory must end, and the time bounds and slack scales every search
//! prunes with (docs/MATH.md §2 for the bounds, §7 for the scales).

use crate::error::{Error, Result};
use crate::model::{goal_size, wrap_angle, Pose};

/// Beyond this distance only tangent trajectories are optimal (docs/MATH.md §4, measured:
/// rolls were found out to |p| ≈ 10.5; we keep a margin).
pub const GENERIC_RADIUS: f64 = 12.0;

/// Goals farther than this are refused: f64 cannot place the end of a
/// trajectory that long within the 1e-7 the solver promises.
pub const MAX_DISTANCE: f64 = 1.0e6;

/// Goals smaller than this (`max(|p|, |θ|)`, [`goal_size`]) are the
/// identity: the answer is "no motion", a trajectory without segments and of
/// time 0 (it ends within this of such a goal). Every goal of size 1e-12 or
/// more is solved: the threshold sits below, so the rounding of a goal's
/// inverse or of a change of frame never makes such a goal vanish.
pub const IDENTITY_SIZE: f64 = 5e-13;

/// Positions closer to the start than this fraction of the heading are solved
/// as pure rotations: the spin ends within `1e-12·|θ|` of the goal, and the
/// optimal time exceeds `|θ|` by less than the position.
pub const SPIN_REL: f64 = 1e-12;

/// Every returned trajectory, composed from the identity, ends within this
/// fraction of the goal's size ([`goal_size`]); a candidate that misses by
/// more is polished in its durations ([`words::polish`](super::words::polish)) or dropped.
pub const ENDPOINT_REL: f64 = 1e-10;

/// Candidates whose times differ by less than this fraction of the goal's
/// size tie; the one with fewer segments is kept.
pub const TIE_REL: f64 = 1e-12;

/// Relative margin on the upper bound `|p| + |θ|` of the optimal time (spin,
/// then translate at speed at least 1), so a candidate that ties it is kept.
pub const UPPER_BOUND_MARGIN: f64 = 1e-9;

/// The factor applied to the solver's time slacks (seeds, words, tangent
/// roots) for a goal: 1 from the atlas's reference size up, proportional to
/// the goal's size below it, where every candidate's time is of the order of
/// the goal's size and seeds are scaled with it ([`Atlas::seeds_scaled`](super::atlas::Atlas::seeds_scaled)).
#[must_use]
pub fn slack_scale(g: &Pose) -> f64 {
    (goal_size(g) / REFERENCE_SIZE).min(1.0)
}

/// The upper bound `|p| + |wrap θ|` of the optimal time to a relative goal
/// (a spin, then a translation at speed ≥ 1), with [`UPPER_BOUND_MARGIN`].
#[must_use]
pub fn time_upper_bound(g: &Pose) -> f64 {
    (g.x.hypot(g.y) + wrap_angle(g.theta).abs()) * (1.0 + UPPER_BOUND_MARGIN)
}

/// Goals smaller than this (`max(|p|, |θ|)`) also take the seeds of the same
/// goal scaled up to this size ([`Atlas::seeds_scaled`](super::atlas::Atlas::seeds_scaled)).
pub const REFERENCE_SIZE: f64 = 1e-2;

/// Absolute floor of the stopping tolerance: the `(θ0, y0, T)`
/// parametrisation places an end no better than a few ulps of the
/// line-frame offsets (which are of order 1 whatever the goal's size).
pub const PRECISION_FLOOR: f64 = 4e-15;

/// A relative goal as every solver takes it: checked finite, its heading
/// wrapped, within [`MAX_DISTANCE`]; with its distance `|p|`.
pub fn admit(g: &Pose) -> Result<(Pose, f64)> {
    g.check()?;
    let g = g.wrapped();
    let dist = g.x.hypot(g.y);
    if dist > MAX_DISTANCE {
        return Err(Error::TooFar { distance: dist, limit: MAX_DISTANCE });
    }
    Ok((g, dist))
}
