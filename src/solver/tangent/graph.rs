//! The lobe graph of the tangent class (docs/MATH.md §5): the twelve
//! directed arcs of the `λ0 = 2√3` level set, built from lobe 0 by the two
//! symmetries of the `(y, θ)` flow; walks through its nodes, their compact
//! ids (the table records' `aux`) and their trajectories.
//!
//! Arcs are parametrised by heading progress `w ∈ [0, π/3]` from their start
//! node, which makes the heading equation of a walk linear.

use crate::model::{Controls, Pose, Segment, Twist};
use crate::trajectory::{Family, SwitchingLine, Trajectory};
use std::f64::consts::{FRAC_PI_3, PI};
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
    pub(super) x_rate: f64,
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
        // Lobe 0, from docs/MATH.md §5.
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::extremal::{lambda0, switching_functions, LAMBDA_TANGENT};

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
