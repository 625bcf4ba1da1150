//! The costate that certifies a trajectory of any layout as an extremal of
//! the maximum principle (docs/MATH.md §11.2).
//!
//! Along a trajectory from the identity the world-frame costate of the
//! position `μ` is constant and that of the heading is
//! `λ_θ(t) = λ_θ(0) + μ × p(t)`, so the Hamiltonian of segment `k` at time `t`,
//! `H = ⟨μ, R(ψ(t)) u_k⟩ + λ_θ(t)·ω_k`, is *linear* in `c = (μ_x, μ_y, λ_θ(0))`
//! (and constant along the segment, for any `c`).
//! Requiring `H = 1` on every segment gives a linear system; its
//! least-squares solution is the candidate costate, and the trajectory is
//! certified when every segment's twist is a support point of `P` for the
//! body costate `η(t) = (R(−ψ)μ, λ_θ(t))` all along it.

use crate::layout::Layout;
use crate::model::{wrap_angle, Pose, Segment, Twist};
use crate::trajectory::SwitchingLine;

/// Samples per segment (besides its ends) at which the support condition is checked.
pub const CHECK_SAMPLES: usize = 16;
/// Segments shorter than this fraction of the trajectory (the rounding of
/// its total) are left out of the costate's equations. A segment's row does
/// not depend on its duration, so even the `O(|p|)` pushes of a nearly pure
/// rotation (1e-12 of the turn) count; they are all checked.
pub const NEGLIGIBLE: f64 = 1e-15;
/// A costate whose position part is below this (relative to `|λ_θ|`) is the
/// spin's "line at infinity": no switching line.
pub const LINE_AT_INFINITY: f64 = 1e-12;

/// A trajectory's costate and how well it certifies it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Certificate {
    /// The world-frame costate of the position, `μ` (constant).
    pub mu: [f64; 2],
    /// The heading costate at the start, `λ_θ(0)`.
    pub lambda_theta: f64,
    /// The largest violation found, over the checked times, of
    /// `h_P(η) = ⟨η, ξ_k⟩ = 1` (0 for an exact extremal).
    pub gap: f64,
}

impl Certificate {
    /// The switching line `(θ0, y0)` of docs/MATH.md §4 and §11.2 (the line
    /// where `λ_θ` vanishes, its direction opposite `μ`); `None` for a spin's
    /// costate (`μ = 0`).
    #[must_use]
    pub fn line(&self) -> Option<SwitchingLine> {
        let k = self.mu[0].hypot(self.mu[1]);
        if !(k > LINE_AT_INFINITY * self.lambda_theta.abs()) {
            return None;
        }
        let nu = self.mu[1].atan2(self.mu[0]);
        Some(SwitchingLine {
            theta0: wrap_angle(std::f64::consts::PI - nu),
            y0: -self.lambda_theta / k,
        })
    }

    /// The costate of a switching line (inverse of [`Certificate::line`]),
    /// with normalisation `k = |μ|` (so that `H = 1`, `k = 1/h_P` at the start).
    #[must_use]
    pub fn from_line(layout: &Layout, line: &SwitchingLine) -> Certificate {
        let (s, c) = line.theta0.sin_cos();
        // η at the start, unnormalised: (−cos θ0, sin θ0, −y0).
        let (h, _) = layout.support(&[-c, s, -line.y0]);
        let k = 1.0 / h;
        // μ in the start frame = R(−θ0)·(−k, 0).
        Certificate { mu: [-k * c, k * s], lambda_theta: -k * line.y0, gap: 0.0 }
    }
}

/// The poses at the start of each segment of `segs` (from the identity) and the end.
fn frames(segs: &[Segment]) -> Vec<Pose> {
    let mut out = Vec::with_capacity(segs.len() + 1);
    let mut p = Pose::IDENTITY;
    out.push(p);
    for s in segs {
        p = p.compose(&s.twist().exp(s.duration()));
        out.push(p);
    }
    out
}

/// `H`'s coefficients in `c = (μ_x, μ_y, λ_θ(0))` for twist `t` at pose `f`
/// (the same at every pose along a segment of `t`).
#[must_use]
pub fn h_row(t: &Twist, f: &Pose) -> [f64; 3] {
    let (s, c) = f.theta.sin_cos();
    let (wx, wy) = (c * t.ux - s * t.uy, s * t.ux + c * t.uy);
    [wx + t.omega * f.y, wy - t.omega * f.x, t.omega]
}

/// The body costate `η` at pose `f` for costate `c`.
fn eta(c: &[f64; 3], f: &Pose) -> [f64; 3] {
    let (s, co) = f.theta.sin_cos();
    let lt = c[2] + c[0] * f.y - c[1] * f.x;
    [co * c[0] + s * c[1], -s * c[0] + co * c[1], lt]
}

/// The costate that certifies `segs` (a trajectory from the identity) on
/// `layout`, by least squares on `H = 1` along every segment, and the
/// largest violation of the support condition found (docs/MATH.md §11.2).
///
/// `H` is constant along a constant-control segment for any costate, so each
/// segment gives one row `r_k` with `H_k = r_k·c`; an extremal's rows lie on
/// the plane `r·c = 1`. The least squares is solved by a singular value
/// decomposition of the rows themselves (not the normal equations, whose
/// squared condition number cost `λ_θ` its sixth digit on a spin–translation–spin
/// word whose translation lasts 2e-9); directions the rows do not determine
/// (below [`RANK_REL`] of the largest singular value) are left at zero, the
/// least-norm costate.
#[must_use]
pub fn certificate(layout: &Layout, segs: &[Segment]) -> Certificate {
    let fr = frames(segs);
    let total: f64 = segs.iter().map(|s| s.duration()).sum();
    // A segment of no duration fixes nothing (its control may be any point
    // of the face it touches); it is still checked below.
    let rows: Vec<[f64; 3]> = segs
        .iter()
        .zip(&fr)
        .filter(|(s, _)| s.duration() >= NEGLIGIBLE * total)
        .map(|(s, f)| h_row(&s.twist(), f))
        .collect();
    let (mut c, null) = svd_ones(&rows);
    if segs.iter().all(|s| s.twist().omega == 0.0) {
        // Translations only: H fixes μ but not λ_θ(0); centre
        // λ_θ(t) = λ_θ(0) + μ × p(t) between the spins' bounds.
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for f in &fr {
            let m = c[0] * f.y - c[1] * f.x;
            lo = lo.min(m);
            hi = hi.max(m);
        }
        c[2] = -0.5 * (lo + hi);
    }
    let mut gap = support_gap(layout, segs, &c);
    if gap > FREE_SEARCH_GAP && !null.is_empty() {
        (c, gap) = best_in_null_space(layout, segs, &fr, c, gap, &null);
    }
    Certificate { mu: [c[0], c[1]], lambda_theta: c[2], gap }
}

/// A least-norm costate whose gap exceeds this is improved over the
/// directions the rows leave free ([`best_in_null_space`]).
const FREE_SEARCH_GAP: f64 = 1e-13;
/// Golden-section steps per free direction (the bracket shrinks by 0.618
/// each: to 1e-13 of the span).
const GOLDEN_STEPS: usize = 64;

/// The least of the convex `f` over `[−span, span]` by golden sections:
/// `(where, value)`.
fn golden(span: f64, f: impl Fn(f64) -> f64) -> (f64, f64) {
    let (mut a, mut b) = (-span, span);
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (b - r * (b - a), a + r * (b - a));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..GOLDEN_STEPS {
        if f1 <= f2 {
            b = x2;
            (x2, f2) = (x1, f1);
            x1 = b - r * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            (x1, f1) = (x2, f2);
            x2 = a + r * (b - a);
            f2 = f(x2);
        }
    }
    if f1 <= f2 {
        (x1, f1)
    } else {
        (x2, f2)
    }
}

/// The costate minimising the support gap over `c + span(null)`.
///
/// `H = 1` holds on that whole set; the support condition says that each
/// segment's twist `ξ` maximises `⟨η, ·⟩` over `P`, i.e. `⟨η, V − ξ⟩ ≤ 0`
/// for every vertex `V`, linear in the costate (`η` is linear in `c`), so
/// the gap is a convex function on the set and golden-section searches
/// (nested for two free directions) find its least value. A two-segment word has
/// one free direction (a spin and a translation certify with a family of
/// costates of which the least-norm one need not be one), a lone segment two.
fn best_in_null_space(
    layout: &Layout,
    segs: &[Segment],
    fr: &[Pose],
    mut c: [f64; 3],
    mut gap: f64,
    null: &[[f64; 3]],
) -> ([f64; 3], f64) {
    // An extremal's costate has |η| ≤ h_P(η)/r = 1/r, r = 1/max|m_i| the
    // inradius of P; λ_θ(0) differs from λ_θ(t) by |μ||p(t)|.
    let m = layout.rows_of_m().iter().map(|m| (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt());
    let reach = fr.iter().map(|f| f.x.hypot(f.y)).fold(0.0, f64::max);
    let span = 2.0 * (1.0 + reach) * m.fold(0.0, f64::max) + c.iter().map(|x| x.abs()).sum::<f64>();
    let f = |x: &[f64; 3]| support_gap(layout, segs, x);
    let along = |base: [f64; 3], n: [f64; 3], f: &dyn Fn(&[f64; 3]) -> f64| {
        golden(span, |s| f(&[base[0] + s * n[0], base[1] + s * n[1], base[2] + s * n[2]]))
    };
    let best = match null {
        [n] => {
            let (s, g) = along(c, *n, &f);
            ([c[0] + s * n[0], c[1] + s * n[1], c[2] + s * n[2]], g)
        }
        // Nested: the least gap along the inner direction is convex along
        // the outer one (a partial minimum of a convex function).
        [n, m, ..] => {
            let inner = |x: &[f64; 3]| along(*x, *m, &f).1;
            let (s, _) = along(c, *n, &inner);
            let x = [c[0] + s * n[0], c[1] + s * n[1], c[2] + s * n[2]];
            let (r, g) = along(x, *m, &f);
            ([x[0] + r * m[0], x[1] + r * m[1], x[2] + r * m[2]], g)
        }
        [] => (c, gap),
    };
    if best.1 < gap {
        (c, gap) = best;
    }
    (c, gap)
}

/// Singular values below this fraction of the largest are the rows' null
/// space in [`least_squares_ones`].
pub const RANK_REL: f64 = 1e-13;
/// Sweeps of the one-sided Jacobi rotations, at most (3 columns converge in a few).
const JACOBI_SWEEPS: usize = 30;

/// The least-norm least-squares solution `c` of `r_k·c = 1` over `rows`,
/// by a one-sided Jacobi SVD of the `n×3` matrix of rows.
#[must_use]
pub fn least_squares_ones(rows: &[[f64; 3]]) -> [f64; 3] {
    svd_ones(rows).0
}

/// Rows held on the stack by [`svd_ones`] (longer inputs go to the heap).
const STACK_ROWS: usize = 32;

/// [`least_squares_ones`] and the unit directions the rows do not determine
/// (their null space, below [`RANK_REL`] of the largest singular value),
/// from one decomposition.
fn svd_ones(rows: &[[f64; 3]]) -> ([f64; 3], Vec<[f64; 3]>) {
    let mut stack = [[0.0; 3]; STACK_ROWS];
    let mut heap = Vec::new();
    let a: &mut [[f64; 3]] = if rows.len() <= STACK_ROWS {
        stack[..rows.len()].copy_from_slice(rows);
        &mut stack[..rows.len()]
    } else {
        heap.extend_from_slice(rows);
        &mut heap
    };
    svd_ones_in(a)
}

/// [`svd_ones`] on a copy of the rows (A, n×3), rotated in place: its
/// columns become `U·Σ`.
fn svd_ones_in(a: &mut [[f64; 3]]) -> ([f64; 3], Vec<[f64; 3]>) {
    // The accumulated right rotations V.
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let dot = |a: &[[f64; 3]], p: usize, q: usize| a.iter().map(|r| r[p] * r[q]).sum::<f64>();
    for _ in 0..JACOBI_SWEEPS {
        let mut rotated = false;
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            // The three sums in one pass over the rows, each in row order
            // from −0 as `Iterator::sum` adds (the same values as three
            // passes).
            let (mut alpha, mut beta, mut gamma) = (-0.0, -0.0, -0.0);
            for r in a.iter() {
                alpha += r[p] * r[p];
                beta += r[q] * r[q];
                gamma += r[p] * r[q];
            }
            if gamma == 0.0 || gamma.abs() <= f64::EPSILON * (alpha * beta).sqrt() {
                continue;
            }
            rotated = true;
            let zeta = (beta - alpha) / (2.0 * gamma);
            // √(ζ² + 1) without hypot's cost; |ζ| this large is 1/(2|ζ|).
            let t = if zeta.abs() < 1e150 {
                zeta.signum() / (zeta.abs() + (zeta * zeta + 1.0).sqrt())
            } else {
                0.5 / zeta
            };
            let cs = 1.0 / (t * t + 1.0).sqrt();
            let sn = cs * t;
            for r in a.iter_mut() {
                let (x, y) = (r[p], r[q]);
                r[p] = cs * x - sn * y;
                r[q] = sn * x + cs * y;
            }
            for row in &mut v {
                let (x, y) = (row[p], row[q]);
                row[p] = cs * x - sn * y;
                row[q] = sn * x + cs * y;
            }
        }
        if !rotated {
            break;
        }
    }
    let sigma = [0, 1, 2].map(|j| dot(a, j, j).sqrt());
    let smax = sigma.iter().copied().fold(0.0, f64::max);
    let mut x = [0.0; 3];
    let mut null = Vec::new();
    for j in 0..3 {
        if !(sigma[j] > RANK_REL * smax) {
            null.push([v[0][j], v[1][j], v[2][j]]);
            continue;
        }
        // u_j·1 / σ_j, along v_j.
        let w = a.iter().map(|r| r[j]).sum::<f64>() / (sigma[j] * sigma[j]);
        for (i, xi) in x.iter_mut().enumerate() {
            *xi += v[i][j] * w;
        }
    }
    (x, null)
}

/// The largest violation of `h_P(η) = ⟨η, ξ_k⟩ = 1` over each segment's ends
/// and [`CHECK_SAMPLES`] interior times, for costate `c`.
#[must_use]
pub fn support_gap(layout: &Layout, segs: &[Segment], c: &[f64; 3]) -> f64 {
    let fr = frames(segs);
    let mut worst = 0.0f64;
    for (k, s) in segs.iter().enumerate() {
        let tw = s.twist();
        for q in 0..=CHECK_SAMPLES + 1 {
            let f = fr[k].compose(&tw.exp(s.duration() * q as f64 / (CHECK_SAMPLES + 1) as f64));
            let e = eta(c, &f);
            let h = e[0] * tw.ux + e[1] * tw.uy + e[2] * tw.omega;
            let (sup, _) = layout.support(&e);
            worst = worst.max((sup - h).abs()).max((h - 1.0).abs());
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A spin–translation–spin word of the X drive whose translation lasts
    /// 2.4e-9 (the optimum next to a pure rotation): the normal equations
    /// put `λ_θ` 3e-6 off and the certificate failed; the SVD holds it.
    #[test]
    fn short_translation_between_spins_is_certified() {
        let x = Layout::xdrive();
        let seg = |ux: f64, w: f64, d: f64| {
            crate::solver::layouts::segment(&x, Twist { ux, uy: 0.0, omega: w }, d)
        };
        let segs = [
            seg(0.0, 1.0, 1.220543585312948e-1),
            seg(2f64.sqrt(), 0.0, 2.439674890468583e-9),
            seg(0.0, 1.0, 1.632219568121113e-1),
        ];
        let c = certificate(&x, &segs);
        assert!(c.gap < 1e-12, "{c:?}");
        assert!((c.lambda_theta - 1.0).abs() < 1e-12, "{c:?}");
    }

    /// Exact solutions, least-squares ones and the null space's least norm.
    #[test]
    fn least_squares_of_ones() {
        let x = least_squares_ones(&[[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 4.0]]);
        assert_eq!(x, [1.0, 0.5, 0.25]);
        // Two rows only: the third direction is free and left at 0.
        let x = least_squares_ones(&[[1.0, 1.0, 0.0], [1.0, -1.0, 0.0]]);
        assert!((x[0] - 1.0).abs() < 1e-15 && x[1].abs() < 1e-15 && x[2] == 0.0, "{x:?}");
        // Inconsistent rows: the mean.
        let x = least_squares_ones(&[
            [1.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ]);
        assert!((x[0] - 0.6).abs() < 1e-15, "{x:?}");
    }
}
