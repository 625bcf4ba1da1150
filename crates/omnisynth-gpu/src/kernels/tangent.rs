//! Twin of the `tangent_node` kernel: the tangent-walk search of
//! [`omnisynth::internal::solver::tangent`] in f32 on the canonical goal.
//!
//! Walks of 2..=4 arcs are enumerated by their [`omnisynth::internal::solver::tangent::walk_id`]
//! code (bits 0–3 first arc, 4–5 length − 2, 6.. "keeps direction" bits):
//! one flat loop over the codes `0..512`, no recursion. For each walk and
//! each `m ∈ −2..=2` the heading equation gives the admissible interval of
//! the start progress `u0`, the offset residual is sampled at 17 points, each
//! sign change is bisected, and the along-line equation gives the dwell `D`.
//!
//! WGSL twin: `shaders/tangent.wgsl` (`tangent_eval` there is
//! [`tangent_node`] here, the entry point `tangent_node` is in
//! `shaders/entry.wgsl`).

use super::common::{canonicalize, node_goal, twist_exp, unfold_line, P3};
use super::fmath::{wrap, THIRD_PI, TWO_PI};
use super::layout::{ArcEntry, ArcTable, GridParams, TanSeed};
use super::{
    BIG, BISECT_ITERS, DWELL_SPEED, DWELL_TOL, INTERVAL_EPS, ROOT_TOL, SAMPLES, SPIN_EPS, TAN_SEEDS,
};
use omnisynth::internal::table::record::NodeRecord;

/// A line-frame pose on an arc, with `sin θ` and `cos θ`.
#[derive(Clone, Copy, Debug, Default)]
pub struct ArcPose {
    /// X.
    pub x: f32,
    /// y.
    pub y: f32,
    /// θ.
    pub th: f32,
    /// sin θ.
    pub s: f32,
    /// cos θ.
    pub c: f32,
}

/// Index of the piece holding heading progress `w`.
#[inline]
pub fn arc_piece(e: &ArcEntry, w: f32) -> usize {
    let np = e.link[2] as usize;
    let mut k = 0;
    while k + 1 < np && w > e.cum_w[k + 1] {
        k += 1;
    }
    k
}

/// Time from the arc's start node to progress `w`.
#[inline]
pub fn arc_time_at(e: &ArcEntry, w: f32) -> f32 {
    let k = arc_piece(e, w);
    e.cum_t[k] + (w - e.cum_w[k]) / e.piece[k][2].abs()
}

/// Line-frame pose at progress `w` (start node at X = 0).
#[inline]
pub fn arc_pose_at(e: &ArcEntry, w: f32) -> ArcPose {
    let k = arc_piece(e, w);
    let pc = e.piece[k];
    let tw = [pc[0], pc[1], pc[2]];
    let dt = (w - e.cum_w[k]) / pc[2].abs();
    let d = twist_exp(tw, dt);
    let sk = e.cum_sin[k];
    let ck = e.cum_cos[k];
    let ca = 1.0 - d[4];
    ArcPose {
        x: e.cum_x[k] + ck * d[0] - sk * d[1],
        y: e.cum_y[k] + sk * d[0] + ck * d[1],
        th: e.cum_th[k] + d[2],
        s: sk * ca + ck * d[3],
        c: ck * ca - sk * d[3],
    }
}

/// The best tangent candidate so far.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TanBest {
    /// Time (arcs plus dwell), [`BIG`] when none.
    pub time: f32,
    /// Switching line of the start (canonical frame).
    pub theta0: f32,
    /// Offset of the start.
    pub y0: f32,
    /// Walk id.
    pub walk: u32,
    /// The shortest roots with negative dwell (seeds), sorted by time.
    pub neg: [TanSeed; TAN_SEEDS as usize],
    /// How many of `neg` are used.
    pub n_neg: u32,
}

/// An unused seed slot.
#[inline]
pub const fn no_seed() -> TanSeed {
    TanSeed { theta0: 0.0, y0: 0.0, t: BIG, end_theta: 0.0, end_y: 0.0, dwell: 0.0, pad: [0.0; 2] }
}

/// Insert a negative-dwell root, keeping the [`TAN_SEEDS`] shortest, sorted.
pub fn neg_insert(best: &mut TanBest, s: TanSeed) {
    let cap = TAN_SEEDS as usize;
    if best.n_neg as usize == cap && s.t >= best.neg[cap - 1].t {
        return;
    }
    let mut k = (best.n_neg as usize).min(cap - 1);
    if (best.n_neg as usize) < cap {
        best.n_neg += 1;
    }
    while k > 0 && best.neg[k - 1].t > s.t {
        best.neg[k] = best.neg[k - 1];
        k -= 1;
    }
    best.neg[k] = s;
}

/// One walk being solved: its first and last arcs and what lies between.
#[derive(Clone, Copy, Debug)]
pub struct WalkEq {
    /// First arc index.
    pub first: usize,
    /// Last arc index.
    pub last: usize,
    /// Time of the interior (full) arcs.
    pub interior_t: f32,
    /// X of the last arc's start node relative to the first arc's.
    pub x_last_node: f32,
    /// `w1 = a + b·u0` (heading equation).
    pub a: f32,
    /// See `a`.
    pub b: f32,
    /// Walk id.
    pub walk: u32,
}

/// The offset residual of the walk at start progress `u0`.
#[inline]
pub fn walk_resid(arcs: &ArcTable, g: P3, q: &WalkEq, u0: f32) -> f32 {
    let w1 = (q.a + q.b * u0).clamp(0.0, THIRD_PI);
    let s = arc_pose_at(&arcs.arcs[q.first], u0);
    let e = arc_pose_at(&arcs.arcs[q.last], w1);
    e.y - s.y - (g.x * s.s + g.y * s.c)
}

/// A root `u0` of the walk: check it, compute the dwell, keep it if best.
pub fn walk_emit(arcs: &ArcTable, g: P3, q: &WalkEq, u0: f32, best: &mut TanBest) {
    let first = &arcs.arcs[q.first];
    let last = &arcs.arcs[q.last];
    let w1 = (q.a + q.b * u0).clamp(0.0, THIRD_PI);
    let s = arc_pose_at(first, u0);
    let e = arc_pose_at(last, w1);
    let scale = 1.0 + g.x.abs() + g.y.abs();
    let f = e.y - s.y - (g.x * s.s + g.y * s.c);
    if f.abs() > ROOT_TOL * scale {
        return;
    }
    let dx_arcs = (q.x_last_node + e.x) - s.x;
    let along = g.x * s.c - g.y * s.s;
    let dwell = (dx_arcs - along) / DWELL_SPEED;
    let t_arcs = (first.info[1] - arc_time_at(first, u0)) + q.interior_t + arc_time_at(last, w1);
    let time = t_arcs + dwell.max(0.0);
    if dwell >= -DWELL_TOL * scale {
        if time < best.time {
            best.time = time;
            best.theta0 = s.th;
            best.y0 = s.y;
            best.walk = q.walk;
        }
    } else {
        neg_insert(
            best,
            TanSeed {
                theta0: s.th,
                y0: s.y,
                t: time,
                end_theta: e.th,
                end_y: e.y,
                dwell,
                pad: [0.0; 2],
            },
        );
    }
}

/// Bisection on a bracket `[x0, x1]` with `f(x0) = f0`, `f(x1) = f1` of opposite signs.
pub fn walk_bisect(arcs: &ArcTable, g: P3, q: &WalkEq, x0: f32, x1: f32, f0: f32, f1: f32) -> f32 {
    let (mut x0, mut x1, mut f0, mut f1) = (x0, x1, f0, f1);
    for _ in 0..BISECT_ITERS {
        let xm = 0.5 * (x0 + x1);
        if xm <= x0 || xm >= x1 {
            break;
        }
        let fm = walk_resid(arcs, g, q, xm);
        if fm == 0.0 {
            return xm;
        }
        if (fm > 0.0) == (f0 > 0.0) {
            x0 = xm;
            f0 = fm;
        } else {
            x1 = xm;
            f1 = fm;
        }
    }
    if f0.abs() <= f1.abs() {
        x0
    } else {
        x1
    }
}

/// The arc after `prev` that keeps (`keep`) or reverses its direction.
#[inline]
pub fn next_arc(arcs: &ArcTable, prev: usize, keep: bool) -> usize {
    let e = &arcs.arcs[prev];
    let dir = if keep { e.info[0] } else { -e.info[0] };
    e.link[1] as usize * 2 + usize::from(dir > 0.0)
}

/// The tangent search on canonical goal `g`: the best walk with `D ≥ 0`.
pub fn tangent_search(arcs: &ArcTable, g: P3) -> TanBest {
    let mut best = TanBest {
        time: BIG,
        theta0: 0.0,
        y0: 0.0,
        walk: 0,
        neg: [no_seed(); TAN_SEEDS as usize],
        n_neg: 0,
    };
    for code in 0u32..512 {
        let first = (code & 15) as usize;
        let len = ((code >> 4) & 3) + 2;
        let keep = code >> 6;
        if first >= 12 || len > 4 || keep >= (1 << (len - 1)) {
            continue;
        }
        // Walk the arcs: interior time and X, heading of the last arc's start node.
        let mut cur = first;
        let mut interior_t = 0.0f32;
        let mut interior_x = 0.0f32;
        let mut heading = 0.0f32;
        for k in 1..len {
            heading += arcs.arcs[cur].info[0] * THIRD_PI;
            cur = next_arc(arcs, cur, (keep >> (k - 1)) & 1 == 1);
            if k + 1 < len {
                interior_t += arcs.arcs[cur].info[1];
                interior_x += arcs.arcs[cur].info[2];
            }
        }
        if interior_t >= best.time {
            continue;
        }
        let fe = &arcs.arcs[first];
        let le = &arcs.arcs[cur];
        let d0 = fe.info[0];
        let dn = le.info[0];
        for m in -2i32..=2 {
            let target = g.th + TWO_PI * m as f32 - heading;
            let a = dn * target;
            let b = dn * d0;
            let c1 = (0.0 - a) / b;
            let c2 = (THIRD_PI - a) / b;
            let lo = c1.min(c2).max(0.0);
            let mut hi = c1.max(c2).min(THIRD_PI);
            if lo > hi + INTERVAL_EPS {
                continue;
            }
            hi = hi.max(lo);
            let q = WalkEq {
                first,
                last: cur,
                interior_t,
                x_last_node: fe.info[2] + interior_x,
                a,
                b,
                walk: code,
            };
            if hi - lo < INTERVAL_EPS {
                walk_emit(arcs, g, &q, lo, &mut best);
                continue;
            }
            let mut prev_u = lo;
            let mut prev_f = walk_resid(arcs, g, &q, lo);
            if prev_f == 0.0 {
                walk_emit(arcs, g, &q, lo, &mut best);
            }
            for k in 1..=SAMPLES {
                let u = lo + (hi - lo) * (k as f32 / SAMPLES as f32);
                let f = walk_resid(arcs, g, &q, u);
                if f == 0.0 {
                    walk_emit(arcs, g, &q, u, &mut best);
                }
                if prev_f != 0.0 && f != 0.0 && (prev_f > 0.0) != (f > 0.0) {
                    let r = walk_bisect(arcs, g, &q, prev_u, u, prev_f, f);
                    walk_emit(arcs, g, &q, r, &mut best);
                }
                prev_u = u;
                prev_f = f;
            }
        }
    }
    best
}

/// What the tangent kernel writes per node: the record so far and the
/// negative-dwell roots that seed the generic search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TangentOut {
    /// The spin or tangent record (time [`BIG`] when no tangent walk fits).
    pub rec: NodeRecord,
    /// Seeds, canonical frame, unused ones with `t = BIG`.
    pub seeds: [TanSeed; TAN_SEEDS as usize],
}

/// The `tangent_node` kernel's twin: the spin record at the origin, else the
/// best tangent walk ([`BIG`] time when none) with its walk id and its start
/// line mapped back to the node's frame, and the negative-dwell seeds.
pub fn tangent_node(p: &GridParams, arcs: &ArcTable, l: u32) -> TangentOut {
    let g = node_goal(p, l);
    if (g.x * g.x + g.y * g.y).sqrt() <= SPIN_EPS {
        let rec = NodeRecord { time: wrap(g.th).abs(), theta0: 0.0, y0: 0.0, label: 0 };
        return TangentOut { rec, seeds: [no_seed(); TAN_SEEDS as usize] };
    }
    let cn = canonicalize(g);
    let best = tangent_search(arcs, cn.c);
    let (theta0, y0) = unfold_line(cn.rot, cn.reflect, best.theta0, best.y0);
    TangentOut {
        rec: NodeRecord { time: best.time, theta0, y0, label: 3 | (best.walk << 16) },
        seeds: best.neg,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use omnisynth::internal::model::Pose;
    use omnisynth::internal::solver::tangent::{best_tangent, walk_id, walk_of_id, WalkSearch};

    #[test]
    fn codes_are_walk_ids() {
        let arcs = ArcTable::global();
        let mut n = 0;
        for code in 0u32..512 {
            let first = (code & 15) as usize;
            let len = ((code >> 4) & 3) + 2;
            let keep = code >> 6;
            if first >= 12 || len > 4 || keep >= (1 << (len - 1)) {
                continue;
            }
            n += 1;
            let mut w = vec![first];
            for k in 1..len {
                w.push(next_arc(arcs, *w.last().unwrap(), (keep >> (k - 1)) & 1 == 1));
            }
            assert_eq!(walk_id(&w), Some(code as u16));
            assert_eq!(walk_of_id(code as u16).unwrap(), w);
        }
        assert_eq!(n, 12 * (2 + 4 + 8));
    }

    #[test]
    fn matches_f64_tangent_search() {
        let arcs = ArcTable::global();
        let mut worst = 0.0f64;
        let mut n = 0;
        for i in 0..40 {
            for th in [-3.0, -2.2, -1.0, -0.3, 0.0, 0.4, 1.3, 2.6, 3.1] {
                let r = 0.3 + 0.25 * i as f64;
                let a = (i as f64 * 7.0).to_radians().rem_euclid(std::f64::consts::FRAC_PI_3);
                let g = Pose::new(r * a.cos(), r * a.sin(), th);
                let (exact, _) = best_tangent(&g, WalkSearch::default());
                let got =
                    tangent_search(arcs, P3 { x: g.x as f32, y: g.y as f32, th: g.theta as f32 });
                if let Some(e) = exact {
                    let d = (got.time as f64 - e.time).abs();
                    if got.time < BIG {
                        worst = worst.max(d);
                        n += 1;
                    }
                    assert!(
                        d < 1e-3 || got.time < e.time as f32,
                        "{g:?}: f32 {} f64 {}",
                        got.time,
                        e.time
                    );
                }
            }
        }
        eprintln!("tangent f32 vs f64: {n} goals, worst |dT| {worst:e}");
        assert!(worst < 1e-3);
    }
}
