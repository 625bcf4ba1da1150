//! A word of constant controls solved in its durations as an *extremal*
//! (docs/MATH.md §11.2): the goal's three equations and the consistency of
//! the costate, `r_k·c = 1` for one `c` over every segment's row `r_k`
//! (`n − 3` conditions for `n` segments), so that `n` durations meet `n`
//! equations. It is the general layouts' counterpart of the kiwi's words,
//! whose condition is the collinearity of the switching points (§7 item 7).

use super::costate::least_squares_ones;
use crate::layout::Layout;
use crate::model::{goal_size, wrap_angle, Pose, Twist};

/// Longest word solved.
pub const MAX_WORD: usize = 8;
/// Levenberg–Marquardt iterations, at most.
const ITERS: usize = 40;
/// Converged when the goal's residual is below this (relative to its size)…
const GOAL_TOL: f64 = 1e-14;
/// … and the costate's below this.
const COSTATE_TOL: f64 = 1e-13;
/// Accepted when the goal is met within this (relative): the layouts' polish
/// finishes it.
const ACCEPT: f64 = 1e-9;
/// Difference step of the Jacobian where the costate rows are too close to
/// rank-deficient for [`jacobian`], relative to the duration …
const STEP: f64 = 1e-7;
/// … or to this fraction of the position's scale, if larger.
const STEP_FLOOR: f64 = 1e-3;
/// The position's scale is at least this fraction of the goal's size.
const POSITION_FLOOR: f64 = 1e-15;

/// Residuals of a word: the goal's three, then one per segment (four or more).
const MAX_RESIDUALS: usize = MAX_WORD + 3;

/// The poses at the start of each segment of a word and its end, each
/// segment's costate row ([`super::costate::h_row`]) and their least-squares costate (four
/// segments or more): what [`residual`] computes, kept so that a change of
/// duration `j` recomputes only from segment `j` on, and for the Jacobian.
#[derive(Clone, Copy)]
struct Chain {
    frames: [Pose; MAX_WORD + 1],
    /// `θ.sin_cos()` of each segment's start frame.
    trig: [(f64, f64); MAX_WORD],
    rows: [[f64; 3]; MAX_WORD],
    costate: [f64; 3],
}

impl Chain {
    const EMPTY: Chain = Chain {
        frames: [Pose::IDENTITY; MAX_WORD + 1],
        trig: [(0.0, 1.0); MAX_WORD],
        rows: [[0.0; 3]; MAX_WORD],
        costate: [0.0; 3],
    };
}

/// The residuals of durations `t` into `out` (their count returned): the
/// goal's (its position relative to `scale[0]`, its heading relative to
/// `scale[1]`) then, for four segments or more, the costate's `r_k·c − 1`.
/// `chain` holds the frames and rows of segments before `from` (unchanged
/// durations) and is completed from there.
fn residual(
    tw: &[Twist],
    t: &[f64],
    g: &Pose,
    scale: [f64; 2],
    chain: &mut Chain,
    from: usize,
    out: &mut [f64; MAX_RESIDUALS],
) -> usize {
    let n = tw.len();
    let mut p = chain.frames[from];
    for k in from..n {
        // `h_row` and `Pose::compose` (their formulas, bit for bit) on one
        // sine and cosine of the frame's heading.
        let (s, c) = p.theta.sin_cos();
        let v = &tw[k];
        let (wx, wy) = (c * v.ux - s * v.uy, s * v.ux + c * v.uy);
        chain.trig[k] = (s, c);
        chain.rows[k] = [wx + v.omega * p.y, wy - v.omega * p.x, v.omega];
        let o = v.exp(t[k]);
        p = Pose {
            x: p.x + c * o.x - s * o.y,
            y: p.y + s * o.x + c * o.y,
            theta: p.theta + o.theta,
        };
        chain.frames[k + 1] = p;
    }
    out[0] = (p.x - g.x) / scale[0];
    out[1] = (p.y - g.y) / scale[0];
    out[2] = wrap_angle(p.theta - g.theta) / scale[1];
    if n > 3 {
        let rows = &chain.rows[..n];
        let c = least_squares_ones(rows);
        chain.costate = c;
        for (o, r) in out[3..3 + n].iter_mut().zip(rows) {
            *o = r[0] * c[0] + r[1] * c[1] + r[2] * c[2] - 1.0;
        }
        n + 3
    } else {
        3
    }
}

/// The normal matrix `RᵀR` of the costate rows counts as invertible for
/// [`jacobian`] when its determinant is above this fraction of its trace
/// cubed (then its condition number is below the inverse, far from the
/// rank cut of [`least_squares_ones`], whose costate is then `(RᵀR)⁻¹Rᵀ1`).
const NORMAL_DET_REL: f64 = 1e-10;

/// The Jacobian of [`residual`] at the durations whose frames, rows and
/// costate `chain` holds (`r` its residuals, `m` their count) into `jac`
/// (row-major, `n` columns); `false` when the costate rows are too close to
/// rank-deficient for it (the caller differences instead).
///
/// A longer segment `j` moves every later frame by the left action of its
/// twist carried to the end of the segment: a point `p` moves at
/// `R(θ_{j+1}) u_j + ω_j J (p − p_{j+1})` (`J` the quarter turn) and turns
/// at `ω_j`. That gives the goal's columns and each later row's change
/// `dr_k` (the row is linear in the frame's position and rotates with its
/// heading); the costate `c = (RᵀR)⁻¹Rᵀ1` changes by
/// `dc = −(RᵀR)⁻¹(dRᵀρ + Rᵀ dR c)` (`ρ = Rc − 1`, the costate residuals),
/// and `ρ` by `dR c + R dc`.
fn jacobian(
    tw: &[Twist],
    chain: &Chain,
    r: &[f64; MAX_RESIDUALS],
    m: usize,
    scale: [f64; 2],
    jac: &mut [f64; MAX_RESIDUALS * MAX_WORD],
) -> bool {
    let n = tw.len();
    let rows = &chain.rows[..n];
    let mut normal = [[0.0; 3]; 3];
    if n > 3 {
        for row in rows {
            for a in 0..3 {
                for b in 0..3 {
                    normal[a][b] += row[a] * row[b];
                }
            }
        }
        let trace = normal[0][0] + normal[1][1] + normal[2][2];
        let det = normal[0][0] * (normal[1][1] * normal[2][2] - normal[1][2] * normal[2][1])
            - normal[0][1] * (normal[1][0] * normal[2][2] - normal[1][2] * normal[2][0])
            + normal[0][2] * (normal[1][0] * normal[2][1] - normal[1][1] * normal[2][0]);
        if !(det > NORMAL_DET_REL * trace * trace * trace) {
            return false;
        }
    }
    let c = chain.costate;
    let end = [chain.frames[n].x, chain.frames[n].y];
    let end_trig = chain.frames[n].theta.sin_cos();
    for j in 0..n {
        let f = chain.frames[j + 1];
        let (s, co) = if j + 1 < n { chain.trig[j + 1] } else { end_trig };
        let (w, om) = ([co * tw[j].ux - s * tw[j].uy, s * tw[j].ux + co * tw[j].uy], tw[j].omega);
        let vel = |p: [f64; 2]| [w[0] - om * (p[1] - f.y), w[1] + om * (p[0] - f.x)];
        let ve = vel(end);
        jac[j] = ve[0] / scale[0];
        jac[n + j] = ve[1] / scale[0];
        jac[2 * n + j] = om / scale[1];
        if n <= 3 {
            continue;
        }
        let mut dr = [[0.0; 3]; MAX_WORD];
        for k in j + 1..n {
            let fk = chain.frames[k];
            let dp = vel([fk.x, fk.y]);
            let (sk, ck) = chain.trig[k];
            let wk = [ck * tw[k].ux - sk * tw[k].uy, sk * tw[k].ux + ck * tw[k].uy];
            dr[k] = [-wk[1] * om + tw[k].omega * dp[1], wk[0] * om - tw[k].omega * dp[0], 0.0];
        }
        let mut rhs = [0.0; 3];
        for k in j + 1..n {
            let drc = dr[k][0] * c[0] + dr[k][1] * c[1] + dr[k][2] * c[2];
            for a in 0..3 {
                rhs[a] -= dr[k][a] * r[3 + k] + rows[k][a] * drc;
            }
        }
        let Some(dc) = crate::solver::newton::solve3(normal, rhs) else { return false };
        for k in 0..n {
            let drc = dr[k][0] * c[0] + dr[k][1] * c[1] + dr[k][2] * c[2];
            jac[(3 + k) * n + j] =
                drc + rows[k][0] * dc[0] + rows[k][1] * dc[1] + rows[k][2] * dc[2];
        }
    }
    debug_assert_eq!(m, if n > 3 { n + 3 } else { 3 });
    true
}

fn norm2(r: &[f64]) -> f64 {
    r.iter().map(|x| x * x).sum()
}

/// The durations, from `t0`, with which the word of twists `tw` reaches `g`
/// as an extremal (every segment's `H` one constant), or `None` when damped
/// Newton does not get there. Durations stay non-negative; a word whose
/// segment shrinks to 0 is returned as it is (the certificate decides).
#[must_use]
pub fn solve_extremal(tw: &[Twist], t0: &[f64], g: &Pose) -> Option<Vec<f64>> {
    let n = tw.len();
    if n == 0 || n > MAX_WORD || t0.len() != n {
        return None;
    }
    let size = goal_size(g);
    if !(size > 0.0) {
        return None;
    }
    // The position is held relative to its own size: next to a pure
    // rotation it is far below the heading, and the pushes that reach it
    // are the word's structure.
    let scale = [g.x.hypot(g.y).clamp(POSITION_FLOOR * size, size), size];
    let mut t = [0.0; MAX_WORD];
    for (x, &d) in t.iter_mut().zip(t0) {
        *x = d.max(0.0);
    }
    let (mut r, mut rp) = ([0.0; MAX_RESIDUALS], [0.0; MAX_RESIDUALS]);
    let (mut chain, mut scratch) = (Chain::EMPTY, Chain::EMPTY);
    let m = residual(tw, &t[..n], g, scale, &mut chain, 0, &mut r);
    let mut cost = norm2(&r[..m]);
    let mut jac = [0.0; MAX_RESIDUALS * MAX_WORD];
    let mut mu = 1e-6;
    let converged = |r: &[f64]| {
        r[..3].iter().all(|x| x.abs() < GOAL_TOL) && r[3..m].iter().all(|x| x.abs() < COSTATE_TOL)
    };
    for _ in 0..ITERS {
        if converged(&r) {
            break;
        }
        // The costate rows' own Jacobian, or differences where they are
        // too close to rank-deficient for it.
        if !jacobian(tw, &chain, &r, m, scale, &mut jac) {
            for j in 0..n {
                let h = STEP * t[j].max(STEP_FLOOR * scale[0]);
                let mut tj = t;
                tj[j] += h;
                scratch = chain;
                residual(tw, &tj[..n], g, scale, &mut scratch, j, &mut rp);
                for i in 0..m {
                    jac[i * n + j] = (rp[i] - r[i]) / h;
                }
            }
        }
        let mut jtj = [0.0; MAX_WORD * MAX_WORD];
        let mut jtr = [0.0; MAX_WORD];
        for a in 0..n {
            for b in 0..n {
                jtj[a * n + b] = (0..m).map(|i| jac[i * n + a] * jac[i * n + b]).sum();
            }
            jtr[a] = -(0..m).map(|i| jac[i * n + a] * r[i]).sum::<f64>();
        }
        let mut stepped = false;
        for _ in 0..10 {
            let mut a = jtj;
            for k in 0..n {
                a[k * n + k] += mu * (jtj[k * n + k] + 1e-30);
            }
            let mut b = jtr;
            let Some(d) = crate::solver::words::solve_dense(&mut a[..n * n], &mut b[..n], n) else {
                mu *= 10.0;
                continue;
            };
            let mut tn = [0.0; MAX_WORD];
            for k in 0..n {
                tn[k] = (t[k] + d[k]).max(0.0);
            }
            residual(tw, &tn[..n], g, scale, &mut scratch, 0, &mut rp);
            let c = norm2(&rp[..m]);
            if c < cost {
                t = tn;
                chain = scratch;
                std::mem::swap(&mut r, &mut rp);
                cost = c;
                mu = (mu * 0.2).max(1e-12);
                stepped = true;
                break;
            }
            mu *= 10.0;
        }
        if !stepped || t[..n].iter().any(|x| !x.is_finite()) {
            break;
        }
    }
    (r[..3].iter().all(|x| x.abs() < ACCEPT)).then(|| t[..n].to_vec())
}

/// Starting durations of the short-word search, as fractions of its bound:
/// even, and weighted to each end and to the middle.
const SPLITS: [[f64; 3]; 4] =
    [[0.34, 0.33, 0.33], [0.05, 0.6, 0.35], [0.35, 0.6, 0.05], [0.05, 0.9, 0.05]];

/// Every word of two or three controls — the vertices of `P` and the
/// singular translations, consecutive ones on a common facet — solved for
/// goal `g` from four starting splits of `bound` (the time to beat): the words that
/// reach `g`, as twists and durations. The last resort of the general
/// solver when its answer does not certify (docs/MATH.md §11.5): on goals
/// far from the start a spin and two opposite off-centre rotations can beat
/// the search's spin–rotation–spin by several per cent.
#[must_use]
pub fn short_words(layout: &Layout, g: &Pose, bound: f64) -> Vec<(Vec<Twist>, Vec<f64>)> {
    let mut ctl: Vec<Twist> =
        layout.vertices().iter().map(|q| Twist { ux: q[0], uy: q[1], omega: q[2] }).collect();
    ctl.extend(layout.translations().iter().map(|t| Twist { ux: t.u[0], uy: t.u[1], omega: 0.0 }));
    let on = |t: &Twist, m: &[f64; 3]| m[0] * t.ux + m[1] * t.uy + m[2] * t.omega;
    let adjacent = |a: &Twist, b: &Twist| {
        layout.rows_of_m().iter().any(|m| {
            let (x, y) = (on(a, m), on(b, m));
            ((x - 1.0).abs() < FACET_TOL && (y - 1.0).abs() < FACET_TOL)
                || ((x + 1.0).abs() < FACET_TOL && (y + 1.0).abs() < FACET_TOL)
        })
    };
    let n = ctl.len();
    let mut out = Vec::new();
    let mut try_word = |idx: &[usize]| {
        let tw: Vec<Twist> = idx.iter().map(|&i| ctl[i]).collect();
        if lower_bound(&tw, g) >= bound {
            return;
        }
        for split in SPLITS {
            let t0: Vec<f64> = split[..idx.len()].iter().map(|f| f * bound).collect();
            if let Some(t) = solve_extremal(&tw, &t0, g) {
                out.push((tw.clone(), t));
            }
        }
    };
    for a in 0..n {
        for b in (0..n).filter(|&b| b != a && adjacent(&ctl[a], &ctl[b])) {
            try_word(&[a, b]);
            for c in (0..n).filter(|&c| c != b && adjacent(&ctl[b], &ctl[c])) {
                try_word(&[a, b, c]);
            }
        }
    }
    out
}

/// Every walk of four vertices along edges of `P` (where regular extremals
/// switch, docs/MATH.md §11.2) solved for goal `g` as an extremal, from the
/// durations of `answer` (twists and durations) aligned to the word where
/// its letters appear in order, new letters at a small fraction of its
/// time, and from an even split: the words that reach `g`. The general
/// solver's rescue, with [`short_words`], of an answer that does not
/// certify: on goals of omniwheels at 60°/135°/225°/300° the optimum is
/// `S V S V'`, `V S V' S` or `S V V' S` where the search returned `S V S`.
#[must_use]
pub fn four_vertex_words(
    layout: &Layout,
    g: &Pose,
    answer: &[(Twist, f64)],
) -> Vec<(Vec<Twist>, Vec<f64>)> {
    let v: Vec<Twist> =
        layout.vertices().iter().map(|q| Twist { ux: q[0], uy: q[1], omega: q[2] }).collect();
    let n = v.len();
    let mut nbr = vec![Vec::new(); n];
    for &[a, b] in layout.edges() {
        nbr[a].push(b);
        nbr[b].push(a);
    }
    let total: f64 = answer.iter().map(|a| a.1).sum();
    let tol = 1e-12 * layout.size().max(1.0);
    let same = |a: &Twist, b: &Twist| {
        (a.ux - b.ux).abs() + (a.uy - b.uy).abs() + (a.omega - b.omega).abs() < tol
    };
    let mut out = Vec::new();
    for a in 0..n {
        for &b in &nbr[a] {
            for &c in &nbr[b] {
                for &d in &nbr[c] {
                    let tw = [v[a], v[b], v[c], v[d]];
                    if lower_bound(&tw, g) >= total {
                        continue;
                    }
                    // The answer's durations where its letters match in
                    // order (`None` for the new letters).
                    let mut aligned = [None; 4];
                    let mut k = 0;
                    let mut matched = 0;
                    for (t, dur) in answer {
                        while k < 4 && !same(&tw[k], t) {
                            k += 1;
                        }
                        if k < 4 {
                            aligned[k] = Some(*dur);
                            matched += 1;
                            k += 1;
                        }
                    }
                    let with_new = |f: f64| aligned.map(|x| x.unwrap_or(f * total));
                    let even = [0.25 * total; 4];
                    let mut seeds = vec![even];
                    if matched >= 2 {
                        seeds.extend(NEW_LETTER.map(with_new));
                    }
                    for t0 in &seeds {
                        if let Some(t) = solve_extremal(&tw, t0, g) {
                            out.push((tw.to_vec(), t));
                        }
                    }
                }
            }
        }
    }
    out
}

/// A letter of a four-vertex word that the answer lacks starts at these
/// fractions of the answer's time: a short push, and one that only tips
/// the costate (next to a pure rotation the optimum's extra push can be
/// 1e-5 of the turn).
const NEW_LETTER: [f64; 2] = [0.05, 1e-5];

/// A lower bound of the time of any trajectory to `g` using only the
/// controls `tw`: the net turn is the goal's heading up to whole turns, so
/// at least `|wrap θ|`, at most `max|ω|` per unit time; the position moves
/// at most `max|u|` per unit time. A word whose bound is not below the
/// time to beat cannot beat it and is not solved.
fn lower_bound(tw: &[Twist], g: &Pose) -> f64 {
    let w = tw.iter().map(|t| t.omega.abs()).fold(0.0, f64::max);
    let u = tw.iter().map(|t| t.ux.hypot(t.uy)).fold(0.0, f64::max);
    (wrap_angle(g.theta).abs() / w).max(g.x.hypot(g.y) / u)
}

/// Two controls share a facet when both attain `±1` on one row within this.
const FACET_TOL: f64 = 1e-9;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::layouts::{certificate, segment, solve_with};

    /// The solver's certified four-segment answer for a goal of the
    /// 60°/135°/225°/300° layout near a pure rotation (spin, push, spin,
    /// push), restarted from durations 5% off: the extremal solve returns
    /// to the same durations, reaching the goal with one costate.
    #[test]
    fn a_spin_push_spin_push_word_returns_to_its_extremal() {
        let l = Layout::omni(&[60.0, 135.0, 225.0, 300.0]).unwrap();
        let g = Pose::new(0.05, 0.02, 1.5);
        let best = solve_with(&l, &Pose::IDENTITY, &g).unwrap();
        let segs = best.segments();
        assert_eq!(segs.len(), 4, "{}", best.structure());
        assert!(certificate(&l, segs).gap < 1e-12);
        let tw: Vec<Twist> = segs.iter().map(|s| s.twist()).collect();
        let t0: Vec<f64> =
            segs.iter().enumerate().map(|(k, s)| s.duration() * [1.05, 0.95][k % 2]).collect();
        let t = solve_extremal(&tw, &t0, &g).expect("converges");
        for (s, d) in segs.iter().zip(&t) {
            assert!((s.duration() - d).abs() < 1e-9, "{t:?} vs {segs:?}");
        }
        let again: Vec<_> = tw.iter().zip(&t).map(|(w, &d)| segment(&l, *w, d)).collect();
        assert!(certificate(&l, &again).gap < 1e-9);
    }

    /// [`jacobian`] matches central differences of [`residual`] on random
    /// words of two to six vertices of the 60°/135°/225°/300° layout with
    /// random durations (the goal's and the costate's rows).
    #[test]
    fn the_word_jacobian_matches_differences() {
        let l = Layout::omni(&[60.0, 135.0, 225.0, 300.0]).unwrap();
        let v: Vec<Twist> =
            l.vertices().iter().map(|q| Twist { ux: q[0], uy: q[1], omega: q[2] }).collect();
        let mut rng = omnisynth_testkit::Rng::new(23);
        let (g, scale) = (Pose::new(0.3, -0.2, 0.7), [0.36, 0.7]);
        let mut checked = 0;
        for trial in 0..200 {
            let n = 2 + trial % 5;
            let tw: Vec<Twist> =
                (0..n).map(|_| v[(rng.unit() * v.len() as f64) as usize % v.len()]).collect();
            let t: Vec<f64> = (0..n).map(|_| rng.range(0.05, 1.0)).collect();
            let (mut chain, mut r, mut jac) =
                (Chain::EMPTY, [0.0; MAX_RESIDUALS], [0.0; MAX_RESIDUALS * MAX_WORD]);
            let m = residual(&tw, &t, &g, scale, &mut chain, 0, &mut r);
            let mut f = Pose::IDENTITY;
            for k in 0..n {
                assert_eq!(chain.rows[k], crate::solver::layouts::costate::h_row(&tw[k], &f));
                f = f.compose(&tw[k].exp(t[k]));
                assert_eq!(chain.frames[k + 1], f);
            }
            if !jacobian(&tw, &chain, &r, m, scale, &mut jac) {
                continue;
            }
            let h = 1e-6;
            for j in 0..n {
                let (mut tp, mut tm) = (t.clone(), t.clone());
                tp[j] += h;
                tm[j] -= h;
                let (mut rp, mut rm) = ([0.0; MAX_RESIDUALS], [0.0; MAX_RESIDUALS]);
                let mut scratch = Chain::EMPTY;
                residual(&tw, &tp, &g, scale, &mut scratch, 0, &mut rp);
                residual(&tw, &tm, &g, scale, &mut scratch, 0, &mut rm);
                for i in 0..m {
                    let fd = (rp[i] - rm[i]) / (2.0 * h);
                    let a = jac[i * n + j];
                    assert!(
                        (a - fd).abs() < 1e-5 * (1.0 + fd.abs()),
                        "{tw:?} {t:?} [{i}][{j}]: {a} vs {fd}"
                    );
                }
            }
            checked += 1;
        }
        assert!(checked > 150, "{checked} of 200 words checked");
    }
}
