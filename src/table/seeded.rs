//! The table-seeded exact re-solve behind [`Table::solve`](super::Table::solve).
//!
//! A query is folded into the canonical wedge and located among the stored
//! cells. Where the cell's eight corners agree on one candidate (all tangent
//! with one walk id; all roll with switching lines within
//! [`SEEDED_ROLL_AGREE`] of the nearest corner's; all shuffle with switching
//! lines and times within [`SEEDED_AGREE`] of it), that candidate is
//! re-solved exactly at the query; everywhere else, and whenever the seeded
//! candidate fails or is slower than the table predicts (the main grid's
//! interpolation, computed from the corners' records), the caller runs the
//! full solver. Trying each corner's candidate where the corners disagree is
//! not enough: a third walk can be optimal on a sliver thinner than a cell
//! between two others (seen on random goals: walk 6 between the regions of
//! walks 70 and 5 at |p| ≈ 9.5; measured, the best corner walk missed the
//! optimum in 0.9% of such cells, 0.2% with the walks of the 64 nodes
//! around), and two shuffle basins can differ by 1e-4 in
//! time. Those cells go to the full solver, which is exact by definition.
//!
//! **One tangent walk, certified** ([`solve_walk`]). The walk search of
//! [`tangent`] samples the walk's offset residual over its whole admissible
//! start-progress interval for five heading windings and bisects every sign
//! change to machine precision (about 8 µs). Here the same residual
//!
//! `f(u) = y_e(w1(u)) − y_s(u) − (g_x sin θ(u) + g_y cos θ(u))`,
//!
//! (`u` the start progress on the first arc, `θ(u) = θ_from + d0·u` the start
//! heading, `w1 = A + B·u` the end progress on the last arc, `B = ±1`) is
//! solved with a proof that no root is missed:
//!
//! * a root needs `|g_x sin θ + g_y cos θ| = |p|·|sin(θ + β)| = |y_e − y_s|
//!   ≤ Y_SPAN`, so only two narrow windows of `θ` around `−β` and `π − β`
//!   can hold one (the same windows as the walk search);
//! * on an interval of `u`, `|f'| ≥ |p|·min|cos(θ + β)| − max|y_s'| −
//!   max|y_e'|`, with each arc piece's `|dy/dw| = (|u|/|ω|)·|sin(θ + γ)|`
//!   bounded over the interval's headings: where this is positive, `f` is
//!   strictly monotone and the interval holds at most one root, which exists
//!   iff the end values differ in sign and is found by a safeguarded Newton
//!   iteration (bracketed, a bisection step whenever Newton leaves the
//!   bracket) to machine precision;
//! * where it is not, `|f(a)| + |f(b)| > L·(b − a)` (`L` an upper bound of
//!   `|f'|` over the interval) proves the interval empty, and otherwise the
//!   interval is halved, at most [`MAX_SPLIT_DEPTH`] times; an interval still
//!   undecided then makes the answer [`WalkAnswer::Unsure`] (the caller uses
//!   [`tangent::solve_walk_id`]).
//!
//! Every root found gets its dwell and time exactly as in the walk search, and
//! the best one with dwell ≥ −tolerance is the walk's answer: the same root
//! that [`tangent::solve_walk_id`] returns, found with about a tenth of the
//! residual evaluations. The stored line heading of the nearest corner seeds
//! Newton in its bracket.
//!
//! **Roll and shuffle.** A damped Newton refinement of the extremal's
//! `(θ0, y0, T)` from the corners' values interpolated at the query, with
//! little initial damping ([`SEEDED_LM_MU0`]).

use super::grid::{fold, Cell, GridSpec, Locator};
use super::lookup::{node_ratio, normaliser};
use super::record::NodeRecord;
use crate::model::{wrap_angle, Pose};
use crate::search;
use crate::solve;
use crate::tangent::{self, Arc, TangentRoot, INTERVAL_EPS, Y_SPAN};
use crate::trajectory::{Family, SwitchingLine, Trajectory};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_3, PI, TAU};
use std::sync::OnceLock;

/// Goals nearer the start than this are left to the full solver by
/// [`Table::solve`](super::Table::solve) (its spin and short-word cases).
pub const SEEDED_MIN_RADIUS: f64 = 1e-9;

/// Newton iterations for a roll/shuffle seed interpolated from the corners.
pub const SEEDED_MAX_ITER: usize = 20;

/// Levenberg–Marquardt damping at the start of a roll/shuffle refinement
/// from the corners' interpolated `(θ0, y0, T)`. With the solver's
/// [`search::LM_MU0`] (1e-3) most of these seeds need four evaluations of
/// the extremal; with 1e-6 most need three (1.62 → 1.23 µs median on 12,366
/// goals in agreeing roll cells), and one of them did not converge (it goes
/// to the full solver); with 1e-9, 310 did not.
pub const SEEDED_LM_MU0: f64 = 1e-6;

/// Shuffle corners agree (share one basin) when their stored `θ0`, `y0`
/// and `T` are all within this of the nearest corner's. The time test
/// matters: two shuffle basins can have switching lines within 0.01 of each
/// other (a regression goal in `tests/table_lookup.rs`: refining from the
/// nearest corner of a cell whose times differ by more than this lands in a
/// basin 5.4e-5 slower than the optimum).
pub const SEEDED_AGREE: f64 = 0.1;

/// Roll corners agree when their stored switching lines (`θ0` and `y0`) are
/// within this of the nearest corner's; their times are not compared (a
/// cell's corner times differ by 0.1 to 0.25 in a smooth roll basin, so a
/// time test like the shuffles' would leave every roll cell to the full
/// solver). Measured on the 194,073 goals in all-roll cells among 10^6
/// seeded random goals in the extent: refining from the nearest corner was
/// never slower than the full solver while the lines' largest deviation was
/// below 0.4 (151,957 goals), and slower on 33 of 21,256 goals between 0.4
/// and 0.6 (by 1e-3 to 4e-3, another roll basin), so half of 0.4 is used.
pub const SEEDED_ROLL_AGREE: f64 = 0.2;

/// A seeded answer slower than the interpolated cost by more than this
/// fraction is taken to be in the wrong basin (the full solver is used).
pub const SEEDED_ACCEPT_REL: f64 = 0.05;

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

/// What [`solve_walk`] proved about one walk at one goal.
#[derive(Clone, Debug)]
pub enum WalkAnswer {
    /// The walk's best root with dwell ≥ −tolerance.
    Root(TangentRoot),
    /// The walk has no root with dwell ≥ −tolerance.
    NoRoot,
    /// Some interval could not be decided (a point interval, a residual
    /// neither monotone nor excluded after [`MAX_SPLIT_DEPTH`] halvings, or
    /// Newton not converging): ask [`tangent::solve_walk_id`].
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
        for (n, arc) in tangent::arcs().iter().enumerate() {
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
/// [`tangent::solve_walk_id`]), certified as in the module docs.
/// `seed_theta0` is a line heading near the expected root (the stored `θ0`
/// of a table node); any value is safe, a good one saves Newton steps.
#[must_use]
pub fn solve_walk(g: &Pose, id: u16, seed_theta0: f64) -> WalkAnswer {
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
struct WalkRoot {
    time: f64,
    dwell: f64,
    line: SwitchingLine,
    u0: f64,
    w1: f64,
    end_line: SwitchingLine,
    arcs: [usize; tangent::MAX_WALK_ARCS],
    len: usize,
}

impl WalkRoot {
    fn walk(&self) -> &[usize] {
        &self.arcs[..self.len]
    }

    /// [`TangentRoot::trajectory`].
    fn trajectory(&self) -> Trajectory {
        tangent::walk_trajectory(self.walk(), self.u0, self.w1, self.dwell, self.line)
    }
}

/// [`WalkAnswer`] with a [`WalkRoot`] (no allocation).
enum Certified {
    Root(WalkRoot),
    NoRoot,
    Unsure,
}

/// [`solve_walk`], its root's walk not yet in a `Vec`.
fn certify_walk(g: &Pose, id: u16, seed_theta0: f64) -> Certified {
    let Some((arcs_of_walk, len)) = tangent::walk_arcs_of_id(id) else { return Certified::NoRoot };
    let walk = &arcs_of_walk[..len];
    let arcs = tangent::arcs();
    let pieces = arc_pieces();
    let (h_last, interior_t, interior_x) = tangent::walk_interior(walk);
    let (i0, i1) = (walk[0], walk[walk.len() - 1]);
    let (first, last) = (&arcs[i0], &arcs[i1]);
    let (root_tol, dwell_tol) = (tangent::root_tolerance(g), tangent::dwell_tolerance(g));
    let x_last_node = first.delta_x() + interior_x;
    let t_first = first.time();
    let terms = tangent::WalkTerms { first, last, x_last_node, t_first, interior_t };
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

/// The corners' stored `(θ0, y0, T)`, interpolated trilinearly at the query
/// (each `θ0` unwrapped next to the nearest corner's `r`): the seed of the
/// walk's Newton iteration (its `θ0`) and of a roll or shuffle refinement.
fn interpolated_seed(
    corner: &[NodeRecord; 8],
    weights: &[f64; 8],
    r: NodeRecord,
) -> (f64, f64, f64) {
    let (t0, y0, time) = (r.theta0 as f64, r.y0 as f64, r.time as f64);
    let (mut dt0, mut dy0, mut dtime) = (0.0, 0.0, 0.0);
    for (o, w) in corner.iter().zip(weights) {
        dt0 += w * wrap_angle(o.theta0 as f64 - t0);
        dy0 += w * (o.y0 as f64 - y0);
        dtime += w * (o.time as f64 - time);
    }
    (t0 + dt0, y0 + dy0, time + dtime)
}

/// The eight corner nodes of a canonical goal's cell (record indices),
/// their trilinear weights, and the nearest corner (L1 distance in cell units).
#[derive(Clone, Copy, Debug)]
pub struct CellCorners {
    /// The located cell.
    pub cell: Cell,
    /// Record indices: slice `k` then `k1`, each `(i, j), (i, j+1), (i+1, j), (i+1, j+1)`.
    pub corners: [usize; 8],
    /// The corners' trilinear weights at the goal.
    pub weights: [f64; 8],
    /// The nearest corner's position in [`CellCorners::corners`].
    pub nearest_corner: usize,
}

impl CellCorners {
    /// The corners of canonical goal `c`'s cell in the main grid of `loc`.
    #[must_use]
    pub fn of(loc: &Locator, c: &Pose) -> CellCorners {
        let cell = loc.locate(c.x, c.y, c.theta);
        let (b0, b1) = loc.bases(&cell);
        let sy = loc.stride_y();
        let mut out = CellCorners { cell, corners: [0; 8], weights: [0.0; 8], nearest_corner: 0 };
        let mut near_d = f64::INFINITY;
        let mut n = 0;
        for (base, dk) in [(b0, cell.ft), (b1, 1.0 - cell.ft)] {
            for (di, dx) in [(0, cell.fx), (1, 1.0 - cell.fx)] {
                for (dj, dy) in [(0, cell.fy), (sy, 1.0 - cell.fy)] {
                    out.corners[n] = base + di + dj;
                    out.weights[n] = (1.0 - dx) * (1.0 - dy) * (1.0 - dk);
                    if dx + dy + dk < near_d {
                        (out.nearest_corner, near_d) = (n, dx + dy + dk);
                    }
                    n += 1;
                }
            }
        }
        out
    }

    /// The record index of the nearest corner.
    #[inline]
    #[must_use]
    pub fn nearest(&self) -> usize {
        self.corners[self.nearest_corner]
    }

    /// The eight corners' records, in the order of [`CellCorners::corners`].
    ///
    /// All eight loads are issued before anything branches on their values:
    /// after other goals' full solves they miss the cache, and a load behind
    /// a mispredicted branch on an earlier miss waits for it (loading them
    /// one by one while checking agreement cost about 0.1–0.2 µs more per
    /// seeded goal in the per-goal bench).
    #[inline]
    #[must_use]
    pub fn load(&self, records: &[NodeRecord]) -> [NodeRecord; 8] {
        self.corners.map(|i| records[i])
    }

    /// The family all eight corners agree on, if they do: all tangent with
    /// one walk id, all roll with switching lines within
    /// [`SEEDED_ROLL_AGREE`] of the nearest corner's, or all shuffle with
    /// switching lines and times within [`SEEDED_AGREE`] of the nearest
    /// corner's.
    #[must_use]
    pub fn agreed_family(&self, records: &[NodeRecord]) -> Option<Family> {
        self.agreed_family_of(&self.load(records))
    }

    /// [`CellCorners::agreed_family`] of the corners' records ([`CellCorners::load`]).
    #[must_use]
    pub fn agreed_family_of(&self, corner: &[NodeRecord; 8]) -> Option<Family> {
        let r = corner[self.nearest_corner];
        let family = r.family()?;
        let agree = |o: &NodeRecord| {
            o.family() == Some(family)
                && match family {
                    Family::Tangent => o.aux() == r.aux(),
                    Family::Roll => {
                        wrap_angle((o.theta0 - r.theta0) as f64).abs() < SEEDED_ROLL_AGREE
                            && ((o.y0 - r.y0) as f64).abs() < SEEDED_ROLL_AGREE
                    }
                    _ => {
                        wrap_angle((o.theta0 - r.theta0) as f64).abs() < SEEDED_AGREE
                            && ((o.y0 - r.y0) as f64).abs() < SEEDED_AGREE
                            && ((o.time - r.time) as f64).abs() < SEEDED_AGREE
                    }
                }
        };
        corner.iter().all(agree).then_some(family)
    }
}

/// The main grid's interpolated cost at canonical goal `c` (heading in
/// `[−π, π]`), as the lookup interpolates it (`T / B` trilinearly, times `B`
/// at the goal, `B` the lookup's normaliser), from the corners' records that
/// the seeded solve has loaded anyway rather than from the lookup's arrays
/// (a cold read of those cost about 0.5 µs after other goals' full solves).
/// NaN where a corner's time is not finite.
fn interpolated_cost(spec: &GridSpec, corner: &[NodeRecord; 8], cc: &CellCorners, c: &Pose) -> f64 {
    let cell = &cc.cell;
    let mut ratio = 0.0;
    for (n, (o, &w)) in corner.iter().zip(&cc.weights).enumerate() {
        let k = if n < 4 { cell.k } else { cell.k1 };
        let p = spec.node_pose_ijk(cell.i + (n as u32 / 2) % 2, cell.j + n as u32 % 2, k);
        ratio += w * node_ratio(o.time as f64, &p);
    }
    normaliser(c.x, c.y, c.theta) * ratio
}

/// Seeded re-solve of a relative goal from the cell's stored parameters
/// (`records` the table's, `loc` and `spec` its main grid's locator and
/// spec); `None` sends the goal to the full solver.
///
/// Only cells whose eight corners agree are re-solved from the table (see
/// the module docs); a tangent walk is solved by [`solve_walk`], falling back
/// to [`tangent::solve_walk_id`] where that is unsure.
pub(crate) fn solve_seeded(
    loc: &Locator,
    spec: &GridSpec,
    records: &[NodeRecord],
    g: &Pose,
) -> Option<Trajectory> {
    let g = g.wrapped();
    if g.x.hypot(g.y) <= SEEDED_MIN_RADIUS {
        return None;
    }
    let (sym, c) = fold(&g);
    let cc = CellCorners::of(loc, &c);
    let corner = cc.load(records);
    let family = cc.agreed_family_of(&corner)?;
    let r = corner[cc.nearest_corner];
    let seed = interpolated_seed(&corner, &cc.weights, r);
    let b = match family {
        Family::Tangent => match certify_walk(&c, r.aux(), seed.0) {
            Certified::Root(root) => root.trajectory(),
            Certified::NoRoot => return None,
            Certified::Unsure => tangent::solve_walk_id(&c, r.aux())?.trajectory(),
        },
        // Nodes solved through their reversal store the forward
        // trajectory's own switching line, so both refine the same way.
        Family::Roll | Family::Shuffle => {
            search::refine_close(seed, &c, SEEDED_MAX_ITER, SEEDED_LM_MU0)?
        }
        _ => return None,
    };
    // A seeded answer much slower than the interpolation is a different basin.
    // (A NaN interpolation, from a corner without a time, rejects too.)
    let limit = interpolated_cost(spec, &corner, &cc, &c) * (1.0 + SEEDED_ACCEPT_REL);
    if !(b.time() <= limit) {
        return None;
    }
    Some(solve::unfold_owned(b, sym))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::unit;

    /// The seeded solve's acceptance interpolation, from the corners'
    /// records, is the lookup's `cost` (up to the f32 rounding of the
    /// lookup's stored ratios) on seeded goals beyond the inner grid.
    #[cfg(feature = "embedded-table")]
    #[test]
    fn interpolated_cost_is_the_lookups() {
        let t = super::super::Table::embedded();
        let (spec, loc) = (*t.spec(), Locator::new(t.spec()));
        let mut rng = 0x5EED_1C05;
        for _ in 0..20_000 {
            let r = 0.75 + 11.25 * unit(&mut rng).sqrt();
            let a = FRAC_PI_3 * unit(&mut rng);
            let g = Pose::new(r * a.cos(), r * a.sin(), PI * (2.0 * unit(&mut rng) - 1.0));
            let cc = CellCorners::of(&loc, &g);
            let ours = interpolated_cost(&spec, &cc.load(t.records()), &cc, &g);
            let lookup = t.cost_relative(&g);
            assert!(
                (ours - lookup).abs() <= 1e-6 * lookup,
                "{g:?}: {ours} vs the lookup's {lookup}"
            );
        }
    }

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
                match (solve_walk(&g, id, seed), slow) {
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
