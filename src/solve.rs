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

use crate::atlas::Atlas;
use crate::error::{Error, Result};
use crate::model::{wrap_angle, Pose, Segment};
use crate::search;
use crate::symmetry::{reverse_segments, Sym};
use crate::tangent::{self, WalkSearch};
use crate::trajectory::{Family, SwitchingLine, Trajectory};
use crate::words;

/// Beyond this distance only tangent trajectories are optimal (MATH.md §4:
/// rolls were found out to |p| ≈ 10.5; we keep a margin).
pub const GENERIC_RADIUS: f64 = 12.0;

/// Reject NaN and ±∞ coordinates with an error naming the coordinate.
pub fn check_pose(p: &Pose) -> Result<()> {
    for (name, value) in [("x", p.x), ("y", p.y), ("theta", p.theta)] {
        if !value.is_finite() {
            return Err(Error::NonFinite { name, value });
        }
    }
    Ok(())
}

/// Goals farther than this are refused: f64 cannot place the end of a
/// trajectory that long within the 1e-7 the solver promises.
pub const MAX_DISTANCE: f64 = 1.0e6;

/// Positions closer than this to the start are solved as pure rotations.
const SPIN_RADIUS: f64 = 1e-12;

/// A solved goal with how it was found (used by tables to re-solve fast).
#[derive(Clone, Debug)]
pub struct Solved {
    /// The optimal trajectory (from the identity, to the relative goal).
    pub trajectory: Trajectory,
    /// For tangent trajectories: the walk id ([`tangent::walk_id`]) in the
    /// canonical goal's frame.
    pub walk: Option<u16>,
    /// True when the winner came from solving the time-reversed goal.
    pub reversed: bool,
}

/// The globally time-optimal trajectory from `start` to `goal`.
///
/// Any finite heading is accepted and wrapped; NaN or ±∞ coordinates give
/// [`Error::NonFinite`], goals farther than [`MAX_DISTANCE`] give
/// [`Error::TooFar`].
pub fn solve(start: &Pose, goal: &Pose) -> Result<Trajectory> {
    check_pose(start)?;
    check_pose(goal)?;
    let g = start.relative(goal);
    let mut t = solve_relative(&g)?;
    t.start = Pose::new(start.x, start.y, start.theta);
    Ok(t)
}

/// The time-optimal trajectory from the identity to the relative goal `g`.
pub fn solve_relative(g: &Pose) -> Result<Trajectory> {
    Ok(solve_relative_detailed(g)?.trajectory)
}

/// [`solve_relative`] with the details of how the optimum was found.
pub fn solve_relative_detailed(g: &Pose) -> Result<Solved> {
    check_pose(g)?;
    let g = g.wrapped();
    let dist = g.x.hypot(g.y);
    if dist > MAX_DISTANCE {
        return Err(Error::TooFar { distance: dist, limit: MAX_DISTANCE });
    }
    if dist <= SPIN_RADIUS {
        return Ok(Solved { trajectory: spin(g.theta), walk: None, reversed: false });
    }
    let (sym, c) = Sym::canonicalize(&g);
    let best = solve_canonical(&c).ok_or(Error::NoSolution { x: g.x, y: g.y, theta: g.theta })?;
    Ok(Solved {
        trajectory: unfold(&best.trajectory, sym),
        walk: best.walk,
        reversed: best.reversed,
    })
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
pub(crate) fn unfold(t: &Trajectory, sym: Sym) -> Trajectory {
    let segments = t
        .segments
        .iter()
        .map(|s| Segment::new(sym.invert_controls(&s.controls), s.duration))
        .collect();
    // The switching line maps with the inverse element.
    let line = t.line.map(|l| {
        let inv = sym.inverse();
        let (theta0, y0) = inv.apply_line(l.theta0, l.y0);
        SwitchingLine { theta0, y0 }
    });
    Trajectory { start: t.start, segments, family: t.family, line }
}

/// A negative-dwell walk is refined unless its arcs alone, less its missing
/// dwell and this margin, are already slower than the best time.
const WORD_SLACK: f64 = 0.2;
/// Goals nearer than this also try the two-switch words.
const SHORT_GOAL: f64 = 3.0;
/// Seeds tried per goal direction, at most.
const MAX_SEEDS: usize = 40;
/// A seed is skipped when its duration exceeds the best time so far by this much.
const SEED_SLACK: f64 = 0.6;
/// Seeds this close (in θ0 and y0) to a converged solution share its basin.
const BASIN: f64 = 0.03;

/// Keep `t` in `best` if it is faster.
fn consider(best: &mut Option<Solved>, t: Trajectory, walk: Option<u16>, reversed: bool) {
    if best.as_ref().is_none_or(|b| t.time() < b.trajectory.time()) {
        *best = Some(Solved { trajectory: t, walk, reversed });
    }
}

fn best_time(best: &Option<Solved>) -> f64 {
    best.as_ref().map_or(f64::INFINITY, |b| b.trajectory.time())
}

/// Solve a canonical goal: best over tangent and generic candidates for the
/// goal and its time reversal.
pub(crate) fn solve_canonical(c: &Pose) -> Option<Solved> {
    let mut best: Option<Solved> = None;
    let opts = WalkSearch::default();
    let (tan, roots) = tangent::best_tangent(c, opts);
    if let Some(r) = &tan {
        consider(&mut best, r.trajectory(), r.walk_id(), false);
    }
    if c.position().length() <= GENERIC_RADIUS {
        let atlas = Atlas::global();
        let mut seeds = Vec::new();
        // The goal itself.
        let mut direct: Vec<(f64, f64, f64)> = Vec::new();
        atlas.seeds_for(c, &mut seeds);
        direct.extend(seeds.iter().map(|s| (s.theta0 as f64, s.y0 as f64, s.t as f64)));
        direct.extend(
            roots.iter().filter(|r| r.dwell < 0.0).map(|r| (r.line.theta0, r.line.y0, r.time)),
        );
        run_seeds(c, &mut direct, &mut best, false, |t| t);
        // Walks a hair short of feasible (small negative dwell): their shuffle
        // or roll neighbour, refined in duration space when it has three segments.
        for r in roots.iter().filter(|r| r.dwell < 0.0 && r.dwell > -0.5) {
            // The neighbour can be faster than the walk's arcs (the missing
            // dwell is negative), so prune only with that slack.
            if r.time + r.dwell - WORD_SLACK >= best_time(&best) {
                continue;
            }
            let mut walk = r.clone();
            walk.dwell = 0.0;
            let segs = walk.trajectory().segments;
            // Newton from the word and from its reversal (towards c⁻¹) can land
            // on different neighbours; trying both keeps T(q) = T(q⁻¹).
            let c_inv = c.inverse().wrapped();
            let mut try_word = |w: &[crate::model::Segment]| {
                let mut found = false;
                if let Some(t) = words::refine_word(w, c) {
                    consider(&mut best, t, None, false);
                    found = true;
                }
                if let Some(t) = words::refine_word(&reverse_segments(w), &c_inv) {
                    consider(&mut best, reverse(&t), None, true);
                    found = true;
                }
                found
            };
            if !try_word(&segs) && segs.len() > 3 {
                // The neighbour may have lost a vanishing end segment.
                let n = segs.len();
                try_word(&segs[..n - 1]);
                try_word(&segs[1..]);
            }
        }
        // Its time reversal (a very short last segment is a very short first one backwards).
        let (sym_r, cr) = Sym::canonicalize(&c.inverse().wrapped());
        seeds.clear();
        atlas.seeds_for(&cr, &mut seeds);
        let mut rev: Vec<(f64, f64, f64)> =
            seeds.iter().map(|s| (s.theta0 as f64, s.y0 as f64, s.t as f64)).collect();
        // The goal's tangent roots, reversed, are the reversal's roots: their
        // end, with the line's direction flipped, seeds the reversed search.
        for r in roots.iter().filter(|r| r.dwell < 0.0) {
            let (th, y) = sym_r
                .apply_line(wrap_angle(r.end_line.theta0 + std::f64::consts::PI), -r.end_line.y0);
            rev.push((th, y, r.time));
        }
        run_seeds(&cr, &mut rev, &mut best, true, |t| reverse(&unfold(&t, sym_r)));
        // Short goals: two-switch words solved in their durations, for the
        // goal and for its reversal (Newton's starts land on different
        // solutions of the two; trying both keeps T(q) = T(q⁻¹)).
        if c.position().length() < SHORT_GOAL {
            let mut sols = Vec::new();
            words::solve_short(c, best_time(&best), &mut sols);
            for t in sols.drain(..) {
                consider(&mut best, t, None, false);
            }
            words::solve_short(&cr, best_time(&best), &mut sols);
            for t in sols {
                consider(&mut best, reverse(&unfold(&t, sym_r)), None, true);
            }
        }
    }
    if best.is_none() {
        best = thorough(c);
    }
    best
}

/// Last resort when the regular candidates found nothing: longer walks and the
/// two-switch words at any distance.
fn thorough(c: &Pose) -> Option<Solved> {
    let mut best: Option<Solved> = None;
    let (tan, _) = tangent::best_tangent(c, WalkSearch { max_arcs: 5, samples: 48 });
    if let Some(r) = &tan {
        consider(&mut best, r.trajectory(), r.walk_id(), false);
    }
    let mut sols = Vec::new();
    words::solve_short(c, best_time(&best), &mut sols);
    for t in sols {
        consider(&mut best, t, None, false);
    }
    best
}

/// Refine seeds towards `target`, map each converged trajectory with `map`
/// into the canonical goal's frame, and keep the best.
fn run_seeds(
    target: &Pose,
    seeds: &mut [(f64, f64, f64)],
    best: &mut Option<Solved>,
    reversed: bool,
    map: impl Fn(Trajectory) -> Trajectory,
) {
    seeds.sort_by(|a, b| a.2.total_cmp(&b.2));
    // Converged solutions so far: a seed next to one of them (in θ0, y0 and T)
    // lies in the same basin and is skipped.
    let mut found: Vec<(f64, f64, f64)> = Vec::new();
    let mut tried = 0;
    for &(th, y0, t) in seeds.iter() {
        let bound = best_time(best);
        if t > bound + SEED_SLACK || tried >= MAX_SEEDS {
            break;
        }
        let near = |&(a, b, c): &(f64, f64, f64)| {
            wrap_angle(a - th).abs() < BASIN
                && (b - y0).abs() < BASIN
                && (c - t).abs() < 2.0 * BASIN
        };
        if found.iter().any(near) {
            continue;
        }
        tried += 1;
        if let Some(sol) = search::refine((th, y0, t), target, 30, bound + SEED_SLACK) {
            found.push((sol.theta0, sol.y0, sol.t));
            if sol.t < bound {
                consider(best, map(sol.trajectory()), None, reversed);
            }
        }
    }
}

/// Time reversal of a trajectory from the identity: it reaches the inverse goal.
/// The switching line of the reversal is the same line with its direction
/// flipped, seen from the old end.
fn reverse(t: &Trajectory) -> Trajectory {
    let line = t.line.map(|l| {
        let end = Pose::new(0.0, l.y0, l.theta0).compose(&t.end_pose_from_identity());
        SwitchingLine { theta0: wrap_angle(end.theta + std::f64::consts::PI), y0: -end.y }
    });
    Trajectory {
        start: Pose::IDENTITY,
        segments: reverse_segments(&t.segments),
        family: t.family,
        line,
    }
}
