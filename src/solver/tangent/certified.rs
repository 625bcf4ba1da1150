//! One tangent walk solved at one goal with a proof that no root is missed
//! (docs/MATH.md §10): the walk's offset residual is bounded on windows of
//! start progress, proved monotone (one root, found by a bracketed Newton
//! iteration) or proved empty by a Lipschitz bound, and otherwise split; a
//! window that stays undecided makes the answer [`WalkAnswer::Unsure`], and
//! the caller asks the walk search ([`super::solve_walk_id`]). The table-seeded
//! solve calls it for cells whose corners share one walk.

use super::graph::{arcs, walk_arcs_of_id, walk_interior, walk_trajectory, Arc, MAX_WALK_ARCS};
use super::roots::INTERVAL_EPS;
use super::walk::{dwell_tolerance, root_tolerance, TangentRoot, WalkTerms, Y_SPAN};
use crate::model::Pose;
use crate::trajectory::{SwitchingLine, Trajectory};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_3, PI, TAU};
use std::sync::OnceLock;

/// Deepest halving of a window on which neither the monotonicity nor the
/// Lipschitz exclusion holds (deeper goals are left to the walk search).
pub const MAX_SPLIT_DEPTH: u32 = 6;

/// Safeguarded Newton steps at most per bracketed root (a bisection step
/// halves the bracket, so 80 steps reach any f64 bracket's resolution).
pub const MAX_NEWTON_STEPS: usize = 80;

/// Newton stops when its next step is below this many ulps of the iterate.
const NEWTON_STEP_ULPS: f64 = 4.0;

/// Angle intervals are widened by this on each side before bounding
/// `|sin|`/`|cos|` over them, so that rounding of the interval's ends cannot
/// hide an extremum; the bounds then also absorb the rounding of `sin`/`cos`.
const ANGLE_PAD: f64 = 1e-12;

/// Relative margin of the monotonicity certificate and absolute margin (per
/// unit of `1 + |p|`) of the Lipschitz exclusion: far above the rounding of
/// the residual's evaluation (`~1e-15·(1 + |p|)`).
const CERT_MARGIN: f64 = 1e-9;

/// Most roots the certified walk solve isolates in one window (a window with
/// more is left to the walk search, as an undecided one is; one or two is usual).
pub const MAX_WINDOW_ROOTS: usize = 8;

/// The roots found in one window, with their states when Newton has them
/// (a fixed buffer: no allocation per goal).
struct Roots {
    at: [(f64, Option<Ends>); MAX_WINDOW_ROOTS],
    len: usize,
}

impl Roots {
    fn new() -> Roots {
        Roots { at: [(0.0, None); MAX_WINDOW_ROOTS], len: 0 }
    }

    /// Adds a root; `false` when the buffer is full.
    fn push(&mut self, root: (f64, Option<Ends>)) -> bool {
        let Some(slot) = self.at.get_mut(self.len) else { return false };
        *slot = root;
        self.len += 1;
        true
    }

    fn as_slice(&self) -> &[(f64, Option<Ends>)] {
        &self.at[..self.len]
    }
}

/// What [`solve_walk_certified`] proved about one walk at one goal.
#[derive(Clone, Debug)]
pub enum WalkAnswer {
    /// The walk's best root with dwell ≥ −tolerance.
    Root(TangentRoot),
    /// The walk has no root with dwell ≥ −tolerance.
    NoRoot,
    /// Some interval could not be decided (a point interval, a residual
    /// neither monotone nor excluded after [`MAX_SPLIT_DEPTH`] halvings, or
    /// Newton not converging): ask [`super::solve_walk_id`].
    Unsure,
}

/// One constant-control piece of an arc, for bounding and differentiating
/// the offset `y` along the arc's heading progress `w`.
#[derive(Clone, Copy, Debug)]
struct Piece {
    /// Progress at the piece's start and end.
    w0: f64,
    w1: f64,
    /// Body velocity and `1/|ω|`.
    ux: f64,
    uy: f64,
    inv_om: f64,
    /// `|u|/|ω|`, the largest `|dy/dw|` on the piece.
    gain: f64,
    /// Direction `γ` of the body velocity: `dy/dw = gain·sin(θ + γ)`.
    gamma: f64,
}

/// The pieces of the twelve arcs (three at most per arc).
struct ArcPieces {
    pieces: [[Piece; 3]; 12],
    count: [usize; 12],
    /// The largest [`Piece::gain`] of all (4: `|u|/|ω|` of every `C`).
    max_gain: f64,
}

fn arc_pieces() -> &'static ArcPieces {
    static P: OnceLock<ArcPieces> = OnceLock::new();
    P.get_or_init(|| {
        let empty =
            Piece { w0: 0.0, w1: 0.0, ux: 0.0, uy: 0.0, inv_om: 0.0, gain: 0.0, gamma: 0.0 };
        let mut out = ArcPieces { pieces: [[empty; 3]; 12], count: [0; 12], max_gain: 0.0 };
        for (n, arc) in arcs().iter().enumerate() {
            let mut w = 0.0;
            for (k, s) in arc.segs.iter().enumerate() {
                let tw = s.twist();
                let om = tw.omega.abs();
                let w_end = w + om * s.duration;
                out.pieces[n][k] = Piece {
                    w0: w,
                    w1: w_end,
                    ux: tw.ux,
                    uy: tw.uy,
                    inv_om: 1.0 / om,
                    gain: tw.ux.hypot(tw.uy) / om,
                    gamma: tw.uy.atan2(tw.ux),
                };
                w = w_end;
            }
            out.count[n] = arc.segs.len();
            for p in &out.pieces[n][..arc.segs.len()] {
                out.max_gain = out.max_gain.max(p.gain * (1.0 + CERT_MARGIN));
            }
        }
        out
    })
}

/// Largest `|x|` for which the interval bounds' `(|sin x|, |cos x|)` is
/// within [`ABS_TRIG_ERROR`] of the true values (their angles stay below 30).
pub const ABS_TRIG_RANGE: f64 = 100.0;

/// Error bound of the interval bounds' `(|sin x|, |cos x|)` on
/// `|x| ≤` [`ABS_TRIG_RANGE`], far below the bounds' angle padding (1e-12),
/// which absorbs it.
pub const ABS_TRIG_ERROR: f64 = 1e-14;

/// `(|sin x|, |cos x|)` for the interval bounds, without a library call:
/// `x` reduced by the nearest multiple of `π/2` (in two parts) to
/// `|r| ≤ π/4`, then Taylor polynomials to `r¹⁵` and `r¹⁶` (truncation
/// below 1e-16). The bounds called libm's `sin`/`cos` about nine times per
/// goal, a sixth of the certified walk solve's time.
#[inline]
fn abs_sin_cos(x: f64) -> (f64, f64) {
    // π/2 as the f64 nearest it plus the rest.
    const PIO2_HI: f64 = FRAC_PI_2;
    const PIO2_LO: f64 = 6.123_233_995_736_766e-17;
    // Adding and subtracting 1.5·2^52 rounds to the nearest integer.
    const ROUND: f64 = 6_755_399_441_055_744.0;
    let k = (x * std::f64::consts::FRAC_2_PI + ROUND) - ROUND;
    let r = (x - k * PIO2_HI) - k * PIO2_LO;
    let z = r * r;
    let s = r
        * (1.0
            + z * (-1.0 / 6.0
                + z * (1.0 / 120.0
                    + z * (-1.0 / 5_040.0
                        + z * (1.0 / 362_880.0
                            + z * (-1.0 / 39_916_800.0
                                + z * (1.0 / 6_227_020_800.0 - z / 1_307_674_368_000.0)))))));
    let c = 1.0
        + z * (-0.5
            + z * (1.0 / 24.0
                + z * (-1.0 / 720.0
                    + z * (1.0 / 40_320.0
                        + z * (-1.0 / 3_628_800.0
                            + z * (1.0 / 479_001_600.0
                                + z * (-1.0 / 87_178_291_200.0 + z / 20_922_789_888_000.0)))))));
    if (k as i64) & 1 == 0 {
        (s.abs(), c.abs())
    } else {
        (c.abs(), s.abs())
    }
}

/// `⌈x⌉` for `|x| < 2^52` without a library call.
#[inline]
fn ceil_small(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t < x {
        t + 1.0
    } else {
        t
    }
}

/// `max |sin x|` over `[lo, hi]`, from above.
fn max_abs_sin(lo: f64, hi: f64) -> f64 {
    let (lo, hi) = (lo - ANGLE_PAD, hi + ANGLE_PAD);
    // A maximum of |sin| (x = π/2 + kπ) inside?
    let k = ceil_small((lo - FRAC_PI_2) / PI);
    if FRAC_PI_2 + k * PI <= hi {
        return 1.0;
    }
    abs_sin_cos(lo).0.max(abs_sin_cos(hi).0) + ANGLE_PAD
}

/// `min |cos x|` over `[lo, hi]`, from below.
fn min_abs_cos(lo: f64, hi: f64) -> f64 {
    let (lo, hi) = (lo - ANGLE_PAD, hi + ANGLE_PAD);
    let k = ceil_small((lo - FRAC_PI_2) / PI);
    if FRAC_PI_2 + k * PI <= hi {
        return 0.0;
    }
    (abs_sin_cos(lo).1.min(abs_sin_cos(hi).1) - ANGLE_PAD).max(0.0)
}

/// `max |cos x|` over `[lo, hi]`, from above.
fn max_abs_cos(lo: f64, hi: f64) -> f64 {
    max_abs_sin(lo + FRAC_PI_2, hi + FRAC_PI_2)
}

/// The states of [`Walk::ends_at`]: the start on the first arc with its
/// heading's sine and cosine, the end on the last arc, and the residual.
#[derive(Clone, Copy, Debug)]
struct Ends {
    s: Pose,
    st: f64,
    ct: f64,
    e: Pose,
    f: f64,
}

/// One walk at one goal: the arcs, the heading equation of one winding and
/// the goal's terms.
struct Walk<'a> {
    first: &'a Arc,
    last: &'a Arc,
    first_pieces: &'a [Piece],
    last_pieces: &'a [Piece],
    /// `θ_from` of the first arc and of the last, and their directions.
    th_first: f64,
    th_last: f64,
    d0: f64,
    dn: f64,
    /// `w1 = A + B·u`.
    big_a: f64,
    big_b: f64,
    /// Goal position and its polar form `g_x sin θ + g_y cos θ = r·sin(θ + β)`.
    gx: f64,
    gy: f64,
    r: f64,
    beta: f64,
    /// The largest `|dy/dw|` of any arc piece.
    max_gain: f64,
}

impl Walk<'_> {
    /// End progress on the last arc for start progress `u`.
    #[inline]
    fn w1(&self, u: f64) -> f64 {
        (self.big_a + self.big_b * u).clamp(0.0, FRAC_PI_3)
    }

    /// The residual at `u` (as in the walk search).
    #[inline]
    fn f(&self, u: f64) -> f64 {
        self.ends_at(u).f
    }

    /// The line-frame states at both ends of the arcs for start progress `u`
    /// and the residual there.
    #[inline]
    fn ends_at(&self, u: f64) -> Ends {
        let (s, st, ct) = self.first.state_at(u);
        let e = self.last.pose_at(self.w1(u));
        Ends { s, st, ct, e, f: e.y - s.y - (self.gx * st + self.gy * ct) }
    }

    /// The states and residual at `u` ([`Walk::ends_at`]) and the residual's
    /// derivative there.
    #[inline]
    fn ends_and_df(&self, u: f64) -> (Ends, f64) {
        let w1 = self.w1(u);
        let (s, st, ct) = self.first.state_at(u);
        let (e, se, ce) = self.last.state_at(w1);
        let f = e.y - s.y - (self.gx * st + self.gy * ct);
        let dy = |pieces: &[Piece], w: f64, sn: f64, cs: f64| {
            let p = pieces.iter().find(|p| w <= p.w1).unwrap_or(&pieces[pieces.len() - 1]);
            (sn * p.ux + cs * p.uy) * p.inv_om
        };
        let df = self.big_b * dy(self.last_pieces, w1, se, ce)
            - dy(self.first_pieces, u, st, ct)
            - self.d0 * (self.gx * ct - self.gy * st);
        (Ends { s, st, ct, e, f }, df)
    }

    /// Upper bound of `|dy/dw|` over progress `[wa, wb]` of an arc.
    fn dy_bound(pieces: &[Piece], th_from: f64, dir: f64, wa: f64, wb: f64) -> f64 {
        let mut m: f64 = 0.0;
        for p in pieces {
            let (a, b) = (wa.max(p.w0), wb.min(p.w1));
            if a > b + ANGLE_PAD || p.gain == 0.0 {
                continue;
            }
            let (ta, tb) = (th_from + dir * a + p.gamma, th_from + dir * b + p.gamma);
            m = m.max(p.gain * max_abs_sin(ta.min(tb), ta.max(tb)));
        }
        m * (1.0 + CERT_MARGIN)
    }

    /// Bounds over `[a, b]`: `(lower bound of |f'| where positive, else 0;
    /// upper bound of |f'|)`.
    fn derivative_bounds(&self, a: f64, b: f64) -> (f64, f64) {
        let (ta, tb) =
            (self.th_first + self.d0 * a + self.beta, self.th_first + self.d0 * b + self.beta);
        let (lo, hi) = (ta.min(tb), ta.max(tb));
        let cmin = self.r * min_abs_cos(lo, hi) * (1.0 - CERT_MARGIN);
        // Far goals: the goal term alone beats both arcs' largest |dy/dw|.
        let quick = cmin - 2.0 * self.max_gain;
        if quick > 0.0 {
            return (quick, self.r + 2.0 * self.max_gain);
        }
        let ms = Self::dy_bound(self.first_pieces, self.th_first, self.d0, a, b);
        let (wa, wb) = (self.w1(a), self.w1(b));
        let me = Self::dy_bound(self.last_pieces, self.th_last, self.dn, wa.min(wb), wa.max(wb));
        let cmax = self.r * max_abs_cos(lo, hi) * (1.0 + CERT_MARGIN);
        ((cmin - ms - me).max(0.0), cmax + ms + me)
    }

    /// The roots of `f` in `[a, b]` (end values `fa`, `fb`) into `out`;
    /// `false` when some part could not be decided (or `out` is full).
    #[allow(clippy::too_many_arguments)]
    fn isolate(
        &self,
        a: f64,
        b: f64,
        fa: f64,
        fb: f64,
        seed: f64,
        depth: u32,
        out: &mut Roots,
    ) -> bool {
        if fa == 0.0 && !out.push((a, None)) {
            return false;
        }
        if fb == 0.0 && !out.push((b, None)) {
            return false;
        }
        let (lo, hi) = self.derivative_bounds(a, b);
        if lo > 0.0 {
            // Monotone: one root at most, inside iff the end values differ in sign.
            if (fa > 0.0) != (fb > 0.0) && fa != 0.0 && fb != 0.0 {
                match self.newton(a, b, fa, seed) {
                    Some((u, ends)) => return out.push((u, Some(ends))),
                    None => return false,
                }
            }
            return true;
        }
        let noise = CERT_MARGIN * (1.0 + self.r);
        if fa.abs() + fb.abs() > hi * (b - a) + noise {
            return true;
        }
        if depth >= MAX_SPLIT_DEPTH {
            return false;
        }
        let m = 0.5 * (a + b);
        let fm = self.f(m);
        // The midpoint is reported once, by the left half.
        let fm_right = if fm == 0.0 { f64::MIN_POSITIVE.copysign(fb) } else { fm };
        self.isolate(a, m, fa, fm, seed, depth + 1, out)
            && self.isolate(m, b, fm_right, fb, seed, depth + 1, out)
    }

    /// The root of a monotone `f` in `[a, b]` with `f(a) = fa` and a sign
    /// change: Newton from `seed` (or the secant point), bisecting whenever a
    /// step leaves the bracket, to machine precision; with the states there.
    fn newton(&self, mut a: f64, mut b: f64, fa: f64, seed: f64) -> Option<(f64, Ends)> {
        let positive_at_a = fa > 0.0;
        let mut u = if seed > a && seed < b { seed } else { 0.5 * (a + b) };
        for _ in 0..MAX_NEWTON_STEPS {
            let (ends, df) = self.ends_and_df(u);
            let f = ends.f;
            if f == 0.0 {
                return Some((u, ends));
            }
            if (f > 0.0) == positive_at_a {
                a = u;
            } else {
                b = u;
            }
            let step = f / df;
            // Converged: the next step would move `u` by a few ulps at most.
            if step.abs() <= NEWTON_STEP_ULPS * f64::EPSILON * u.abs().max(f64::EPSILON) {
                return Some((u, ends));
            }
            let mut next = u - step;
            if !(next > a && next < b) {
                next = 0.5 * (a + b);
                if next <= a || next >= b {
                    // The bracket is at f64 resolution.
                    return Some((u, ends));
                }
            }
            u = next;
        }
        None
    }
}

/// The exact best root of walk `id` at the canonical goal `g` (the answer of
/// [`super::solve_walk_id`]), certified as in the module docs.
/// `seed_theta0` is a line heading near the expected root (the stored `θ0`
/// of a table node); any value is safe, a good one saves Newton steps.
#[must_use]
pub fn solve_walk_certified(g: &Pose, id: u16, seed_theta0: f64) -> WalkAnswer {
    match certify_walk(g, id, seed_theta0) {
        Certified::Root(b) => WalkAnswer::Root(TangentRoot {
            time: b.time,
            dwell: b.dwell,
            line: b.line,
            walk: b.walk().to_vec(),
            u0: b.u0,
            w1: b.w1,
            end_line: b.end_line,
        }),
        Certified::NoRoot => WalkAnswer::NoRoot,
        Certified::Unsure => WalkAnswer::Unsure,
    }
}

/// A walk's best root as [`certify_walk`] finds it: a [`TangentRoot`] with
/// its walk in a fixed array.
#[derive(Clone, Copy, Debug)]
pub(crate) struct WalkRoot {
    time: f64,
    dwell: f64,
    line: SwitchingLine,
    u0: f64,
    w1: f64,
    end_line: SwitchingLine,
    arcs: [usize; MAX_WALK_ARCS],
    len: usize,
}

impl WalkRoot {
    fn walk(&self) -> &[usize] {
        &self.arcs[..self.len]
    }

    /// The root's time (arcs plus dwell).
    pub(crate) fn time(&self) -> f64 {
        self.time
    }

    /// [`TangentRoot::trajectory`].
    pub(crate) fn trajectory(&self) -> Trajectory {
        walk_trajectory(self.walk(), self.u0, self.w1, self.dwell, self.line)
    }
}

/// [`WalkAnswer`] with a [`WalkRoot`] (no allocation).
pub(crate) enum Certified {
    Root(WalkRoot),
    NoRoot,
    Unsure,
}

/// [`solve_walk_certified`], its root's walk not yet in a `Vec`.
pub(crate) fn certify_walk(g: &Pose, id: u16, seed_theta0: f64) -> Certified {
    let Some((arcs_of_walk, len)) = walk_arcs_of_id(id) else { return Certified::NoRoot };
    let walk = &arcs_of_walk[..len];
    let arcs = arcs();
    let pieces = arc_pieces();
    let (h_last, interior_t, interior_x) = walk_interior(walk);
    let (i0, i1) = (walk[0], walk[walk.len() - 1]);
    let (first, last) = (&arcs[i0], &arcs[i1]);
    let (root_tol, dwell_tol) = (root_tolerance(g), dwell_tolerance(g));
    let x_last_node = first.delta_x() + interior_x;
    let t_first = first.time();
    let terms = WalkTerms { first, last, x_last_node, t_first, interior_t };
    let (d0, dn) = (first.dir as f64, last.dir as f64);
    let th_first = first.from as f64 * FRAC_PI_3;
    let r = g.x.hypot(g.y);
    let beta = g.y.atan2(g.x);
    let seed_u = (d0 * (seed_theta0 - th_first)).rem_euclid(TAU);
    // The start progress at the centres of the windows where
    // |r·sin(θ + β)| ≤ Y_SPAN, and their half-width (the same for every winding).
    let window_centres = [-beta, PI - beta].map(|c| (d0 * (c - th_first)).rem_euclid(TAU));
    let alpha = if r > Y_SPAN { (Y_SPAN / r).asin() } else { 0.0 };
    // The best root so far: (time, dwell, u0, w1, start state, end state).
    let mut best: Option<(f64, f64, f64, f64, Pose, Pose)> = None;
    for m in -2..=2 {
        let target = g.theta + TAU * m as f64 - h_last;
        let (big_a, big_b) = (dn * target, dn * d0);
        let (c1, c2) = ((0.0 - big_a) / big_b, (FRAC_PI_3 - big_a) / big_b);
        let lo = c1.min(c2).max(0.0);
        let hi = c1.max(c2).min(FRAC_PI_3);
        if lo > hi + INTERVAL_EPS {
            continue;
        }
        let hi = hi.max(lo);
        if hi - lo < INTERVAL_EPS {
            return Certified::Unsure;
        }
        let w = Walk {
            first,
            last,
            first_pieces: &pieces.pieces[i0][..pieces.count[i0]],
            last_pieces: &pieces.pieces[i1][..pieces.count[i1]],
            th_first,
            th_last: last.from as f64 * FRAC_PI_3,
            d0,
            dn,
            big_a,
            big_b,
            gx: g.x,
            gy: g.y,
            r,
            beta,
            max_gain: pieces.max_gain,
        };
        // The windows of start progress where |r·sin(θ + β)| ≤ Y_SPAN.
        let mut windows = [(0.0, -1.0); 4];
        if r <= Y_SPAN {
            windows[0] = (lo, hi);
        } else {
            let mut k = 0;
            for u_c in window_centres {
                for shift in [0.0, -TAU] {
                    let (a, b) = ((u_c + shift - alpha).max(lo), (u_c + shift + alpha).min(hi));
                    if a <= b {
                        windows[k] = (a, b);
                        k += 1;
                    }
                }
            }
        }
        for &(a, b) in windows.iter().filter(|(a, b)| a <= b) {
            let (ea, eb) = (w.ends_at(a), w.ends_at(b));
            let mut roots = Roots::new();
            if !w.isolate(a, b, ea.f, eb.f, seed_u, 0, &mut roots) {
                return Certified::Unsure;
            }
            // The window's ends are candidates too, as in the walk search: a
            // root exactly at an end (u0 = π/3, the first arc used up) has no
            // sign change beside it (the tolerance test below decides). Their
            // states are the ones just computed for the residual, as Newton's
            // roots come with theirs.
            let ends = [(a, Some(ea)), (b, Some(eb))];
            for &(u0, known) in roots.as_slice().iter().chain(&ends) {
                let w1 = w.w1(u0);
                let Ends { s, st, ct, e, f } = known.unwrap_or_else(|| w.ends_at(u0));
                if f.abs() > root_tol {
                    continue;
                }
                let (dwell, time) = terms.dwell_and_time(g, u0, w1, &s, st, ct, e.x);
                if dwell >= -dwell_tol && best.is_none_or(|b| time < b.0) {
                    best = Some((time, dwell, u0, w1, s, e));
                }
            }
        }
    }
    match best {
        Some((time, dwell, u0, w1, s, e)) => Certified::Root(WalkRoot {
            time,
            dwell,
            line: SwitchingLine { theta0: s.theta, y0: s.y },
            u0,
            w1,
            end_line: SwitchingLine { theta0: e.theta, y0: e.y },
            arcs: arcs_of_walk,
            len,
        }),
        None => Certified::NoRoot,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::tangent;
    use omnisynth_testkit::unit;

    /// The bounds' trigonometry is within [`ABS_TRIG_ERROR`] of libm's on
    /// seeded random angles up to [`ABS_TRIG_RANGE`], at multiples of `π/4`
    /// (quadrant edges) and at 0; `ceil_small` is `ceil`.
    #[test]
    fn bound_trigonometry_is_libms() {
        let mut rng = 0x5EED_7A16;
        let mut xs: Vec<f64> = (0..200_000)
            .map(|_| ABS_TRIG_RANGE * (2.0 * unit(&mut rng) - 1.0) * unit(&mut rng).powi(3))
            .collect();
        xs.extend((-127..=127).map(|k| k as f64 * std::f64::consts::FRAC_PI_4));
        xs.extend([0.0, -0.0, 1e-300, ABS_TRIG_RANGE, -ABS_TRIG_RANGE]);
        for x in xs {
            let (s, c) = abs_sin_cos(x);
            let err = (s - x.sin().abs()).abs().max((c - x.cos().abs()).abs());
            assert!(err <= ABS_TRIG_ERROR, "x = {x}: off by {err:e}");
            let y = x / 3.0;
            assert_eq!(ceil_small(y), y.ceil(), "ceil({y})");
        }
    }

    /// The certified walk solve gives the walk search's answer (same best
    /// root time, same "no root") on random canonical goals, for the walks of
    /// the goal's tangent roots (the optimal walk among them) and a random
    /// walk, with a random seed heading, and is rarely unsure.
    #[test]
    fn certified_walk_equals_the_walk_search() {
        let mut rng = 0x5EED_0001;
        let (mut unsure, mut roots, mut n) = (0, 0, 0);
        for _ in 0..1500 {
            let r = 12.0 * unit(&mut rng).sqrt();
            let a = FRAC_PI_3 * unit(&mut rng);
            let g = Pose::new(r * a.cos(), r * a.sin(), PI * (2.0 * unit(&mut rng) - 1.0));
            let len = 2 + (unit(&mut rng) * 4.0) as u16;
            let bits = (unit(&mut rng) * (1 << (len - 1)) as f64) as u16;
            let random = (unit(&mut rng) * 12.0) as u16 | (len - 2) << 4 | bits << 6;
            let (_, found) = tangent::best_tangent(&g, tangent::WalkSearch::default());
            let mut ids: Vec<u16> = found.iter().filter_map(|r| r.walk_id()).collect();
            ids.sort_unstable();
            ids.dedup();
            ids.push(random);
            for id in ids {
                n += 1;
                let seed = TAU * unit(&mut rng);
                let slow = tangent::solve_walk_id(&g, id);
                match (solve_walk_certified(&g, id, seed), slow) {
                    (WalkAnswer::Root(f), Some(s)) => {
                        roots += 1;
                        assert!(
                            (f.time - s.time).abs() <= 1e-9 * s.time.max(1.0),
                            "{g:?} walk {id}: {} vs {}",
                            f.time,
                            s.time
                        );
                        let (tf, ts) = (f.trajectory(), s.trajectory());
                        assert!(tf.end_pose().distance(&g) < 1e-9, "{g:?} walk {id} misses");
                        assert!((tf.time() - ts.time()).abs() <= 1e-9 * ts.time().max(1.0));
                    }
                    (WalkAnswer::NoRoot, None) => {}
                    (WalkAnswer::Unsure, _) => unsure += 1,
                    (f, s) => panic!("{g:?} walk {id}: {f:?} vs {s:?}"),
                }
            }
        }
        println!("{n} walks: {roots} with a root, {unsure} unsure");
        assert!(roots > n / 4, "only {roots} of {n} walks with a root");
        assert!(unsure * 10 < n, "{unsure} of {n} unsure");
    }
}
