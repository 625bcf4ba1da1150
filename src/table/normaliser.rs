//! The interpolation's normaliser `B` (docs/MATH.md §8): the time of the
//! single constant-control segment that reaches a goal, faded to a constant
//! far from the start. The table interpolates `T / B` and multiplies back,
//! so the cone of `T` at the start is carried exactly; the lookup and the
//! table-seeded solve's acceptance test evaluate the same function.

use crate::model::Pose;
use std::f64::consts::PI;

/// The time scale `c` (model seconds) beyond which the interpolation's
/// normaliser fades to a constant: `B = Fseg / √(1 + (Fseg/c)²)`. Chosen on
/// the default table by a scan of `c ∈ [0.25, 2]` against `solve` (smaller
/// values lose the cone near the start, larger ones let the normaliser's
/// kinks into the far field).
pub const CONE_SCALE: f64 = 1.0;

/// The normaliser's truncated series `1 − z·q(z)` at `z = π²` (it is 0 for
/// the exact `(θ/2)·cot(θ/2)`), about 2.6e-3; subtracted in proportion to `z`.
const SERIES_RESIDUAL_AT_PI: f64 = {
    let z = PI * PI;
    let q = (1.0 / 12.0 + z * (1.0 / 720.0)) + z * z * (1.0 / 30_240.0 + z * (1.0 / 1_209_600.0));
    1.0 - z * q
};

/// `√3/2`, the wheels' `|sin β_i|`.
pub(crate) const SQRT3_2: f64 = 0.866_025_403_784_438_6;

/// `max(a, b)` for operands that are never NaN (one `maxsd`).
#[inline(always)]
pub(crate) fn fmax(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// The interpolation's normaliser `B` at a canonical goal with heading in
/// `[−π, π]`: the time of the single constant-control segment that reaches
/// it, [`first_order_time`](crate::model::first_order_time) of the twist `(a·x + b·y, −b·x + a·y, θ)` with
/// `b = θ/2` and `a = (θ/2)·cot(θ/2)` by its series to `θ⁸` (the series is
/// accurate enough for any heading here: `B` is a fixed function used
/// identically at nodes and queries, not a bound), faded to the constant
/// [`CONE_SCALE`] far from the start. Positive except at the identity, where
/// it is 0.
///
/// The truncated series for `a = (θ/2)·cot(θ/2)` is corrected by
/// the series residual at `π` so that, like the exact `a`, it vanishes at
/// `θ = ±π`: then `B(x, y, π) = B(x, y, −π)` (the two logarithms are negatives
/// of each other) and the interpolation has no seam at the heading wrap.
#[inline(always)]
#[must_use]
pub fn normaliser(x: f64, y: f64, theta: f64) -> f64 {
    let (ux, uy) = log_series(x, y, theta);
    // first_order_time(ux, uy, θ): wheel speeds θ + u_y and θ − u_y/2 ∓ (√3/2)·u_x.
    let f = fmax((theta + uy).abs(), (theta - 0.5 * uy).abs() + SQRT3_2 * ux.abs());
    fade(f)
}

/// The linear part `(u_x, u_y)` of the twist of the single constant-control
/// segment from the identity to `(x, y, θ)` (the SE(2) logarithm), with
/// `a = (θ/2)·cot(θ/2)` by its corrected series ([`normaliser`]).
#[inline(always)]
fn log_series(x: f64, y: f64, theta: f64) -> (f64, f64) {
    // a = 1 − z·(1/12 + z/720 + z²/30240 + z³/1209600), z = θ², by Estrin's scheme.
    let z = theta * theta;
    let z2 = z * z;
    let q = (1.0 / 12.0 + z * (1.0 / 720.0)) + z2 * (1.0 / 30_240.0 + z * (1.0 / 1_209_600.0));
    let a = 1.0 - z * (q + SERIES_RESIDUAL_AT_PI * (1.0 / (PI * PI)));
    let b = 0.5 * theta;
    (a * x + b * y, a * y - b * x)
}

/// The fade of a single-segment time `f` to the constant [`CONE_SCALE`].
#[inline(always)]
fn fade(f: f64) -> f64 {
    f / (1.0 + f * f * (1.0 / (CONE_SCALE * CONE_SCALE))).sqrt()
}

/// [`normaliser`] for any wheel layout with rows `rows` (docs/MATH.md §8,
/// §11.6): the first-order time `max_i |m_i · ξ|` of the same single-segment
/// twist `ξ`, faded alike. The layout's symmetries permute and negate its
/// rows and commute with the logarithm, so it is invariant under them; for
/// the kiwi's rows it is [`normaliser`] up to rounding.
#[inline]
#[must_use]
pub fn layout_normaliser(rows: &[[f64; 3]], x: f64, y: f64, theta: f64) -> f64 {
    let (ux, uy) = log_series(x, y, theta);
    let f = rows.iter().fold(0.0, |m, r| fmax(m, (r[0] * ux + r[1] * uy + r[2] * theta).abs()));
    fade(f)
}

/// [`node_ratio`] for a layout with rows `rows` ([`layout_normaliser`]).
#[inline]
pub fn layout_node_ratio(rows: &[[f64; 3]], t: f64, node: &Pose) -> f64 {
    let b = layout_normaliser(rows, node.x, node.y, node.theta);
    if b > 0.0 {
        t / b
    } else {
        1.0
    }
}

/// `T / B` at a node with stored time `t` (what the cost interpolates; at
/// the identity `T = B = 0` and the ratio's limit is 1).
#[inline]
pub fn node_ratio(t: f64, node: &Pose) -> f64 {
    let b = normaliser(node.x, node.y, node.theta);
    if b > 0.0 {
        t / b
    } else {
        1.0
    }
}
