//! The tangent class as a graph (MATH.md §5).
//!
//! The level set `λ0 = 2√3` is a chain of six lobes on the `(y, θ)` cylinder,
//! touching at six nodes `(0, kπ/3)`. Each lobe has an inner arc (one `C` of
//! 60°, time π, ΔX = −4) and an outer arc (`C P C`, ΔX ≈ −2.532). At a node the
//! robot may dwell on the singular control `S`, translating along −X at 2/√3.
//! A tangent extremal is a walk through nodes: a partial first arc, full
//! interior arcs, a partial last arc, and a total dwell `D ≥ 0`.
//!
//! Arcs are parametrised by heading progress `w ∈ [0, π/3]` from their start
//! node, which makes the heading equation linear; the offset equation is a 1-D
//! root search in the start's progress, and the along-line equation gives `D`.

use crate::model::{Controls, Pose, Segment, Twist};
use crate::trajectory::{Family, SwitchingLine, Trajectory};
use std::f64::consts::{FRAC_PI_3, PI, TAU};
use std::sync::OnceLock;

/// Duration of each `C` of an outer arc: `3(π/3 − asin(1/√3))`.
pub const OUTER_ARC_TC: f64 = 1.295_153_527_6;
/// Duration of the spin inside an outer arc: `2 asin(1/√3) − π/3`.
pub const OUTER_ARC_TP: f64 = 0.183_761_866_1;
/// Translation speed on the singular control: `2/√3`.
pub const DWELL_SPEED: f64 = 1.154_700_538_379_251_5;

/// Exact values of the outer-arc durations (the constants above are their
/// rounded decimal forms, kept for documentation; code uses these).
#[must_use]
pub fn outer_arc_times() -> (f64, f64) {
    let a = (1.0 / 3f64.sqrt()).asin();
    (3.0 * (FRAC_PI_3 - a), 2.0 * a - FRAC_PI_3)
}

/// Singular (dwell) controls at node `k mod 6`.
pub const DWELL_CONTROLS: [Controls; 6] = [
    [0.0, 1.0, -1.0],
    [1.0, 0.0, -1.0],
    [1.0, -1.0, 0.0],
    [0.0, -1.0, 1.0],
    [-1.0, 0.0, 1.0],
    [-1.0, 1.0, 0.0],
];

/// One directed arc of the lobe graph.
#[derive(Clone, Debug)]
pub struct Arc {
    /// Start node (0..6).
    pub from: usize,
    /// Direction of rotation: +1 (θ↑) or −1 (θ↓).
    pub dir: i32,
    /// Lobe index (0..6).
    pub lobe: usize,
    /// Inner (one `C`) or outer (`C P C`).
    pub inner: bool,
    /// Constant-control pieces.
    pub segs: Vec<Segment>,
    /// Number of pieces (1 to [`ARC_PIECES`]); the fixed arrays below keep
    /// an arc's numbers inline, in a few cache lines.
    n: usize,
    /// Cumulative heading progress at each piece's start (and the end, π/3).
    cum_w: [f64; ARC_PIECES + 1],
    /// Cumulative time at each piece's start (and the end).
    cum_t: [f64; ARC_PIECES + 1],
    /// Line-frame pose (node at X = 0) at each piece's start (and the end).
    cum_pose: [Pose; ARC_PIECES + 1],
    /// `(sin, cos)` of each piece's start heading, and each piece's twist.
    cum_trig: [(f64, f64); ARC_PIECES + 1],
    twists: [Twist; ARC_PIECES],
    /// Largest `|dX/dw|` over the arc's pieces (`|u|/|ω|`): a Lipschitz
    /// bound of the line-frame X in the heading progress.
    x_rate: f64,
}

/// Most constant-control pieces of an arc (an outer arc is `C P C`).
pub const ARC_PIECES: usize = 3;

impl Arc {
    fn new(from: usize, dir: i32, lobe: usize, inner: bool, segs: Vec<Segment>) -> Arc {
        let n = segs.len();
        assert!((1..=ARC_PIECES).contains(&n), "an arc has 1 to {ARC_PIECES} pieces");
        // Entries past the last piece repeat the end (never read).
        let twists: [Twist; ARC_PIECES] = std::array::from_fn(|k| segs[k.min(n - 1)].twist());
        let mut cum_w = [0.0; ARC_PIECES + 1];
        let mut cum_t = [0.0; ARC_PIECES + 1];
        let mut cum_pose = [Pose::new(0.0, 0.0, from as f64 * FRAC_PI_3); ARC_PIECES + 1];
        for k in 0..ARC_PIECES {
            let (tw, d) = (&twists[k], if k < n { segs[k].duration } else { 0.0 });
            cum_w[k + 1] = if k < n { cum_w[k] + tw.omega.abs() * d } else { cum_w[k] };
            cum_t[k + 1] = if k < n { cum_t[k] + d } else { cum_t[k] };
            cum_pose[k + 1] = if k < n { cum_pose[k].compose(&tw.exp(d)) } else { cum_pose[k] };
        }
        let cum_trig = cum_pose.map(|p| p.theta.sin_cos());
        let x_rate =
            twists[..n].iter().map(|t| t.ux.hypot(t.uy) / t.omega.abs()).fold(0.0, f64::max);
        Arc { from, dir, lobe, inner, segs, n, cum_w, cum_t, cum_pose, cum_trig, twists, x_rate }
    }

    /// Duration of the whole arc.
    #[must_use]
    pub fn time(&self) -> f64 {
        self.cum_t[self.n]
    }

    /// X travelled along the whole arc.
    #[must_use]
    pub fn delta_x(&self) -> f64 {
        self.cum_pose[self.n].x
    }

    /// End node (0..6).
    #[must_use]
    pub fn to(&self) -> usize {
        (self.from as i32 + self.dir).rem_euclid(6) as usize
    }

    fn piece_at(&self, w: f64) -> usize {
        let mut k = 0;
        while k + 1 < self.n && w > self.cum_w[k + 1] {
            k += 1;
        }
        k
    }

    /// Time from the start node to progress `w`.
    #[must_use]
    pub fn time_at(&self, w: f64) -> f64 {
        let k = self.piece_at(w);
        let om = self.twists[k].omega.abs();
        self.cum_t[k] + (w - self.cum_w[k]) / om
    }

    /// Line-frame pose at progress `w` (the start node at X = 0, heading `from·π/3`).
    #[must_use]
    pub fn pose_at(&self, w: f64) -> Pose {
        self.state_at(w).0
    }

    /// [`Arc::pose_at`] with `(sin θ, cos θ)` of the pose's heading, from one
    /// `sin_cos` (the piece starts' trigonometry is precomputed).
    #[inline]
    #[must_use]
    pub fn state_at(&self, w: f64) -> (Pose, f64, f64) {
        let k = self.piece_at(w);
        let tw = &self.twists[k];
        let dt = (w - self.cum_w[k]) / tw.omega.abs();
        let a = tw.omega * dt;
        let (sa, ca) = a.sin_cos();
        // displacement of the piece in its start frame (ω ≠ 0 on every arc piece)
        let (dx, dy) = (
            (sa * tw.ux - (1.0 - ca) * tw.uy) / tw.omega,
            ((1.0 - ca) * tw.ux + sa * tw.uy) / tw.omega,
        );
        let p0 = &self.cum_pose[k];
        let (s0, c0) = self.cum_trig[k];
        let pose = Pose::new(p0.x + c0 * dx - s0 * dy, p0.y + s0 * dx + c0 * dy, p0.theta + a);
        (pose, s0 * ca + c0 * sa, c0 * ca - s0 * sa)
    }

    /// The pieces from progress `a` to progress `b` (`a ≤ b`).
    pub fn pieces_between(&self, a: f64, b: f64, out: &mut Vec<Segment>) {
        let (ta, tb) = (self.time_at(a), self.time_at(b));
        for (k, s) in self.segs.iter().enumerate() {
            let lo = self.cum_t[k].max(ta);
            let hi = self.cum_t[k + 1].min(tb);
            if hi > lo {
                out.push(Segment::new(s.controls, hi - lo));
            }
        }
    }
}

fn rot_controls(v: &Controls) -> Controls {
    [v[1], v[2], v[0]]
}

fn shift_controls(v: &Controls) -> Controls {
    [-v[2], -v[0], -v[1]]
}

/// The twelve arcs, indexed by `from * 2 + (dir > 0)`.
pub fn arcs() -> &'static [Arc; 12] {
    static ARCS: OnceLock<[Arc; 12]> = OnceLock::new();
    ARCS.get_or_init(|| {
        let (tc, tp) = outer_arc_times();
        // Lobe 0, from MATH.md §5.
        let inner0 = vec![Segment::new([1.0, 1.0, -1.0], PI)];
        let outer0 = vec![
            Segment::new([1.0, -1.0, -1.0], tc),
            Segment::new([-1.0, -1.0, -1.0], tp),
            Segment::new([-1.0, 1.0, -1.0], tc),
        ];
        // (lobe, inner, from, dir, segs)
        let mut list: Vec<(usize, bool, usize, i32, Vec<Segment>)> = Vec::new();
        for m in 0..3usize {
            let rot = |segs: &Vec<Segment>| -> Vec<Segment> {
                segs.iter()
                    .map(|s| {
                        let mut v = s.controls;
                        for _ in 0..m {
                            v = rot_controls(&v);
                        }
                        Segment::new(v, s.duration)
                    })
                    .collect()
            };
            let even = 2 * m;
            list.push((even, true, even, 1, rot(&inner0)));
            list.push((even, false, even + 1, -1, rot(&outer0)));
            // Odd lobe: shift map with time reversal of the even one.
            let shift = |segs: Vec<Segment>| -> Vec<Segment> {
                segs.iter()
                    .rev()
                    .map(|s| Segment::new(shift_controls(&s.controls), s.duration))
                    .collect()
            };
            let odd = even + 1;
            // inner even runs even → even+1; its image runs (even+2) → (even+1).
            list.push((odd, true, (even + 2) % 6, -1, shift(rot(&inner0))));
            // outer even runs even+1 → even; its image runs (even+1) → (even+2).
            list.push((odd, false, odd, 1, shift(rot(&outer0))));
        }
        let mut out: Vec<Option<Arc>> = (0..12).map(|_| None).collect();
        for (lobe, inner, from, dir, segs) in list {
            let idx = from * 2 + usize::from(dir > 0);
            out[idx] = Some(Arc::new(from, dir, lobe, inner, segs));
        }
        let v: Vec<Arc> =
            out.into_iter().map(|a| a.expect("every (node, dir) has one arc")).collect();
        v.try_into().unwrap()
    })
}

/// The arc leaving `node` in direction `dir`.
#[must_use]
pub fn arc_from(node: usize, dir: i32) -> &'static Arc {
    &arcs()[(node % 6) * 2 + usize::from(dir > 0)]
}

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

/// The trajectory (from the identity) of the root of `walk` at start
/// progress `u0`, end progress `w1` and dwell `dwell` (`≥ 0` used), with
/// switching line `line` ([`TangentRoot::trajectory`]).
pub(crate) fn walk_trajectory(
    walk: &[usize],
    u0: f64,
    w1: f64,
    dwell: f64,
    line: SwitchingLine,
) -> Trajectory {
    let a = arcs();
    let n = walk.len();
    // Every arc has at most ARC_PIECES pieces, plus the dwell.
    let mut segs = Vec::with_capacity(ARC_PIECES * n + 1);
    let first = &a[walk[0]];
    first.pieces_between(u0, FRAC_PI_3, &mut segs);
    segs.push(Segment::new(DWELL_CONTROLS[first.to()], dwell.max(0.0)));
    for &k in &walk[1..n - 1] {
        segs.extend(a[k].segs.iter().copied());
    }
    a[walk[n - 1]].pieces_between(0.0, w1, &mut segs);
    let mut t = Trajectory {
        start: Pose::IDENTITY,
        segments: segs,
        family: Family::Tangent,
        line: Some(line),
    };
    t.normalize();
    t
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

/// [`search`]; with `feasible_only = Some(ub)` (the initial `best`, an upper
/// bound of the optimal time), only the roots that can still win are looked
/// for: windows of start progress whose every root has a negative dwell, or
/// whose time (arcs plus dwell) is bounded below by the best time so far, are
/// skipped ([`FeasibleOnly`]). Roots that are found are the same.
fn search_with(
    g: &Pose,
    opts: WalkSearch,
    best: &mut f64,
    feasible_only: Option<f64>,
    sink: &mut dyn FnMut(TangentRoot),
) {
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
                solve_walk(g, a, &walk, interior_t, interior_x, heading, opts, &tol, best, sink);
            }
        }
    }
}

/// Solve one walk: `walk[0]` partial from `u0`, `walk[1..n-1]` full (their time
/// and ΔX are `interior_t`, `interior_x`), `walk[n-1]` partial up to `w1`.
#[allow(clippy::too_many_arguments)]
fn solve_walk(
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
        let f_of = |u: f64| resid(u).0;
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
/// [`crate::solve::slack_scale`]) are not searched for.
pub const SCAN_SLACK: f64 = 0.75;

/// Sample `[lo, hi]` and report every root found, skipping the parts where
/// `hopeless(a, b)`.
fn scan_interval(
    f_of: &dyn Fn(f64) -> f64,
    hopeless: &dyn Fn(f64, f64) -> bool,
    lo: f64,
    hi: f64,
    n: usize,
    g: &Pose,
    emit: &mut dyn FnMut(f64),
) {
    // |df/du0| ≤ 4 + 4 + |p|: |dy/du| ≤ (4/3)/(1/3) on arcs (0 on spins),
    // and the goal term turns with θ0 at rate |p|. An interval whose end
    // values have one sign and sum to more than L·width holds no root.
    let lip = 8.0 + g.x.hypot(g.y);
    let mut prev_u = lo;
    let mut prev_f = f_of(lo);
    // The interval's ends are offered whatever their sign: a root exactly at
    // an end (the heading equation pins the first arc to be used up, u0 =
    // π/3, e.g. a dwell from a node) has no sign change next to it, and its
    // residual is rounding-small rather than 0 (`emit` checks the tolerance).
    // Without this, (3.3833, 5.4782, 0.1052) missed its optimum 5.5647 and
    // took 5.8224, while its 120° rotations found it.
    emit(lo);
    for k in 1..=n {
        let u = lo + (hi - lo) * k as f64 / n as f64;
        let f = f_of(u);
        if f == 0.0 || k == n {
            emit(u);
        }
        if !hopeless(prev_u, u) {
            scan(f_of, hopeless, prev_u, u, prev_f, f, lip, 0, emit);
        }
        prev_u = u;
        prev_f = f;
    }
}

/// Find the roots of `f` in `(a, b)` given the end values: bisect sign
/// changes, split intervals the Lipschitz bound cannot exclude.
#[allow(clippy::too_many_arguments)]
fn scan(
    f: &dyn Fn(f64) -> f64,
    hopeless: &dyn Fn(f64, f64) -> bool,
    a: f64,
    b: f64,
    fa: f64,
    fb: f64,
    lip: f64,
    depth: u32,
    out: &mut dyn FnMut(f64),
) {
    if fa == 0.0 || fb == 0.0 {
        return;
    }
    if (fa > 0.0) != (fb > 0.0) {
        out(bisect(f, a, b, fa, fb));
        return;
    }
    if depth >= MAX_SPLIT_DEPTH || fa.abs() + fb.abs() > lip * (b - a) {
        return;
    }
    let m = 0.5 * (a + b);
    let fm = f(m);
    if fm == 0.0 {
        out(m);
        return;
    }
    if !hopeless(a, m) {
        scan(f, hopeless, a, m, fa, fm, lip, depth + 1, out);
    }
    if !hopeless(m, b) {
        scan(f, hopeless, m, b, fm, fb, lip, depth + 1, out);
    }
}

/// Admissible start-progress intervals shorter than this are a single point
/// (the heading equation pins the start, e.g. for headings at nodes).
pub const INTERVAL_EPS: f64 = 1e-12;
/// Deepest split of a sample interval that the Lipschitz bound cannot
/// exclude (2^-18 of it).
pub const MAX_SPLIT_DEPTH: u32 = 18;
/// Root-polishing steps at most (the Brent iteration stops far earlier, at machine
/// precision).
pub const MAX_BISECTIONS: usize = 200;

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
}

impl Tolerances {
    fn of(g: &Pose) -> Tolerances {
        Tolerances {
            root: root_tolerance(g),
            dwell: dwell_tolerance(g),
            scan_slack: SCAN_SLACK * crate::solve::slack_scale(g),
            feasible_only: None,
            windows: WindowGeometry::of(g),
        }
    }
}

/// The offset-equation tolerance of goal `g` ([`ROOT_TOL`]); its floor is
/// the precision of line-frame offsets of order 1.
#[must_use]
pub(crate) fn root_tolerance(g: &Pose) -> f64 {
    let size = crate::model::goal_size(g);
    ROOT_TOL * (size.min(1.0) + g.x.abs() + g.y.abs()) + crate::search::PRECISION_FLOOR
}

/// The dwell tolerance of goal `g` ([`DWELL_TOL`]).
#[must_use]
pub(crate) fn dwell_tolerance(g: &Pose) -> f64 {
    DWELL_TOL * crate::model::goal_size(g).min(1.0) + crate::search::PRECISION_FLOOR
}

/// Most samples per admissible interval.
const MAX_SAMPLES: usize = 64;

/// The root of `f` in a sign-change bracket `[x0, x1]` with `f(x0) = f0`
/// and `f(x1) = f1`, to machine precision: Brent's method (inverse quadratic
/// interpolation and secant steps, safeguarded by bisection), stopped when
/// the bracket is a few ulps wide ([`ROOT_ULPS`]) or `f` vanishes. It keeps a
/// bracket throughout, like plain bisection, so a sign change at a
/// discontinuity converges to the jump (whose large residual the caller
/// rejects); smooth roots take about ten evaluations instead of fifty.
/// Returns the bracket end with the smaller `|f|`.
fn bisect(f: &dyn Fn(f64) -> f64, x0: f64, x1: f64, f0: f64, f1: f64) -> f64 {
    // Brent (1973), `zeroin`: b is the best estimate, [b, c] the bracket,
    // a the previous b.
    let (mut a, mut b, mut fa, mut fb) = (x0, x1, f0, f1);
    let (mut c, mut fc) = (a, fa);
    let (mut d, mut e) = (b - a, b - a);
    for _ in 0..MAX_BISECTIONS {
        if (fb > 0.0) == (fc > 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = ROOT_ULPS * f64::EPSILON * b.abs() + f64::MIN_POSITIVE;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return b;
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let sr = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * sr;
                q = 1.0 - sr;
            } else {
                let qa = fa / fc;
                let r = fb / fc;
                p = sr * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
                q = (qa - 1.0) * (r - 1.0) * (sr - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b);
    }
    b
}

/// Width, in units of the root's ulp (`f64::EPSILON·|u|`), at which the root
/// bracket of [`bisect`] counts as closed (each side at most this).
const ROOT_ULPS: f64 = 2.0;

/// A compact id of a walk (for table records): bits 0–3 the first arc,
/// bits 4–5 the number of arcs minus two, bits 6.. one bit per later arc
/// (1 = it keeps the direction of rotation of the arc before it).
#[must_use]
pub fn walk_id(walk: &[usize]) -> Option<u16> {
    if walk.len() < 2 || walk.len() > MAX_WALK_ARCS {
        return None;
    }
    let a = arcs();
    let mut id = walk[0] as u16 | ((walk.len() as u16 - 2) << 4);
    for k in 1..walk.len() {
        if a[walk[k]].dir == a[walk[k - 1]].dir {
            id |= 1 << (6 + k - 1);
        }
    }
    Some(id)
}

/// Most arcs in a walk that has an id ([`walk_id`]).
pub const MAX_WALK_ARCS: usize = 5;

/// The walk of an id made by [`walk_id`].
#[must_use]
pub fn walk_of_id(id: u16) -> Option<Vec<usize>> {
    let (walk, len) = walk_arcs_of_id(id)?;
    Some(walk[..len].to_vec())
}

/// [`walk_of_id`] in a fixed array (no allocation), with the walk's length.
#[must_use]
pub(crate) fn walk_arcs_of_id(id: u16) -> Option<([usize; MAX_WALK_ARCS], usize)> {
    let first = (id & 0xF) as usize;
    if first >= 12 {
        return None;
    }
    let len = ((id >> 4) & 0x3) as usize + 2;
    let a = arcs();
    let mut walk = [first; MAX_WALK_ARCS];
    for k in 1..len {
        let prev = &a[walk[k - 1]];
        let keep = id >> (6 + k - 1) & 1 == 1;
        let dir = if keep { prev.dir } else { -prev.dir };
        walk[k] = prev.to() * 2 + usize::from(dir > 0);
    }
    Some((walk, len))
}

/// A walk's fixed sums: the heading its arcs before the last turn (`θ` of
/// the last arc's start node relative to the first's, unwrapped), and the
/// time and ΔX of its full interior arcs (all but the first and last).
#[must_use]
pub fn walk_interior(walk: &[usize]) -> (f64, f64, f64) {
    let a = arcs();
    let (mut heading, mut time, mut dx) = (0.0, 0.0, 0.0);
    for (k, &arc) in walk[..walk.len().saturating_sub(1)].iter().enumerate() {
        heading += a[arc].dir as f64 * FRAC_PI_3;
        if k >= 1 {
            time += a[arc].time();
            dx += a[arc].delta_x();
        }
    }
    (heading, time, dx)
}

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
    solve_walk(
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
/// optimal time ([`crate::solve::time_upper_bound`]) are not solved.
#[must_use]
pub fn best_tangent(g: &Pose, opts: WalkSearch) -> (Option<TangentRoot>, Vec<TangentRoot>) {
    let mut best = crate::solve::time_upper_bound(g);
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
    let ub = crate::solve::time_upper_bound(g);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::extremal::{lambda0, switching_functions, LAMBDA_TANGENT};

    #[test]
    fn constants_match_closed_forms() {
        let (tc, tp) = outer_arc_times();
        assert!((tc - OUTER_ARC_TC).abs() < 1e-9);
        assert!((tp - OUTER_ARC_TP).abs() < 1e-9);
        assert!((2.0 * tc + tp - 2.774_068_921_3).abs() < 1e-9);
        assert!((DWELL_SPEED - 2.0 / 3f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn arcs_connect_nodes_and_obey_the_switching_law() {
        for arc in arcs() {
            let end = &arc.cum_pose[arc.n];
            assert!(end.y.abs() < 1e-12, "arc {}→{} ends off the line", arc.from, arc.to());
            let want = arc.from as f64 * FRAC_PI_3 + arc.dir as f64 * FRAC_PI_3;
            assert!((end.theta - want).abs() < 1e-12);
            if arc.inner {
                assert!((arc.time() - PI).abs() < 1e-12);
                assert!((arc.delta_x() + 4.0).abs() < 1e-12, "{}", arc.delta_x());
            } else {
                assert!((arc.time() - 2.774_068_921_3).abs() < 1e-9);
                assert!((arc.delta_x() + 2.531_972_647_4).abs() < 1e-9, "{}", arc.delta_x());
            }
            // even lobes above the line, odd below
            let mid = arc.pose_at(FRAC_PI_3 / 2.0);
            assert_eq!(mid.y > 0.0, arc.lobe % 2 == 0, "lobe {}", arc.lobe);
            for k in 0..arc.segs.len() {
                let tw = arc.segs[k].twist();
                let p = arc.cum_pose[k].compose(&tw.exp(arc.segs[k].duration / 2.0));
                let phi = switching_functions(p.y, p.theta);
                for i in 0..3 {
                    assert!(
                        phi[i] * arc.segs[k].controls[i] < 0.0,
                        "arc lobe {} piece {k} wheel {i}",
                        arc.lobe
                    );
                }
                assert!((lambda0(p.y, p.theta) - LAMBDA_TANGENT).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn walk_ids_roundtrip() {
        let a = arcs();
        for first in 0..12 {
            let mut w = vec![first];
            for k in 0..4 {
                let prev = &a[w[k]];
                let dir = if k % 2 == 0 { prev.dir } else { -prev.dir };
                w.push(prev.to() * 2 + usize::from(dir > 0));
                let id = walk_id(&w).unwrap();
                assert_eq!(walk_of_id(id).unwrap(), w);
            }
        }
    }

    #[test]
    fn dwell_moves_along_minus_x() {
        for (k, v) in DWELL_CONTROLS.iter().enumerate() {
            let node = Pose::new(0.0, 0.0, k as f64 * FRAC_PI_3);
            let p = node.compose(&Twist::from_controls(v).exp(1.0));
            assert!((p.x + DWELL_SPEED).abs() < 1e-12 && p.y.abs() < 1e-12, "node {k}");
            let phi = switching_functions(0.0, node.theta);
            let rest = v.iter().position(|c| *c == 0.0).unwrap();
            assert!(phi[rest].abs() < 1e-12);
        }
    }
}
