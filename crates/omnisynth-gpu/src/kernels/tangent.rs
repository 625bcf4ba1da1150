//! Twin of the `tangent_node` kernel: the tangent-walk search of
//! [`omnisynth::internal::solver::tangent`] in `F` on the canonical goal.
//!
//! Walks of 2..=4 arcs are enumerated by their [`omnisynth::internal::solver::tangent::walk_id`]
//! code (bits 0–3 first arc, 4–5 length − 2, 6.. "keeps direction" bits):
//! one flat loop over the codes `0..512`, no recursion, pruned by the time
//! bound `|p| + |θ|` as the exact search. For each walk and each
//! `m ∈ −2..=2` the heading equation gives the admissible interval of the
//! start progress `u0`, the offset residual is sampled at 17 points (both
//! ends offered as roots), each sign change is solved by Brent's method,
//! and the along-line equation gives the dwell `D`. Roots with `D < 0` are
//! kept twice: the [`TAN_SEEDS`] shortest as Newton seeds, and the
//! [`WORD_SEEDS`] with `−WORD_DWELL < D < 0` and the smallest `T + D` for
//! the words stage ([`super::words`]), with their walk and progress.
//!
//! WGSL twin: `shaders/tangent.wgsl` (`tangent_eval` there is
//! [`tangent_node`] here, the entry point `tangent_node` is in
//! `shaders/entry.wgsl`).

use super::common::{
    canonicalize, goal_size, node_goal, note_family, rec_of, twist_exp, unfold_line, P3,
};
use super::fmath::wrap;
use super::layout::{ArcEntry, ArcTable, GridParams, Rec, TanSeed};
use super::{
    BIG, BRENT_ITERS, DWELL_FLOOR, DWELL_SPEED, DWELL_TOL, EPS, F, INTERVAL_EPS, NO_NODE,
    REFERENCE_SIZE, ROOT_FLOOR, ROOT_TOL, ROOT_ULPS, SAME_ROOT, SAMPLES, SPIN_EPS, TAN_SEEDS,
    THIRD_PI, TWO_PI, WORDS_OVERFLOW, WORD_DWELL, WORD_SEEDS,
};

/// A line-frame pose on an arc, with `sin θ` and `cos θ`.
#[derive(Clone, Copy, Debug, Default)]
pub struct ArcPose {
    /// X.
    pub x: F,
    /// y.
    pub y: F,
    /// θ.
    pub th: F,
    /// sin θ.
    pub s: F,
    /// cos θ.
    pub c: F,
}

/// Index of the piece holding heading progress `w`.
#[inline]
pub fn arc_piece(e: &ArcEntry, w: F) -> usize {
    let np = e.link[2] as usize;
    let mut k = 0;
    while k + 1 < np && w > e.cum_w[k + 1] {
        k += 1;
    }
    k
}

/// Time from the arc's start node to progress `w`.
#[inline]
pub fn arc_time_at(e: &ArcEntry, w: F) -> F {
    let k = arc_piece(e, w);
    e.cum_t[k] + (w - e.cum_w[k]) / e.piece[k][2].abs()
}

/// Line-frame pose at progress `w` (start node at X = 0).
#[inline]
pub fn arc_pose_at(e: &ArcEntry, w: F) -> ArcPose {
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

/// The best tangent candidate so far, and the negative-dwell roots kept.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TanBest {
    /// Time (arcs plus dwell): the time bound until a walk is found.
    pub time: F,
    /// Switching line of the start (canonical frame).
    pub theta0: F,
    /// Offset of the start.
    pub y0: F,
    /// Walk id ([`NO_NODE`] when none).
    pub walk: u32,
    /// The shortest roots with negative dwell (seeds), sorted by time.
    pub neg: [TanSeed; TAN_SEEDS as usize],
    /// How many of `neg` are used.
    pub n_neg: u32,
    /// The word candidates (`−WORD_DWELL < D < 0`), sorted by `T + D`.
    pub words: [TanSeed; WORD_SEEDS as usize],
    /// How many distinct word candidates were found (may exceed [`WORD_SEEDS`]).
    pub n_words: u32,
}

/// An unused seed slot.
#[inline]
pub fn no_seed() -> TanSeed {
    TanSeed {
        theta0: 0.0,
        y0: 0.0,
        t: BIG,
        end_theta: 0.0,
        end_y: 0.0,
        dwell: 0.0,
        u0: 0.0,
        w1: 0.0,
        walk: 0,
        pad: Default::default(),
    }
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

/// Insert a word candidate, keeping the [`WORD_SEEDS`] of smallest `T + D`,
/// sorted, and counting every one. A root already kept is skipped, and so
/// is one of the same time and dwell (to [`SAME_ROOT`]): on the symmetry
/// axes of the goal space mirror-image walks give pairs of such roots,
/// whose words are mirror images of the same time.
pub fn word_insert(best: &mut TanBest, s: TanSeed) {
    let cap = WORD_SEEDS as usize;
    let n = (best.n_words as usize).min(cap);
    for k in 0..n {
        let o = best.words[k];
        if (o.walk == s.walk && (o.u0 - s.u0).abs() <= 1.0e-6)
            || ((o.t - s.t).abs() <= SAME_ROOT * (1.0 + s.t)
                && (o.dwell - s.dwell).abs() <= SAME_ROOT)
        {
            return;
        }
    }
    best.n_words += 1;
    if n == cap && s.t + s.dwell >= best.words[cap - 1].t + best.words[cap - 1].dwell {
        return;
    }
    let mut k = n.min(cap - 1);
    while k > 0 && best.words[k - 1].t + best.words[k - 1].dwell > s.t + s.dwell {
        best.words[k] = best.words[k - 1];
        k -= 1;
    }
    best.words[k] = s;
}

/// One walk being solved: its first and last arcs and what lies between.
#[derive(Clone, Copy, Debug)]
pub struct WalkEq {
    /// First arc index.
    pub first: usize,
    /// Last arc index.
    pub last: usize,
    /// Time of the interior (full) arcs.
    pub interior_t: F,
    /// X of the last arc's start node relative to the first arc's.
    pub x_last_node: F,
    /// `w1 = a + b·u0` (heading equation).
    pub a: F,
    /// See `a`.
    pub b: F,
    /// Walk id.
    pub walk: u32,
}

/// The offset residual of the walk at start progress `u0`.
#[inline]
pub fn walk_resid(arcs: &ArcTable, g: P3, q: &WalkEq, u0: F) -> F {
    let w1 = (q.a + q.b * u0).clamp(0.0, THIRD_PI);
    let s = arc_pose_at(&arcs.arcs[q.first], u0);
    let e = arc_pose_at(&arcs.arcs[q.last], w1);
    e.y - s.y - (g.x * s.s + g.y * s.c)
}

/// A root `u0` of the walk: check it, compute the dwell, keep it if best,
/// and as a seed and word candidate if its dwell is negative.
pub fn walk_emit(arcs: &ArcTable, g: P3, q: &WalkEq, u0: F, best: &mut TanBest) {
    let first = &arcs.arcs[q.first];
    let last = &arcs.arcs[q.last];
    let w1 = (q.a + q.b * u0).clamp(0.0, THIRD_PI);
    let s = arc_pose_at(first, u0);
    let e = arc_pose_at(last, w1);
    let size = goal_size(g);
    let f = e.y - s.y - (g.x * s.s + g.y * s.c);
    if f.abs() > ROOT_TOL * (size.min(1.0) + g.x.abs() + g.y.abs()) + ROOT_FLOOR {
        return;
    }
    let dx_arcs = (q.x_last_node + e.x) - s.x;
    let along = g.x * s.c - g.y * s.s;
    let dwell = (dx_arcs - along) / DWELL_SPEED;
    let t_arcs = (first.info[1] - arc_time_at(first, u0)) + q.interior_t + arc_time_at(last, w1);
    let time = t_arcs + dwell.max(0.0);
    if dwell >= -(DWELL_TOL * size.min(1.0) + DWELL_FLOOR) && time < best.time {
        best.time = time;
        best.theta0 = s.th;
        best.y0 = s.y;
        best.walk = q.walk;
    }
    if dwell < 0.0 {
        let seed = TanSeed {
            theta0: s.th,
            y0: s.y,
            t: time,
            end_theta: e.th,
            end_y: e.y,
            dwell,
            u0,
            w1,
            walk: q.walk,
            pad: Default::default(),
        };
        neg_insert(best, seed);
        if dwell > -WORD_DWELL * slack_scale(g) {
            word_insert(best, seed);
        }
    }
}

/// The factor of the slacks: 1 from [`REFERENCE_SIZE`] up, the goal's size
/// over it below (as [`omnisynth::internal::solver::limits::slack_scale`]).
#[inline]
pub fn slack_scale(g: P3) -> F {
    (goal_size(g) / REFERENCE_SIZE).min(1.0)
}

/// The root in a sign-change bracket `[x0, x1]` with `f(x0) = f0` and
/// `f(x1) = f1`, to [`ROOT_ULPS`] ulps: Brent's method, as the exact
/// solver's (`omnisynth::internal::solver::tangent::roots`).
#[allow(clippy::many_single_char_names)]
pub fn walk_root(arcs: &ArcTable, g: P3, q: &WalkEq, x0: F, x1: F, f0: F, f1: F) -> F {
    let (mut a, mut b, mut fa, mut fb) = (x0, x1, f0, f1);
    let (mut c, mut fc) = (a, fa);
    let (mut d, mut e) = (b - a, b - a);
    for _ in 0..BRENT_ITERS {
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
        let tol = ROOT_ULPS * EPS * b.abs() + 1.0e-30;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return b;
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let sr = fb / fa;
            let (mut p, mut qq);
            if a == c {
                p = 2.0 * m * sr;
                qq = 1.0 - sr;
            } else {
                let qa = fa / fc;
                let r = fb / fc;
                p = sr * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
                qq = (qa - 1.0) * (r - 1.0) * (sr - 1.0);
            }
            if p > 0.0 {
                qq = -qq;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * qq - (tol * qq).abs()).min((e * qq).abs()) {
                e = d;
                d = p / qq;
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
        if d.abs() > tol {
            b += d;
        } else if m > 0.0 {
            b += tol;
        } else {
            b -= tol;
        }
        fb = walk_resid(arcs, g, q, b);
    }
    b
}

/// The arc after `prev` that keeps (`keep`) or reverses its direction.
#[inline]
pub fn next_arc(arcs: &ArcTable, prev: usize, keep: bool) -> usize {
    let e = &arcs.arcs[prev];
    let dir = if keep { e.info[0] } else { -e.info[0] };
    e.link[1] as usize * 2 + usize::from(dir > 0.0)
}

/// A walk's arcs summed: first and last arc, length (0 for a code that is
/// no walk), interior time and X, and the heading of the last arc's start
/// node.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WalkInfo {
    /// First arc.
    pub first: usize,
    /// Last arc.
    pub last: usize,
    /// Number of arcs (0: no walk).
    pub len: u32,
    /// Time of the full interior arcs.
    pub interior_t: F,
    /// X travelled along them.
    pub interior_x: F,
    /// Heading of the last arc's start node relative to the first's.
    pub heading: F,
}

/// The walk of id `code`, summed.
pub fn walk_info(arcs: &ArcTable, code: u32) -> WalkInfo {
    let mut out = WalkInfo::default();
    let first = (code & 15) as usize;
    let len = ((code >> 4) & 3) + 2;
    let keep = code >> 6;
    if first >= 12 || len > 4 || keep >= (1 << (len - 1)) {
        return out;
    }
    let mut cur = first;
    for k in 1..len {
        out.heading += arcs.arcs[cur].info[0] * THIRD_PI;
        cur = next_arc(arcs, cur, (keep >> (k - 1)) & 1 == 1);
        if k + 1 < len {
            out.interior_t += arcs.arcs[cur].info[1];
            out.interior_x += arcs.arcs[cur].info[2];
        }
    }
    out.first = first;
    out.last = cur;
    out.len = len;
    out
}

/// Every root of the walk `code` towards `g`, `samples` samples per
/// admissible interval, into `best`.
pub fn solve_walk(arcs: &ArcTable, g: P3, code: u32, samples: u32, best: &mut TanBest) {
    let wi = walk_info(arcs, code);
    if wi.len == 0 || wi.interior_t >= best.time {
        return;
    }
    let d0 = arcs.arcs[wi.first].info[0];
    let dn = arcs.arcs[wi.last].info[0];
    for m in -2i32..=2 {
        let target = g.th + TWO_PI * m as F - wi.heading;
        let a = dn * target;
        let b = dn * d0;
        let c1 = (0.0 - a) * b;
        let c2 = (THIRD_PI - a) * b;
        let lo = c1.min(c2).max(0.0);
        let mut hi = c1.max(c2).min(THIRD_PI);
        if lo > hi + INTERVAL_EPS {
            continue;
        }
        hi = hi.max(lo);
        let q = WalkEq {
            first: wi.first,
            last: wi.last,
            interior_t: wi.interior_t,
            x_last_node: arcs.arcs[wi.first].info[2] + wi.interior_x,
            a,
            b,
            walk: code,
        };
        walk_emit(arcs, g, &q, lo, best);
        if hi - lo < INTERVAL_EPS {
            continue;
        }
        let mut prev_u = lo;
        let mut prev_f = walk_resid(arcs, g, &q, lo);
        for k in 1..=samples {
            let u = lo + (hi - lo) * (k as F / samples as F);
            let f = walk_resid(arcs, g, &q, u);
            if f == 0.0 || k == samples {
                walk_emit(arcs, g, &q, u, best);
            }
            if prev_f != 0.0 && f != 0.0 && (prev_f > 0.0) != (f > 0.0) {
                let r = walk_root(arcs, g, &q, prev_u, u, prev_f, f);
                walk_emit(arcs, g, &q, r, best);
            }
            prev_u = u;
            prev_f = f;
        }
    }
}

/// No walk found yet, no roots kept.
pub fn empty_best() -> TanBest {
    TanBest {
        time: BIG,
        theta0: 0.0,
        y0: 0.0,
        walk: NO_NODE,
        neg: [no_seed(); TAN_SEEDS as usize],
        n_neg: 0,
        words: [no_seed(); WORD_SEEDS as usize],
        n_words: 0,
    }
}

/// The tangent search on canonical goal `g`: the best walk with `D ≥ 0`
/// faster than the bound `|p| + |θ|`, and the roots kept.
pub fn tangent_search(arcs: &ArcTable, g: P3) -> TanBest {
    let mut best = empty_best();
    best.time = ((g.x * g.x + g.y * g.y).sqrt() + wrap(g.th).abs()) * (1.0 + 1.0e-9);
    for code in 0u32..512 {
        solve_walk(arcs, g, code, SAMPLES, &mut best);
    }
    best
}

/// What the tangent kernel writes per node: the record so far and the
/// negative-dwell roots that seed the generic search and the words.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TangentOut {
    /// The spin or tangent record (time [`BIG`] when no tangent walk fits;
    /// [`WORDS_OVERFLOW`] when word candidates were dropped).
    pub rec: Rec,
    /// Seeds, canonical frame, unused ones with `t = BIG`.
    pub seeds: [TanSeed; TAN_SEEDS as usize],
    /// Word candidates, unused ones with `t = BIG`.
    pub words: [TanSeed; WORD_SEEDS as usize],
    /// How many word candidates were found.
    pub n_words: u32,
}

/// The `tangent_node` kernel's twin: the spin record at the origin, else the
/// best tangent walk ([`BIG`] time when none) with its walk id and its start
/// line mapped back to the node's frame, and the negative-dwell roots.
pub fn tangent_node(p: &GridParams, arcs: &ArcTable, l: u32) -> TangentOut {
    let g = node_goal(p, l);
    let mut out = TangentOut {
        rec: rec_of(BIG, 0.0, 0.0, 0),
        seeds: [no_seed(); TAN_SEEDS as usize],
        words: [no_seed(); WORD_SEEDS as usize],
        n_words: 0,
    };
    if (g.x * g.x + g.y * g.y).sqrt() <= SPIN_EPS {
        out.rec = rec_of(wrap(g.th).abs(), 0.0, 0.0, 0);
        return out;
    }
    let cn = canonicalize(g);
    let best = tangent_search(arcs, cn.c);
    let (mut time, mut walk) = (best.time, best.walk);
    if walk == NO_NODE {
        time = BIG;
        walk = 0;
    }
    let (theta0, y0) = unfold_line(cn.rot, cn.reflect, best.theta0, best.y0);
    out.rec = rec_of(time, theta0, y0, 3 | (walk << 16));
    out.rec.fams = note_family(out.rec.fams, out.rec);
    if best.n_words > WORD_SEEDS {
        out.rec.label |= WORDS_OVERFLOW;
    }
    out.seeds = best.neg;
    out.words = best.words;
    out.n_words = best.n_words;
    out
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
            let wi = walk_info(arcs, code);
            if wi.len == 0 {
                continue;
            }
            n += 1;
            let keep = code >> 6;
            let mut w = vec![wi.first];
            for k in 1..wi.len {
                w.push(next_arc(arcs, *w.last().unwrap(), (keep >> (k - 1)) & 1 == 1));
            }
            assert_eq!(*w.last().unwrap(), wi.last);
            assert_eq!(walk_id(&w), Some(code as u16));
            assert_eq!(walk_of_id(code as u16).unwrap(), w);
        }
        assert_eq!(n, 12 * (2 + 4 + 8));
    }

    /// The walk search finds the exact solver's best tangent time (within
    /// the path's rounding) on seeded goals, never misses one by more.
    #[test]
    fn matches_the_exact_tangent_search() {
        let arcs = ArcTable::global();
        let tol: f64 = if F::EPSILON > 1e-10 { 1e-3 } else { 1e-9 };
        let mut worst = 0.0f64;
        let mut n = 0;
        for i in 0..40 {
            for th in [-3.0, -2.2, -1.0, -0.3, 0.0, 0.4, 1.3, 2.6, 3.1] {
                let r = 0.3 + 0.25 * i as f64;
                let a = (i as f64 * 7.0).to_radians().rem_euclid(std::f64::consts::FRAC_PI_3);
                let g = Pose::new(r * a.cos(), r * a.sin(), th);
                let (exact, _) = best_tangent(&g, WalkSearch::default());
                let got = tangent_search(arcs, P3 { x: g.x as F, y: g.y as F, th: g.theta as F });
                if let Some(e) = exact {
                    assert!(got.walk != NO_NODE, "{g:?}: no walk, exact {}", e.time);
                    let d = (got.time as f64 - e.time).abs();
                    worst = worst.max(d);
                    n += 1;
                    assert!(d < tol, "{g:?}: twin {} exact {}", got.time, e.time);
                }
            }
        }
        eprintln!("tangent twin vs exact: {n} goals, worst |dT| {worst:e}");
    }
}
