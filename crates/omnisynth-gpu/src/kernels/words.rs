//! Twin of the `words_node` kernel: the exact solver's short words
//! ([`omnisynth::internal::solver::words`]) in `F`, then the node's final
//! record.
//!
//! Bang-bang words solved in their durations find the optima the
//! `(θ0, y0, T)` Newton of the refine stage cannot hold (a very short first,
//! middle or last segment; a shuffle whose `λ0` is a hair off `2√3`), in
//! the order of [`omnisynth::solve()`]:
//!
//! 1. every word candidate of the tangent stage (a root with
//!    `−WORD_DWELL < D < 0` whose arcs less its missing dwell and
//!    [`WORD_SLACK`] beat the bound) as the walk's bang-bang word without
//!    dwell ([`walk_word`]), refined towards the goal and, reversed, towards
//!    its inverse ([`refine_word`]: Newton on the durations with the
//!    switching points kept on one line); when neither converges, the word
//!    less its last or first segment;
//! 2. goals nearer than [`SHORT_GOAL`]: every three-segment word whose
//!    consecutive controls differ in one wheel, from its closed-form
//!    durations ([`closed_form`]: the heading is linear in the turns, the
//!    position a two-link chain), for the goal and for its time reversal
//!    ([`solve_short`]);
//! 3. the best generic word less its first or last segment.
//!
//! Every solution is certified as an extremal ([`certify`]: the line
//! through its first two switching points, the switching law on every
//! segment) and stored as that line and its duration, like any roll or
//! shuffle. A node whose search could not be completed — word candidates
//! dropped for want of slots that could have won, or no candidate at all —
//! gets [`INCOMPLETE`]: the host re-solves it exactly.
//!
//! WGSL twin: `shaders/words.wgsl` (`words_eval` there is [`words_node`]
//! here, the entry point `words_node` is in `shaders/entry.wgsl`).

use super::common::{
    apply_line, canonicalize, earliest_switch, extremal_controls, goal_size, inverse, node_goal,
    note_family, switching, twist, twist_exp, wheel_cos, wheel_sin, Canon, P3,
};
use super::fmath::{acos, atan2, rem_euclid, sincos, wrap};
use super::layout::{ArcTable, Fams, GridParams, Rec};
use super::refine::{generic_record, reversed_record, solve3, Sol};
use super::tangent::{arc_time_at, next_arc, slack_scale, walk_info, TangentOut};
use super::{
    BIG, CLOSED_FORM_MARGIN, F, FD_STEP, FIRST_ORDER_SIZE, FIRST_ORDER_SLACK, INCOMPLETE,
    KAPPA_SLACK, LAW_TOL, LINE_SPAN_MIN, MAX_CLOSED_FORM, MAX_DROP_WORD, MAX_PIECES, MAX_WORD,
    PIVOT_MIN, PRECISION_FLOOR, REVERSE_MARGIN, SHORT_GOAL, THIRD_PI, TIE, TIE_BAND, TIE_REL, TINY,
    TWO_PI, WORDS_OVERFLOW, WORD_ACCEPT, WORD_GIVE_UP_GAIN, WORD_GIVE_UP_ITER, WORD_ITERS,
    WORD_SEEDS, WORD_SLACK, WORD_TOL, WORD_T_MAX, WRAP_EPS,
};
use omnisynth::internal::table::record::NodeRecord;

const W: usize = MAX_WORD as usize;

/// A bang-bang word: per segment its controls as a bit mask (bit `i` set:
/// `v_i = +1`) and its duration; `n > MAX_WORD` marks no word.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Word {
    /// Controls of each segment.
    pub ctrl: [u32; W],
    /// Durations.
    pub t: [F; W],
    /// Segments used.
    pub n: u32,
}

/// A line-frame pose with `sin θ` and `cos θ`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WPose {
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

/// A certified word: its duration and switching line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WordSol {
    /// Total duration ([`BIG`] when none).
    pub t: F,
    /// Switching-line angle.
    pub theta0: F,
    /// Switching-line offset.
    pub y0: F,
    /// Found.
    pub ok: bool,
}

/// No word found.
#[inline]
pub fn no_word() -> WordSol {
    WordSol { t: BIG, theta0: 0.0, y0: 0.0, ok: false }
}

/// The word of no segments.
#[inline]
pub fn empty_word() -> Word {
    Word { ctrl: [0; W], t: [0.0; W], n: 0 }
}

/// Wheel speeds (±1) of a control mask.
#[inline]
pub fn vertex_controls(m: u32) -> [F; 3] {
    [0, 1, 2].map(|i| if m >> i & 1 == 1 { 1.0 } else { -1.0 })
}

/// The control mask of wheel speeds (±1).
#[inline]
pub fn controls_mask(v: [F; 3]) -> u32 {
    u32::from(v[0] > 0.0) | u32::from(v[1] > 0.0) << 1 | u32::from(v[2] > 0.0) << 2
}

/// `p` followed by the twist `tw` for `t`.
#[inline]
pub fn wpose_step(p: WPose, tw: [F; 3], t: F) -> WPose {
    let d = twist_exp(tw, t);
    let ca = 1.0 - d[4];
    WPose {
        x: p.x + p.c * d[0] - p.s * d[1],
        y: p.y + p.s * d[0] + p.c * d[1],
        th: p.th + d[2],
        s: p.s * ca + p.c * d[3],
        c: p.c * ca - p.s * d[3],
    }
}

/// The switching point of wheel `i` at pose `p`: the body point at distance
/// 2 opposite the wheel.
#[inline]
pub fn switch_pt(p: WPose, i: u32) -> [F; 2] {
    let i = i as usize;
    let ca = p.c * wheel_cos(i) - p.s * wheel_sin(i);
    let sa = p.s * wheel_cos(i) + p.c * wheel_sin(i);
    [p.x - 2.0 * ca, p.y - 2.0 * sa]
}

/// Append a segment, merging it into the last one when the controls agree
/// (a trajectory's `normalize`); a word longer than [`MAX_WORD`] gets
/// `n = MAX_WORD + 1` (no word).
pub fn word_push(w: &mut Word, m: u32, d: F) {
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(d > 0.0) || w.n > MAX_WORD {
        return;
    }
    if w.n > 0 && w.ctrl[w.n as usize - 1] == m {
        w.t[w.n as usize - 1] += d;
        return;
    }
    if w.n == MAX_WORD {
        w.n = MAX_WORD + 1;
        return;
    }
    w.ctrl[w.n as usize] = m;
    w.t[w.n as usize] = d;
    w.n += 1;
}

/// The pieces of arc `e` from progress `a` to progress `b` (`a ≤ b`).
pub fn arc_pieces(arcs: &ArcTable, w: &mut Word, e: usize, a: F, b: F) {
    let arc = &arcs.arcs[e];
    let ta = arc_time_at(arc, a);
    let tb = arc_time_at(arc, b);
    for k in 0..arc.link[2] as usize {
        let lo = arc.cum_t[k].max(ta);
        let hi = arc.cum_t[k + 1].min(tb);
        if hi > lo {
            word_push(w, arc.ctrl[k], hi - lo);
        }
    }
}

/// The bang-bang word of the walk `code` from start progress `u0` to end
/// progress `w1` with no dwell (the walk's neighbouring shuffle or roll).
pub fn walk_word(arcs: &ArcTable, code: u32, u0: F, w1: F) -> Word {
    let mut w = empty_word();
    let wi = walk_info(arcs, code);
    if wi.len == 0 {
        return w;
    }
    let keep = code >> 6;
    let mut cur = wi.first;
    arc_pieces(arcs, &mut w, cur, u0, THIRD_PI);
    for k in 1..wi.len {
        cur = next_arc(arcs, cur, (keep >> (k - 1)) & 1 == 1);
        if k + 1 < wi.len {
            arc_pieces(arcs, &mut w, cur, 0.0, THIRD_PI);
        } else {
            arc_pieces(arcs, &mut w, cur, 0.0, w1);
        }
    }
    w
}

/// The time reversal of a word: reversed order, every control negated.
pub fn word_reversed(w: Word) -> Word {
    let mut out = empty_word();
    out.n = w.n;
    for k in 0..w.n as usize {
        out.ctrl[k] = 7 - w.ctrl[w.n as usize - 1 - k];
        out.t[k] = w.t[w.n as usize - 1 - k];
    }
    out
}

/// The segments `a..b` of a word.
pub fn word_slice(w: Word, a: u32, b: u32) -> Word {
    let mut out = empty_word();
    for k in a..b {
        out.ctrl[(k - a) as usize] = w.ctrl[k as usize];
        out.t[(k - a) as usize] = w.t[k as usize];
    }
    out.n = b - a;
    out
}

/// The wheel each switch of the word flips; false unless every switch
/// flips exactly one.
pub fn word_flips(w: &Word, flips: &mut [u32; W]) -> bool {
    for k in 1..w.n as usize {
        let d = w.ctrl[k - 1] ^ w.ctrl[k];
        flips[k - 1] = match d {
            1 => 0,
            2 => 1,
            4 => 2,
            _ => return false,
        };
    }
    true
}

/// The residual of durations `t`: the end's offset from `g` (heading
/// wrapped) and the distances of the switching points 3.. from the line
/// through the first two.
pub fn word_resid(w: &Word, t: &[F; W], flips: &[u32; W], g: P3, out: &mut [F; W]) {
    let n = w.n as usize;
    let mut p = WPose { x: 0.0, y: 0.0, th: 0.0, s: 0.0, c: 1.0 };
    let mut pts = [[0.0 as F; 2]; W];
    for k in 0..n {
        p = wpose_step(p, twist(vertex_controls(w.ctrl[k])), t[k]);
        if k + 1 < n {
            pts[k] = switch_pt(p, flips[k]);
        }
    }
    out[0] = p.x - g.x;
    out[1] = p.y - g.y;
    out[2] = wrap(p.th - g.th);
    let a = pts[0];
    let dx = pts[1][0] - a[0];
    let dy = pts[1][1] - a[1];
    let len = (dx * dx + dy * dy).sqrt().max(TINY);
    for k in 2..n.saturating_sub(1) {
        out[k + 1] = (dx * (pts[k][1] - a[1]) - dy * (pts[k][0] - a[0])) / len;
    }
}

/// Gaussian elimination with partial pivoting of the `n × n` row-major `a`;
/// `b` becomes the solution. False when a pivot is below [`PIVOT_MIN`].
pub fn solve_dense(a: &mut [F; W * W], b: &mut [F; W], n: u32) -> bool {
    let n = n as usize;
    for col in 0..n {
        let mut piv = col;
        for i in col + 1..n {
            if a[i * n + col].abs() > a[piv * n + col].abs() {
                piv = i;
            }
        }
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(a[piv * n + col].abs() >= PIVOT_MIN) {
            return false;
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
    for row in (0..n).rev() {
        let mut s = b[row];
        for k in row + 1..n {
            s -= a[row * n + k] * b[k];
        }
        b[row] = s / a[row * n + row];
    }
    true
}

/// The switching law along the word from the line `(θ0, y0)`: every wheel
/// runs at `−sign φ_i` a quarter, half and three quarters into every segment.
pub fn law_holds_all(w: &Word, theta0: F, y0: F) -> bool {
    let total: F = w.t[..w.n as usize].iter().sum();
    let unit = total.min(1.0);
    let tol = LAW_TOL * unit + PRECISION_FLOOR;
    let (s0, c0) = sincos(theta0);
    let mut p = WPose { x: 0.0, y: y0, th: theta0, s: s0, c: c0 };
    for k in 0..w.n as usize {
        let v = vertex_controls(w.ctrl[k]);
        let tw = twist(v);
        let d = w.t[k];
        if d > LAW_TOL * unit {
            for q in 1..=3 {
                let m = wpose_step(p, tw, d * 0.25 * q as F);
                let phi = switching(m.y, m.s, m.c);
                if phi[0] * v[0] > tol || phi[1] * v[1] > tol || phi[2] * v[2] > tol {
                    return false;
                }
            }
        }
        p = wpose_step(p, tw, d);
    }
    true
}

/// A solved word as an extremal: the line through its first two switching
/// points, if the switching law holds on every segment from it.
pub fn certify(w: &Word, flips: &[u32; W]) -> WordSol {
    let p0 = WPose { x: 0.0, y: 0.0, th: 0.0, s: 0.0, c: 1.0 };
    let p1 = wpose_step(p0, twist(vertex_controls(w.ctrl[0])), w.t[0]);
    let p2 = wpose_step(p1, twist(vertex_controls(w.ctrl[1])), w.t[1]);
    let s1 = switch_pt(p1, flips[0]);
    let s2 = switch_pt(p2, flips[1]);
    let dx = s2[0] - s1[0];
    let dy = s2[1] - s1[1];
    let total: F = w.t[..w.n as usize].iter().sum();
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !((dx * dx + dy * dy).sqrt() >= LINE_SPAN_MIN * total.min(1.0)) {
        return no_word();
    }
    for sign in [1.0, -1.0] {
        let psi = atan2(sign * dy, sign * dx);
        let (sp, cp) = sincos(psi);
        let theta0 = wrap(-psi);
        let y0 = s1[0] * sp - s1[1] * cp;
        if law_holds_all(w, theta0, y0) {
            return WordSol { t: total, theta0, y0, ok: true };
        }
    }
    no_word()
}

/// [`omnisynth::internal::solver::words::refine_word`] in `F`: Newton on
/// the durations of a word of 3..=[`MAX_WORD`] segments (finite-difference
/// Jacobian) so that it reaches `g` with every switching point on one line.
pub fn refine_word(w_in: Word, g: P3) -> WordSol {
    let mut w = w_in;
    let n = w.n;
    if !(3..=MAX_WORD).contains(&n) {
        return no_word();
    }
    let nu = n as usize;
    let mut flips = [0u32; W];
    if !word_flips(&w, &mut flips) {
        return no_word();
    }
    let mut t = w.t;
    let unit = goal_size(g).min(1.0);
    let tol = (WORD_TOL * unit).max(PRECISION_FLOOR);
    let total: F = t[..nu].iter().sum();
    let mut r = [0.0 as F; W];
    let mut rp = [0.0 as F; W];
    let mut jac = [0.0 as F; W * W];
    let mut step = [0.0 as F; W];
    // One evaluation per pass (one call site in the kernel, so that the
    // word's Newton is compiled once): column 0 is the residual at `t`,
    // column c + 1 its difference quotient in `t[c]`; a Newton step after
    // the last column.
    let (mut it, mut col) = (0u32, 0usize);
    loop {
        let (mut old, mut h): (F, F) = (0.0, 0.0);
        if col > 0 {
            old = t[col - 1];
            h = FD_STEP * (old + total.min(1.0));
            t[col - 1] = old + h;
        }
        word_resid(&w, &t, &flips, g, &mut rp);
        if col == 0 {
            r = rp;
            let rn = r[..nu].iter().fold(0.0 as F, |m, v| m.max(v.abs()));
            if rn < tol || it == WORD_ITERS {
                break;
            }
            col = 1;
            continue;
        }
        t[col - 1] = old;
        for row in 0..nu {
            jac[row * nu + col - 1] = (rp[row] - r[row]) / h;
        }
        col += 1;
        if col <= nu {
            continue;
        }
        for k in 0..nu {
            step[k] = -r[k];
        }
        if !solve_dense(&mut jac, &mut step, n) {
            return no_word();
        }
        for k in 0..nu {
            t[k] = (t[k] + step[k]).max(0.0);
            #[allow(clippy::neg_cmp_op_on_partial_ord)]
            if !(t[k] <= WORD_T_MAX) {
                return no_word();
            }
        }
        it += 1;
        col = 0;
    }
    let rn = r[..nu].iter().fold(0.0 as F, |m, v| m.max(v.abs()));
    if rn > (WORD_ACCEPT * unit).max(10.0 * tol) {
        return no_word();
    }
    w.t = t;
    certify(&w, &flips)
}

/// The end of a three-segment word and its Jacobian in the durations (rows
/// x, y, θ).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct End3 {
    /// The end.
    pub e: WPose,
    /// `∂(x, y, θ)/∂(t1, t2, t3)`, `jac[row][col]`.
    pub jac: [[F; 3]; 3],
}

/// The end of the three-segment word of twists `tw` after durations `t`,
/// with its Jacobian: lengthening segment `k` turns what follows about its
/// instantaneous centre `c_k`, `∂p/∂t_k = ω_k·J(p − c_k)`, `∂θ/∂t_k = ω_k`.
pub fn word3_end(tw0: [F; 3], tw1: [F; 3], tw2: [F; 3], t: [F; 3]) -> End3 {
    let tws = [tw0, tw1, tw2];
    let mut p = WPose { x: 0.0, y: 0.0, th: 0.0, s: 0.0, c: 1.0 };
    let mut cx = [0.0 as F; 3];
    let mut cy = [0.0 as F; 3];
    let om = [tw0[2], tw1[2], tw2[2]];
    for k in 0..3 {
        let tw = tws[k];
        let icx = -tw[1] / tw[2];
        let icy = tw[0] / tw[2];
        cx[k] = p.x + p.c * icx - p.s * icy;
        cy[k] = p.y + p.s * icx + p.c * icy;
        p = wpose_step(p, tw, t[k]);
    }
    let mut jac = [[0.0 as F; 3]; 3];
    for k in 0..3 {
        jac[0][k] = -om[k] * (p.y - cy[k]);
        jac[1][k] = om[k] * (p.x - cx[k]);
        jac[2][k] = om[k];
    }
    End3 { e: p, jac }
}

/// Converged durations of a three-segment word.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dur3 {
    /// The durations.
    pub t: [F; 3],
    /// Converged.
    pub ok: bool,
}

/// Newton on a three-segment word's durations from `t0` towards `g`
/// (`omnisynth::internal::solver::words`' `newton`).
pub fn word3_newton(tw0: [F; 3], tw1: [F; 3], tw2: [F; 3], g: P3, t0: [F; 3]) -> Dur3 {
    let size = goal_size(g);
    let fail = Dur3 { t: t0, ok: false };
    let mut t = t0;
    let mut first = BIG;
    for it in 0..=WORD_ITERS {
        let ej = word3_end(tw0, tw1, tw2, t);
        let r = [ej.e.x - g.x, ej.e.y - g.y, wrap(ej.e.th - g.th)];
        if it == WORD_ITERS {
            let err = (r[0] * r[0] + r[1] * r[1]).sqrt().max(r[2].abs());
            return Dur3 { t, ok: err < WORD_ACCEPT * size };
        }
        let rn = r[0].abs().max(r[1].abs().max(r[2].abs()));
        if rn < WORD_TOL * size {
            return Dur3 { t, ok: true };
        }
        if it == 0 {
            first = rn;
        } else if it == WORD_GIVE_UP_ITER && rn > WORD_GIVE_UP_GAIN * first && rn > 1.0e-8 * size {
            return fail;
        }
        let (d, ok) = solve3(ej.jac, [-r[0], -r[1], -r[2]]);
        if !ok {
            return fail;
        }
        for k in 0..3 {
            t[k] = (t[k] + d[k]).max(0.0);
        }
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(t[0] <= WORD_T_MAX && t[1] <= WORD_T_MAX && t[2] <= WORD_T_MAX) {
            return fail;
        }
    }
    fail
}

/// Every solution `t ≥ 0` of the three-segment word `ctrl` (its heading
/// linear in the turns `α_k = ω_k t_k`, its position the two-link chain
/// `R(α1)A + R(α1 + α2)B = q`, solved by the law of cosines, two solutions
/// per turn count) with a total below `limit`, as Newton starts (the
/// smallest non-negative duration of each turn first, then a period longer
/// while the total stays below the limit; a duration a hair below its
/// period is also tried as 0); how many, at most [`MAX_CLOSED_FORM`].
pub fn closed_form(
    ctrl: [u32; 3],
    g: P3,
    limit: F,
    out: &mut [[F; 3]; MAX_CLOSED_FORM as usize],
) -> u32 {
    let tw0 = twist(vertex_controls(ctrl[0]));
    let tw1 = twist(vertex_controls(ctrl[1]));
    let tw2 = twist(vertex_controls(ctrl[2]));
    let c1 = [-tw0[1] / tw0[2], tw0[0] / tw0[2]];
    let c2 = [-tw1[1] / tw1[2], tw1[0] / tw1[2]];
    let c3 = [-tw2[1] / tw2[2], tw2[0] / tw2[2]];
    let av = [c2[0] - c1[0], c2[1] - c1[1]];
    let bv = [c3[0] - c2[0], c3[1] - c2[1]];
    let a = (av[0] * av[0] + av[1] * av[1]).sqrt();
    let b = (bv[0] * bv[0] + bv[1] * bv[1]).sqrt();
    let arg_a = atan2(av[1], av[0]);
    let arg_b = atan2(bv[1], bv[0]);
    let om = [tw0[2], tw1[2], tw2[2]];
    let (sth, cth) = sincos(g.th);
    let qx = g.x - c1[0] + cth * c3[0] - sth * c3[1];
    let qy = g.y - c1[1] + sth * c3[0] + cth * c3[1];
    let rho = (qx * qx + qy * qy).sqrt();
    if !(rho > 0.0 && a > 0.0 && b > 0.0) {
        return 0;
    }
    let kappa = (rho * rho + a * a - b * b) / (2.0 * a * rho);
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(kappa.abs() <= 1.0 + KAPPA_SLACK) {
        return 0;
    }
    let gamma = acos(kappa.clamp(-1.0, 1.0));
    let psi = atan2(qy, qx);
    let period = om.map(|o| TWO_PI / o.abs());
    let mut n = 0u32;
    let roots = if gamma == 0.0 { 1 } else { 2 };
    for ri in 0..roots {
        let phi1 = if ri == 1 { psi - gamma } else { psi + gamma };
        let (s1, co1) = sincos(phi1);
        let phi2 = atan2(qy - a * s1, qx - a * co1);
        let a1 = phi1 - arg_a;
        let a2 = phi2 - arg_b - a1;
        let a3 = g.th - a1 - a2;
        let alpha = [a1, a2, a3];
        let mut base0 = [0.0 as F; 3];
        let mut count = [1u32; 3];
        for k in 0..3 {
            let t = rem_euclid(alpha[k] / om[k], period[k]);
            base0[k] = t;
            if t > period[k] * (1.0 - WRAP_EPS) {
                count[k] = 2;
            }
        }
        for i in 0..count[0] {
            for j in 0..count[1] {
                for l in 0..count[2] {
                    let t0 = [
                        if i == 1 { 0.0 } else { base0[0] },
                        if j == 1 { 0.0 } else { base0[1] },
                        if l == 1 { 0.0 } else { base0[2] },
                    ];
                    let mut m = [0.0 as F; 3];
                    loop {
                        let t = [0, 1, 2].map(|k| t0[k] + m[k] * period[k]);
                        if t[0] + t[1] + t[2] < limit {
                            if n == MAX_CLOSED_FORM {
                                return n;
                            }
                            out[n as usize] = t;
                            n += 1;
                        }
                        // Odometer over the turn counts, bounded by the limit.
                        let mut k = 0;
                        loop {
                            m[k] += 1.0;
                            let tt = [0, 1, 2].map(|r| t0[r] + m[r] * period[r]);
                            if tt[0] + tt[1] + tt[2] < limit {
                                break;
                            }
                            m[k] = 0.0;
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

/// A converged three-segment word, certified as an extremal.
pub fn word3_certify(ctrl: [u32; 3], t: [F; 3]) -> WordSol {
    let mut w = empty_word();
    w.n = 3;
    w.ctrl[..3].copy_from_slice(&ctrl);
    w.t[..3].copy_from_slice(&t);
    let mut flips = [0u32; W];
    if !word_flips(&w, &mut flips) {
        return no_word();
    }
    certify(&w, &flips)
}

/// [`omnisynth::internal::solver::words::solve_short`] with a finite bound:
/// the fastest certified three-segment word reaching `g` faster than
/// `bound` (the 72 words whose consecutive controls differ in one wheel,
/// from their closed-form durations and, below [`FIRST_ORDER_SIZE`], from
/// their first-order durations and six fixed starts too).
pub fn solve_short(g: P3, bound: F) -> WordSol {
    let mut best = no_word();
    let mut lim = bound;
    let size = goal_size(g);
    let mut starts = [[0.0 as F; 3]; MAX_CLOSED_FORM as usize];
    for wd in 0u32..72 {
        let a = wd / 9;
        let i = (wd / 3) % 3;
        let j = wd % 3;
        let bm = a ^ (1 << i);
        let ctrl = [a, bm, bm ^ (1 << j)];
        let tw0 = twist(vertex_controls(ctrl[0]));
        let tw1 = twist(vertex_controls(ctrl[1]));
        let tw2 = twist(vertex_controls(ctrl[2]));
        let limit = lim * (1.0 + CLOSED_FORM_MARGIN) + CLOSED_FORM_MARGIN;
        let mut n = closed_form(ctrl, g, limit, &mut starts);
        if size < FIRST_ORDER_SIZE {
            n = fixed_starts(tw0, tw1, tw2, g, n, &mut starts);
        }
        for s in 0..n as usize {
            let d = word3_newton(tw0, tw1, tw2, g, starts[s]);
            if !d.ok {
                continue;
            }
            let total = d.t[0] + d.t[1] + d.t[2];
            if total >= lim {
                continue;
            }
            let sol = word3_certify(ctrl, d.t);
            if sol.ok && sol.t < best.t {
                best = sol;
                lim = lim.min(sol.t);
            }
        }
    }
    best
}

/// After the closed-form starts `0..n`, the starts of goals smaller than
/// [`FIRST_ORDER_SIZE`]: the word's first-order durations when they are
/// (nearly) non-negative, then six fixed starts scaled with the goal; the
/// new count.
pub fn fixed_starts(
    tw0: [F; 3],
    tw1: [F; 3],
    tw2: [F; 3],
    g: P3,
    n_in: u32,
    out: &mut [[F; 3]; MAX_CLOSED_FORM as usize],
) -> u32 {
    let mut n = n_in;
    let size = goal_size(g);
    let a = [[tw0[0], tw1[0], tw2[0]], [tw0[1], tw1[1], tw2[1]], [tw0[2], tw1[2], tw2[2]]];
    let (lin, ok) = solve3(a, [g.x, g.y, g.th]);
    let lo = -FIRST_ORDER_SLACK * size;
    if ok && lin[0] >= lo && lin[1] >= lo && lin[2] >= lo && n < MAX_CLOSED_FORM {
        out[n as usize] = lin.map(|x| x.max(0.0));
        n += 1;
    }
    const STARTS: [[F; 3]; 6] = [
        [0.3, 0.3, 0.3],
        [0.1, 0.8, 0.1],
        [0.6, 0.1, 0.3],
        [0.3, 0.1, 0.6],
        [0.5, 0.02, 0.5],
        [0.02, 0.5, 0.5],
    ];
    for f in STARTS {
        if n == MAX_CLOSED_FORM {
            break;
        }
        out[n as usize] = f.map(|x| x * size);
        n += 1;
    }
    n
}

/// The extremal `(θ0, y0)` for `t_total` as a word (its pieces, merged);
/// `n = MAX_WORD + 1` when it has more than [`MAX_WORD`] segments or does
/// not reach `t_total` within [`MAX_PIECES`] pieces.
pub fn extremal_word(theta0: F, y0: F, t_total: F) -> Word {
    let mut w = empty_word();
    let mut py = y0;
    let mut pth = wrap(theta0);
    let (s0, c0) = sincos(pth);
    let (mut st, mut ct) = (s0, c0);
    let mut v = extremal_controls(y0, st, ct);
    let mut t: F = 0.0;
    let mut n = 0u32;
    let mut done = false;
    while !done && n < MAX_PIECES {
        let tw = twist(v);
        let (dt, who) = earliest_switch(py, st, ct, v, tw);
        let rest = t_total - t;
        let mut step = dt;
        if dt >= rest {
            step = rest;
            done = true;
        }
        word_push(&mut w, controls_mask(v), step);
        let d = twist_exp(tw, step);
        py += st * d[0] + ct * d[1];
        pth = wrap(pth + d[2]);
        t += step;
        n += 1;
        let sc = sincos(pth);
        st = sc.0;
        ct = sc.1;
        if !done && who < 3 {
            v[who] = -v[who];
        }
    }
    if !done {
        w.n = MAX_WORD + 1;
    }
    w
}

/// The state of the words stage at one node: the record, its time, and the
/// words' pruning bound (the goal's own best before its time reversal was
/// searched, lowered by every word found).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WordsState {
    /// The best record so far.
    pub rec: Rec,
    /// Its time.
    pub best: F,
    /// The pruning bound of the word candidates.
    pub bound: F,
    /// The best candidate of each family seen (roll, shuffle, tangent).
    pub fams: Fams,
    /// A word replaces the record only when faster by more than this
    /// ([`REVERSE_MARGIN`] plus the exact solver's tie window).
    pub margin: F,
}

/// A word solution towards the canonical goal (`reversed` false, line in
/// the frame of `cn.c`) or towards `ci = c⁻¹` (line in the frame of `ci`
/// itself): kept when faster than the best by more than the state's margin;
/// true when there was a solution.
pub fn word_keep(st: &mut WordsState, sol: WordSol, reversed: bool, cn: Canon, ci: P3) -> bool {
    if !sol.ok {
        return false;
    }
    st.bound = st.bound.min(sol.t);
    let s = Sol { theta0: sol.theta0, y0: sol.y0, t: sol.t, ok: true, win: true };
    let cand = if reversed {
        reversed_record(s, Canon { c: ci, rot: 0, reflect: false }, ci, cn)
    } else {
        generic_record(s, cn)
    };
    st.fams = note_family(st.fams, cand);
    if sol.t < st.best - st.margin {
        st.best = sol.t;
        st.rec = cand;
    }
    true
}

/// A kernel record as a table record (times in f32).
#[inline]
pub fn finish_rec(r: Rec) -> NodeRecord {
    NodeRecord { time: r.time as f32, theta0: r.theta0 as f32, y0: r.y0 as f32, label: r.label }
}

/// What the words kernel writes per node: the node's record and, when a
/// candidate of another family tied with it ([`TIE`]), that candidate
/// (time [`BIG`] otherwise).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WordsOut {
    /// The node's record.
    pub rec: NodeRecord,
    /// The tying candidate.
    pub alt: NodeRecord,
}

/// The `words_node` kernel's twin: the refine stage's record `rec` of local
/// node `l` (with the tangent stage's word candidates `tout`) improved by
/// the short words, as the node's table record ([`INCOMPLETE`] when the
/// search could not be completed, [`TIE`] with the tying candidate when
/// one of another family came within [`TIE_BAND`]).
pub fn words_node(
    p: &GridParams,
    arcs: &ArcTable,
    l: u32,
    tout: &TangentOut,
    rec: Rec,
) -> WordsOut {
    let mut rec = rec;
    let overflow = rec.label & WORDS_OVERFLOW != 0;
    rec.label &= !WORDS_OVERFLOW;
    if rec.label & 0xFF == 0 {
        return WordsOut { rec: finish_rec(rec), alt: no_alt() };
    }
    let g = node_goal(p, l);
    let cn = canonicalize(g);
    let c = cn.c;
    if (c.x * c.x + c.y * c.y).sqrt() > p.generic_radius {
        let mut out = WordsOut { rec: finish_rec(rec), alt: no_alt() };
        if rec.time >= BIG {
            out.rec.label |= INCOMPLETE;
        }
        return out;
    }
    let ci = inverse(c);
    let cr = canonicalize(ci);
    let ub = ((c.x * c.x + c.y * c.y).sqrt() + wrap(c.th).abs()) * (1.0 + 1.0e-9);
    let margin = REVERSE_MARGIN + TIE_REL * goal_size(c);
    let mut st =
        WordsState { rec, best: rec.time, bound: rec.bound.min(ub), fams: rec.fams, margin };
    let shrink = slack_scale(c);
    let mut incomplete = false;
    // One loop over the stage's jobs, as the kernel (each solver has one
    // call site there): phase 0, every word candidate's word towards the
    // goal, its reversal towards the inverse, and when neither converges the
    // same for the word less its last, then its first segment (`stage`
    // 0..6); phase 1, the three-segment words of the goal and of its
    // reversal (`stage` 0, 1); phase 2, the best word less its first, then
    // its last segment (`stage` 0, 1).
    let (mut phase, mut k, mut stage, mut found) = (0u32, 0usize, 0u32, false);
    let mut w = empty_word();
    loop {
        let mut job;
        let mut rev = false;
        if phase == 0 {
            if stage == 0 {
                if k >= WORD_SEEDS as usize {
                    phase = 1;
                    continue;
                }
                let ts = tout.words[k];
                if ts.t >= BIG {
                    phase = 1;
                    continue;
                }
                if ts.t + ts.dwell - WORD_SLACK * shrink >= st.bound {
                    k += 1;
                    continue;
                }
                if k + 1 == WORD_SEEDS as usize && overflow {
                    incomplete = true;
                }
                w = walk_word(arcs, ts.walk, ts.u0, ts.w1);
                found = false;
            }
            job = if stage < 2 {
                w
            } else if stage < 4 {
                word_slice(w, 0, w.n.saturating_sub(1))
            } else {
                word_slice(w, 1.min(w.n), w.n)
            };
            rev = stage & 1 == 1;
            stage += 1;
            if stage == 2 && (found || !(w.n > 3 && w.n <= MAX_WORD)) {
                stage = 6;
            }
            if stage == 6 {
                stage = 0;
                k += 1;
            }
        } else if phase == 1 {
            if stage >= 2 || (c.x * c.x + c.y * c.y).sqrt() >= SHORT_GOAL {
                phase = 2;
                stage = 0;
                w = empty_word();
                let fam = st.rec.label & 0xFF;
                if (fam == 1 || fam == 2) && st.rec.time < BIG {
                    let (th, y) = apply_line(cn.rot, cn.reflect, st.rec.theta0, st.rec.y0);
                    w = extremal_word(th, y, st.rec.time);
                }
                continue;
            }
            let goal = if stage == 1 { cr.c } else { c };
            let s = solve_short(goal, st.best.min(ub));
            if s.ok {
                let sol = Sol { theta0: s.theta0, y0: s.y0, t: s.t, ok: true, win: true };
                let cand = if stage == 1 {
                    reversed_record(sol, cr, ci, cn)
                } else {
                    generic_record(sol, cn)
                };
                st.fams = note_family(st.fams, cand);
                if s.t < st.best - st.margin {
                    st.best = s.t;
                    st.rec = cand;
                }
            }
            stage += 1;
            continue;
        } else {
            if stage >= 2 || !(w.n >= 4 && w.n <= MAX_DROP_WORD) {
                break;
            }
            job = if stage == 0 { word_slice(w, 1, w.n) } else { word_slice(w, 0, w.n - 1) };
            stage += 1;
        }
        let mut goal = c;
        if rev {
            job = word_reversed(job);
            goal = ci;
        }
        if word_keep(&mut st, refine_word(job, goal), rev, cn, ci) {
            found = true;
        }
    }
    let tie = family_tie(st.fams, st.rec.label & 0xFF, st.rec.time);
    let mut out = WordsOut { rec: finish_rec(st.rec), alt: no_alt() };
    if tie > 0 {
        let k = tie as usize - 1;
        out.rec.label |= TIE;
        out.alt = NodeRecord {
            time: st.fams.t[k] as f32,
            theta0: st.fams.th[k] as f32,
            y0: st.fams.y[k] as f32,
            label: st.fams.label[k],
        };
    }
    if incomplete || st.rec.time >= BIG {
        out.rec.label |= INCOMPLETE;
    }
    out
}

/// The family (1 roll, 2 shuffle, 3 tangent) of the best candidate of
/// another family than the winner's `fam` that came within
/// `TIE_BAND·(1 + t)` of its time `t`, or 0: the exact solver's choice
/// between near-equal candidates (the faster by its tie window, else the
/// first found or the one with fewer segments) is the host's to make.
pub fn family_tie(fams: Fams, fam: u32, t: F) -> u32 {
    let mut best = 0u32;
    for f in 1..=3u32 {
        let tf = fams.t[f as usize - 1];
        if f != fam
            && tf <= t + TIE_BAND * (1.0 + t)
            && (best == 0 || tf < fams.t[best as usize - 1])
        {
            best = f;
        }
    }
    best
}

/// No tying candidate.
#[inline]
fn no_alt() -> NodeRecord {
    NodeRecord { time: BIG as f32, theta0: 0.0, y0: 0.0, label: 0 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use omnisynth::internal::model::Pose;

    /// A short goal whose optimum the exact solver finds as a three-segment
    /// word: the closed form finds the same time.
    #[test]
    fn short_words_match_the_exact_solver() {
        let mut checked = 0;
        for (x, y, th) in [(0.0, 0.125, 0.0), (0.3, 0.1, 0.2), (0.05, 0.02, -0.1), (1.0, 0.5, 1.0)]
        {
            let g = Pose::new(x, y, th);
            let exact = omnisynth::solve(&Pose::IDENTITY, &g).unwrap();
            let s = solve_short(P3 { x: x as F, y: y as F, th: th as F }, exact.time() as F + 0.5);
            if exact.segments().len() == 3 {
                assert!(s.ok, "{g:?}: exact {}", exact.time());
                checked += 1;
            }
            if s.ok {
                let tol = if F::EPSILON > 1e-10 { 1e-4 } else { 1e-9 };
                assert!(
                    s.t as f64 >= exact.time() - tol,
                    "{g:?}: word {} below exact {}",
                    s.t,
                    exact.time()
                );
                if exact.segments().len() == 3 {
                    assert!(
                        (s.t as f64 - exact.time()).abs() < tol,
                        "{g:?}: {} vs {}",
                        s.t,
                        exact.time()
                    );
                }
            }
        }
        assert!(checked > 0);
    }

    /// A walk's word has the walk's arcs' pieces, merged.
    #[test]
    fn walk_words_are_the_walks_pieces() {
        let arcs = ArcTable::global();
        for code in 0u32..512 {
            let wi = walk_info(arcs, code);
            if wi.len == 0 {
                continue;
            }
            let w = walk_word(arcs, code, 0.0, THIRD_PI);
            let want: F = arcs.arcs[wi.first].info[1] + wi.interior_t + arcs.arcs[wi.last].info[1];
            let got: F = w.t[..w.n as usize].iter().sum();
            assert!((got - want).abs() < 1e-5, "walk {code}: {got} vs {want}");
            for k in 1..w.n as usize {
                assert_ne!(w.ctrl[k], w.ctrl[k - 1], "walk {code}: unmerged");
            }
        }
    }
}
