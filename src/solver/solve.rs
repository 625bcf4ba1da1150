//! The exact solver: the minimum over every candidate family (spin, roll,
//! shuffle, tangent) of the time to reach a goal.
//!
//! Data flow: validate and make the goal relative (`start⁻¹ ∘ goal`), fold it
//! into the canonical 60° wedge (docs/MATH.md §3), then take the best of
//! - the closed-form spin (pure rotations),
//! - the tangent walks of the lobe graph ([`crate::solver::tangent`]),
//! - the generic roll/shuffle extremals found from atlas seeds by damped Newton
//!   ([`crate::solver::newton`]), for the goal and for its time reversal,
//!
//! and map the winner back to the caller's frame.

use crate::error::{Error, Result};
use crate::model::{goal_size, wrap_angle, Pose, Segment};
use crate::solver::atlas::Atlas;
use crate::solver::limits::{
    admit, slack_scale, time_upper_bound, ENDPOINT_REL, GENERIC_RADIUS, IDENTITY_SIZE, SPIN_REL,
    TIE_REL,
};
use crate::solver::newton::{self, Refined};
use crate::solver::tangent::{self, WalkSearch};
use crate::solver::words;
use crate::symmetry::{reverse_segments, Sym};
use crate::trajectory::{Family, SwitchingLine, Trajectory};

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
/// [`Error::NonFinite`], goals farther than [`MAX_DISTANCE`](crate::MAX_DISTANCE) give
/// [`Error::TooFar`]. Goals of any size are solved: the trajectory ends
/// within [`ENDPOINT_REL`] of the relative goal's size `max(|p|, |θ|)`;
/// relative goals smaller than [`IDENTITY_SIZE`] are the identity (no
/// segments, time 0).
///
/// # Examples
///
/// ```
/// use omnisynth::{solve, Pose};
/// let t = solve(&Pose::IDENTITY, &Pose::new(1e-9, 0.0, 0.0)).unwrap();
/// // A tiny pure translation along a wheel-at-rest direction: one straight
/// // segment at speed 2/√3.
/// assert!((t.time() - 3f64.sqrt() / 2.0 * 1e-9).abs() < 1e-20);
/// assert_eq!(solve(&Pose::IDENTITY, &Pose::IDENTITY).unwrap().time(), 0.0);
/// ```
pub fn solve(start: &Pose, goal: &Pose) -> Result<Trajectory> {
    start.check()?;
    goal.check()?;
    let g = start.relative(goal);
    let mut t = solve_relative(&g)?;
    t.start = Pose::new(start.x, start.y, start.theta);
    Ok(t)
}

/// [`solve`] for many `(start, goal)` pairs, on all cores (rayon): one result
/// per pair, in input order; a bad pair gives its own error and the others
/// are still solved.
///
/// ```
/// use omnisynth::{solve_batch, Pose};
/// let pairs = [
///     (Pose::IDENTITY, Pose::new(1.0, 0.5, 0.3)),
///     (Pose::IDENTITY, Pose::new(f64::NAN, 0.0, 0.0)),
/// ];
/// let out = solve_batch(&pairs);
/// assert!(out[0].is_ok() && out[1].is_err());
/// ```
#[must_use]
pub fn solve_batch(pairs: &[(Pose, Pose)]) -> Vec<Result<Trajectory>> {
    use rayon::prelude::*;
    pairs.par_iter().map(|(s, g)| solve(s, g)).collect()
}

/// The time-optimal trajectory from the identity to the relative goal `g`.
pub fn solve_relative(g: &Pose) -> Result<Trajectory> {
    Ok(solve_relative_detailed(g)?.trajectory)
}

/// [`solve_relative`] with the details of how the optimum was found.
pub fn solve_relative_detailed(g: &Pose) -> Result<Solved> {
    let (g, dist) = admit(g)?;
    if goal_size(&g) < IDENTITY_SIZE {
        return Ok(Solved { trajectory: identity(), walk: None, reversed: false });
    }
    if dist <= SPIN_REL * g.theta.abs() {
        return Ok(Solved { trajectory: spin(g.theta), walk: None, reversed: false });
    }
    let (sym, c) = Sym::canonicalize(&g);
    let Some(best) = solve_canonical(&c) else {
        // Time reversal (docs/MATH.md §3): T(q) = T(q⁻¹), and the searches seeded
        // from q⁻¹'s own tangent roots and atlas bins can succeed where q's
        // found nothing.
        let (sym_r, cr) = Sym::canonicalize(&g.inverse().wrapped());
        let back =
            solve_canonical(&cr).ok_or(Error::NoSolution { x: g.x, y: g.y, theta: g.theta })?;
        let trajectory = reverse(&unfold(&back.trajectory, sym_r));
        return Ok(Solved { trajectory, walk: None, reversed: !back.reversed });
    };
    Ok(Solved {
        trajectory: unfold(&best.trajectory, sym),
        walk: best.walk,
        reversed: best.reversed,
    })
}

/// No motion: the answer for goals smaller than [`IDENTITY_SIZE`].
#[must_use]
pub fn identity() -> Trajectory {
    Trajectory { start: Pose::IDENTITY, segments: Vec::new(), family: Family::Spin, line: None }
}

/// The pure rotation by `theta` (wrapped): optimal for goals at the start's position.
#[must_use]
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
    unfold_owned(t.clone(), sym)
}

/// [`unfold`] in place (no new allocation).
pub(crate) fn unfold_owned(mut t: Trajectory, sym: Sym) -> Trajectory {
    for s in &mut t.segments {
        *s = Segment::new(sym.invert_controls(&s.controls), s.duration);
    }
    // The switching line maps with the inverse element.
    t.line = t.line.map(|l| {
        let inv = sym.inverse();
        let (theta0, y0) = inv.apply_line(l.theta0, l.y0);
        SwitchingLine { theta0, y0 }
    });
    t
}

/// A negative-dwell walk is refined unless its arcs alone, less its missing
/// dwell and this margin, are already slower than the best time.
const WORD_SLACK: f64 = 0.2;
/// Walks whose dwell came out negative by less than this are refined as
/// words ([`words::refine_word`]).
const WORD_DWELL: f64 = 0.5;
/// The best word is re-solved without an end segment when it has at most
/// this many segments.
const MAX_DROP_WORD: usize = 8;
/// Goals nearer than this also try the two-switch words.
const SHORT_GOAL: f64 = 3.0;
/// Seeds tried per goal direction, at most.
const MAX_SEEDS: usize = 40;
/// A seed is skipped when its duration exceeds the best time so far by this much.
const SEED_SLACK: f64 = 0.6;
/// Seeds this close (in θ0 and y0) to a converged solution share its basin.
const BASIN: f64 = 0.03;
/// Goals nearer the start than this refine up to [`MAX_SEEDS_CROWDED`] seeds
/// and skip none for sharing a basin: distinct optima crowd closer than
/// [`BASIN`] there, and a skipped seed can converge to a faster one
/// (measured: docs/design-notes.md).
const CROWDED_RADIUS: f64 = 1.0;
/// Seeds tried per goal direction, at most, nearer than [`CROWDED_RADIUS`]
/// (with 40 seeds and no skip, 23 of the 712 misses above remained).
const MAX_SEEDS_CROWDED: usize = 400;

/// How many atlas and tangent seeds a goal refines, and which it skips.
#[derive(Clone, Copy, Debug, PartialEq)]
struct SeedLimits {
    /// Seeds tried per goal direction, at most.
    max_seeds: usize,
    /// Seeds this close to a converged solution (in `θ0` and `y0`, twice
    /// this in `T`; scaled with the goal below the atlas's reference size)
    /// are skipped; 0 skips none.
    basin: f64,
    /// Seeds whose duration exceeds the best time so far by more than this
    /// (scaled as `basin`) are not refined.
    slack: f64,
    /// Seeds converging to solutions no faster than the best so far are
    /// abandoned early ([`newton::SLOWER_CONTRACTION`]).
    abandon_slower: bool,
}

impl SeedLimits {
    /// The limits for canonical goal `c` (see [`CROWDED_RADIUS`]).
    fn of(c: &Pose) -> SeedLimits {
        let (max_seeds, basin) = if c.position().length() < CROWDED_RADIUS {
            (MAX_SEEDS_CROWDED, 0.0)
        } else {
            (MAX_SEEDS, BASIN)
        };
        SeedLimits { max_seeds, basin, slack: SEED_SLACK, abandon_slower: true }
    }
}

/// Newton iterations per atlas or tangent seed.
const NEWTON_ITERS: usize = 30;

/// Keep `t` in `best` if it is faster and reaches `goal` within
/// [`ENDPOINT_REL`] of its size (polished in its durations if it misses by
/// more than [`TIE_REL`] of it, kept as it is if that fails within
/// [`ENDPOINT_REL`]).
///
/// Candidates are ranked by the time they prove ([`proven_time`]), not by
/// their own time: one that misses the goal by `m` can be up to `m` faster
/// than one that reaches it. Next to a pure rotation (`|p|` far below the
/// goal's size `|θ|`) a spin, which ignores the position and ends within
/// [`ENDPOINT_REL`] of the goal, undercut the optimum `|θ| + O(|p|)` (issue
/// 19); and a candidate polished for `q` but not for `q⁻¹` broke
/// `T(q) = T(q⁻¹)` by its miss.
fn consider(
    best: &mut Option<Solved>,
    mut t: Trajectory,
    walk: Option<u16>,
    reversed: bool,
    goal: &Pose,
) {
    let best_proven = best.as_ref().map(|b| proven_time(&b.trajectory, goal));
    // A miss of `m` can change the time by about `m` once polished.
    let end = t.end_pose_from_identity();
    let miss = end.distance(goal);
    if best_proven.is_some_and(|bp| !(t.time() < bp + 2.0 * miss)) {
        return;
    }
    let size = goal_size(goal);
    let mut proven = t.time() + gap(&end, goal);
    if !(miss <= TIE_REL * size) {
        match words::polish(&t.segments, goal) {
            Some(segs) => {
                t.segments = segs;
                t.normalize();
                proven = proven_time(&t, goal);
            }
            None if miss <= ENDPOINT_REL * size => {}
            None => return,
        }
    }
    // Within TIE_REL of the best time, the simpler trajectory wins (a
    // chattering word can tie a singular translation to rounding), unless
    // it misses the goal by more than the tie and the other does not.
    let tie = TIE_REL * size;
    let better = best.as_ref().zip(best_proven).is_none_or(|(b, bp)| {
        let nb = b.trajectory.segments.len();
        let (exact, exact_b) = (proven - t.time() <= tie, bp - b.trajectory.time() <= tie);
        let simpler = (exact && !exact_b) || (exact == exact_b && t.segments.len() < nb);
        proven < bp - tie || (proven < bp + tie && simpler)
    });
    if better {
        *best = Some(Solved { trajectory: t, walk, reversed });
    }
}

/// The time a trajectory from the identity proves for `goal`: its own time
/// plus the spin and the translation (at speed at least 1) from its end to
/// the goal, `T + |Δp| + |Δθ|`, an upper bound of the optimum however far it
/// misses, and `T` for one that reaches the goal.
fn proven_time(t: &Trajectory, goal: &Pose) -> f64 {
    t.time() + gap(&t.end_pose_from_identity(), goal)
}

/// `|Δp| + |Δθ|` from `end` to `goal`: a bound of the time between them.
fn gap(end: &Pose, goal: &Pose) -> f64 {
    (end.x - goal.x).hypot(end.y - goal.y) + wrap_angle(end.theta - goal.theta).abs()
}

/// The best time so far, or the upper bound `ub` if lower: the bound that
/// prunes seeds (a seed converging to the best's own optimum, within its
/// miss, need not be refined).
fn best_time(best: &Option<Solved>, ub: f64) -> f64 {
    best.as_ref().map_or(ub, |b| b.trajectory.time().min(ub))
}

/// The best time proven so far for `goal` ([`proven_time`]), or the upper
/// bound `ub` if lower: the bound of the two-switch words, which are the
/// exact candidates next to a pure rotation, where the best so far can be a
/// spin that misses the position and whose own time is below the optimum.
fn best_proven_time(best: &Option<Solved>, ub: f64, goal: &Pose) -> f64 {
    best.as_ref().map_or(ub, |b| proven_time(&b.trajectory, goal).min(ub))
}

/// Solve a canonical goal: best over tangent and generic candidates for the
/// goal and its time reversal.
pub(crate) fn solve_canonical(c: &Pose) -> Option<Solved> {
    solve_canonical_with(c, true)
}

/// Relative steps, in units of the goal's size, to the neighbouring goals of
/// [`continue_from_neighbours`], nearest first.
const CONTINUATION_STEPS: [f64; 3] = [1e-2, 3e-2, 1e-1];

/// [`solve_canonical`]; with `continuation`, a goal that every search misses
/// is reached from the optima of its neighbours ([`continue_from_neighbours`]).
fn solve_canonical_with(c: &Pose, continuation: bool) -> Option<Solved> {
    let best = solve_canonical_searches(c, SeedLimits::of(c));
    if best.is_some() || !continuation {
        return best;
    }
    continue_from_neighbours(c)
}

/// Last resort: optimal basins are connected, so the optimum of a goal the
/// searches missed (seen on degenerate goals where the atlas bin holds a
/// single seed) is the continuation of its neighbours' optima. Solve the six
/// goals a step of [`CONTINUATION_STEPS`] (times the goal's size) away along
/// each coordinate, the nearest step that reaches the goal first, map each optimum back to this goal's frame, and re-solve its
/// word towards this goal in duration space (bang-bang words stay certified
/// extremals; words with translations are polished). The fastest one that
/// reaches the goal wins.
fn continue_from_neighbours(c: &Pose) -> Option<Solved> {
    CONTINUATION_STEPS.iter().find_map(|&step| continue_at(c, step * goal_size(c)))
}

/// [`continue_from_neighbours`] from the six neighbours at distance `d`.
fn continue_at(c: &Pose, d: f64) -> Option<Solved> {
    let mut best: Option<Solved> = None;
    for (dx, dy, dt) in [
        (d, 0.0, 0.0),
        (-d, 0.0, 0.0),
        (0.0, d, 0.0),
        (0.0, -d, 0.0),
        (0.0, 0.0, d),
        (0.0, 0.0, -d),
    ] {
        let n = Pose::new(c.x + dx, c.y + dy, c.theta + dt);
        let (sym, cn) = Sym::canonicalize(&n);
        let Some(near) = solve_canonical_with(&cn, false) else { continue };
        let segs = unfold(&near.trajectory, sym).segments;
        let reached = match words::refine_word(&segs, c) {
            Some(t) => Some(t),
            None => words::polish(&segs, c).map(|segments| {
                let mut t = Trajectory {
                    start: Pose::IDENTITY,
                    segments,
                    family: near.trajectory.family,
                    line: None,
                };
                t.normalize();
                t
            }),
        };
        if let Some(t) = reached {
            consider(&mut best, t, None, false, c);
        }
    }
    best
}

/// Every search of [`solve_canonical`] but the continuation.
fn solve_canonical_searches(c: &Pose, limits: SeedLimits) -> Option<Solved> {
    if goal_size(c) < TINY_SIZE {
        if let Some(s) = solve_tiny(c) {
            return Some(s);
        }
    }
    let mut best: Option<Solved> = None;
    let ub = time_upper_bound(c);
    let opts = WalkSearch::default();
    // Beyond the generic radius only the tangent winner is used, not the
    // other roots (seeds of the generic search).
    let (tan, roots) = if c.position().length() <= GENERIC_RADIUS {
        tangent::best_tangent(c, opts)
    } else {
        (tangent::best_tangent_only(c, opts), Vec::new())
    };
    if let Some(r) = &tan {
        consider(&mut best, r.trajectory(), r.walk_id(), false, c);
    }
    if c.position().length() <= GENERIC_RADIUS {
        let atlas = Atlas::global();
        // The goal itself.
        let mut direct: Vec<(f64, f64, f64)> = Vec::new();
        atlas.seeds_scaled(c, &mut direct);
        direct.extend(
            roots.iter().filter(|r| r.dwell < 0.0).map(|r| (r.line.theta0, r.line.y0, r.time)),
        );
        run_seeds(c, c, &mut direct, &mut best, ub, limits, false, |t| t);
        // Walks a hair short of feasible (small negative dwell): their shuffle
        // or roll neighbour, refined in duration space when it has three segments.
        let shrink = slack_scale(c);
        for r in roots.iter().filter(|r| r.dwell < 0.0 && r.dwell > -WORD_DWELL * shrink) {
            // The neighbour can be faster than the walk's arcs (the missing
            // dwell is negative), so prune only with that slack.
            if r.time + r.dwell - WORD_SLACK * shrink >= best_time(&best, ub) {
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
                    consider(&mut best, t, None, false, c);
                    found = true;
                }
                if let Some(t) = words::refine_word(&reverse_segments(w), &c_inv) {
                    consider(&mut best, reverse(&t), None, true, c);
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
        let mut rev: Vec<(f64, f64, f64)> = Vec::new();
        atlas.seeds_scaled(&cr, &mut rev);
        // The goal's tangent roots, reversed, are the reversal's roots: their
        // end, with the line's direction flipped, seeds the reversed search.
        for r in roots.iter().filter(|r| r.dwell < 0.0) {
            let (th, y) = sym_r
                .apply_line(wrap_angle(r.end_line.theta0 + std::f64::consts::PI), -r.end_line.y0);
            rev.push((th, y, r.time));
        }
        let unfold_rev = |t| reverse(&unfold_owned(t, sym_r));
        run_seeds(&cr, c, &mut rev, &mut best, ub, limits, true, unfold_rev);
        // Short goals: two-switch words solved in their durations, for the
        // goal and for its reversal (Newton's starts land on different
        // solutions of the two; trying both keeps T(q) = T(q⁻¹)).
        if c.position().length() < SHORT_GOAL {
            let mut sols = Vec::new();
            words::solve_short(c, best_proven_time(&best, ub, c), &mut sols);
            for t in sols.drain(..) {
                consider(&mut best, t, None, false, c);
            }
            words::solve_short(&cr, best_proven_time(&best, ub, c), &mut sols);
            for t in sols {
                consider(&mut best, reverse(&unfold_owned(t, sym_r)), None, true, c);
            }
        }
    }
    // The best word without its first or last segment, re-solved: two
    // mirror-image shuffles can tie the symmetric one they bracket, and the
    // seeds may find only that one (goals on the symmetry axes).
    if let Some(b) = &best {
        let segs = b.trajectory.segments.clone();
        let n = segs.len();
        if (4..=MAX_DROP_WORD).contains(&n) && b.trajectory.family != Family::Tangent {
            for w in [&segs[1..], &segs[..n - 1]] {
                if let Some(t) = words::refine_word(w, c) {
                    consider(&mut best, t, None, false, c);
                }
            }
        }
    }
    if best.is_none() {
        best = thorough(c);
    }
    best
}

/// Goals smaller than this (`max(|p|, |θ|)`) also try the optimum of the same
/// goal scaled up to this size, scaled back down and polished: below it the
/// `(θ0, y0, T)` parametrisation (whose offsets are of order 1) cannot place
/// the switches to the goal's relative precision.
pub const TINY_SIZE: f64 = 1e-7;

/// A goal smaller than [`TINY_SIZE`]: the optimum of the same goal scaled up
/// to that size, its durations scaled back and polished to the goal. The
/// problem is homogeneous to first order: the optimal word converges as the
/// goal shrinks, its time is `first_order_time · s · (1 + O(s))`, and words
/// that are optimal at nearby scales differ in time by `O(s²)`, far below
/// the solver's relative tolerance here.
fn solve_tiny(c: &Pose) -> Option<Solved> {
    let k = TINY_SIZE / goal_size(c);
    let big = solve_canonical(&Pose::new(c.x * k, c.y * k, c.theta * k))?;
    let mut t = big.trajectory;
    for s in &mut t.segments {
        s.duration /= k;
    }
    let mut best = None;
    consider(&mut best, t, None, big.reversed, c);
    best
}

/// Last resort when the regular candidates found nothing: longer walks and the
/// two-switch words at any distance.
fn thorough(c: &Pose) -> Option<Solved> {
    let mut best: Option<Solved> = None;
    let (tan, _) = tangent::best_tangent(c, WalkSearch { max_arcs: 5, samples: 48 });
    if let Some(r) = &tan {
        consider(&mut best, r.trajectory(), r.walk_id(), false, c);
    }
    let mut sols = Vec::new();
    words::solve_short(c, f64::INFINITY, &mut sols);
    for t in sols {
        consider(&mut best, t, None, false, c);
    }
    best
}

/// Refine seeds towards `target`, map each converged trajectory with `map`
/// into the frame of the canonical goal `c`, and keep the best.
#[allow(clippy::too_many_arguments)]
fn run_seeds(
    target: &Pose,
    c: &Pose,
    seeds: &mut [(f64, f64, f64)],
    best: &mut Option<Solved>,
    ub: f64,
    limits: SeedLimits,
    reversed: bool,
    map: impl Fn(Trajectory) -> Trajectory,
) {
    seeds.sort_by(|a, b| a.2.total_cmp(&b.2));
    // Converged solutions so far: a seed next to one of them (in θ0, y0 and T)
    // lies in the same basin and is skipped.
    let mut found: Vec<(f64, f64, f64)> = Vec::new();
    let mut tried = 0;
    // Below the atlas's reference size, seeds are scaled with the goal
    // (Atlas::seeds_scaled), and so are the slack and the basins.
    let shrink = slack_scale(target);
    let (slack, basin) = (limits.slack * shrink, limits.basin * shrink);
    for &(th, y0, t) in seeds.iter() {
        let bound = best_time(best, ub);
        if t > bound + slack || tried >= limits.max_seeds {
            break;
        }
        let near = |&(a, b, c): &(f64, f64, f64)| {
            wrap_angle(a - th).abs() < basin
                && (b - y0).abs() < basin
                && (c - t).abs() < 2.0 * basin
        };
        if basin > 0.0 && found.iter().any(near) {
            continue;
        }
        tried += 1;
        // A solution must beat the bound by the tie to be kept (tiny goals
        // converge to an absolute floor, polished in consider): seeds
        // converging to the best's own optimum are abandoned, whichever side
        // of it their rounding falls (consider keeps the candidate that
        // reaches the goal, not the one whose time undershoots).
        let beat = bound - TIE_REL * goal_size(c) + 2.0 * newton::ACCEPT_FLOOR;
        let abandon = if limits.abandon_slower { beat } else { f64::INFINITY };
        match newton::refine_rough((th, y0, t), target, NEWTON_ITERS, bound + slack, abandon) {
            Refined::Converged(sol) => {
                found.push((sol.theta0, sol.y0, sol.t));
                if sol.t < beat {
                    consider(best, map(sol.trajectory()), None, reversed, c);
                }
            }
            // Its basin is known as well as a converged one's.
            Refined::Slower(sol) => found.push((sol.theta0, sol.y0, sol.t)),
            Refined::Failed => {}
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

#[cfg(test)]
mod tests {
    use super::*;
    use omnisynth_testkit::unit;

    /// Limits that refine every seed the atlas and the tangent roots offer
    /// (and more slack): the reference for the solver's own limits.
    const EXHAUSTIVE: SeedLimits =
        SeedLimits { max_seeds: 2000, basin: 0.0, slack: 1.5, abandon_slower: false };

    /// The solver's seed limits find the optimum that refining every seed
    /// finds, on seeded short nearly straight moves (`|p|` log-uniform in
    /// `[1e-4, 1]`, `|θ| ≤ |p|`), where distinct optima crowd together (with
    /// the basin skip applied there, about 3.6% of such goals came out slow).
    #[test]
    fn seed_limits_find_the_exhaustive_optimum_on_short_moves() {
        let mut rng = 0x5EED_0C0D;
        for _ in 0..400 {
            let r = 10f64.powf(-4.0 * unit(&mut rng));
            let a = std::f64::consts::TAU * unit(&mut rng);
            let th = r * 10f64.powf(-3.0 * unit(&mut rng)) * (2.0 * unit(&mut rng) - 1.0).signum();
            let (_, c) = Sym::canonicalize(&Pose::new(r * a.cos(), r * a.sin(), th));
            let ours = solve_canonical_searches(&c, SeedLimits::of(&c)).unwrap();
            let all = solve_canonical_searches(&c, EXHAUSTIVE).unwrap();
            let (t, t_all) = (ours.trajectory.time(), all.trajectory.time());
            assert!(
                t <= t_all * (1.0 + 1e-9),
                "{c:?}: {t} with the limits, {t_all} with every seed"
            );
        }
    }

    /// Abandoning seeds that converge to slower solutions changes no
    /// optimum: the same times with and without it on seeded goals in the
    /// near-start region, all headings (the default table's 428,016 nodes
    /// were also rebuilt with it: max |ΔT| 0).
    #[test]
    fn abandoning_slower_seeds_keeps_every_optimum() {
        let mut rng = 0x5EED_AB4D;
        for _ in 0..300 {
            let r = 8.0 * unit(&mut rng).sqrt();
            let a = std::f64::consts::TAU * unit(&mut rng);
            let th = std::f64::consts::PI * (2.0 * unit(&mut rng) - 1.0);
            let (_, c) = Sym::canonicalize(&Pose::new(r * a.cos(), r * a.sin(), th));
            let limits = SeedLimits::of(&c);
            let fast = solve_canonical_searches(&c, limits).unwrap().trajectory.time();
            let full = SeedLimits { abandon_slower: false, ..limits };
            let t = solve_canonical_searches(&c, full).unwrap().trajectory.time();
            assert!(
                (fast - t).abs() <= 1e-11 * t,
                "{c:?}: {fast} abandoning slower seeds, {t} not"
            );
        }
    }
}
