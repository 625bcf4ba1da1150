//! Octahedral polytopes (X drive, mecanum): the closed forms of
//! docs/MATH.md §11.4.
//!
//! `P` has two spin vertices `±(0, 0, w)` and four translation vertices
//! `±a, ±b`. Optimal trajectories alternate spins and translations; the
//! candidates here are every word with at most two translation phases that
//! the maximum principle allows, each solved in closed form or by one
//! monotone (or sampled) 1-D root search in the level `t = 1/|μ|`:
//!
//! - `S T* S`: spin, one translation phase (a vertex, or a point of an edge
//!   of the cross-section `P ∩ {ω = 0}`), spin — the heading of the
//!   translation from the kinks and stationary points of its time;
//! - `T S T`, `T S T S`, `S T S T`, `S T S T S`: oscillating extremals whose
//!   interior translations and spin are fixed by the level.
//!
//! Every candidate is a real trajectory; they are ranked by time and the
//! caller takes the fastest that reaches the goal. The level functions
//! depend on the polytope only, so they are tabulated once per layout
//! ([`Octa::new`], cached by the layout) and a goal's searches read them;
//! the window half-widths enter through their cosines and sines
//! (`t/|v|`, `√(1 − t²/|v|²)`), never through `acos` and back.

use crate::model::{wrap_angle, Pose};
use std::f64::consts::{PI, TAU};

/// A letter of an octahedral word: a spin (`±w`) or translation vertex `i`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Letter {
    /// Spin with direction `+1` or `−1` (rate `w`).
    Spin(f64),
    /// Translation vertex `i` of [`Octa::v`].
    Trans(usize),
}

/// A word with durations (at most [`MAX_LETTERS`] letters).
#[derive(Clone, Copy, Debug)]
pub struct Word {
    /// Letters and durations.
    pub letters: [(Letter, f64); MAX_LETTERS],
    /// How many.
    pub len: usize,
}

/// Longest word a candidate family produces.
pub const MAX_LETTERS: usize = 6;

impl Word {
    fn new() -> Word {
        Word { letters: [(Letter::Spin(1.0), 0.0); MAX_LETTERS], len: 0 }
    }

    fn push(&mut self, l: Letter, d: f64) {
        if d > 0.0 && self.len < MAX_LETTERS {
            self.letters[self.len] = (l, d);
            self.len += 1;
        }
    }

    /// Total duration.
    #[must_use]
    pub fn time(&self) -> f64 {
        self.letters[..self.len].iter().map(|l| l.1).sum()
    }
}

/// The octahedral polytope's data, with the goal-independent level
/// functions of its searches tabulated (built once per layout:
/// [`Layout::octa`](crate::Layout)).
#[derive(Clone, Debug)]
pub struct Octa {
    /// Spin rate of the spin vertex.
    pub w: f64,
    /// Translation vertices `a, b, −a, −b`.
    pub v: [[f64; 2]; 4],
    len: [f64; 4],
    ang: [f64; 4],
    /// Every window pair `(a, b, σ)` whose gap exists over a level range.
    pairs: Vec<Pair>,
}

/// One window pair `(a, b, σ)` of [`Octa::gap_range`], with the level
/// functions of its root searches at fixed lattices of the level: they
/// depend on the polytope only, so a goal's searches read them instead of
/// evaluating them (the bulk of a solve's `acos` and `sincos`), and each
/// root is then searched in one lattice interval.
#[derive(Clone, Debug)]
struct Pair {
    a: usize,
    b: usize,
    sigma: f64,
    d: f64,
    /// `T S T S`'s sample levels ([`tsts_level`]).
    tsts_t: [f64; LEVEL_SAMPLES + 1],
    /// The world offset `l·(cos, sin)` of the full second translation at each
    /// of `tsts_t`: the residual there is `v_a × (g − this) / |v_a|`.
    tsts_l: [[f64; 2]; LEVEL_SAMPLES + 1],
    /// The monotone searches' lattice, from [`bisect`]'s own first end to
    /// its last, so that a root's existence is decided on the same values.
    mono_t: [f64; LEVEL_SAMPLES + 1],
    /// `ln |F(t)|` of `S T S T S` at `mono_t` (increasing; searched in
    /// logarithms, since `F` has a pole at `t_hi` that a far goal's root
    /// comes close to).
    ln_f: [f64; LEVEL_SAMPLES + 1],
    /// The gap `G(t)` of `T S T` at `mono_t` (increasing).
    gap: [f64; LEVEL_SAMPLES + 1],
}

/// Sample `k` of `T S T S`'s level lattice over `(t_lo, t_hi)`: denser
/// towards `t_hi`, where the full time blows up.
fn tsts_level(t_lo: f64, t_hi: f64, k: usize) -> f64 {
    let s = k as f64 / LEVEL_SAMPLES as f64;
    let t = t_lo + (t_hi - t_lo) * (1.0 - (1.0 - s) * (1.0 - s)) * (1.0 - 1e-12);
    t.max(t_lo + 1e-15)
}

/// Samples of the level in the root searches that are not monotone.
const LEVEL_SAMPLES: usize = 24;
/// Steps of every level root search, at most.
const BISECTIONS: usize = 80;

impl Octa {
    /// From the spin rate and the two translation vertices.
    #[must_use]
    pub fn new(w: f64, a: [f64; 2], b: [f64; 2]) -> Octa {
        let v = [a, b, [-a[0], -a[1]], [-b[0], -b[1]]];
        let mut o = Octa {
            w,
            v,
            len: v.map(|q| q[0].hypot(q[1])),
            ang: v.map(|q| q[1].atan2(q[0])),
            pairs: Vec::new(),
        };
        for a in 0..4 {
            for b in 0..4 {
                for sigma in [1.0, -1.0] {
                    if a == b {
                        continue;
                    }
                    if let Some(p) = o.pair(a, b, sigma) {
                        o.pairs.push(p);
                    }
                }
            }
        }
        o
    }

    /// The tabulated pair `(a, b, σ)`, when its gap exists.
    fn pair(&self, a: usize, b: usize, sigma: f64) -> Option<Pair> {
        let (t_lo, t_hi, d) = self.gap_range(a, b, sigma)?;
        let (lo, hi) = bisect_ends(t_lo, t_hi);
        let tsts_t = std::array::from_fn(|k| tsts_level(t_lo, t_hi, k));
        let mono_t: [f64; LEVEL_SAMPLES + 1] = std::array::from_fn(|k| match k {
            0 => lo,
            LEVEL_SAMPLES => hi,
            _ => lo + (hi - lo) * (1.0 - (1.0 - k as f64 / LEVEL_SAMPLES as f64).powi(2)),
        });
        Some(Pair {
            a,
            b,
            sigma,
            d,
            tsts_t,
            tsts_l: tsts_t.map(|t| self.tsts_offset(a, b, sigma, t)),
            mono_t,
            ln_f: mono_t.map(|t| self.stsxs_level(a, b, sigma, t).0.ln()),
            gap: mono_t.map(|t| self.gap(a, b, d, t)),
        })
    }

    /// `S T S T S`'s `F(t)`: the sum of its two full translations at level
    /// `t`, as (length, direction) relative to the first window's centre.
    fn stsxs_level(&self, a: usize, b: usize, sigma: f64, t: f64) -> (f64, f64) {
        let ((ca, sa), (cb, sb)) = (self.half_cs(a, t), self.half_cs(b, t));
        let (la, lb) = (self.full(a, t) * self.len[a], self.full(b, t) * self.len[b]);
        let (x, y) = (la * ca + lb * cb, sigma * (la * sa - lb * sb));
        (x.hypot(y), y.atan2(x))
    }

    /// `T S T S`'s full second translation at level `t`, in the world frame.
    fn tsts_offset(&self, a: usize, b: usize, sigma: f64, t: f64) -> [f64; 2] {
        // ν = α_a − σ a_a; T_b's world direction ν − σ a_b: the direction of
        // v_a turned by −σ(a_a + a_b), by the half-widths' cosines and sines.
        let ((ca, sa), (cb, sb)) = (self.half_cs(a, t), self.half_cs(b, t));
        let (c, s) = (ca * cb - sa * sb, sigma * (sa * cb + ca * sb));
        let u = [self.v[a][0] / self.len[a], self.v[a][1] / self.len[a]];
        let l = self.full(b, t) * self.len[b];
        [l * (c * u[0] + s * u[1]), l * (c * u[1] - s * u[0])]
    }

    /// Every candidate word for goal `g` (relative pose, heading wrapped,
    /// `|p| > 0`), fastest first (equal times in the
    /// order they were found). The caller takes the first that reaches the
    /// goal: far from the start (|p| ~ 10^5 and more) a word whose level
    /// sits on its time's pole can claim a time it does not reach.
    #[must_use]
    pub fn candidates(&self, g: &Pose) -> Vec<Word> {
        let mut all = Vec::with_capacity(32);
        let mut keep = |w: Word| all.push(w);
        self.spin_translate_spin(g, &mut keep);
        self.oscillating(g, &mut keep);
        // S T S T: the time reversal of T S T S on the inverse goal.
        let inv = g.inverse().wrapped();
        self.tsts(&inv, &mut |w: Word| keep(reverse(&w)));
        all.sort_by(|a, b| a.time().total_cmp(&b.time()));
        all
    }

    /// `S T* S`: the translation phase at body heading `h` moves by
    /// `R(−h)·p` at the cost of the cross-section's gauge; `h` ranges over
    /// the vertex directions, the spin kinks `0` and `θ`, and the
    /// stationary points where the gauge's slope balances the spins'.
    fn spin_translate_spin(&self, g: &Pose, keep: &mut impl FnMut(Word)) {
        let (pr, pb) = (g.x.hypot(g.y), g.y.atan2(g.x));
        let mut hs: [f64; 16] = [0.0; 16];
        let mut n = 0;
        for i in 0..4 {
            hs[n] = pb - self.ang[i];
            n += 1;
        }
        hs[n] = 0.0;
        hs[n + 1] = g.theta;
        n += 2;
        // Edge (i, i+1) of the cross-section: facet normal f with ⟨f, v⟩ = 1 at both ends.
        for i in 0..4 {
            let (p, q) = (self.v[i], self.v[(i + 1) % 4]);
            let det = p[0] * q[1] - p[1] * q[0];
            if det.abs() < 1e-300 {
                continue;
            }
            let f = [(q[1] - p[1]) / det, (p[0] - q[0]) / det];
            let (fr, fa) = (f[0].hypot(f[1]), f[1].atan2(f[0]));
            // gauge(R(−h)p) = ⟨R(h)f, p⟩ = fr·pr·cos(fa + h − pb); slope ±2/w.
            let s = 2.0 / (self.w * fr * pr);
            if s <= 1.0 {
                let x = s.asin();
                for z in [x, PI - x, -x, PI + x] {
                    if n < hs.len() {
                        hs[n] = pb - fa + z;
                        n += 1;
                    }
                }
            }
        }
        for &h in &hs[..n] {
            let (sh, ch) = (-h).sin_cos();
            let b = [ch * g.x - sh * g.y, sh * g.x + ch * g.y];
            let Some((i, li, j, lj)) = self.decompose(b) else { continue };
            let mut w = Word::new();
            let (p1, p3) = self.spins(h, g.theta);
            w.push(Letter::Spin(p1.signum()), p1.abs() / self.w);
            w.push(Letter::Trans(i), li);
            w.push(Letter::Trans(j), lj);
            w.push(Letter::Spin(p3.signum()), p3.abs() / self.w);
            keep(w);
        }
    }

    /// Turns `φ1 ≡ h`, `φ3 ≡ θ − φ1` (mod 2π) of least total size. Both are
    /// wrapped before the full turns are tried, so that a turn of `θ` itself
    /// (`h = θ`, tiny goals) stays exact: reducing it to `[0, 2π)` first
    /// would cost it `2π·ε` absolutely, a whole relative digit per decade.
    fn spins(&self, h: f64, theta: f64) -> (f64, f64) {
        let mut best = (f64::INFINITY, 0.0, 0.0);
        let h = wrap_angle(h);
        for p1 in [h, h - TAU, h + TAU] {
            let r = wrap_angle(theta - p1);
            for p3 in [r, r - TAU, r + TAU] {
                let c = p1.abs() + p3.abs();
                if c < best.0 {
                    best = (c, p1, p3);
                }
            }
        }
        (best.1, best.2)
    }

    /// `b = λ_i v_i + λ_j v_j`, `λ ≥ 0`, for the cone of cross-section edge
    /// `(i, j = i + 1)` that holds `b`.
    fn decompose(&self, b: [f64; 2]) -> Option<(usize, f64, usize, f64)> {
        for i in 0..4 {
            let j = (i + 1) % 4;
            let (p, q) = (self.v[i], self.v[j]);
            let det = p[0] * q[1] - p[1] * q[0];
            let li = (b[0] * q[1] - b[1] * q[0]) / det;
            let lj = (p[0] * b[1] - p[1] * b[0]) / det;
            let tol = 1e-14 * (li.abs() + lj.abs());
            if li >= -tol && lj >= -tol {
                // A share within rounding of 0 is 0 (the translation is a vertex).
                let snap = |l: f64| if l <= tol { 0.0 } else { l };
                return Some((i, snap(li), j, snap(lj)));
            }
        }
        None
    }

    /// The half-width `a_v = acos(t/|v|)` of vertex `v`'s window at level `t`.
    fn half(&self, v: usize, t: f64) -> f64 {
        (t / self.len[v]).clamp(-1.0, 1.0).acos()
    }

    /// `(cos, sin)` of the half-width `a_v` at level `t` without its angle:
    /// `(t/|v|, √(1 − (t/|v|)²))`.
    fn half_cs(&self, v: usize, t: f64) -> (f64, f64) {
        let x = (t / self.len[v]).clamp(-1.0, 1.0);
        (x, ((1.0 - x) * (1.0 + x)).sqrt())
    }

    /// The full interior translation time of vertex `v` at level `t`: `2/(w tan a_v)`.
    fn full(&self, v: usize, t: f64) -> f64 {
        let l = self.len[v];
        2.0 * t / (self.w * (l * l - t * t).max(0.0).sqrt())
    }

    /// The level range `(t_lo, t_hi)` in which the gap from `a`'s window to
    /// `b`'s (direction `σ`) exists with no window between, and the angle
    /// `D` between their centres, or `None`.
    fn gap_range(&self, a: usize, b: usize, sigma: f64) -> Option<(f64, f64, f64)> {
        // Window centres (ν = 0) at −α_v.
        let d = (sigma * (self.ang[a] - self.ang[b])).rem_euclid(TAU);
        let mut t_lo = 0.0f64;
        for v in 0..4 {
            if v == a || v == b {
                continue;
            }
            let dv = (sigma * (self.ang[a] - self.ang[v])).rem_euclid(TAU);
            if dv < d {
                t_lo = t_lo.max(self.len[v]);
            }
        }
        let t_hi = self.len[a].min(self.len[b]);
        (t_lo < t_hi && d > 0.0).then_some((t_lo, t_hi, d))
    }

    /// The gap width `G(t) = D − a_a − a_b`.
    fn gap(&self, a: usize, b: usize, d: f64, t: f64) -> f64 {
        d - self.half(a, t) - self.half(b, t)
    }

    /// `T S T` and `S T S T S` (and `T S T S` through [`Octa::tsts`]).
    fn oscillating(&self, g: &Pose, keep: &mut impl FnMut(Word)) {
        let (pr, pb) = (g.x.hypot(g.y), g.y.atan2(g.x));
        for p in &self.pairs {
            let (a, b, sigma, d) = (p.a, p.b, p.sigma, p.d);
            let valid = |t: f64| self.gap(a, b, d, t) >= 0.0;
            // S T S T S: |F(t)| = |p|, F increasing in t.
            let ln_pr = pr.ln();
            let f = |t: f64| self.stsxs_level(a, b, sigma, t).0.ln() - ln_pr;
            if let Some(t) = monotone_root(&p.mono_t, &p.ln_f, ln_pr, f) {
                if valid(t) {
                    let nu = pb - self.stsxs_level(a, b, sigma, t).1;
                    self.word_stsxs(a, b, sigma, d, t, nu, g, keep);
                }
            }
            // T S T: σG(t) ≡ θ, G increasing in t.
            // The turn σθ in [0, 2π), exactly (not rem_euclid's
            // rounding of a tiny θ, which would cost the word 2π·ε).
            let target =
                if sigma * g.theta >= 0.0 { sigma * g.theta } else { sigma * g.theta + TAU };
            let gap = |t: f64| self.gap(a, b, d, t) - target;
            if let Some(t) = monotone_root(&p.mono_t, &p.gap, target, gap) {
                if valid(t) {
                    self.word_tst(a, b, sigma, target, g, keep);
                }
            }
        }
        self.tsts(g, keep);
    }

    /// The `S T S T S` word at level `t`, rotation `ν`.
    #[allow(clippy::too_many_arguments)]
    fn word_stsxs(
        &self,
        a: usize,
        b: usize,
        sigma: f64,
        d: f64,
        t: f64,
        nu: f64,
        g: &Pose,
        keep: &mut impl FnMut(Word),
    ) {
        let gw = self.gap(a, b, d, t);
        let psi_a = nu - self.ang[a] + sigma * self.half(a, t);
        let psi_b = psi_a + sigma * gw;
        // S1 (direction −σ) from 0 to ψ_a; S3 (direction −σ) from ψ_b to θ.
        let t1 = (sigma * (0.0 - psi_a)).rem_euclid(TAU);
        let t3 = (sigma * (psi_b - g.theta)).rem_euclid(TAU);
        let mut w = Word::new();
        w.push(Letter::Spin(-sigma), t1 / self.w);
        w.push(Letter::Trans(a), self.full(a, t));
        w.push(Letter::Spin(sigma), gw / self.w);
        w.push(Letter::Trans(b), self.full(b, t));
        w.push(Letter::Spin(-sigma), t3 / self.w);
        keep(w);
    }

    /// The `T S T` word whose spin turns by `gw` (the gap at its level,
    /// which is the goal's turn: passed exactly rather than recomputed from
    /// the level, whose window half-widths carry `π·ε` absolutely).
    fn word_tst(
        &self,
        a: usize,
        b: usize,
        sigma: f64,
        gw: f64,
        g: &Pose,
        keep: &mut impl FnMut(Word),
    ) {
        // λ_a v_a + λ_b R(θ) v_b = p.
        let (s, c) = g.theta.sin_cos();
        let va = self.v[a];
        let vb = [c * self.v[b][0] - s * self.v[b][1], s * self.v[b][0] + c * self.v[b][1]];
        let det = va[0] * vb[1] - va[1] * vb[0];
        if det.abs() < 1e-300 {
            return;
        }
        let la = (g.x * vb[1] - g.y * vb[0]) / det;
        let lb = (va[0] * g.y - va[1] * g.x) / det;
        if !(la >= 0.0 && lb >= 0.0) {
            return;
        }
        let mut w = Word::new();
        w.push(Letter::Trans(a), la);
        w.push(Letter::Spin(sigma), gw / self.w);
        w.push(Letter::Trans(b), lb);
        keep(w);
    }

    /// `T S T S`: the start on `a`'s gate (partial translation), the second
    /// translation full, the last spin partial; the residual (the goal's
    /// offset from `a`'s direction) is read at the pair's sample levels and
    /// its sign changes searched.
    fn tsts(&self, g: &Pose, keep: &mut impl FnMut(Word)) {
        for p in &self.pairs {
            let (a, b, sigma) = (p.a, p.b, p.sigma);
            let va = self.v[a];
            let rest_at = |l: [f64; 2]| [g.x - l[0], g.y - l[1]];
            let resid_at = |l: [f64; 2]| {
                let r = rest_at(l);
                (va[0] * r[1] - va[1] * r[0]) / self.len[a]
            };
            let resid = |t: f64| resid_at(self.tsts_offset(a, b, sigma, t));
            let mut prev: Option<(f64, f64)> = None;
            for (&t, &l) in p.tsts_t.iter().zip(&p.tsts_l) {
                let r = resid_at(l);
                if let Some((tp, rp)) = prev {
                    if (r > 0.0) != (rp > 0.0) {
                        if let Some(root) = bisect(tp, t, resid) {
                            let rest = rest_at(self.tsts_offset(a, b, sigma, root));
                            self.word_tsts(a, b, sigma, p.d, root, &rest, g, keep);
                        }
                    }
                }
                prev = Some((t, r));
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn word_tsts(
        &self,
        a: usize,
        b: usize,
        sigma: f64,
        d: f64,
        t: f64,
        rest: &[f64; 2],
        g: &Pose,
        keep: &mut impl FnMut(Word),
    ) {
        if self.gap(a, b, d, t) < 0.0 {
            return;
        }
        let va = self.v[a];
        let la = (va[0] * rest[0] + va[1] * rest[1]) / (self.len[a] * self.len[a]);
        if !(la >= 0.0) {
            return;
        }
        let gw = self.gap(a, b, d, t);
        let psi_b = sigma * gw;
        let t3 = (sigma * (psi_b - g.theta)).rem_euclid(TAU);
        let mut w = Word::new();
        w.push(Letter::Trans(a), la);
        w.push(Letter::Spin(sigma), gw / self.w);
        w.push(Letter::Trans(b), self.full(b, t));
        w.push(Letter::Spin(-sigma), t3 / self.w);
        keep(w);
    }
}

/// The reversed word (reached goal inverted): letters in reverse order, each negated.
fn reverse(w: &Word) -> Word {
    let mut out = Word::new();
    for &(l, d) in w.letters[..w.len].iter().rev() {
        let neg = match l {
            Letter::Spin(s) => Letter::Spin(-s),
            Letter::Trans(i) => Letter::Trans((i + 2) % 4),
        };
        out.push(neg, d);
    }
    out
}

/// A root of `f` in `(lo, hi)` when `f` changes sign between the ends
/// (evaluated just inside them): the Illinois variant of regula falsi,
/// which keeps the bracket of bisection and converges superlinearly on the
/// smooth level functions here (a dozen steps instead of bisection's 53 to
/// full precision), falling back to a bisection step whenever the secant
/// point leaves the bracket or stalls; at most [`BISECTIONS`] steps.
fn bisect(lo: f64, hi: f64, f: impl Fn(f64) -> f64) -> Option<f64> {
    let (a, b) = bisect_ends(lo, hi);
    illinois(a, f(a), b, f(b), f)
}

/// The points just inside `(lo, hi)` where [`bisect`] starts.
fn bisect_ends(lo: f64, hi: f64) -> (f64, f64) {
    (lo + (hi - lo) * 1e-14 + 1e-300, hi - (hi - lo) * 1e-14)
}

/// The root of the increasing `f(t) = F(t) − target` whose `F` is
/// tabulated (`values` at the levels `ts`, the ends [`bisect`]'s own): none
/// when `target` is outside the table's range (as [`bisect`] decides it),
/// otherwise [`illinois`] in the lattice interval that brackets it.
fn monotone_root(
    ts: &[f64; LEVEL_SAMPLES + 1],
    values: &[f64; LEVEL_SAMPLES + 1],
    target: f64,
    f: impl Fn(f64) -> f64,
) -> Option<f64> {
    let (lo, hi) = (values[0] - target, values[LEVEL_SAMPLES] - target);
    if !(lo.is_finite() && hi.is_finite()) || (lo > 0.0) == (hi > 0.0) {
        return None;
    }
    // The first sample above the target (values increase; `hi > 0` here).
    let k = values.partition_point(|&v| !(v - target > 0.0)).clamp(1, LEVEL_SAMPLES);
    let (fa, fb) = (values[k - 1] - target, values[k] - target);
    if (fa > 0.0) == (fb > 0.0) {
        // Not monotone after all (rounding at a flat end): search it all.
        return illinois(ts[0], lo, ts[LEVEL_SAMPLES], hi, f);
    }
    illinois(ts[k - 1], fa, ts[k], fb, f)
}

/// The Illinois regula falsi of [`bisect`] from the bracket `(a, b)` with
/// the values `fa`, `fb` there; `None` unless they are finite and differ in
/// sign.
fn illinois(
    mut a: f64,
    mut fa: f64,
    mut b: f64,
    mut fb: f64,
    f: impl Fn(f64) -> f64,
) -> Option<f64> {
    if !(fa.is_finite() && fb.is_finite()) || (fa > 0.0) == (fb > 0.0) {
        return None;
    }
    // Which end moved last (Illinois: halve the other end's value when the
    // same end moves twice).
    let mut side = 0i8;
    for _ in 0..BISECTIONS {
        let mut m = (a * fb - b * fa) / (fb - fa);
        if !(m > a && m < b) {
            m = 0.5 * (a + b);
        }
        if m <= a || m >= b || b - a <= 4.0 * f64::EPSILON * a.abs().max(b.abs()) {
            break;
        }
        let fm = f(m);
        if fm == 0.0 {
            return Some(m);
        }
        if (fm > 0.0) == (fa > 0.0) {
            (a, fa) = (m, fm);
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            (b, fb) = (m, fm);
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
    }
    Some(if fa.abs() < fb.abs() { a } else { b })
}

/// Wrapped heading of a word's end (for tests).
#[must_use]
pub fn word_heading(o: &Octa, w: &Word) -> f64 {
    let mut h = 0.0;
    for &(l, d) in &w.letters[..w.len] {
        if let Letter::Spin(s) = l {
            h += s * o.w * d;
        }
    }
    wrap_angle(h)
}
