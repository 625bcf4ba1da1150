//! Goals next to a pure rotation (docs/MATH.md §11.9): the first-order
//! optimum of the turn's *pushes*, as candidate words.
//!
//! Turning by `θ` (sign `s`) at the spin vertex `S = (0, 0, s·w)` costs
//! `|θ|/w`; using a neighbour `V` of `S` for `dt` instead costs the *excess*
//! `e_V·dt`, `e_V = 1 − sω_V/w`, and moves the robot by `R(φ)u_V·dt` at
//! heading `φ`: per unit of excess, `R(φ)d_V` with `d_V = u_V/e_V`, the
//! central projection of `V` from `S` onto `ω = 0` (an edge of `P` from `S`
//! that crosses `ω = 0` projects to its translation, which pushes alike).
//! To first order in `|p|` the least excess that reaches `p` is the gauge of
//! `p` in `K = conv ⋃_{φ ∈ [0, θ]} R(φ)·D`, `D = conv{d_V}`: its boundary is
//! made of arcs of circles about 0 (one push at an interior heading: `S V S`),
//! chords between arc ends (pushes at the start and the end: `V S V'`),
//! rotated edges of `D` (two pushes at one end: `V V' S`, `S V V'`) and
//! tangents from an arc end to a smaller circle (`S V S V'`, `V S V' S`).
//! The words of the least gauges are returned with their first-order
//! durations; [`super::word::solve_extremal`] solves them exactly.

use crate::layout::Layout;
use crate::model::{Pose, Twist};
use std::f64::consts::TAU;

/// Goals with `|p|` up to this fraction of `|θ|` (and at most
/// [`NEAR_SPIN_MAX`]) get the near-spin words.
pub const NEAR_SPIN_RATIO: f64 = 2.0;
/// Largest `|p|` given the near-spin words.
pub const NEAR_SPIN_MAX: f64 = 3.0;
/// Combinations whose first-order excess is within this fraction (plus
/// `|p|`, the size of the second-order terms) of the least are solved.
const MARGIN: f64 = 0.05;
/// At most this many combinations are solved.
const MAX_COMBOS: usize = 6;

/// A push of the first-order problem: pusher `who` used at effective
/// heading progress `phi` with excess `gamma`.
#[derive(Clone, Copy, Debug)]
struct Push {
    /// The push per unit of excess, rotated to its heading: `R(sφ)·d`.
    at: [f64; 2],
    /// Its effective heading progress `φ` (the middle of its own turn).
    phi: f64,
    /// Which pusher.
    who: usize,
    /// Its excess (in a combination).
    gamma: f64,
    /// Where in the turn: at its start (−1), inside (0) or at its end (1).
    end: i8,
}

/// A control that pushes: a neighbour of the spin vertex along an edge of
/// `P`, or the translation where such an edge crosses `ω = 0`.
#[derive(Clone, Copy, Debug)]
struct Pusher {
    control: Twist,
    /// `d = u/e`, the push per unit of excess.
    d: [f64; 2],
    /// `e = 1 − sω/w`, the excess per unit of time.
    excess: f64,
    /// Half its own turn over the push that reaches `|p|` alone, `sω·τ/2`
    /// (`τ = |p|/|u|`): the effective heading lies this far inside the turn.
    shift: f64,
}

/// A candidate word: twists and first-order durations.
pub type Word = (Vec<Twist>, Vec<f64>);

/// The near-spin candidate words for goal `g` (relative, wrapped), best
/// first-order excess first; empty when `P` has no pure spin vertex at its
/// fastest turn or the goal is not near a rotation.
#[must_use]
pub fn words(layout: &Layout, g: &Pose) -> Vec<Word> {
    let th = g.theta;
    let pr = g.x.hypot(g.y);
    if !(th != 0.0 && pr > 0.0 && pr <= NEAR_SPIN_RATIO * th.abs() && pr <= NEAR_SPIN_MAX) {
        return Vec::new();
    }
    let s = th.signum();
    let w = layout.max_spin();
    let tol = 1e-12 * layout.size().max(1.0);
    let Some(spin) =
        layout.vertices().iter().position(|v| v[0].hypot(v[1]) < tol && (v[2] * s - w).abs() < tol)
    else {
        return Vec::new();
    };
    let pushers = pushers(layout, spin, s, w, pr);
    let turn = th.abs();
    let beta = g.y.atan2(g.x);
    let rot = |d: [f64; 2], phi: f64| {
        let (sn, c) = (s * phi).sin_cos();
        [c * d[0] - sn * d[1], sn * d[0] + c * d[1]]
    };
    let push = |who: usize, phi: f64, end: i8| Push {
        at: rot(pushers[who].d, phi),
        phi,
        who,
        gamma: 0.0,
        end,
    };
    // Candidate extreme points of K: the arcs' ends …
    let mut pts: Vec<Push> = Vec::new();
    for (k, q) in pushers.iter().enumerate() {
        if q.shift < turn - q.shift {
            pts.push(push(k, q.shift, -1));
            pts.push(push(k, turn - q.shift, 1));
        }
    }
    let ends = pts.clone();
    let mut combos: Vec<(f64, Vec<Push>)> = Vec::new();
    for (k, q) in pushers.iter().enumerate() {
        let (r, a) = (q.d[0].hypot(q.d[1]), q.d[1].atan2(q.d[0]));
        let inside = |phi: f64| phi > q.shift && phi < turn - q.shift;
        // … the arc point on the goal's bearing: one push …
        let phi = (s * (beta - a)).rem_euclid(TAU);
        if inside(phi) {
            let mut one = push(k, phi, 0);
            one.gamma = pr / r;
            combos.push((one.gamma, vec![one]));
        }
        // … and the tangents from the arcs' ends to this circle.
        for e in &ends {
            let re = e.at[0].hypot(e.at[1]);
            if !(re > r * (1.0 + 1e-12)) {
                continue;
            }
            let ae = e.at[1].atan2(e.at[0]);
            let off = (r / re).acos();
            for t in [ae + off, ae - off] {
                let phi = (s * (t - a)).rem_euclid(TAU);
                if inside(phi) {
                    pts.push(push(k, phi, 0));
                }
            }
        }
    }
    // Pairs: p = a·P_i + b·P_j with a, b ≥ 0.
    for i in 0..pts.len() {
        for j in i + 1..pts.len() {
            let (u, v) = (pts[i].at, pts[j].at);
            let det = u[0] * v[1] - u[1] * v[0];
            if det.abs() < 1e-14 * (u[0].hypot(u[1]) * v[0].hypot(v[1])) {
                continue;
            }
            let a = (g.x * v[1] - g.y * v[0]) / det;
            let b = (u[0] * g.y - u[1] * g.x) / det;
            if a >= 0.0 && b >= 0.0 {
                let (mut pa, mut pb) = (pts[i], pts[j]);
                pa.gamma = a;
                pb.gamma = b;
                combos.push((a + b, vec![pa, pb]));
            }
        }
    }
    combos.sort_by(|a, b| a.0.total_cmp(&b.0));
    let Some(least) = combos.first().map(|c| c.0) else { return Vec::new() };
    let spin_tw = Twist { ux: 0.0, uy: 0.0, omega: s * w };
    let mut out: Vec<Word> = Vec::new();
    for (gamma, pushes) in combos.iter().take(MAX_COMBOS) {
        if *gamma > least * (1.0 + MARGIN + pr) {
            break;
        }
        let mut pushes = pushes.clone();
        pushes.sort_by(|a, b| a.end.cmp(&b.end).then(a.phi.total_cmp(&b.phi)));
        let mut orders = vec![pushes.clone()];
        if pushes.len() == 2 && pushes[0].end == pushes[1].end && pushes[0].end != 0 {
            orders.push(vec![pushes[1], pushes[0]]);
        }
        for order in orders {
            let mut tw = Vec::new();
            let mut t = Vec::new();
            // Heading progress reached so far, and the last spin's index.
            let (mut at, mut last) = (0.0, None);
            for p in &order {
                let q = pushers[p.who];
                let d = p.gamma / q.excess;
                let own = s * q.control.omega * d;
                // A push at the turn's start begins there, one at its end
                // finishes there, one inside turns by `own` about `φ`.
                let begin = match p.end {
                    -1 => at,
                    1 => (turn - own).max(at),
                    _ => (p.phi - 0.5 * own).max(at),
                };
                if begin > at {
                    last = Some(tw.len());
                    tw.push(spin_tw);
                    t.push((begin - at) / w);
                }
                tw.push(q.control);
                t.push(d);
                at = begin + own;
            }
            if turn > at && order.last().is_none_or(|p| p.end != 1) {
                tw.push(spin_tw);
                t.push((turn - at) / w);
            } else if let Some(k) = last {
                // The heading the pushes took or left comes off the last spin.
                t[k] = (t[k] + (turn - at) / w).max(0.0);
            }
            out.push((tw, t));
        }
    }
    out
}

/// The pushers of the spin vertex `spin` (turn sign `s`, rate `w`) for a
/// goal at distance `pr`: its neighbours along the edges of `P` and the
/// translations where those edges cross `ω = 0`.
fn pushers(layout: &Layout, spin: usize, s: f64, w: f64, pr: f64) -> Vec<Pusher> {
    let vs = layout.vertices();
    let mut out = Vec::new();
    for e in layout.edges() {
        let other = match *e {
            [a, b] if a == spin => b,
            [a, b] if b == spin => a,
            _ => continue,
        };
        let v = vs[other];
        let mut controls = vec![Twist { ux: v[0], uy: v[1], omega: v[2] }];
        if let Some(t) =
            layout.translations().iter().find(|t| t.ends.contains(&spin) && t.ends.contains(&other))
        {
            controls.push(Twist { ux: t.u[0], uy: t.u[1], omega: 0.0 });
        }
        for c in controls {
            let excess = 1.0 - s * c.omega / w;
            let speed = c.ux.hypot(c.uy);
            if !(excess > 1e-12 && speed > 0.0) {
                continue;
            }
            let shift = 0.5 * s * c.omega * pr / speed;
            out.push(Pusher { control: c, d: [c.ux / excess, c.uy / excess], excess, shift });
        }
    }
    out
}
