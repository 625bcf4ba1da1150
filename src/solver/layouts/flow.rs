//! The extremal flow of any polytope `P` in switching-line coordinates
//! (docs/MATH.md §11.2): the body costate is `η = k·(−cos θ, sin θ, −y)`
//! at line-frame state `(y, θ)`, the control is a support point of `P` for
//! it, and between switches the switching function of each neighbouring
//! vertex `b` of the current vertex `a`, `ψ_b = ⟨η, V_b − V_a⟩`, is a
//! sinusoid plus a constant in time (`ω ≠ 0`) or affine (`ω = 0`): switch
//! times are closed-form roots, as in the kiwi's flow (docs/MATH.md §4).

use crate::layout::Layout;
use crate::model::{Pose, Twist};
use std::f64::consts::{PI, TAU};

/// Most pieces of one integrated extremal or branch.
pub const MAX_PIECES: usize = 32;
/// Vertices whose support values [`Poly::control_at`] keeps on the stack.
const VALUES: usize = 64;
/// Two support values closer than this are a tie.
pub const TIE: f64 = 1e-12;
/// A turn rate below this is a straight motion.
pub const STRAIGHT: f64 = 1e-13;

/// The polytope's vertices and edge neighbours, for the flow.
#[derive(Clone, Debug)]
pub struct Poly {
    /// Vertices (body twists).
    pub v: Vec<Twist>,
    /// Neighbours of each vertex along edges.
    pub nbr: Vec<Vec<usize>>,
    /// The vertex `−V_i`.
    pub anti: Vec<usize>,
    /// For each neighbour `b` of `a` (as in `nbr`), the amplitude and phase
    /// `(√(P² + Q²), atan2(Q, P))` of `ψ_b` under `a`'s own motion: they do
    /// not depend on the state (`None` for a straight `a`).
    phase: Vec<Vec<Option<(f64, f64)>>>,
}

impl Poly {
    /// From a layout.
    #[must_use]
    pub fn new(layout: &Layout) -> Poly {
        let v: Vec<Twist> =
            layout.vertices().iter().map(|q| Twist { ux: q[0], uy: q[1], omega: q[2] }).collect();
        let mut nbr = vec![Vec::new(); v.len()];
        for &[a, b] in layout.edges() {
            nbr[a].push(b);
            nbr[b].push(a);
        }
        let tol = 1e-9 * layout.size().max(1.0);
        let anti = v
            .iter()
            .map(|p| {
                v.iter()
                    .position(|q| {
                        (p.ux + q.ux).abs() < tol
                            && (p.uy + q.uy).abs() < tol
                            && (p.omega + q.omega).abs() < tol
                    })
                    .unwrap_or(0)
            })
            .collect();
        let phase = (0..v.len())
            .map(|a| {
                nbr[a]
                    .iter()
                    .map(|&b| {
                        let s = Sinusoid::of(&v[a], &v[b], &v[a], 0.0, 0.0, (0.0, 1.0));
                        (s.w != 0.0).then(|| s.phase())
                    })
                    .collect()
            })
            .collect();
        Poly { v, nbr, anti, phase }
    }

    /// `⟨η, V_i⟩` with `η = (−cos θ, sin θ, −y)`.
    #[must_use]
    pub fn value(&self, i: usize, y: f64, st: f64, ct: f64) -> f64 {
        let v = &self.v[i];
        -ct * v.ux + st * v.uy - y * v.omega
    }

    /// The support vertex at `(y, θ)`; among ties, one that stays the support
    /// when moved along (its neighbours' switching functions not rising).
    #[must_use]
    pub fn control_at(&self, y: f64, th: f64) -> usize {
        self.control_at_trig(y, th, th.sin_cos())
    }

    /// [`Poly::control_at`] with `(st, ct) = θ.sin_cos()` given.
    fn control_at_trig(&self, y: f64, th: f64, (st, ct): (f64, f64)) -> usize {
        let n = self.v.len();
        // Each vertex's value once (on the stack for up to `VALUES`).
        let mut stack = [0.0; VALUES];
        let mut heap = Vec::new();
        let values: &mut [f64] = if n <= VALUES {
            &mut stack[..n]
        } else {
            heap.resize(n, 0.0);
            &mut heap
        };
        for (i, x) in values.iter_mut().enumerate() {
            *x = self.value(i, y, st, ct);
        }
        let best = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let tol = TIE * (1.0 + best.abs());
        let is_tied = |i: &usize| values[*i] >= best - tol;
        let mut tied_iter = (0..n).filter(is_tied);
        let first = tied_iter.next().unwrap_or(0);
        if tied_iter.next().is_none() {
            return first;
        }
        let tied: Vec<usize> = (0..n).filter(is_tied).collect();
        // The tied vertex whose motion keeps every other tied vertex below.
        let mut pick = (f64::NEG_INFINITY, tied[0]);
        for &a in &tied {
            let m = self.v[a];
            let worst = tied
                .iter()
                .filter(|&&b| b != a)
                .map(|&b| self.rate(a, b, &m, y, th))
                .fold(f64::NEG_INFINITY, f64::max);
            if -worst > pick.0 {
                pick = (-worst, a);
            }
        }
        pick.1
    }

    /// `dψ_b/dt` at `t = 0` for `ψ_b = ⟨η, V_b − V_a⟩` under motion `m`.
    fn rate(&self, a: usize, b: usize, m: &Twist, y: f64, th: f64) -> f64 {
        let s = Sinusoid::of(&self.v[a], &self.v[b], m, y, th, th.sin_cos());
        s.rate(0.0)
    }

    /// The earliest time `> skip` at which a neighbour of `a` overtakes it
    /// under motion `m` from line-frame `(y, θ)`, and that neighbour
    /// (`usize::MAX` if none within a turn).
    #[must_use]
    pub fn next_switch(
        &self,
        a: usize,
        m: &Twist,
        y: f64,
        th: f64,
        skip: Option<usize>,
    ) -> (f64, usize) {
        self.next_switch_trig(a, m, y, th, th.sin_cos(), skip, false)
    }

    /// [`Poly::next_switch`] with `trig = θ.sin_cos()` given; `own` when
    /// `m` is `a`'s twist (then the sinusoids' phases are the stored ones).
    #[allow(clippy::too_many_arguments)]
    fn next_switch_trig(
        &self,
        a: usize,
        m: &Twist,
        y: f64,
        th: f64,
        trig: (f64, f64),
        skip: Option<usize>,
        own: bool,
    ) -> (f64, usize) {
        // The earliest root, its neighbour and sinusoid, and its rate once
        // a tie has needed it.
        let mut best = (f64::INFINITY, usize::MAX);
        let mut best_s: Option<(Sinusoid, Option<f64>)> = None;
        // A plain index, not `skip == Some(b)`: the optimiser compares the
        // payload of a `None` branch-free, which memcheck (the C ABI's CI
        // runs the solver under valgrind) reports as an undefined jump.
        let skip = skip.unwrap_or(usize::MAX);
        for (i, &b) in self.nbr[a].iter().enumerate() {
            let s = Sinusoid::of(&self.v[a], &self.v[b], m, y, th, trig);
            let floor = if skip == b { 1e-9 } else { 0.0 };
            let phase = if own { self.phase[a][i] } else { None };
            if let Some(t) = s.first_rise(floor, phase) {
                // The rates only break ties (the larger wins): computed
                // for neither a later nor an earlier root.
                if t > best.0 + 1e-15 {
                    continue;
                }
                if t < best.0 - 1e-15 {
                    best = (t, b);
                    best_s = Some((s, None));
                    continue;
                }
                // A tie (or a NaN root, which never wins).
                let Some(held) = best_s.as_mut() else { continue };
                let r = s.rate(t);
                let r_best = *held.1.get_or_insert_with(|| held.0.rate(best.0));
                if r > r_best {
                    best = (t, b);
                    best_s = Some((s, Some(r)));
                }
            }
        }
        best
    }
}

/// `ψ(t) = K + P cos θ(t) + Q sin θ(t)`, `θ(t) = θ + w t` (or `ψ0 + s t` when `w = 0`).
#[derive(Clone, Copy)]
struct Sinusoid {
    k: f64,
    p: f64,
    q: f64,
    th: f64,
    w: f64,
}

impl Sinusoid {
    /// `ψ_b − ψ_a` under motion `m` from `(y, θ)`, `(st, ct)` = `θ.sin_cos()`.
    fn of(va: &Twist, vb: &Twist, m: &Twist, y: f64, th: f64, (st, ct): (f64, f64)) -> Sinusoid {
        let (dx, dy, dw) = (vb.ux - va.ux, vb.uy - va.uy, vb.omega - va.omega);
        if m.omega.abs() < STRAIGHT {
            // Affine: ψ0 + s·t with s = −dw·(sin θ m_x + cos θ m_y).
            let psi0 = -ct * dx + st * dy - y * dw;
            let s = -dw * (st * m.ux + ct * m.uy);
            return Sinusoid { k: psi0, p: s, q: 0.0, th, w: 0.0 };
        }
        let w = m.omega;
        let k = -dw * (y + (m.ux * ct - m.uy * st) / w);
        Sinusoid { k, p: -dx + dw * m.ux / w, q: dy - dw * m.uy / w, th, w }
    }

    fn rate(&self, t: f64) -> f64 {
        if self.w == 0.0 {
            return self.p;
        }
        let (s, c) = (self.th + self.w * t).sin_cos();
        self.w * (-self.p * s + self.q * c)
    }

    /// `(√(P² + Q²), atan2(Q, P))`: `P cos θ + Q sin θ = r cos(θ − β)`.
    fn phase(&self) -> (f64, f64) {
        // √(p² + q²) without hypot's cost (p, q are bounded by the layout's
        // size and the line's offset, far from overflow).
        ((self.p * self.p + self.q * self.q).sqrt(), self.q.atan2(self.p))
    }

    /// The first `t > floor` where `ψ` crosses 0 upwards (or is ≥ 0 and
    /// rising at `floor = 0`); `phase` is [`Sinusoid::phase`] when known.
    fn first_rise(&self, floor: f64, phase: Option<(f64, f64)>) -> Option<f64> {
        if self.w == 0.0 {
            if self.p <= 0.0 {
                return None;
            }
            let t = (-self.k / self.p).max(0.0);
            return (t > floor || (floor == 0.0 && t == 0.0)).then_some(t);
        }
        let (r, beta) = phase.unwrap_or_else(|| self.phase());
        if r <= 1e-300 || self.k.abs() >= r {
            return None;
        }
        let gamma = (-self.k / r).acos();
        // ψ = K + r cos(φ), φ = θ(t) − β; rising where w·sin φ < 0.
        let phi = if self.w > 0.0 { -gamma } else { gamma };
        let period = TAU / self.w.abs();
        let mut t = ((phi + beta - self.th) / self.w).rem_euclid(period);
        if t > period - 1e-13 {
            t = 0.0;
        }
        if t <= floor {
            t += period;
        }
        Some(t)
    }
}

/// A constant-control piece: vertex index, duration.
pub type Piece = (usize, f64);

/// Integrate the extremal from line-frame `(0, y0, θ0)` for `t_total` (from
/// its support control, or starting with vertex `first` and not switching
/// back to `skip` at once), moving with `sign·V` (`−1`: backwards in time).
/// Returns the end line-frame pose and the pieces.
#[must_use]
pub fn run(
    poly: &Poly,
    start: Pose,
    t_total: f64,
    first: Option<usize>,
    skip: Option<usize>,
    pieces: &mut Vec<Piece>,
) -> Pose {
    run_with::<false>(poly, start, t_total, first, skip, pieces).0
}

/// The sensitivities of the line-frame end `(X, y, θ)` of a flow to its
/// start's `(θ, y)` (columns), and its last vertex.
#[derive(Clone, Copy, Debug)]
struct Sens {
    x: [f64; 2],
    y: [f64; 2],
    th: [f64; 2],
    last: usize,
}

/// [`run`], with the sensitivities of the end when `SENS` (the pose and
/// pieces are the same bit for bit either way), and the start heading's
/// sine and cosine. Along a piece of vertex `a`
/// a change of the start heading turns the piece's displacement; at a
/// switch to `b` (where `ψ_b = ⟨η, V_b − V_a⟩` crosses 0) the switch time
/// moves by `−∇ψ·δs / ∇ψ·f_a` (the implicit function theorem), which adds
/// `(f_b − f_a)·∇ψ·δs / ∇ψ·f_a` to the sensitivity (the saltation, as in
/// the kiwi's `endpoint_and_jacobian`, docs/MATH.md §4).
fn run_with<const SENS: bool>(
    poly: &Poly,
    start: Pose,
    t_total: f64,
    first: Option<usize>,
    skip: Option<usize>,
    pieces: &mut Vec<Piece>,
) -> (Pose, Sens, (f64, f64)) {
    pieces.clear();
    let mut p = start;
    // One sine and cosine of the heading for the switch search and the
    // step (`Pose::compose`'s own formula), and at the start the support.
    let mut trig = p.theta.sin_cos();
    let start_trig = trig;
    let mut a = first.unwrap_or_else(|| poly.control_at_trig(p.y, p.theta, trig));
    let mut sens = Sens { x: [0.0; 2], y: [0.0, 1.0], th: [1.0, 0.0], last: a };
    let mut t = 0.0;
    let mut skip = skip;
    while t < t_total && pieces.len() < MAX_PIECES {
        let m = poly.v[a];
        let (s, c) = trig;
        let (dt, b) = poly.next_switch_trig(a, &m, p.y, p.theta, (s, c), skip, true);
        skip = None;
        let step = dt.min(t_total - t);
        pieces.push((a, step));
        let e = m.exp(step);
        p = Pose {
            x: p.x + c * e.x - s * e.y,
            y: p.y + s * e.x + c * e.y,
            theta: p.theta + e.theta,
        };
        t += step;
        let switch = step == dt && b != usize::MAX;
        if SENS {
            let (dx, dy) = (c * e.x - s * e.y, s * e.x + c * e.y);
            for k in 0..2 {
                sens.x[k] -= dy * sens.th[k];
                sens.y[k] += dx * sens.th[k];
            }
        }
        if !switch {
            break;
        }
        trig = p.theta.sin_cos();
        if SENS {
            let (s, c) = trig;
            let vel = |v: &Twist| [c * v.ux - s * v.uy, s * v.ux + c * v.uy, v.omega];
            let (fa, fb) = (vel(&m), vel(&poly.v[b]));
            let vb = poly.v[b];
            let (ddx, ddy, ddw) = (vb.ux - m.ux, vb.uy - m.uy, vb.omega - m.omega);
            // ∇ψ over (X, y, θ).
            let (gy, gth) = (-ddw, s * ddx + c * ddy);
            let den = gy * fa[1] + gth * fa[2];
            if den.abs() > SALTATION_MIN_RATE {
                for k in 0..2 {
                    let q = (gy * sens.y[k] + gth * sens.th[k]) / den;
                    sens.x[k] += (fb[0] - fa[0]) * q;
                    sens.y[k] += (fb[1] - fa[1]) * q;
                    sens.th[k] += (fb[2] - fa[2]) * q;
                }
            }
            sens.last = b;
        }
        a = b;
    }
    (p, sens, start_trig)
}

/// A switching function crossing slower than this (per unit time, at unit
/// costate) leaves the sensitivity without its switch's saltation (a
/// grazing switch, where the flow is not differentiable).
const SALTATION_MIN_RATE: f64 = 1e-12;

/// The goal reached from the identity by the extremal `(θ0, y0)` after `t`
/// (docs/MATH.md §4's map, `goal_θ = θ − θ0`, `goal_p = R(−θ0)(X, y − y0)`).
#[must_use]
pub fn endpoint(
    poly: &Poly,
    theta0: f64,
    y0: f64,
    t: f64,
    pieces: &mut Vec<Piece>,
) -> Option<Pose> {
    endpoint_with::<false>(poly, theta0, y0, t, pieces).map(|q| q.0)
}

/// [`endpoint`] (the same pose, bit for bit) and its Jacobian: rows the
/// goal's `(x, y, θ)`, columns `(θ0, y0, t)`.
#[must_use]
pub fn endpoint_and_jacobian(
    poly: &Poly,
    theta0: f64,
    y0: f64,
    t: f64,
    pieces: &mut Vec<Piece>,
) -> Option<(Pose, [[f64; 3]; 3])> {
    endpoint_with::<true>(poly, theta0, y0, t, pieces)
}

fn endpoint_with<const SENS: bool>(
    poly: &Poly,
    theta0: f64,
    y0: f64,
    t: f64,
    pieces: &mut Vec<Piece>,
) -> Option<(Pose, [[f64; 3]; 3])> {
    if !(t >= 0.0) {
        return None;
    }
    // `(s, c) = θ0.sin_cos()`, as the flow's start.
    let (e, sn, (s, c)) = run_with::<SENS>(poly, Pose::new(0.0, y0, theta0), t, None, None, pieces);
    let done: f64 = pieces.iter().map(|p| p.1).sum();
    if done < t - 1e-12 * (1.0 + t) {
        return None;
    }
    let dy = e.y - y0;
    let g = Pose::new(c * e.x + s * dy, -s * e.x + c * dy, e.theta - theta0);
    let mut jac = [[0.0; 3]; 3];
    if SENS {
        let v = poly.v[sn.last];
        let (sg, cg) = g.theta.sin_cos();
        let rate = [cg * v.ux - sg * v.uy, sg * v.ux + cg * v.uy, v.omega];
        let d_theta0 =
            [c * sn.x[0] + s * sn.y[0] + g.y, -s * sn.x[0] + c * sn.y[0] - g.x, sn.th[0] - 1.0];
        let d_y0 =
            [c * sn.x[1] + s * (sn.y[1] - 1.0), -s * sn.x[1] + c * (sn.y[1] - 1.0), sn.th[1]];
        for (row, j) in jac.iter_mut().enumerate() {
            *j = [d_theta0[row], d_y0[row], rate[row]];
        }
    }
    Some((g, jac))
}

/// A node (docs/MATH.md §11.2): where the singular translation `u` of the
/// edge `ends` is the control, at line-frame `(y, θ)`.
#[derive(Clone, Copy, Debug)]
pub struct Node {
    /// The translation.
    pub u: [f64; 2],
    /// The edge's vertices.
    pub ends: [usize; 2],
    /// Line-frame offset.
    pub y: f64,
    /// Line-frame heading.
    pub theta: f64,
}

/// The nodes of the layout's edge translations (translation vertices,
/// whose nodes are segments of fixed points, are left out).
#[must_use]
pub fn nodes(layout: &Layout, poly: &Poly) -> Vec<Node> {
    let mut out = Vec::new();
    for tr in layout.translations() {
        let [a, b] = tr.ends;
        if a == b {
            continue;
        }
        // R(θ)u = −|u|·X̂.
        let theta = PI - tr.u[1].atan2(tr.u[0]);
        let (va, vb) = (poly.v[a], poly.v[b]);
        let (dx, dy, dw) = (vb.ux - va.ux, vb.uy - va.uy, vb.omega - va.omega);
        let (st, ct) = theta.sin_cos();
        let y = (-ct * dx + st * dy) / dw;
        out.push(Node { u: tr.u, ends: tr.ends, y, theta });
    }
    out
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use omnisynth_testkit::Rng;

    /// Central differences of `f` in each of three parameters, at steps
    /// `h` and `h/2`: `None` where the two disagree (a switch or the end of
    /// the flow within the step, where the map is not smooth).
    fn difference_jacobian(
        f: impl Fn(&[f64; 3]) -> Option<Pose>,
        z: &[f64; 3],
        h: f64,
    ) -> Option<[[f64; 3]; 3]> {
        let col = |c: usize, h: f64| -> Option<[f64; 3]> {
            let (mut zp, mut zm) = (*z, *z);
            zp[c] += h;
            zm[c] -= h;
            let (p, m) = (f(&zp)?, f(&zm)?);
            Some([
                (p.x - m.x) / (2.0 * h),
                (p.y - m.y) / (2.0 * h),
                (p.theta - m.theta) / (2.0 * h),
            ])
        };
        let mut jac = [[0.0; 3]; 3];
        for c in 0..3 {
            let (a, b) = (col(c, h)?, col(c, 0.5 * h)?);
            for row in 0..3 {
                if (a[row] - b[row]).abs() > 1e-6 * (1.0 + a[row].abs()) {
                    return None;
                }
                jac[row][c] = b[row];
            }
        }
        Some(jac)
    }

    /// Whether `jac` is `f`'s Jacobian at `z` within 1e-5 (relative to 1 +
    /// the difference's size): asserts it where central differences are
    /// smooth ([`difference_jacobian`]), `false` where they are not.
    pub(crate) fn matches_differences(
        f: impl Fn(&[f64; 3]) -> Option<Pose>,
        jac: &[[f64; 3]; 3],
        z: &[f64; 3],
    ) -> bool {
        let Some(fd) = difference_jacobian(f, z, 1e-6) else { return false };
        for row in 0..3 {
            for c in 0..3 {
                let (a, b) = (jac[row][c], fd[row][c]);
                assert!((a - b).abs() < 1e-5 * (1.0 + b.abs()), "{z:?} [{row}][{c}]: {a} vs {b}");
            }
        }
        true
    }

    /// The flow's Jacobian of the 60°/135°/225°/300° layout, from random
    /// starts and durations of up to 12 (tens of switches), matches central
    /// differences wherever the map is smooth, and its pose is
    /// [`endpoint`]'s bit for bit.
    #[test]
    fn the_flow_jacobian_matches_differences() {
        let l = Layout::omni(&[60.0, 135.0, 225.0, 300.0]).unwrap();
        let poly = Poly::new(&l);
        let mut rng = Rng::new(23);
        let mut pieces = Vec::new();
        let (mut checked, mut switches) = (0, 0);
        for _ in 0..400 {
            let z = [rng.heading(), rng.range(-1.5, 1.5), rng.range(0.0, 12.0)];
            let Some((g, jac)) = endpoint_and_jacobian(&poly, z[0], z[1], z[2], &mut pieces) else {
                continue;
            };
            let n = pieces.len();
            let plain = endpoint(&poly, z[0], z[1], z[2], &mut pieces).expect("the same flow");
            assert_eq!((g.x, g.y, g.theta), (plain.x, plain.y, plain.theta));
            let f = |q: &[f64; 3]| endpoint(&poly, q[0], q[1], q[2], &mut Vec::new());
            if !matches_differences(f, &jac, &z) {
                continue;
            }
            checked += 1;
            switches += n - 1;
        }
        assert!(checked > 300 && switches > 600, "{checked} flows, {switches} switches");
    }
}
