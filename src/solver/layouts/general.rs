//! The general extremal search (docs/MATH.md §11.5), for any polytope that
//! is neither the kiwi's nor octahedral: the analogue of the kiwi's solver
//! (§7) over two families of extremals, each a 3-parameter map to the goal:
//!
//! - **generic** extremals `(θ0, y0, T)` of the flow ([`super::flow`]);
//! - **node walks** `(τ_in, D, τ_out)`: the last `τ_in` of a branch arriving
//!   at a node, a dwell `D ≥ 0` on its singular translation, the first
//!   `τ_out` of a branch leaving it (branches are the flow from the node).
//!
//! An atlas of both families (built once per layout, on first use) bins
//! their endpoints by goal; a query refines its bins' seeds by damped Newton
//! on the families' own Jacobians ([`flow::endpoint_and_jacobian`] and the
//! walks' closed form) and polishes the winners in their durations.
//! Small goals also try the first-order words: the vertices of the facet of
//! `P` that the goal, read as a twist, points at, in every order. The goal
//! is folded by the layout's symmetry group first, and its time reversal is
//! searched too.

use super::flow::{self, Node, Piece, Poly};
use super::{reverse_segments, segment};
use crate::layout::Layout;
use crate::model::{goal_size, wrap_angle, Pose, Segment, Twist};
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

/// Longest extremal or branch swept into the atlas.
pub const T_MAX: f64 = 12.0;
/// Bin side at unit scale and beyond (halving with each halving of the size below 1).
pub const BIN: f64 = 0.25;
/// Deepest bin level.
const MAX_LEVEL: i32 = 24;
/// Seeds kept per bin.
const PER_BIN: usize = 12;
/// Generic starts: headings over a full turn …
const GRID_THETA: usize = 96;
/// … times offsets over `[−Y, Y]`.
const GRID_Y: usize = 64;
/// Walk samples per branch parameter.
const WALK_SAMPLES: usize = 20;
/// Dwell samples of the walks.
const DWELL_SAMPLES: usize = 16;
/// Seeds refined per search, at most.
const MAX_SEEDS: usize = 40;
/// Goals smaller than this also try the first-order words.
const WORD_SIZE: f64 = 0.5;
/// Newton (Levenberg–Marquardt) iterations per seed.
const LM_ITERS: usize = 30;
/// Newton stops at this residual (relative to the goal's size).
const LM_TOL: f64 = 1e-12;
/// A refinement is kept when it ends within this (relative), then polished.
const LM_ACCEPT: f64 = 1e-7;

/// One atlas seed: its family and parameters.
#[derive(Clone, Copy, Debug)]
struct Seed {
    /// `u32::MAX` for a generic extremal, else the walk's index.
    fam: u32,
    z: [f64; 3],
    t: f64,
}

/// A node walk: node, the branch arriving (the antipode's branch index,
/// reversed), the branch leaving.
#[derive(Clone, Copy, Debug)]
struct Walk {
    node: usize,
    arrive: (usize, usize),
    leave: (usize, usize),
}

/// A branch: the flow from a node leaving with one of its edge's vertices.
#[derive(Clone, Debug)]
struct Branch {
    pieces: Vec<Piece>,
    len: f64,
    /// The time and displacement at the start of each piece.
    starts: Vec<(f64, Pose)>,
}

impl Branch {
    fn new(poly: &Poly, pieces: &[Piece]) -> Branch {
        let mut starts = Vec::with_capacity(pieces.len());
        let (mut t, mut p) = (0.0, Pose::IDENTITY);
        for &(v, d) in pieces {
            starts.push((t, p));
            p = p.compose(&poly.v[v].exp(d));
            t += d;
        }
        Branch { pieces: pieces.to_vec(), len: t, starts }
    }
}

impl Branch {
    /// The vertex of the piece under way at time `t` (the later piece at a
    /// switch, the last one at the end).
    fn piece_at(&self, t: f64) -> usize {
        let k = self.starts.partition_point(|q| q.0 <= t).max(1) - 1;
        self.pieces[k].0
    }
}

/// A layout's search data.
struct Engine {
    poly: Poly,
    nodes: Vec<Node>,
    /// `branches[node][k]`: leaving with `nodes[node].ends[k]`.
    branches: Vec<[Option<Branch>; 2]>,
    walks: Vec<Walk>,
    bins: HashMap<u64, Vec<Seed>>,
    y_max: f64,
    /// Largest linear speed over `P`.
    v_max: f64,
}

/// A built engine and the rows it was built for.
type Cached = (Vec<[f64; 3]>, Arc<Engine>);

/// Engines built so far, by the layout's rows.
fn engine(layout: &Layout) -> Arc<Engine> {
    static CACHE: OnceLock<Mutex<Vec<Cached>>> = OnceLock::new();
    let cache = CACHE.get_or_init(|| Mutex::new(Vec::new()));
    if let Some(e) = cache
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .iter()
        .find(|(r, _)| r == layout.rows_of_m())
        .map(|(_, e)| e.clone())
    {
        return e;
    }
    let e = Arc::new(Engine::build(layout));
    cache.lock().unwrap_or_else(|p| p.into_inner()).push((layout.rows_of_m().to_vec(), e.clone()));
    e
}

/// The bin key of a goal.
fn key(g: &Pose) -> u64 {
    let r = goal_size(g);
    let level = if r >= 1.0 { 0 } else { ((-r.log2()).floor() as i32 + 1).clamp(1, MAX_LEVEL) };
    key_at(g, level)
}

fn key_at(g: &Pose, level: i32) -> u64 {
    let s = BIN / f64::from(1u32 << level);
    let q = |v: f64| ((v / s).floor() as i64).clamp(-30_000, 30_000) as u64 + 32_768;
    ((level as u64) << 48) | (q(g.x) << 32) | (q(g.y) << 16) | q(wrap_angle(g.theta))
}

impl Engine {
    fn build(layout: &Layout) -> Engine {
        let poly = Poly::new(layout);
        let nodes = flow::nodes(layout, &poly);
        let mut pieces = Vec::new();
        let branches: Vec<[Option<Branch>; 2]> = nodes
            .iter()
            .map(|n| {
                [0, 1].map(|k| {
                    let (c, other) = (n.ends[k], n.ends[1 - k]);
                    let start = Pose::new(0.0, n.y, n.theta);
                    let _ = flow::run(&poly, start, T_MAX, Some(c), Some(other), &mut pieces);
                    // It must leave: the other end falls behind.
                    let (st, ct) = (n.theta + poly.v[c].omega * 1e-4).sin_cos();
                    let p = start.compose(&poly.v[c].exp(1e-4));
                    let _ = (st, ct);
                    let (s2, c2) = p.theta.sin_cos();
                    let ok = poly.value(c, p.y, s2, c2) >= poly.value(other, p.y, s2, c2);
                    let len: f64 = pieces.iter().map(|q| q.1).sum();
                    (ok && len > 0.0).then(|| Branch::new(&poly, &pieces))
                })
            })
            .collect();
        // Walks: arrive via the antipodal node's branches reversed.
        let mut walks = Vec::new();
        for (e, n) in nodes.iter().enumerate() {
            let anti = nodes.iter().position(|m| {
                (m.u[0] + n.u[0]).abs() + (m.u[1] + n.u[1]).abs()
                    < 1e-9 * (1.0 + n.u[0].abs() + n.u[1].abs())
            });
            let Some(anti) = anti else { continue };
            for ka in 0..2 {
                if branches[anti][ka].is_none() {
                    continue;
                }
                for kl in 0..2 {
                    if branches[e][kl].is_some() {
                        walks.push(Walk { node: e, arrive: (anti, ka), leave: (e, kl) });
                    }
                }
            }
        }
        let w = layout.max_spin();
        let y_max = layout
            .vertices()
            .iter()
            .filter(|v| v[2].abs() < w * (1.0 - 1e-9))
            .map(|v| v[0].hypot(v[1]) / (w - v[2].abs()))
            .fold(0.0, f64::max);
        let v_max = layout.max_speed();
        let mut eng = Engine { poly, nodes, branches, walks, bins: HashMap::new(), y_max, v_max };
        eng.sweep();
        eng
    }

    fn insert(&mut self, g: &Pose, s: Seed) {
        if !g.is_finite() {
            return;
        }
        let bin = self.bins.entry(key(g)).or_default();
        let close = |o: &Seed| {
            o.fam == s.fam && (0..3).all(|i| (o.z[i] - s.z[i]).abs() < 0.05 * (1.0 + s.z[i].abs()))
        };
        if let Some(o) = bin.iter_mut().find(|o| close(o)) {
            if s.t < o.t {
                *o = s;
            }
            return;
        }
        if bin.len() < PER_BIN {
            bin.push(s);
            return;
        }
        // Full: the fastest seeds stay.
        let worst = (0..bin.len()).max_by(|&a, &b| bin[a].t.total_cmp(&bin[b].t)).expect("full");
        if s.t < bin[worst].t {
            bin[worst] = s;
        }
    }

    /// Sweep both families into the bins.
    fn sweep(&mut self) {
        let times = sample_times();
        let mut pieces = Vec::new();
        for i in 0..GRID_THETA {
            let th = std::f64::consts::TAU * (i as f64 + 0.5) / GRID_THETA as f64;
            for j in 0..GRID_Y {
                // Denser towards ±y_max, where the spins' windows close.
                let s = 2.0 * (j as f64 + 0.5) / GRID_Y as f64 - 1.0;
                let y0 = self.y_max * s.signum() * (1.0 - (1.0 - s.abs()).powi(2));
                let start = Pose::new(0.0, y0, th);
                let _ = flow::run(&self.poly, start, T_MAX, None, None, &mut pieces);
                // Endpoints at the sample times along the pieces.
                let (s0, c0) = th.sin_cos();
                let mut p = start;
                let mut t0 = 0.0;
                let mut k = 0;
                let mut gs = Vec::new();
                for &(v, d) in &pieces {
                    let tw = self.poly.v[v];
                    while k < times.len() && times[k] <= t0 + d {
                        let e = p.compose(&tw.exp(times[k] - t0));
                        let dy = e.y - y0;
                        gs.push((
                            Pose::new(c0 * e.x + s0 * dy, -s0 * e.x + c0 * dy, e.theta - th),
                            times[k],
                        ));
                        k += 1;
                    }
                    p = p.compose(&tw.exp(d));
                    t0 += d;
                }
                for (g, t) in gs {
                    self.insert(&g, Seed { fam: u32::MAX, z: [th, y0, t], t });
                }
            }
        }
        for w in 0..self.walks.len() {
            let walk = self.walks[w];
            let la = self.branch(walk.arrive).len.min(T_MAX);
            let ll = self.branch(walk.leave).len.min(T_MAX);
            for i in 0..=WALK_SAMPLES {
                let ti = la * param_sample(i);
                for j in 0..=WALK_SAMPLES {
                    let to = ll * param_sample(j);
                    for k in 0..=DWELL_SAMPLES {
                        let d = T_MAX * param_sample(k);
                        let z = [ti, d, to];
                        if let Some(g) = self.walk_end(&walk, &z) {
                            self.insert(&g, Seed { fam: w as u32, z, t: ti + d + to });
                        }
                    }
                }
            }
        }
    }

    fn branch(&self, (n, k): (usize, usize)) -> &Branch {
        self.branches[n][k].as_ref().expect("walks use existing branches")
    }

    /// The displacement of the first `t` of a branch: the pieces composed
    /// from the identity, each for its duration or what is left of `t`.
    /// The pieces before the last one are whole, so their composition is
    /// the branch's stored start of the last one (the same products, bit
    /// for bit); what is left is the same running difference.
    fn disp(&self, b: &Branch, t: f64) -> Pose {
        let mut left = t;
        for (k, &(v, d)) in b.pieces.iter().enumerate() {
            let s = d.min(left);
            left -= s;
            if left <= 0.0 || k + 1 == b.pieces.len() {
                return b.starts[k].1.compose(&self.poly.v[v].exp(s));
            }
        }
        Pose::IDENTITY
    }

    /// The goal of walk `w` with parameters `(τ_in, D, τ_out)`.
    fn walk_end(&self, w: &Walk, z: &[f64; 3]) -> Option<Pose> {
        self.walk_parts(w, z).map(|q| q.1)
    }

    /// The arriving branch's displacement over `τ_in`, inverted, and the
    /// goal of walk `w` at `z`.
    fn walk_parts(&self, w: &Walk, z: &[f64; 3]) -> Option<(Pose, Pose)> {
        let (a, l) = (self.branch(w.arrive), self.branch(w.leave));
        if !(z[0] >= 0.0 && z[0] <= a.len && z[1] >= 0.0 && z[2] >= 0.0 && z[2] <= l.len) {
            return None;
        }
        let u = self.nodes[w.node].u;
        let din = self.disp(a, z[0]).inverse();
        let dwell = Pose::new(u[0] * z[1], u[1] * z[1], 0.0);
        Some((din, din.compose(&dwell).compose(&self.disp(l, z[2]))))
    }

    /// [`Engine::walk_end`] (the same pose, bit for bit) and its Jacobian
    /// (rows the goal's `(x, y, θ)`, columns `(τ_in, D, τ_out)`). With `A`
    /// the arriving branch's displacement over `τ_in`, `E = A⁻¹·W(D)·L(τ_out)`:
    /// a longer `τ_in` composes `exp(−ε ξ_a)` on the left (`ξ_a` the arriving
    /// piece's twist at `τ_in`), a longer dwell adds `R(θ_{A⁻¹}) u` to the
    /// position, a longer `τ_out` composes `exp(ε ξ_l)` on the right.
    fn walk_end_and_jacobian(&self, w: &Walk, z: &[f64; 3]) -> Option<(Pose, [[f64; 3]; 3])> {
        let (din, e) = self.walk_parts(w, z)?;
        let (a, l) = (self.branch(w.arrive), self.branch(w.leave));
        let u = self.nodes[w.node].u;
        let (xa, xl) = (self.poly.v[a.piece_at(z[0])], self.poly.v[l.piece_at(z[2])]);
        let (sa, ca) = din.theta.sin_cos();
        let (se, ce) = e.theta.sin_cos();
        let d_in = [-xa.ux + xa.omega * e.y, -xa.uy - xa.omega * e.x, -xa.omega];
        let d_dwell = [ca * u[0] - sa * u[1], sa * u[0] + ca * u[1], 0.0];
        let d_out = [ce * xl.ux - se * xl.uy, se * xl.ux + ce * xl.uy, xl.omega];
        let mut jac = [[0.0; 3]; 3];
        for (row, j) in jac.iter_mut().enumerate() {
            *j = [d_in[row], d_dwell[row], d_out[row]];
        }
        Some((e, jac))
    }

    /// Every `(τ_in, D, τ_out)` with which walk `w` reaches goal `g` within
    /// time `bound`: for each pair of pieces (one of the arriving branch,
    /// one of the leaving), the heading equation is linear (each piece turns
    /// at a constant rate), which leaves the offset across the dwell line,
    /// a 1-D residual sampled finer than its turn and bisected at sign
    /// changes; the dwell follows along the line (docs/MATH.md §11.5).
    fn walk_solutions(&self, w: &Walk, g: &Pose, bound: f64, out: &mut Vec<[f64; 3]>) {
        let (a, l) = (self.branch(w.arrive), self.branch(w.leave));
        let u = self.nodes[w.node].u;
        let speed = u[0].hypot(u[1]);
        let uh = [u[0] / speed, u[1] / speed];
        let gp = g.x.hypot(g.y);
        let vmax = self.v_max;
        for (i, &(va, da)) in a.pieces.iter().enumerate() {
            let (ta, pa) = a.starts[i];
            let reach_a = pa.x.hypot(pa.y) + vmax * da;
            if ta >= bound {
                break;
            }
            for (j, &(vl, dl)) in l.pieces.iter().enumerate() {
                let (tl, pl) = l.starts[j];
                let reach_l = pl.x.hypot(pl.y) + vmax * dl;
                // The dwell covers what the branches do not.
                let floor = ta + tl + ((gp - reach_a - reach_l) / speed).max(0.0);
                if floor >= bound {
                    if tl >= bound {
                        break;
                    }
                    continue;
                }
                self.piece_pair(g, (pa, va, da, ta), (pl, vl, dl, tl), uh, speed, bound, out);
            }
        }
    }

    /// [`Engine::walk_solutions`] on one pair of pieces: arriving piece
    /// `(start, vertex, duration, start time)`, leaving piece alike.
    #[allow(clippy::too_many_arguments)]
    fn piece_pair(
        &self,
        g: &Pose,
        (pa, va, da, ta): (Pose, usize, f64, f64),
        (pl, vl, dl, tl): (Pose, usize, f64, f64),
        uh: [f64; 2],
        speed: f64,
        bound: f64,
        out: &mut Vec<[f64; 3]>,
    ) {
        let (xa, xl) = (self.poly.v[va], self.poly.v[vl]);
        let (wa, wl) = (xa.omega, xl.omega);
        // V(s, s') = α_p + R(θ_α) g_p − B_p must be D·u: α = the arriving
        // branch forward (its reversal arrives), B the leaving one.
        let resid = |s: f64, s2: f64| -> ([f64; 2], f64) {
            let al = pa.compose(&xa.exp(s));
            let b = pl.compose(&xl.exp(s2));
            let (sn, c) = al.theta.sin_cos();
            let v = [al.x + c * g.x - sn * g.y - b.x, al.y + sn * g.x + c * g.y - b.y];
            (v, v[0] * uh[1] - v[1] * uh[0])
        };
        // θ_B − θ_α = θ_g + 2πm: with the leaving piece turning, s' = k0 + k1·s.
        let (free_a, free_l) = (wa.abs() > flow::STRAIGHT, wl.abs() > flow::STRAIGHT);
        let mut lines: Vec<(f64, f64, f64, f64)> = Vec::new(); // (s_lo, s_hi, k0, k1)
        if free_l {
            let k1 = wa / wl;
            let base = (g.theta + pa.theta - pl.theta) / wl;
            // s' over s ∈ [0, da]: base + 2πm/wl + k1·s ∈ [0, dl].
            let turns = |m: f64| base + std::f64::consts::TAU * m / wl;
            let span = (k1 * da).abs() + dl;
            let m0 = ((-(base.abs() + span)) * wl.abs() / std::f64::consts::TAU).floor() - 1.0;
            let m1 = ((base.abs() + span) * wl.abs() / std::f64::consts::TAU).ceil() + 1.0;
            let mut m = m0;
            while m <= m1 {
                let k0 = turns(m);
                // s where 0 ≤ k0 + k1 s ≤ dl.
                let (mut lo, mut hi) = (0.0f64, da);
                if k1.abs() < 1e-300 {
                    if !(0.0..=dl).contains(&k0) {
                        m += 1.0;
                        continue;
                    }
                } else {
                    let (e0, e1) = ((0.0 - k0) / k1, (dl - k0) / k1);
                    lo = lo.max(e0.min(e1));
                    hi = hi.min(e0.max(e1));
                }
                if lo <= hi {
                    lines.push((lo, hi, k0, k1));
                }
                m += 1.0;
            }
        } else if free_a {
            // The leaving piece is straight: the heading pins s; s' is free.
            let base = (pl.theta - g.theta - pa.theta) / wa;
            let mut m = -3.0;
            while m <= 3.0 {
                let s = base + std::f64::consts::TAU * m / wa;
                if (0.0..=da).contains(&s) {
                    self.roots_along(
                        |s2| resid(s, s2),
                        0.0,
                        dl,
                        0.0,
                        |s2| self.accept(resid(s, s2).0, uh, speed, [ta + s, tl + s2], bound, out),
                    );
                }
                m += 1.0;
            }
            return;
        }
        for (lo, hi, k0, k1) in lines {
            let rate = wa.abs() * (1.0 + g.x.hypot(g.y));
            self.roots_along(
                |s| resid(s, k0 + k1 * s),
                lo,
                hi,
                rate,
                |s| {
                    let s2 = (k0 + k1 * s).clamp(0.0, dl);
                    self.accept(resid(s, s2).0, uh, speed, [ta + s, tl + s2], bound, out)
                },
            );
        }
    }

    /// Sign changes of `f(s).1` over `[lo, hi]`, sampled at steps of at most
    /// 0.05 in `s` and 0.1 in `rate·s`, each bisected to the root.
    fn roots_along(
        &self,
        f: impl Fn(f64) -> ([f64; 2], f64),
        lo: f64,
        hi: f64,
        rate: f64,
        mut found: impl FnMut(f64),
    ) {
        let width = hi - lo;
        if !(width >= 0.0) {
            return;
        }
        let n = ((width / 0.05).max(width * rate / 0.1).ceil() as usize).clamp(2, 256);
        let mut prev = (lo, f(lo).1);
        if prev.1 == 0.0 {
            found(lo);
        }
        for k in 1..=n {
            let s = lo + width * k as f64 / n as f64;
            let r = f(s).1;
            if r == 0.0 {
                found(s);
            } else if prev.1 != 0.0 && (r > 0.0) != (prev.1 > 0.0) {
                let (mut a, mut b, fa_pos) = (prev.0, s, prev.1 > 0.0);
                for _ in 0..80 {
                    let m = 0.5 * (a + b);
                    if m <= a || m >= b {
                        break;
                    }
                    if (f(m).1 > 0.0) == fa_pos {
                        a = m;
                    } else {
                        b = m;
                    }
                }
                found(0.5 * (a + b));
            }
            prev = (s, r);
        }
    }

    /// A root's walk parameters, when its dwell is non-negative and its time
    /// within `bound`.
    fn accept(
        &self,
        v: [f64; 2],
        uh: [f64; 2],
        speed: f64,
        t: [f64; 2],
        bound: f64,
        out: &mut Vec<[f64; 3]>,
    ) {
        let d = (v[0] * uh[0] + v[1] * uh[1]) / speed;
        if d >= -1e-9 * (1.0 + d.abs()) && t[0] + t[1] + d.max(0.0) < bound {
            out.push([t[0], d.max(0.0), t[1]]);
        }
    }

    /// The segments of walk `w`.
    fn walk_segments(&self, layout: &Layout, w: &Walk, z: &[f64; 3]) -> Vec<Segment> {
        let (a, l) = (self.branch(w.arrive), self.branch(w.leave));
        let cut = |b: &Branch, t: f64| -> Vec<Segment> {
            let mut out = Vec::new();
            let mut left = t;
            for &(v, d) in &b.pieces {
                let s = d.min(left);
                if s > 0.0 {
                    out.push(segment(layout, self.poly.v[v], s));
                }
                left -= s;
                if left <= 0.0 {
                    break;
                }
            }
            out
        };
        let mut segs = reverse_segments(layout, &cut(a, z[0]));
        let u = self.nodes[w.node].u;
        if z[1] > 0.0 {
            segs.push(segment(layout, Twist { ux: u[0], uy: u[1], omega: 0.0 }, z[1]));
        }
        segs.extend(cut(l, z[2]));
        segs
    }

    /// The end of seed family `fam` at `z` and its Jacobian in `z`.
    fn end_and_jacobian(
        &self,
        fam: u32,
        z: &[f64; 3],
        pieces: &mut Vec<Piece>,
    ) -> Option<(Pose, [[f64; 3]; 3])> {
        if fam == u32::MAX {
            flow::endpoint_and_jacobian(&self.poly, z[0], z[1], z[2], pieces)
        } else {
            self.walk_end_and_jacobian(&self.walks[fam as usize], z)
        }
    }

    fn segments(&self, layout: &Layout, fam: u32, z: &[f64; 3]) -> Vec<Segment> {
        if fam == u32::MAX {
            let mut pieces = Vec::new();
            let _ = flow::endpoint(&self.poly, z[0], z[1], z[2], &mut pieces);
            pieces
                .iter()
                .filter(|p| p.1 > 0.0)
                .map(|&(v, d)| segment(layout, self.poly.v[v], d))
                .collect()
        } else {
            self.walk_segments(layout, &self.walks[fam as usize], z)
        }
    }
}

/// Sample times along an extremal: geometric from 1e-3, then every 0.05.
fn sample_times() -> &'static [f64] {
    static T: OnceLock<Vec<f64>> = OnceLock::new();
    T.get_or_init(|| {
        let mut v = Vec::new();
        let mut t = 1e-3;
        while t < 0.5 {
            v.push(t);
            t *= 1.15;
        }
        let mut t = 0.5;
        while t <= T_MAX {
            v.push(t);
            t += 0.05;
        }
        v
    })
}

/// Sample `k` of a branch or dwell parameter over `[0, 1]`: geometric near 0.
fn param_sample(k: usize) -> f64 {
    if k == 0 {
        return 0.0;
    }
    let s = k as f64 / WALK_SAMPLES as f64;
    (s * s).min(1.0)
}

/// `(x, y, wrapped θ)` residual.
fn resid(e: &Pose, g: &Pose) -> [f64; 3] {
    [e.x - g.x, e.y - g.y, wrap_angle(e.theta - g.theta)]
}

fn norm(r: &[f64; 3]) -> f64 {
    (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt()
}

/// Damped Newton with the map's own Jacobian: `end(z) = (g, ∂g/∂z)`; each
/// accepted step's evaluation gives the next iteration's Jacobian.
fn lm(
    end: impl Fn(&[f64; 3]) -> Option<(Pose, [[f64; 3]; 3])>,
    z0: [f64; 3],
    g: &Pose,
) -> Option<[f64; 3]> {
    let size = goal_size(g);
    let mut z = z0;
    let (e, mut jac) = end(&z)?;
    let mut r = resid(&e, g);
    let mut rn = norm(&r);
    let mut mu = 1e-3;
    for _ in 0..LM_ITERS {
        if rn < LM_TOL * size {
            break;
        }
        let mut jtj = [[0.0; 3]; 3];
        let mut jtr = [0.0; 3];
        for i in 0..3 {
            for j in 0..3 {
                jtj[i][j] = (0..3).map(|k| jac[k][i] * jac[k][j]).sum();
            }
            jtr[i] = (0..3).map(|k| jac[k][i] * r[k]).sum();
        }
        let mut improved = false;
        for _ in 0..8 {
            let mut a = jtj;
            for (i, row) in a.iter_mut().enumerate() {
                row[i] += mu * (jtj[i][i] + 1e-12);
            }
            let Some(d) = crate::solver::newton::solve3(a, [-jtr[0], -jtr[1], -jtr[2]]) else {
                mu *= 10.0;
                continue;
            };
            let cap = (0.5 * (1.0 + z[2].abs())).min(4.0 * size.max(1e-3) + 0.5);
            let sc = (cap / norm(&d)).min(1.0);
            let zn = [z[0] + d[0] * sc, z[1] + d[1] * sc, (z[2] + d[2] * sc).max(0.0)];
            if let Some((e, jn)) = end(&zn) {
                let rr = resid(&e, g);
                let nn = norm(&rr);
                if nn < rn {
                    z = zn;
                    jac = jn;
                    r = rr;
                    rn = nn;
                    mu = (mu * 0.3).max(1e-12);
                    improved = true;
                    break;
                }
            }
            mu *= 8.0;
        }
        if !improved {
            break;
        }
    }
    (rn < LM_ACCEPT * size.max(1e-6)).then_some(z)
}

/// Candidates so far: the fastest trajectory (segments) reaching the goal.
///
/// Candidates are ranked by the time they *prove*: their own plus a bound
/// of the time from their end to the goal (a spin at `w` and a translation
/// at the slowest direction's speed), as the kiwi's solver does (issue 19):
/// next to a pure rotation a word that misses the position by a fraction of
/// `|p|`, within the endpoint tolerance of the goal's size, is otherwise
/// faster than the optimum.
struct Best {
    segs: Option<Vec<Segment>>,
    /// The proven time of `segs`.
    time: f64,
    /// `(1/w, 1/r)`: the time per unit of heading and of position from an
    /// end to the goal.
    rates: (f64, f64),
}

impl Best {
    fn new(layout: &Layout, time: f64) -> Best {
        let w = layout.max_spin();
        let r = layout.rows_of_m().iter().map(|m| m[0].hypot(m[1])).fold(0.0, f64::max);
        Best { segs: None, time, rates: (1.0 / w, r) }
    }

    fn offer(&mut self, segs: Vec<Segment>, g: &Pose) {
        let Some(segs) = crate::solver::words::polish(&segs, g) else { return };
        let mut e = Pose::IDENTITY;
        for s in &segs {
            e = e.compose(&s.twist().exp(s.duration()));
        }
        let miss = self.rates.0 * wrap_angle(e.theta - g.theta).abs()
            + self.rates.1 * (e.x - g.x).hypot(e.y - g.y);
        let t: f64 = segs.iter().map(|s| s.duration()).sum::<f64>() + miss;
        if t < self.time {
            self.time = t;
            self.segs = Some(segs);
        }
    }
}

/// The fastest trajectory found to goal `g` (relative, wrapped, not a pure spin).
pub fn solve(layout: &Layout, g: &Pose) -> Option<Vec<Segment>> {
    let eng = engine(layout);
    let (sym, c) = layout.canonicalize(g);
    let (sym_r, cr) = layout.canonicalize(&g.inverse().wrapped());
    let mut best = Best::new(layout, f64::INFINITY);
    let mut direct = Best::new(layout, f64::INFINITY);
    search(layout, &eng, &c, &mut direct);
    let mut rev = Best::new(layout, direct.time);
    search(layout, &eng, &cr, &mut rev);
    let unmap = |segs: &[Segment], s: &crate::layout::LayoutSym| -> Vec<Segment> {
        segs.iter().map(|q| segment(layout, s.invert_twist(&q.twist()), q.duration())).collect()
    };
    if let Some(s) = direct.segs {
        best.offer(unmap(&s, &sym), g);
    }
    if let Some(s) = rev.segs {
        let back = unmap(&s, &sym_r);
        best.offer(reverse_segments(layout, &back), g);
    }
    best.segs
}

/// Every search for canonical goal `c`.
fn search(layout: &Layout, eng: &Engine, c: &Pose, best: &mut Best) {
    let size = goal_size(c);
    if size < WORD_SIZE {
        first_order_words(layout, eng, c, best);
    }
    spin_word_spin(layout, eng, c, best);
    for (tw, t0) in super::near_spin::words(layout, c) {
        if let Some(t) = super::word::solve_extremal(&tw, &t0, c) {
            let segs =
                tw.iter().zip(&t).filter(|q| *q.1 > 0.0).map(|(w, &d)| segment(layout, *w, d));
            best.offer(segs.collect(), c);
        }
    }
    // Node walks solved exactly in their dwell.
    let mut sols = Vec::new();
    for (k, w) in eng.walks.iter().enumerate() {
        sols.clear();
        eng.walk_solutions(w, c, best.time, &mut sols);
        for z in &sols {
            best.offer(eng.segments(layout, k as u32, z), c);
        }
    }
    // Seeds of the goal's bin and its neighbours.
    let r = goal_size(c);
    let level = if r >= 1.0 { 0 } else { ((-r.log2()).floor() as i32 + 1).clamp(1, MAX_LEVEL) };
    let side = BIN / f64::from(1u32 << level);
    let mut seeds: Vec<Seed> = Vec::new();
    for dx in -1..=1 {
        for dy in -1..=1 {
            for dt in -1..=1 {
                let n = Pose::new(
                    c.x + f64::from(dx) * side,
                    c.y + f64::from(dy) * side,
                    c.theta + f64::from(dt) * side,
                );
                if let Some(b) = eng.bins.get(&key_at(&n, level)) {
                    seeds.extend_from_slice(b);
                }
            }
        }
    }
    seeds.sort_by(|a, b| a.t.total_cmp(&b.t));
    let mut found: Vec<(u32, [f64; 3])> = Vec::new();
    // One buffer for every flow the refinements integrate.
    let pieces = std::cell::RefCell::new(Vec::with_capacity(flow::MAX_PIECES));
    for s in seeds.iter().take(MAX_SEEDS) {
        if s.t > best.time + 0.5 * size.min(1.0) + 0.5 * side {
            break;
        }
        if found.iter().any(|(f, z)| *f == s.fam && (0..3).all(|i| (z[i] - s.z[i]).abs() < 1e-3)) {
            continue;
        }
        let end = |z: &[f64; 3]| eng.end_and_jacobian(s.fam, z, &mut pieces.borrow_mut());
        if let Some(z) = lm(end, s.z, c) {
            found.push((s.fam, z));
            best.offer(eng.segments(layout, s.fam, &z), c);
        }
    }
}

/// The first-order words of a small goal: `q` read as a twist points at a
/// face of `P`; the vertices (and singular translations) of the facets
/// holding `q/F` (`F` the first-order time) make words of one to three
/// segments whose first-order durations are barycentric weights times `F`,
/// polished to the goal in every order.
fn first_order_words(layout: &Layout, eng: &Engine, c: &Pose, best: &mut Best) {
    let f = layout.first_order_time(c);
    if !(f > 0.0) {
        return;
    }
    let z = [c.x / f, c.y / f, c.theta / f];
    let mut pts: Vec<Twist> = Vec::new();
    for fc in layout.facets() {
        let m = layout.rows_of_m()[fc.wheel];
        if ((m[0] * z[0] + m[1] * z[1] + m[2] * z[2]) * fc.sign - 1.0).abs() > 1e-9 {
            continue;
        }
        four_letter_words(layout, eng, &fc.vertices, c, f, best);
        for &v in &fc.vertices {
            pts.push(eng.poly.v[v]);
        }
        for t in layout.translations() {
            if fc.vertices.contains(&t.ends[0]) && fc.vertices.contains(&t.ends[1]) {
                pts.push(Twist { ux: t.u[0], uy: t.u[1], omega: 0.0 });
            }
        }
    }
    let n = pts.len();
    for i in 0..n {
        for j in i..n {
            for k in j..n {
                let (a, b, cc) = (pts[i], pts[j], pts[k]);
                let m = [[a.ux, b.ux, cc.ux], [a.uy, b.uy, cc.uy], [a.omega, b.omega, cc.omega]];
                let w = if i == j || j == k {
                    None
                } else {
                    crate::solver::newton::solve3(m, [c.x, c.y, c.theta])
                };
                let w = match w {
                    Some(w) if w.iter().all(|&x| x >= -1e-9 * f) => w,
                    None if i == j && j == k => {
                        // One point: exactly on its ray?
                        let d = f;
                        if (a.ux * d - c.x).abs()
                            + (a.uy * d - c.y).abs()
                            + (a.omega * d - c.theta).abs()
                            < 1e-12 * f
                        {
                            best.offer(vec![segment(layout, a, d)], c);
                        }
                        continue;
                    }
                    _ => continue,
                };
                let tw = [a, b, cc];
                for order in [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]] {
                    let segs: Vec<Segment> = order
                        .iter()
                        .filter(|&&o| w[o] > 0.0)
                        .map(|&o| segment(layout, tw[o], w[o].max(0.0)))
                        .collect();
                    if !segs.is_empty() {
                        best.offer(segs, c);
                    }
                }
            }
        }
    }
}

/// The four-letter words over a facet's vertices: at first order every
/// non-negative combination reaching `c` takes the first-order time `f`;
/// the mean of the three-vertex ones starts the extremal solve of every
/// order of four vertices that walks along edges of `P` (the second-order
/// terms pick the order and the combination). An order with a diagonal
/// step switches across the facet, which needs the costate on the facet's
/// normal at that instant: a codimension-2 condition that generic goals'
/// extremals miss (switches go along edges, docs/MATH.md §11.2).
fn four_letter_words(
    layout: &Layout,
    eng: &Engine,
    facet: &[usize],
    c: &Pose,
    f: f64,
    best: &mut Best,
) {
    let k = facet.len();
    if k < 4 {
        return;
    }
    for a in 0..k {
        for b in a + 1..k {
            for cc in b + 1..k {
                for d in cc + 1..k {
                    let quad = [facet[a], facet[b], facet[cc], facet[d]];
                    let tw = quad.map(|v| eng.poly.v[v]);
                    // The mean of the non-negative three-vertex combinations.
                    let mut t0 = [0.0; 4];
                    let mut count = 0.0;
                    for skip in 0..4 {
                        let idx: Vec<usize> = (0..4).filter(|&i| i != skip).collect();
                        let (p, q, r) = (tw[idx[0]], tw[idx[1]], tw[idx[2]]);
                        let m =
                            [[p.ux, q.ux, r.ux], [p.uy, q.uy, r.uy], [p.omega, q.omega, r.omega]];
                        let Some(w) = crate::solver::newton::solve3(m, [c.x, c.y, c.theta]) else {
                            continue;
                        };
                        if w.iter().all(|&x| x >= -1e-9 * f) {
                            for (j, &i) in idx.iter().enumerate() {
                                t0[i] += w[j].max(0.0);
                            }
                            count += 1.0;
                        }
                    }
                    if count == 0.0 {
                        continue;
                    }
                    let t0 = t0.map(|x| x / count);
                    let edge = |i: usize, j: usize| {
                        let (a, b) = (quad[i], quad[j]);
                        layout.edges().iter().any(|e| *e == [a, b] || *e == [b, a])
                    };
                    for perm in PERMS4 {
                        if !(0..3).all(|k| edge(perm[k], perm[k + 1])) {
                            continue;
                        }
                        let w: Vec<Twist> = perm.iter().map(|&i| tw[i]).collect();
                        let d: Vec<f64> = perm.iter().map(|&i| t0[i]).collect();
                        if let Some(t) = super::word::solve_extremal(&w, &d, c) {
                            let segs = w
                                .iter()
                                .zip(&t)
                                .filter(|q| *q.1 > 0.0)
                                .map(|(x, &d)| segment(layout, *x, d))
                                .collect();
                            best.offer(segs, c);
                        }
                    }
                }
            }
        }
    }
}

/// The 24 orders of four letters.
const PERMS4: [[usize; 4]; 24] = [
    [0, 1, 2, 3],
    [0, 1, 3, 2],
    [0, 2, 1, 3],
    [0, 2, 3, 1],
    [0, 3, 1, 2],
    [0, 3, 2, 1],
    [1, 0, 2, 3],
    [1, 0, 3, 2],
    [1, 2, 0, 3],
    [1, 2, 3, 0],
    [1, 3, 0, 2],
    [1, 3, 2, 0],
    [2, 0, 1, 3],
    [2, 0, 3, 1],
    [2, 1, 0, 3],
    [2, 1, 3, 0],
    [2, 3, 0, 1],
    [2, 3, 1, 0],
    [3, 0, 1, 2],
    [3, 0, 2, 1],
    [3, 1, 0, 2],
    [3, 1, 2, 0],
    [3, 2, 0, 1],
    [3, 2, 1, 0],
];

/// `S V S` words in closed form: a spin, one constant control `V` (a
/// vertex that turns or translates, or a singular translation), a spin.
/// `V`'s chord over `ε` has length `2ρ|sin(ωε/2)|` (`ρ = |u|/|ω|`) or
/// `|u|ε`; matching the goal's distance gives `ε` (the two roots below a
/// half turn of `V`), its direction the first spin, the heading the last.
fn spin_word_spin(layout: &Layout, eng: &Engine, c: &Pose, best: &mut Best) {
    let wmax = layout.max_spin();
    let spins: Vec<Twist> = eng
        .poly
        .v
        .iter()
        .filter(|v| {
            v.ux.hypot(v.uy) < 1e-12 * layout.size() && (v.omega.abs() - wmax).abs() < 1e-12 * wmax
        })
        .copied()
        .collect();
    if spins.is_empty() {
        return;
    }
    let w = wmax;
    let pr = c.x.hypot(c.y);
    let pb = c.y.atan2(c.x);
    let mut mids: Vec<Twist> =
        eng.poly.v.iter().filter(|v| v.ux.hypot(v.uy) > 0.0).copied().collect();
    mids.extend(layout.translations().iter().map(|t| Twist { ux: t.u[0], uy: t.u[1], omega: 0.0 }));
    for v in mids {
        let speed = v.ux.hypot(v.uy);
        let mut eps = [f64::NAN; 2];
        if v.omega.abs() < 1e-13 {
            eps[0] = pr / speed;
        } else {
            let rho = speed / v.omega.abs();
            let x = pr / (2.0 * rho);
            if x > 1.0 {
                continue;
            }
            let h = x.asin();
            eps = [2.0 * h / v.omega.abs(), 2.0 * (std::f64::consts::PI - h) / v.omega.abs()];
        }
        for e in eps {
            if !(e > 0.0) {
                continue;
            }
            let d = v.exp(e);
            let phi1 = pb - d.y.atan2(d.x);
            for s1 in [1.0, -1.0] {
                let a = (s1 * phi1).rem_euclid(std::f64::consts::TAU) / w;
                let phi3 = c.theta - s1 * a * w - v.omega * e;
                for s3 in [1.0, -1.0] {
                    let b = (s3 * phi3).rem_euclid(std::f64::consts::TAU) / w;
                    if a + e + b >= best.time {
                        continue;
                    }
                    let sp = |s: f64| Twist { ux: 0.0, uy: 0.0, omega: s * w };
                    let mut segs = Vec::new();
                    if a > 0.0 {
                        segs.push(segment(layout, sp(s1), a));
                    }
                    segs.push(segment(layout, v, e));
                    if b > 0.0 {
                        segs.push(segment(layout, sp(s3), b));
                    }
                    best.offer(segs, c);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use omnisynth_testkit::Rng;

    /// Every node walk's Jacobian of the 60°/135°/225°/300° layout, at
    /// random parameters, matches central differences wherever the map is
    /// smooth, and its pose is [`Engine::walk_end`]'s bit for bit.
    #[test]
    fn the_walk_jacobian_matches_differences() {
        let l = Layout::omni(&[60.0, 135.0, 225.0, 300.0]).unwrap();
        let eng = engine(&l);
        assert!(!eng.walks.is_empty());
        let mut rng = Rng::new(23);
        let mut checked = 0;
        for w in &eng.walks {
            let (la, ll) = (eng.branch(w.arrive).len, eng.branch(w.leave).len);
            for _ in 0..20 {
                let z = [rng.range(0.0, la), rng.range(0.0, 3.0), rng.range(0.0, ll)];
                let (g, jac) = eng.walk_end_and_jacobian(w, &z).expect("within the branches");
                let plain = eng.walk_end(w, &z).expect("within the branches");
                assert_eq!((g.x, g.y, g.theta), (plain.x, plain.y, plain.theta));
                let f = |q: &[f64; 3]| eng.walk_end(w, q);
                if super::super::flow::tests::matches_differences(f, &jac, &z) {
                    checked += 1;
                }
            }
        }
        assert!(checked > 10 * eng.walks.len(), "{checked} of {}", 20 * eng.walks.len());
    }
}
