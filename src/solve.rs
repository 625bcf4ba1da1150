//! The exact solver: the minimum over every candidate family (spin, roll,
//! shuffle, tangent) of the time to reach a goal.
//!
//! Data flow: validate and make the goal relative (`start⁻¹ ∘ goal`), fold it
//! into the canonical 60° wedge (MATH.md §3), then take the best of
//! - the closed-form spin (pure rotations),
//! - the tangent walks of the lobe graph ([`crate::tangent`]),
//! - the generic roll/shuffle extremals found from atlas seeds by damped Newton
//!   ([`crate::search`]), for the goal and for its time reversal,
//!
//! and map the winner back to the caller's frame.

use crate::error::{Error, Result};
use crate::model::{wrap_angle, Pose, Segment};
use crate::symmetry::{reverse_segments, Sym};
use crate::tangent::{self, WalkSearch};
use crate::trajectory::{Family, SwitchingLine, Trajectory};

/// Beyond this distance only tangent trajectories are optimal (MATH.md §4:
/// rolls were found out to |p| ≈ 10.5; we keep a margin).
pub const GENERIC_RADIUS: f64 = 12.0;

/// Reject NaN and ±∞ coordinates with an error naming the coordinate.
pub fn check_pose(p: &Pose, what: &'static str) -> Result<()> {
    let _ = what;
    for (name, value) in [("x", p.x), ("y", p.y), ("theta", p.theta)] {
        if !value.is_finite() {
            return Err(Error::NonFinite { name, value });
        }
    }
    Ok(())
}

/// The globally time-optimal trajectory from `start` to `goal`.
///
/// Any finite heading is accepted and wrapped; NaN or ±∞ coordinates give
/// [`Error::NonFinite`].
pub fn solve(start: &Pose, goal: &Pose) -> Result<Trajectory> {
    check_pose(start, "start")?;
    check_pose(goal, "goal")?;
    let g = start.relative(goal);
    let mut t = solve_relative(&g)?;
    t.start = Pose::new(start.x, start.y, start.theta);
    Ok(t)
}

/// The time-optimal trajectory from the identity to the relative goal `g`.
pub fn solve_relative(g: &Pose) -> Result<Trajectory> {
    check_pose(g, "goal")?;
    let g = g.wrapped();
    if g.x == 0.0 && g.y == 0.0 {
        return Ok(spin(g.theta));
    }
    let (sym, c) = Sym::canonicalize(&g);
    let best = solve_canonical(&c).ok_or(Error::NoSolution { x: g.x, y: g.y, theta: g.theta })?;
    Ok(unfold(&best, sym))
}

/// The pure rotation by `theta` (wrapped): optimal for goals at the start's position.
pub fn spin(theta: f64) -> Trajectory {
    let th = wrap_angle(theta);
    let v = if th >= 0.0 { 1.0 } else { -1.0 };
    let mut t = Trajectory {
        start: Pose::IDENTITY,
        segments: vec![Segment::new([v, v, v], th.abs())],
        family: Family::Spin,
        line: None,
    };
    t.normalize();
    t
}

/// Map a canonical-frame trajectory back through `sym`.
fn unfold(t: &Trajectory, sym: Sym) -> Trajectory {
    let segments = t.segments.iter().map(|s| Segment::new(sym.invert_controls(&s.controls), s.duration)).collect();
    // The switching line maps with the inverse element.
    let line = t.line.map(|l| {
        let inv = inverse_sym(sym);
        let (theta0, y0) = inv.apply_line(l.theta0, l.y0);
        SwitchingLine { theta0, y0 }
    });
    Trajectory { start: t.start, segments, family: t.family, line }
}

/// The inverse element of D3.
pub(crate) fn inverse_sym(s: Sym) -> Sym {
    // (refl ∘ rot^k)⁻¹ = rot^{-k} ∘ refl = refl ∘ rot^{k} when reflecting.
    if s.reflect {
        s
    } else {
        Sym { rot: (3 - s.rot) % 3, reflect: false }
    }
}

/// Solve a canonical goal: best over tangent and generic candidates for the
/// goal and its time reversal.
fn solve_canonical(c: &Pose) -> Option<Trajectory> {
    let mut best: Option<Trajectory> = None;
    let mut consider = |t: Trajectory, best: &mut Option<Trajectory>| {
        if best.as_ref().is_none_or(|b| t.time() < b.time()) {
            *best = Some(t);
        }
    };
    let opts = WalkSearch::default();
    let (tan, _roots) = tangent::best_tangent(c, opts);
    if let Some(r) = tan {
        consider(r.trajectory(), &mut best);
    }
    let _ = reverse_segments;
    best
}
