//! The walk search (docs/MATH.md §5): for each walk of the lobe graph up to
//! a length, the heading equation gives the end progress from the start
//! progress, the offset equation is a one-dimensional root search in the
//! start progress ([`super::roots`]) and the along-line equation gives the
//! dwell `D`. Roots with `D ≥ 0` are tangent trajectories; the others seed
//! the generic search.

use super::graph::{arcs, walk_id, walk_interior, walk_of_id, walk_trajectory, Arc, DWELL_SPEED};
use super::roots::{scan_interval, INTERVAL_EPS};
use crate::model::goal_size;
use crate::model::Pose;
use crate::solver::limits::{slack_scale, time_upper_bound, PRECISION_FLOOR};
use crate::trajectory::{SwitchingLine, Trajectory};
use std::cell::Cell;
use std::f64::consts::{FRAC_PI_3, PI, TAU};

/// A tangent candidate found by the walk search.
#[derive(Clone, Debug)]
pub struct TangentRoot {
    /// Total time (arcs plus dwell).
    pub time: f64,
    /// The dwell `D` (negative roots are kept as seeds, not solutions).
    pub dwell: f64,
    /// Switching line of the start.
    pub line: SwitchingLine,
    /// The walk (arc indices).
    pub walk: Vec<usize>,
    /// Start progress on the first arc and end progress on the last.
    pub u0: f64,
    /// End progress on the last arc.
    pub w1: f64,
    /// Line-frame heading and offset at the end (the time reversal's start,
    /// with the line's direction flipped: `(θ + π, −y)`).
    pub end_line: SwitchingLine,
}

impl TangentRoot {
    /// The compact id of this root's walk.
    #[must_use]
    pub fn walk_id(&self) -> Option<u16> {
        walk_id(&self.walk)
    }
}

impl TangentRoot {
    /// The trajectory (from the identity) of a root with `dwell ≥ 0`.
    #[must_use]
    pub fn trajectory(&self) -> Trajectory {
        walk_trajectory(&self.walk, self.u0, self.w1, self.dwell, self.line)
    }
}

/// A walk's fixed terms for its roots' dwell and time: the first and last
/// arcs, the line-frame X of the last arc's start node (the first arc's ΔX
/// plus the interior's), and the times of the first arc and of the interior.
#[derive(Clone, Copy)]
pub(crate) struct WalkTerms<'a> {
    pub first: &'a Arc,
    pub last: &'a Arc,
    pub x_last_node: f64,
    pub t_first: f64,
    pub interior_t: f64,
}

impl WalkTerms<'_> {
    /// The dwell `D` and the time (arcs plus `max(D, 0)`) of the walk's root
    /// at start progress `u0` and end progress `w1`, towards goal `g`, from
    /// the start's line-frame X and heading sine/cosine `(st, ct)` and the
    /// end's X `ex`.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub(crate) fn dwell_and_time(
        &self,
        g: &Pose,
        u0: f64,
        w1: f64,
        s: &Pose,
        st: f64,
        ct: f64,
        ex: f64,
    ) -> (f64, f64) {
        let dx_arcs = (self.x_last_node + ex) - s.x;
        let along = g.x * ct - g.y * st;
        let dwell = (dx_arcs - along) / DWELL_SPEED;
        let t_arcs =
            (self.t_first - self.first.time_at(u0)) + self.interior_t + self.last.time_at(w1);
        (dwell, t_arcs + dwell.max(0.0))
    }
}

/// Search settings for the tangent walks.
#[derive(Clone, Copy, Debug)]
pub struct WalkSearch {
    /// Most arcs in a walk, counting the partial first and last (2..=6).
    pub max_arcs: usize,
    /// Samples of the offset residual per admissible interval.
    pub samples: usize,
}

impl Default for WalkSearch {
    fn default() -> Self {
        WalkSearch { max_arcs: 4, samples: 16 }
    }
}

/// Solve every walk for goal `g` (relative pose from the identity). Roots with
/// `D ≥ 0` that beat `best` lower it; all roots (also `D < 0`) go to `sink`.
///
/// Walks are taken shortest first, so the time bound found by short walks
/// prunes the longer ones (a walk whose full interior arcs alone take longer
/// than the best time cannot win).
pub fn search(g: &Pose, opts: WalkSearch, best: &mut f64, sink: &mut dyn FnMut(TangentRoot)) {
    search_with(g, opts, best, None, sink);
}

/// The cost of [`best_tangent`]'s search for goal `g`: how many times its
/// root scans evaluated the offset residual. A cost measure for tests (it
/// depends on no clock): goals whose residual vanishes on a whole interval
/// took millions before the scans took such runs as one root
/// ([`super::roots`]), ordinary goals take thousands.
#[must_use]
pub fn scan_evaluations(g: &Pose, opts: WalkSearch) -> u64 {
    let mut best = time_upper_bound(g);
    search_with(g, opts, &mut best, None, &mut |_| {})
}

/// [`search`]; with `feasible_only = Some(ub)` (the initial `best`, an upper
/// bound of the optimal time), only the roots that can still win are looked
/// for: windows of start progress whose every root has a negative dwell, or
/// whose time (arcs plus dwell) is bounded below by the best time so far, are
/// skipped ([`FeasibleOnly`]). Roots that are found are the same. Returns
/// the number of residual evaluations of the root scans.
fn search_with(
    g: &Pose,
    opts: WalkSearch,
    best: &mut f64,
    feasible_only: Option<f64>,
    sink: &mut dyn FnMut(TangentRoot),
) -> u64 {
    let a = arcs();
    let mut tol = Tolerances::of(g);
    tol.feasible_only = feasible_only;
    let mut walk = Vec::with_capacity(opts.max_arcs);
    for len in 2..=opts.max_arcs.clamp(2, 5) {
        for first in 0..12 {
            for dirs in 0..(1u32 << (len - 1)) {
                walk.clear();
                walk.push(first);
                let (mut interior_t, mut interior_x, mut heading) = (0.0, 0.0, 0.0);
                for k in 1..len {
                    let prev = &a[walk[k - 1]];
                    heading += prev.dir as f64 * FRAC_PI_3;
                    if k >= 2 {
                        interior_t += prev.time();
                        interior_x += prev.delta_x();
                    }
                    let dir = if dirs >> (k - 1) & 1 == 1 { prev.dir } else { -prev.dir };
                    walk.push(prev.to() * 2 + usize::from(dir > 0));
                }
                if interior_t >= *best {
                    continue;
                }
                solve_walk_roots(
                    g, a, &walk, interior_t, interior_x, heading, opts, &tol, best, sink,
                );
            }
        }
    }
    tol.evaluations.get()
}

/// Solve one walk: `walk[0]` partial from `u0`, `walk[1..n-1]` full (their time
/// and ΔX are `interior_t`, `interior_x`), `walk[n-1]` partial up to `w1`.
#[allow(clippy::too_many_arguments)]
fn solve_walk_roots(
    g: &Pose,
    a: &[Arc; 12],
    walk: &[usize],
    interior_t: f64,
    interior_x: f64,
    h_last: f64,
    opts: WalkSearch,
    tol: &Tolerances,
    best: &mut f64,
    sink: &mut dyn FnMut(TangentRoot),
) {
    let first = &a[walk[0]];
    let last = &a[*walk.last().unwrap()];
    if interior_t >= *best {
        return;
    }
    let d0 = first.dir as f64;
    let dn = last.dir as f64;
    // Heading equation: (θ_from_n − θ_from_0) + dn·w1 − d0·u0 = gθ + 2πm.
    // h_last = θ_from_n − θ_from_0 (unwrapped).
    // x offset of the last arc's start node from the first's: X_first_full + interior_x.
    let x_last_node = first.delta_x() + interior_x;
    let t_first = first.time();
    let terms = WalkTerms { first, last, x_last_node, t_first, interior_t };
    let (root_tol, dwell_tol, scan_slack) = (tol.root, tol.dwell, tol.scan_slack);
    for m in -2..=2 {
        let target = g.theta + TAU * m as f64 - h_last;
        // w1 = dn·(target + d0·u0) = A + B·u0
        let big_a = dn * target;
        let big_b = dn * d0;
        // admissible u0: [0, π/3] ∩ {0 ≤ A + B u0 ≤ π/3}
        let (mut lo, mut hi) = (0.0f64, FRAC_PI_3);
        // big_b is ±1: dividing by it is multiplying, exactly.
        let (c1, c2) = ((0.0 - big_a) * big_b, (FRAC_PI_3 - big_a) * big_b);
        lo = lo.max(c1.min(c2));
        hi = hi.min(c1.max(c2));
        if lo > hi + INTERVAL_EPS {
            continue;
        }
        let hi = hi.max(lo);
        let resid = |u0: f64| -> (f64, f64, Pose, Pose) {
            let w1 = (big_a + big_b * u0).clamp(0.0, FRAC_PI_3);
            let (s, st, ct) = first.state_at(u0);
            let e = last.pose_at(w1);
            let f = e.y - s.y - (g.x * st + g.y * ct);
            (f, w1, s, e)
        };
        let mut emit = |u0: f64, best: &mut f64| {
            let (f, w1, s, e) = resid(u0);
            let ex = e.x;
            if f.abs() > root_tol {
                return;
            }
            let (st, ct) = s.theta.sin_cos();
            let (dwell, time) = terms.dwell_and_time(g, u0, w1, &s, st, ct, ex);
            let root = TangentRoot {
                time,
                dwell,
                line: SwitchingLine { theta0: s.theta, y0: s.y },
                walk: walk.to_vec(),
                u0,
                w1,
                end_line: SwitchingLine { theta0: e.theta, y0: e.y },
            };
            if dwell >= -dwell_tol && time < *best {
                *best = time;
            }
            sink(root);
        };
        if hi - lo < INTERVAL_EPS {
            if !(t_first - first.time_at(lo) + interior_t > *best + scan_slack) {
                emit(lo, best);
            }
            continue;
        }
        let n = opts.samples.clamp(2, MAX_SAMPLES);
        let f_of = |u: f64| {
            tol.evaluations.set(tol.evaluations.get() + 1);
            resid(u).0
        };
        // A lower bound of the arc time over start progress in [a, b]: the
        // rest of the first arc is shortest at b, the last arc's part at the
        // smaller of its ends (w1 is affine in u0).
        let threshold = *best + scan_slack;
        // Only worth checking when the walk's longest arcs exceed it.
        let can_prune = t_first + interior_t + last.time() > threshold;
        let hopeless = |a: f64, b: f64| {
            if !can_prune {
                return false;
            }
            let w = (big_a + big_b * a).min(big_a + big_b * b).clamp(0.0, FRAC_PI_3);
            t_first - first.time_at(b) + interior_t + last.time_at(w) > threshold
        };
        // Far goals' windows are narrow: one evaluation at a window's middle
        // and a Lipschitz bound of the dwell prove most of them useless.
        let narrow = tol.windows.narrow;
        let dwell_lip = (first.x_rate + last.x_rate + Y_SPAN) / DWELL_SPEED;
        for (lo, hi) in offset_windows(&tol.windows, first, d0, lo, hi) {
            if hopeless(lo, hi) {
                continue;
            }
            if let (Some(ub), true) = (tol.feasible_only, narrow) {
                let mid = 0.5 * (lo + hi);
                let (_, _, s, e) = resid(mid);
                let (st, ct) = s.theta.sin_cos();
                let along = g.x * ct - g.y * st;
                let dwell = ((x_last_node + e.x) - s.x - along) / DWELL_SPEED;
                let spread = dwell_lip * 0.5 * (hi - lo) * (1.0 + FEASIBLE_MARGIN)
                    + FEASIBLE_MARGIN * (1.0 + dwell.abs());
                if dwell + spread < -dwell_tol {
                    continue;
                }
                let w = (big_a + big_b * lo).min(big_a + big_b * hi).clamp(0.0, FRAC_PI_3);
                let arcs_lb = t_first - first.time_at(hi) + interior_t + last.time_at(w);
                let lb = arcs_lb + (dwell - spread).max(0.0);
                // A root slower than a feasible one found cannot win; before
                // any, keep the slack of the plain search.
                let limit = if *best < ub { *best } else { *best + scan_slack };
                if lb > limit + FEASIBLE_MARGIN * (1.0 + limit) {
                    continue;
                }
            }
            if hi - lo < INTERVAL_EPS {
                emit(lo, best);
                continue;
            }
            scan_interval(&f_of, &hopeless, lo, hi, n, g, &mut |u| emit(u, best));
        }
    }
}

/// The parts of `[lo, hi]` (start progress `u0` on the first arc) where the
/// offset equation can hold at all: `|Δy| ≤ Y_SPAN` forces
/// `|g_x sin θ0 + g_y cos θ0| = |p|·|sin(θ0 + β)| ≤ Y_SPAN`, two narrow windows
/// of `θ0` for far goals. Near goals get the whole interval.
fn offset_windows(
    win: &WindowGeometry,
    first: &Arc,
    d0: f64,
    lo: f64,
    hi: f64,
) -> impl Iterator<Item = (f64, f64)> {
    let mut out = [(0.0, -1.0); 4];
    if !win.narrow {
        out[0] = (lo, hi);
    } else {
        let (alpha, beta) = (win.alpha, win.beta);
        let th_from = first.from as f64 * FRAC_PI_3;
        let mut k = 0;
        for centre in [-beta, PI - beta] {
            // u0 with θ0 = th_from + d0·u0 ∈ centre ± α (mod 2π)
            let u_c = (d0 * (centre - th_from)).rem_euclid(TAU);
            for shift in [0.0, -TAU] {
                let (a, b) = (u_c + shift - alpha, u_c + shift + alpha);
                let (a, b) = (a.max(lo), b.min(hi));
                if a <= b && k < 4 {
                    out[k] = (a, b);
                    k += 1;
                }
            }
        }
    }
    out.into_iter().filter(|(a, b)| a <= b)
}

/// Relative safety margin of the dwell and time bounds of
/// [`search_with`]'s window pruning (rounding of the bounds themselves).
const FEASIBLE_MARGIN: f64 = 1e-9;

/// The goal's quantities that [`offset_windows`] needs, computed once per
/// goal: whether the windows are narrow (`|p| > 4·Y_SPAN`), their
/// half-width `α = asin(Y_SPAN/|p|)` and the bearing `β` of the goal.
struct WindowGeometry {
    narrow: bool,
    alpha: f64,
    beta: f64,
}

impl WindowGeometry {
    fn of(g: &Pose) -> WindowGeometry {
        let r = g.x.hypot(g.y);
        let narrow = r > 4.0 * Y_SPAN;
        let (alpha, beta) = if narrow { ((Y_SPAN / r).asin(), g.y.atan2(g.x)) } else { (0.0, 0.0) };
        WindowGeometry { narrow, alpha, beta }
    }
}

/// Largest change of the line offset `y_end − y_start` along a walk: each end
/// lies within the outer arcs' peak distance `2/√3` of the line.
pub const Y_SPAN: f64 = 2.0 * DWELL_SPEED + 1e-6;

/// Roots whose arcs alone take longer than the best time plus this (times
/// [`slack_scale`]) are not searched for.
pub const SCAN_SLACK: f64 = 0.75;

/// A root of the offset equation is kept when its residual is below this,
/// relative to the goal's size (at most 1) plus its position's extent: it
/// rejects sign changes at discontinuities.
pub const ROOT_TOL: f64 = 1e-9;
/// Relative dwell tolerance: a root whose dwell is above `−DWELL_TOL` times
/// the goal's size is a tangent trajectory (dwell clamped to 0).
pub const DWELL_TOL: f64 = 1e-12;

/// The tolerances of one goal's walk search, computed once.
struct Tolerances {
    root: f64,
    dwell: f64,
    /// Roots slower than the best by more than this cannot seed anything the
    /// solver keeps (its seed and word slacks are smaller, and shrink with
    /// the goal below the atlas's reference size, as this does).
    scan_slack: f64,
    /// `Some(ub)` when only roots that can win matter (see [`search_with`]).
    feasible_only: Option<f64>,
    /// The goal's offset windows.
    windows: WindowGeometry,
    /// Residual evaluations of the root scans so far ([`scan_evaluations`]).
    evaluations: Cell<u64>,
}

impl Tolerances {
    fn of(g: &Pose) -> Tolerances {
        Tolerances {
            root: root_tolerance(g),
            dwell: dwell_tolerance(g),
            scan_slack: SCAN_SLACK * slack_scale(g),
            feasible_only: None,
            windows: WindowGeometry::of(g),
            evaluations: Cell::new(0),
        }
    }
}

/// The offset-equation tolerance of goal `g` ([`ROOT_TOL`]); its floor is
/// the precision of line-frame offsets of order 1.
#[must_use]
pub(crate) fn root_tolerance(g: &Pose) -> f64 {
    let size = goal_size(g);
    ROOT_TOL * (size.min(1.0) + g.x.abs() + g.y.abs()) + PRECISION_FLOOR
}

/// The dwell tolerance of goal `g` ([`DWELL_TOL`]).
#[must_use]
pub(crate) fn dwell_tolerance(g: &Pose) -> f64 {
    DWELL_TOL * goal_size(g).min(1.0) + PRECISION_FLOOR
}

/// Most samples per admissible interval.
const MAX_SAMPLES: usize = 64;
/// Solve the single walk `id` for goal `g`: the best root with `D ≥ 0`.
#[must_use]
pub fn solve_walk_id(g: &Pose, id: u16) -> Option<TangentRoot> {
    let walk = walk_of_id(id)?;
    let a = arcs();
    let (heading, interior_t, interior_x) = walk_interior(&walk);
    let mut best = f64::INFINITY;
    let mut out: Option<TangentRoot> = None;
    let tol = Tolerances::of(g);
    let dwell_tol = tol.dwell;
    solve_walk_roots(
        g,
        a,
        &walk,
        interior_t,
        interior_x,
        heading,
        WalkSearch::default(),
        &tol,
        &mut best,
        &mut |r| {
            if r.dwell >= -dwell_tol && out.as_ref().is_none_or(|o| r.time < o.time) {
                out = Some(r);
            }
        },
    );
    out
}

/// The optimal tangent trajectory to `g` (from the identity), if one exists
/// within `opts`; also returns every root for seeding. Walks whose full
/// interior arcs alone take longer than the upper bound `|p| + |θ|` of the
/// optimal time ([`time_upper_bound`]) are not solved.
#[must_use]
pub fn best_tangent(g: &Pose, opts: WalkSearch) -> (Option<TangentRoot>, Vec<TangentRoot>) {
    let mut best = time_upper_bound(g);
    let mut roots = Vec::new();
    search(g, opts, &mut best, &mut |r| roots.push(r));
    let dwell_tol = dwell_tolerance(g);
    let winner = roots
        .iter()
        .filter(|r| r.dwell >= -dwell_tol)
        .min_by(|x, y| x.time.total_cmp(&y.time))
        .cloned();
    (winner, roots)
}

/// The optimal tangent trajectory to `g`, as [`best_tangent`], without the
/// other roots: the search skips the windows of start progress where no root
/// can win (every root's dwell is negative, or its time is bounded below by
/// the best time so far), which is most of them for far goals. The winner
/// is the same as [`best_tangent`]'s.
#[must_use]
pub fn best_tangent_only(g: &Pose, opts: WalkSearch) -> Option<TangentRoot> {
    let ub = time_upper_bound(g);
    let mut best = ub;
    let dwell_tol = dwell_tolerance(g);
    let mut winner: Option<TangentRoot> = None;
    search_with(g, opts, &mut best, Some(ub), &mut |r| {
        if r.dwell >= -dwell_tol && winner.as_ref().is_none_or(|w| r.time < w.time) {
            winner = Some(r);
        }
    });
    winner
}
