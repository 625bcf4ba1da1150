//! Short bang-bang words solved directly in their durations.
//!
//! An extremal with two switches is three constant-control segments; its
//! durations `(t1, t2, t3)` map to the goal without the first-switch
//! degeneracy that stalls Newton in `(θ0, y0, T)` (docs/MATH.md §4, first degeneracy).
//! Short goals whose optimum has a very short first, middle or last segment
//! are found this way. Each converged word is turned back into its switching
//! line (the line through the two switching points), checked against the
//! switching law, and handed to [`crate::solver::newton::refine`] so the result is a
//! genuine extremal with its `(θ0, y0, T)`.

use crate::model::Segment;
use crate::model::{wrap_angle, Controls, Pose, Twist, WHEEL_ANGLES};
use crate::solver::extremal::switching_functions;
use crate::solver::extremal::{lambda0, LAMBDA_TANGENT};
use crate::solver::newton;
use crate::trajectory::{Family, SwitchingLine, Trajectory};
use std::sync::OnceLock;

/// The 72 three-segment words whose consecutive controls differ in one wheel.
fn words() -> &'static [([Controls; 3], [usize; 2])] {
    static W: OnceLock<Vec<([Controls; 3], [usize; 2])>> = OnceLock::new();
    W.get_or_init(|| {
        let vert =
            |m: usize| -> Controls { [0, 1, 2].map(|i| if m >> i & 1 == 1 { 1.0 } else { -1.0 }) };
        let mut out = Vec::new();
        for a in 0..8usize {
            for i in 0..3 {
                let b = a ^ (1 << i);
                for j in 0..3 {
                    let c = b ^ (1 << j);
                    out.push(([vert(a), vert(b), vert(c)], [i, j]));
                }
            }
        }
        out
    })
}

/// End pose of the word and its Jacobian in the durations. Lengthening
/// segment `k` turns everything after it about that segment's instantaneous
/// centre `c_k` at rate `ω_k`: `∂p/∂t_k = ω_k·J(p − c_k)`, `∂θ/∂t_k = ω_k`.
fn end_and_jacobian(tw: &[Twist; 3], t: &[f64; 3]) -> (Pose, [[f64; 3]; 3]) {
    let mut p = Pose::IDENTITY;
    let (mut s, mut c) = (0.0, 1.0);
    let mut centres = [(0.0, 0.0); 3];
    for k in 0..3 {
        let (icx, icy) = (-tw[k].uy / tw[k].omega, tw[k].ux / tw[k].omega);
        centres[k] = (p.x + c * icx - s * icy, p.y + s * icx + c * icy);
        // Compose with the segment, rotating the frame by angle addition.
        let (d, sa, ca) = tw[k].exp_trig(t[k]);
        p = Pose::new(p.x + c * d.x - s * d.y, p.y + s * d.x + c * d.y, p.theta + d.theta);
        (s, c) = (s * ca + c * sa, c * ca - s * sa);
    }
    let mut j = [[0.0; 3]; 3];
    for k in 0..3 {
        let w = tw[k].omega;
        j[0][k] = -w * (p.y - centres[k].1);
        j[1][k] = w * (p.x - centres[k].0);
        j[2][k] = w;
    }
    (p, j)
}

/// Newton in durations stops below this fraction of the goal's size
/// ([`crate::model::goal_size`]): the word's end is composed from the
/// identity, so its precision is relative whatever the size.
pub const WORD_TOL: f64 = 1e-13;
/// A word is accepted when it ends within this fraction of the goal's size.
pub const WORD_ACCEPT: f64 = 1e-11;
/// Newton iterations per start.
pub const WORD_ITERS: usize = 30;
/// Iteration by which the residual must have dropped by [`WORD_GIVE_UP_GAIN`].
pub const WORD_GIVE_UP_ITER: usize = 6;
/// Required residual reduction by [`WORD_GIVE_UP_ITER`].
pub const WORD_GIVE_UP_GAIN: f64 = 1e-2;
/// Durations beyond this are not a short word any more: give up.
pub const WORD_T_MAX: f64 = 50.0;

fn newton(tw: &[Twist; 3], g: &Pose, mut t: [f64; 3]) -> Option<[f64; 3]> {
    let size = crate::model::goal_size(g);
    let mut first = f64::INFINITY;
    for it in 0..WORD_ITERS {
        let (e, j) = end_and_jacobian(tw, &t);
        let r = [e.x - g.x, e.y - g.y, wrap_angle(e.theta - g.theta)];
        let rn = r[0].abs().max(r[1].abs()).max(r[2].abs());
        if rn < WORD_TOL * size {
            return Some(t);
        }
        if it == 0 {
            first = rn;
        } else if it == WORD_GIVE_UP_ITER && rn > WORD_GIVE_UP_GAIN * first && rn > 1e-8 * size {
            return None;
        }
        let d = newton::solve3(j, [-r[0], -r[1], -r[2]])?;
        for k in 0..3 {
            t[k] = (t[k] + d[k]).max(0.0);
        }
        if t.iter().any(|x| !x.is_finite() || *x > WORD_T_MAX) {
            return None;
        }
    }
    let (e, _) = end_and_jacobian(tw, &t);
    let err = (e.x - g.x).hypot(e.y - g.y).max(wrap_angle(e.theta - g.theta).abs());
    (err < WORD_ACCEPT * size).then_some(t)
}

/// The durations of a word reaching `g` to first order: the twists as the
/// columns of `A`, `A t = g` (exact as the goal's size goes to 0, where the
/// heading does not turn the translation). `None` if `A` is singular.
fn first_order_durations(tw: &[Twist; 3], g: &Pose) -> Option<[f64; 3]> {
    let a = [
        [tw[0].ux, tw[1].ux, tw[2].ux],
        [tw[0].uy, tw[1].uy, tw[2].uy],
        [tw[0].omega, tw[1].omega, tw[2].omega],
    ];
    newton::solve3(a, [g.x, g.y, g.theta])
}

/// Switching point of wheel `i` at pose `p` (start frame).
fn switch_point(p: &Pose, i: usize) -> (f64, f64) {
    let a = p.theta + WHEEL_ANGLES[i];
    (p.x - 2.0 * a.cos(), p.y - 2.0 * a.sin())
}

/// Every two-switch extremal reaching `g` (relative goal) faster than `bound`.
/// The trajectories come straight from the duration-space Newton (which stays
/// well conditioned where `(θ0, y0, T)` is not, e.g. rolls whose arc is a few
/// milliseconds long and whose start lies within 1e-6 of `|y0| = 2`), with the
/// switching line that certifies them as extremals.
///
/// Newton starts from the word's first-order durations (exact in the limit of
/// tiny goals) when they are all non-negative,
/// then from six fixed starts scaled with the goal's size.
///
/// With a finite `bound`, every solution of each word's equations faster than
/// the bound is also enumerated in closed form (heading linear in the turns, position a two-link chain) and
/// polished by the same Newton; goals of size [`FIRST_ORDER_SIZE`] and more
/// then skip the fixed starts, whose solutions the closed form contains.
pub fn solve_short(g: &Pose, bound: f64, out: &mut Vec<Trajectory>) {
    let scale = crate::model::goal_size(g);
    let closed = bound.is_finite();
    let fixed_starts = !closed || scale < FIRST_ORDER_SIZE;
    let (sth, cth) = g.theta.sin_cos();
    let mut starts_cf = [[0.0; 3]; MAX_CLOSED_FORM];
    for (w, (ctrl, flips)) in words().iter().enumerate() {
        let tw = [0, 1, 2].map(|k| Twist::from_controls(&ctrl[k]));
        if closed {
            let n =
                closed_form_durations(&word_geometry()[w], g, (sth, cth), bound, &mut starts_cf);
            for t0 in &starts_cf[..n] {
                let Some(t) = newton(&tw, g, *t0) else { continue };
                let total = t[0] + t[1] + t[2];
                if total >= bound {
                    continue;
                }
                if let Some(traj) = certify(ctrl, flips, &t) {
                    out.push(traj);
                }
            }
        }
        if !fixed_starts {
            continue;
        }
        let linear = (scale < FIRST_ORDER_SIZE)
            .then(|| first_order_durations(&tw, g))
            .flatten()
            .filter(|t| t.iter().all(|&x| x >= -FIRST_ORDER_SLACK * scale))
            .map(|t| t.map(|x| x.max(0.0)));
        let near_spin = (g.x.hypot(g.y) < NEAR_SPIN_RATIO * g.theta.abs())
            .then(|| near_spin_durations(&tw, g))
            .flatten();
        let starts = STARTS.iter().map(|s| s.map(|f| f * scale));
        for t0 in linear.into_iter().chain(near_spin).chain(starts) {
            let Some(t) = newton(&tw, g, t0) else { continue };
            let total = t[0] + t[1] + t[2];
            if total >= bound {
                continue;
            }
            if let Some(traj) = certify(ctrl, flips, &t) {
                out.push(traj);
            }
        }
    }
}

/// Body-frame geometry of a three-segment word (every vertex control turns,
/// `ω ≠ 0`): segment `k` turns by `α_k = ω_k t_k` about its instantaneous
/// centre `c_k`, so the word ends at heading `α1 + α2 + α3` and position
/// `c1 + R(α1)(c2 − c1) + R(α1 + α2)(c3 − c2) − R(α1 + α2 + α3)c3`.
struct WordGeometry {
    /// Turn rates `ω_k`.
    omega: [f64; 3],
    /// Centres of the first and last segments.
    c1: (f64, f64),
    c3: (f64, f64),
    /// Length and angle of `A = c2 − c1` and of `B = c3 − c2`.
    a: (f64, f64),
    b: (f64, f64),
}

/// [`WordGeometry`] of each of [`words`], in the same order.
fn word_geometry() -> &'static [WordGeometry] {
    static G: OnceLock<Vec<WordGeometry>> = OnceLock::new();
    G.get_or_init(|| {
        words()
            .iter()
            .map(|(ctrl, _)| {
                let tw = ctrl.map(|c| Twist::from_controls(&c));
                let c = tw.map(|t| (-t.uy / t.omega, t.ux / t.omega));
                let polar = |x: f64, y: f64| (x.hypot(y), y.atan2(x));
                WordGeometry {
                    omega: tw.map(|t| t.omega),
                    c1: c[0],
                    c3: c[2],
                    a: polar(c[1].0 - c[0].0, c[1].1 - c[0].1),
                    b: polar(c[2].0 - c[1].0, c[2].1 - c[1].1),
                }
            })
            .collect()
    })
}

/// Most Newton starts [`closed_form_durations`] writes for one word.
const MAX_CLOSED_FORM: usize = 16;
/// A law-of-cosines argument this far beyond ±1 (rounding of a double root)
/// is clamped to ±1 and the start polished by Newton.
const KAPPA_SLACK: f64 = 1e-9;
/// A duration within this fraction of a full turn below the turn's period is
/// also tried as 0 (a vanishing segment rounded to a full turn).
const WRAP_EPS: f64 = 1e-9;
/// Relative margin on the bound for the closed-form durations (Newton's
/// polish moves them by rounding; the polished total is checked exactly).
const CLOSED_FORM_MARGIN: f64 = 1e-9;

/// Every solution `(t1, t2, t3) ≥ 0` of a word's equations (the
/// heading equation is linear in the turns `α_k`, and the position equation
/// is a two-link chain `R(α1)A + R(α1 + α2)B = q` with `q = p − c1 + R(θ)c3`,
/// solved by the law of cosines, two solutions per turn count) whose total is
/// below `bound`, as Newton starts: writes them into `out` and returns their
/// number (at most [`MAX_CLOSED_FORM`]). Each turn `α_k` is known modulo 2π,
/// so each duration modulo its period `2π/|ω_k|`; the smallest non-negative
/// representatives come first, then those a period longer while the total
/// stays below the bound.
fn closed_form_durations(
    w: &WordGeometry,
    g: &Pose,
    (sth, cth): (f64, f64),
    bound: f64,
    out: &mut [[f64; 3]; MAX_CLOSED_FORM],
) -> usize {
    use std::f64::consts::TAU;
    let qx = g.x - w.c1.0 + cth * w.c3.0 - sth * w.c3.1;
    let qy = g.y - w.c1.1 + sth * w.c3.0 + cth * w.c3.1;
    let rho = qx.hypot(qy);
    let ((a, arg_a), (b, arg_b)) = (w.a, w.b);
    if !(rho > 0.0 && a > 0.0 && b > 0.0) {
        return 0;
    }
    let kappa = (rho * rho + a * a - b * b) / (2.0 * a * rho);
    if !(kappa.abs() <= 1.0 + KAPPA_SLACK) {
        return 0;
    }
    let gamma = kappa.clamp(-1.0, 1.0).acos();
    let psi = qy.atan2(qx);
    let limit = bound * (1.0 + CLOSED_FORM_MARGIN) + CLOSED_FORM_MARGIN;
    let period = w.omega.map(|o| TAU / o.abs());
    let mut n = 0;
    let roots = if gamma == 0.0 { 1 } else { 2 };
    for phi1 in [psi + gamma, psi - gamma].into_iter().take(roots) {
        let (s1, c1) = phi1.sin_cos();
        let phi2 = (qy - a * s1).atan2(qx - a * c1);
        let a1 = phi1 - arg_a;
        let a2 = phi2 - arg_b - a1;
        let a3 = g.theta - a1 - a2;
        // The smallest non-negative duration of each turn, and 0 if it is a
        // vanishing segment rounded up to a full period.
        let mut base = [[0.0; 2]; 3];
        let mut count = [1usize; 3];
        for (k, alpha) in [a1, a2, a3].into_iter().enumerate() {
            let t = (alpha / w.omega[k]).rem_euclid(period[k]);
            base[k][0] = t;
            if t > period[k] * (1.0 - WRAP_EPS) {
                base[k][1] = 0.0;
                count[k] = 2;
            }
        }
        for i in 0..count[0] {
            for j in 0..count[1] {
                for l in 0..count[2] {
                    let t0 = [base[0][i], base[1][j], base[2][l]];
                    // Longer turn counts, while the total stays below the bound.
                    let mut m = [0usize; 3];
                    loop {
                        let t = [0, 1, 2].map(|k| t0[k] + m[k] as f64 * period[k]);
                        if t[0] + t[1] + t[2] < limit {
                            if n == MAX_CLOSED_FORM {
                                return n;
                            }
                            out[n] = t;
                            n += 1;
                        }
                        // Odometer over the turn counts, bounded by the limit.
                        let mut k = 0;
                        loop {
                            m[k] += 1;
                            let tot: f64 = (0..3).map(|r| t0[r] + m[r] as f64 * period[r]).sum();
                            if tot < limit {
                                break;
                            }
                            m[k] = 0;
                            k += 1;
                            if k == 3 {
                                break;
                            }
                        }
                        if k == 3 {
                            break;
                        }
                    }
                }
            }
        }
    }
    n
}

/// Refine a bang-bang word of `n ≥ 3` segments to an exact extremal reaching
/// `g`, in duration space: the unknowns are the `n` durations, the equations
/// the three goal coordinates and the `n − 3` collinearity conditions of the
/// switching points (every switch happens on the one switching line, so the
/// `n − 1` switching points are collinear). A tangent walk whose dwell came out
/// slightly negative seeds its neighbouring shuffle or roll, whose `λ0` is a
/// hair off `2√3` and whose basin in `(θ0, y0, T)` is far too thin for Newton.
#[must_use]
pub fn refine_word(segs: &[Segment], g: &Pose) -> Option<Trajectory> {
    refine_word_within(segs, g, WORD_ITERS)
}

/// [`refine_word`] with at most `max_iter` Newton iterations (a word seeded
/// close to its solution converges in a few; one that does not is dropped
/// sooner).
#[must_use]
pub fn refine_word_within(segs: &[Segment], g: &Pose, max_iter: usize) -> Option<Trajectory> {
    let n = segs.len();
    if !(3..=MAX_WORD).contains(&n) {
        return None;
    }
    let ctrl: Vec<Controls> = segs.iter().map(|s| s.controls).collect();
    if ctrl.iter().flatten().any(|v| v.abs() != 1.0) {
        return None;
    }
    let mut flips = Vec::with_capacity(n - 1);
    for k in 1..n {
        let d: Vec<usize> = (0..3).filter(|&i| ctrl[k - 1][i] != ctrl[k][i]).collect();
        if d.len() != 1 {
            return None;
        }
        flips.push(d[0]);
    }
    let tw: Vec<Twist> = ctrl.iter().map(Twist::from_controls).collect();
    let mut t: Vec<f64> = segs.iter().map(|s| s.duration).collect();
    let resid = |t: &[f64], out: &mut [f64]| {
        let mut p = Pose::IDENTITY;
        let mut pts = [(0.0, 0.0); MAX_WORD];
        for k in 0..n {
            p = p.compose(&tw[k].exp(t[k]));
            if k + 1 < n {
                pts[k] = switch_point(&p, flips[k]);
            }
        }
        out[0] = p.x - g.x;
        out[1] = p.y - g.y;
        out[2] = wrap_angle(p.theta - g.theta);
        let (ax, ay) = pts[0];
        let (dx, dy) = (pts[1].0 - ax, pts[1].1 - ay);
        let len = dx.hypot(dy).max(f64::MIN_POSITIVE);
        for k in 2..n - 1 {
            out[k + 1] = (dx * (pts[k].1 - ay) - dy * (pts[k].0 - ax)) / len;
        }
    };
    let mut r = vec![0.0; n];
    let mut rp = vec![0.0; n];
    let mut jac = vec![0.0; n * n];
    // Collinearity rows are distances of body points 2 from the centre:
    // their precision is absolute, hence the floor.
    let unit = crate::model::goal_size(g).min(1.0);
    let tol = (WORD_TOL * unit).max(crate::solver::limits::PRECISION_FLOOR);
    let total: f64 = t.iter().sum();
    for _ in 0..max_iter {
        resid(&t, &mut r);
        let rn = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if rn < tol {
            break;
        }
        for c in 0..n {
            let h = FD_STEP * (t[c] + total.min(1.0));
            let old = t[c];
            t[c] += h;
            resid(&t, &mut rp);
            t[c] = old;
            for row in 0..n {
                jac[row * n + c] = (rp[row] - r[row]) / h;
            }
        }
        let d = solve_dense(&mut jac, &mut r.iter().map(|v| -v).collect::<Vec<_>>(), n)?;
        for k in 0..n {
            t[k] = (t[k] + d[k]).max(0.0);
        }
        if t.iter().any(|x| !x.is_finite() || *x > WORD_T_MAX) {
            return None;
        }
    }
    resid(&t, &mut r);
    if r.iter().fold(0.0f64, |m, v| m.max(v.abs())) > (WORD_ACCEPT * unit).max(10.0 * tol) {
        return None;
    }
    certify(&ctrl, &flips, &t)
}

/// Relative forward-difference step of [`refine_word`]'s Jacobian.
const FD_STEP: f64 = 1e-8;

/// Newton (Gauss–Newton, minimum-norm where the word has more than three
/// segments) on the durations of `segs` so that they reach `g` exactly, with
/// the exact Jacobian: lengthening segment `k` applies its world twist at the
/// switch `F_k` to everything after it, `∂p/∂t_k = R(θ_k)·u_k + ω_k·J(p − F_k)`,
/// `∂θ/∂t_k = ω_k`. Controls are kept (singular `S` segments included).
/// Returns the segments with the corrected durations if they end within
/// [`WORD_ACCEPT`] of the goal's size. Used on candidates whose end, composed
/// from the identity, misses a tiny goal by more than its relative tolerance
/// (their durations came from line-frame quantities of order 1).
#[must_use]
pub fn polish(segs: &[Segment], g: &Pose) -> Option<Vec<Segment>> {
    let n = segs.len();
    if n == 0 {
        return None;
    }
    let size = crate::model::goal_size(g);
    let tw: Vec<Twist> = segs.iter().map(Segment::twist).collect();
    let mut t: Vec<f64> = segs.iter().map(|s| s.duration).collect();
    let mut frames = vec![Pose::IDENTITY; n];
    let mut jac = vec![[0.0; 3]; n];
    let residual = |t: &[f64], frames: &mut [Pose]| -> [f64; 3] {
        let mut p = Pose::IDENTITY;
        for k in 0..n {
            p = p.compose(&tw[k].exp(t[k]));
            frames[k] = p;
        }
        [p.x - g.x, p.y - g.y, wrap_angle(p.theta - g.theta)]
    };
    let err = |r: &[f64; 3]| r[0].hypot(r[1]).max(r[2].abs());
    let mut r = residual(&t, &mut frames);
    for _ in 0..POLISH_ITERS {
        if err(&r) < WORD_TOL * size {
            break;
        }
        let e = frames[n - 1];
        for k in 0..n {
            let f = frames[k];
            let (s, c) = f.theta.sin_cos();
            let w = tw[k].omega;
            jac[k] = [
                c * tw[k].ux - s * tw[k].uy - w * (e.y - f.y),
                s * tw[k].ux + c * tw[k].uy + w * (e.x - f.x),
                w,
            ];
        }
        let d: Vec<f64> = if n >= 3 {
            // d = −Jᵀ (J Jᵀ)⁻¹ r
            let mut m = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    m[i][j] = jac.iter().map(|col| col[i] * col[j]).sum();
                }
            }
            let y = newton::solve3(m, r)?;
            jac.iter().map(|col| -(col[0] * y[0] + col[1] * y[1] + col[2] * y[2])).collect()
        } else {
            // d = −(JᵀJ)⁻¹ Jᵀ r
            let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
            let b: Vec<f64> = jac.iter().map(|col| -dot(col, &r)).collect();
            if n == 1 {
                let a = dot(&jac[0], &jac[0]);
                if !(a > 0.0) {
                    return None;
                }
                vec![b[0] / a]
            } else {
                let (a, bb, c) =
                    (dot(&jac[0], &jac[0]), dot(&jac[0], &jac[1]), dot(&jac[1], &jac[1]));
                let det = a * c - bb * bb;
                if !(det.abs() > 0.0) {
                    return None;
                }
                vec![(c * b[0] - bb * b[1]) / det, (a * b[1] - bb * b[0]) / det]
            }
        };
        for k in 0..n {
            t[k] = (t[k] + d[k]).max(0.0);
        }
        if t.iter().any(|x| !x.is_finite()) {
            return None;
        }
        r = residual(&t, &mut frames);
    }
    (err(&r) < WORD_ACCEPT * size)
        .then(|| segs.iter().zip(&t).map(|(s, &d)| s.with_duration(d)).collect())
}

/// Gauss–Newton iterations of [`polish`] (it starts next to the solution).
const POLISH_ITERS: usize = 12;

/// Longest word [`refine_word`] takes.
pub const MAX_WORD: usize = 12;

/// Gaussian elimination with partial pivoting on an `n × n` row-major matrix.
pub(crate) fn solve_dense(a: &mut [f64], b: &mut [f64], n: usize) -> Option<Vec<f64>> {
    for col in 0..n {
        let piv =
            (col..n).max_by(|&i, &j| a[i * n + col].abs().total_cmp(&a[j * n + col].abs()))?;
        if a[piv * n + col].abs() < 1e-14 {
            return None;
        }
        if piv != col {
            for k in 0..n {
                a.swap(piv * n + k, col * n + k);
            }
            b.swap(piv, col);
        }
        for row in col + 1..n {
            let f = a[row * n + col] / a[col * n + col];
            for k in col..n {
                a[row * n + k] -= f * a[col * n + k];
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = vec![0.0; n];
    for row in (0..n).rev() {
        let mut s = b[row];
        for k in row + 1..n {
            s -= a[row * n + k] * x[k];
        }
        x[row] = s / a[row * n + row];
    }
    Some(x)
}

/// A solved word as a trajectory, if the line through its first two switching
/// points makes it an extremal (the switching law holds on every segment).
fn certify(ctrl: &[Controls], flips: &[usize], t: &[f64]) -> Option<Trajectory> {
    let tw: Vec<Twist> = ctrl.iter().map(Twist::from_controls).collect();
    let p1 = tw[0].exp(t[0]);
    let s1 = switch_point(&p1, flips[0]);
    let (dx, dy) = switch_chord(&p1, &tw[1].exp(t[1]), flips[0], flips[1]);
    if !(dx.hypot(dy) > 0.0) {
        return None;
    }
    for sign in [1.0, -1.0] {
        let psi = (sign * dy).atan2(sign * dx);
        let (sp, cp) = psi.sin_cos();
        let (theta0, y0) = (wrap_angle(-psi), s1.0 * sp - s1.1 * cp);
        if law_holds_all(ctrl, t, (theta0, y0)) {
            let family =
                if lambda0(y0, theta0) > LAMBDA_TANGENT { Family::Roll } else { Family::Shuffle };
            let mut traj = Trajectory {
                start: Pose::IDENTITY,
                segments: ctrl.iter().zip(t).map(|(c, d)| Segment::new(*c, *d)).collect(),
                family,
                line: Some(SwitchingLine { theta0, y0 }),
            };
            traj.normalize();
            return Some(traj);
        }
    }
    None
}

/// The chord `S_j(p1 ∘ d) − S_i(p1)` from the switching point of wheel `i`
/// at pose `p1` to that of wheel `j` after the displacement `d`, with the
/// relative precision of `d` however short it is:
/// `R(θ1)·(d_xy − 2·(e(a_j + d_θ) − e(a_i)))` with `e(a) = (cos a, sin a)`,
/// the difference of the unit vectors taken by sum-to-product. (The
/// difference of the two points, each of size 2, loses the chord of a
/// segment of 1e-10 to rounding: a spin–arc–spin word with so short an arc,
/// the optimum next to a pure rotation, got no line, issue 19.)
fn switch_chord(p1: &Pose, d: &Pose, i: usize, j: usize) -> (f64, f64) {
    let half = 0.5 * (WHEEL_ANGLES[j] - WHEEL_ANGLES[i] + d.theta);
    let mid = 0.5 * (WHEEL_ANGLES[j] + WHEEL_ANGLES[i] + d.theta);
    let sh = half.sin();
    let (ex, ey) = (-2.0 * mid.sin() * sh, 2.0 * mid.cos() * sh);
    let (bx, by) = (d.x - 2.0 * ex, d.y - 2.0 * ey);
    let (s, c) = p1.theta.sin_cos();
    (c * bx - s * by, s * bx + c * by)
}
/// Tolerance of the switching law (`φ_i·v_i ≤ tol`), relative to the word's
/// duration (at most 1): switching functions change at a rate of order 1.
const LAW_TOL: f64 = 1e-9;

fn law_holds_all(ctrl: &[Controls], t: &[f64], (theta0, y0): (f64, f64)) -> bool {
    let unit: f64 = t.iter().sum::<f64>().min(1.0);
    let tol = LAW_TOL * unit + crate::solver::limits::PRECISION_FLOOR;
    let mut p = Pose::new(0.0, y0, theta0);
    for (c, &d) in ctrl.iter().zip(t) {
        let tw = Twist::from_controls(c);
        if d > LAW_TOL * unit {
            for f in [0.25, 0.5, 0.75] {
                let m = p.compose(&tw.exp(d * f));
                let phi = switching_functions(m.y, m.theta);
                if (0..3).any(|i| phi[i] * c[i] > tol) {
                    return false;
                }
            }
        }
        p = p.compose(&tw.exp(d));
    }
    true
}

/// The durations of a spin–arc–spin word `P C P` reaching a goal whose
/// position is small beside its heading, to first order in the position: the
/// arc of length `ε = |p| / |u_C|` placed at the heading `a` where its
/// direction is the goal's bearing, and the second spin makes up the rest of
/// the heading. `None` for other words, or when the arc cannot be placed
/// within the turn.
fn near_spin_durations(tw: &[Twist; 3], g: &Pose) -> Option<[f64; 3]> {
    let (p0, c, p1) = (&tw[0], &tw[1], &tw[2]);
    let spin = |t: &Twist| t.ux == 0.0 && t.uy == 0.0;
    if !(spin(p0) && spin(p1) && p0.omega == p1.omega) || spin(c) || c.omega == 0.0 {
        return None;
    }
    let th = wrap_angle(g.theta);
    if th * p0.omega <= 0.0 {
        return None;
    }
    let speed = c.ux.hypot(c.uy);
    let eps = g.x.hypot(g.y) / speed;
    let turn = th / p0.omega; // total spin time if the arc took none
    let a = (g.y.atan2(g.x) - c.uy.atan2(c.ux)) * p0.omega.signum();
    let a = a.rem_euclid(std::f64::consts::TAU);
    let b = turn - a - c.omega * eps / p0.omega;
    (a <= turn && b >= 0.0).then_some([a, eps, b])
}

/// Goals smaller than this start Newton from the first-order durations too
/// (beyond it the linearisation is no better than the fixed starts).
pub const FIRST_ORDER_SIZE: f64 = 0.1;
/// Goals whose position is below this fraction of the heading start the
/// spin–arc–spin words from their near-spin durations too.
pub const NEAR_SPIN_RATIO: f64 = 0.1;

/// A first-order duration this far below zero (relative to the goal's size)
/// still starts Newton (clamped to 0): second-order terms may make it positive.
pub const FIRST_ORDER_SLACK: f64 = 0.05;

/// Newton starts, as fractions of the goal's size.
const STARTS: [[f64; 3]; 6] = [
    [0.3, 0.3, 0.3],
    [0.1, 0.8, 0.1],
    [0.6, 0.1, 0.3],
    [0.3, 0.1, 0.6],
    [0.5, 0.02, 0.5],
    [0.02, 0.5, 0.5],
];

#[cfg(test)]
mod tests {
    use super::*;

    /// A roll whose arc lasts 7 ms and whose start is 1.4e-6 from |y0| = 2:
    /// Newton in (θ0, y0, T) cannot hold it, the duration-space word can.
    #[test]
    fn near_spin_roll_is_found_as_a_word() {
        let g = Pose::new(0.00816732269622154, -0.004778283122313665, -2.6634051988407395);
        let mut out = Vec::new();
        solve_short(&g, f64::INFINITY, &mut out);
        let best = out.iter().min_by(|a, b| a.time().total_cmp(&b.time())).unwrap();
        assert!((best.time() - 2.668136404).abs() < 1e-8, "{}", best.time());
        assert!(best.end_pose_from_identity().wrapped().distance(&g) < 1e-11);
        assert_eq!(best.structure(), "PCP");
    }
}

#[cfg(test)]
mod near_tangent {
    use super::*;

    /// A shuffle with λ0 = 2√3 − 1.3e-7 next to a tangent walk whose dwell is
    /// −0.0016: found by refining the walk's three segments.
    #[test]
    fn near_tangent_shuffle_from_a_walk() {
        let g = Pose::new(3.625, 2.875, 0.3926990816987237);
        let t = crate::solve_relative(&g).unwrap();
        assert!((t.time() - 3.874062907).abs() < 1e-8, "{} {}", t.time(), t.structure());
        assert!(t.end_pose_from_identity().wrapped().distance(&g) < 1e-10);
    }
}
