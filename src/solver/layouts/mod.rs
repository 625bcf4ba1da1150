//! The exact solver for any wheel layout (docs/MATH.md §11): one entry point,
//! [`solve_with`], that sends the kiwi to the kiwi solver (§4–§7, unchanged),
//! octahedral polytopes to their closed forms ([`octa`]) and every other
//! polytope to the general extremal search ([`general`]), and certifies
//! every answer by its costate ([`costate`]).
//!
//! The parts shared with the kiwi: the model's segment exponentials, the
//! input checks and limits ([`crate::solver::limits`]), the duration-space
//! polish ([`crate::solver::words::polish`], which works on any twists),
//! time reversal and the symmetry group's folding.

pub mod costate;
pub mod flow;
pub mod general;
pub mod near_spin;
pub mod octa;
pub mod word;

use crate::error::{Error, Result};
use crate::layout::{Layout, LayoutClass};
use crate::model::{goal_size, wrap_angle, Pose, Segment, Twist};
use crate::solver::limits::{admit, ENDPOINT_REL, IDENTITY_SIZE, SPIN_REL};
use crate::trajectory::{Family, Trajectory};

pub use costate::{certificate, Certificate};

/// The globally time-optimal trajectory from `start` to `goal` for a base
/// with wheel layout `layout` (model units: the layout's rows as given, rim
/// speeds bounded by 1). The kiwi gives exactly [`crate::solve`]'s answer.
///
/// Errors as [`crate::solve`]'s. The trajectory's
/// [`line`](Trajectory::line) is the costate that certifies it as an
/// extremal (docs/MATH.md §11.2; [`Layout::certificate`] recomputes and
/// checks it).
///
/// ```
/// use omnisynth::{solve_with, Layout, Pose};
/// let x = Layout::xdrive();
/// let t = solve_with(&x, &Pose::IDENTITY, &Pose::new(2.0, 1.0, 0.5)).unwrap();
/// assert!(t.end_pose().distance(&Pose::new(2.0, 1.0, 0.5)) < 1e-9);
/// assert!(x.certificate(&t).gap < 1e-6);
/// ```
pub fn solve_with(layout: &Layout, start: &Pose, goal: &Pose) -> Result<Trajectory> {
    start.check()?;
    goal.check()?;
    let g = start.relative(goal);
    let mut t = solve_relative_with(layout, &g)?;
    t.start = *start;
    Ok(t)
}

/// [`solve_with`] from the identity to the relative goal `g`.
pub fn solve_relative_with(layout: &Layout, g: &Pose) -> Result<Trajectory> {
    if layout.is_kiwi() {
        return crate::solver::solve::solve_relative(g);
    }
    let (g, dist) = admit(g)?;
    if goal_size(&g) < IDENTITY_SIZE {
        return Ok(crate::solver::solve::identity());
    }
    if dist <= SPIN_REL * g.theta.abs() {
        if let Some(t) = pure_spin(layout, g.theta) {
            return Ok(t);
        }
    }
    let t = match layout.class() {
        LayoutClass::Kiwi => unreachable!("handled above"),
        LayoutClass::Octahedral { .. } => {
            let o = layout.octa().expect("octahedral");
            let reach = ENDPOINT_REL * goal_size(&g);
            o.candidates(&g).iter().find_map(|w| {
                let t = finish(layout, octa_segments(layout, o, w), &g)?;
                (t.end_pose_from_identity().distance(&g) <= reach).then_some(t)
            })
        }
        LayoutClass::General => general::solve(layout, &g).and_then(|s| finish(layout, s, &g)),
    };
    let mut t = t.ok_or(Error::NoSolution { x: g.x, y: g.y, theta: g.theta })?;
    if layout.class() == LayoutClass::General
        && t.segments.len() > 1
        && !(certificate(layout, &t.segments).gap <= CERTIFIED)
    {
        t = short_word_rescue(layout, &g, t);
    }
    Ok(t)
}

/// The fastest certified answer among `t` and the short words of
/// [`word::short_words`] (the general solver's last resort for an answer
/// that does not certify).
fn short_word_rescue(layout: &Layout, g: &Pose, t: Trajectory) -> Trajectory {
    let answer: Vec<(Twist, f64)> = t.segments.iter().map(|s| (s.twist(), s.duration())).collect();
    let mut best = t;
    let mut words = word::short_words(layout, g, best.time());
    words.extend(word::four_vertex_words(layout, g, &answer));
    for (tw, d) in words {
        let segs = tw.iter().zip(&d).filter(|q| *q.1 > 0.0).map(|(w, &x)| segment(layout, *w, x));
        let Some(c) = finish(layout, segs.collect(), g) else { continue };
        let ok = c.end_pose_from_identity().distance(g) <= ENDPOINT_REL * goal_size(g);
        if ok && c.time() < best.time() && certificate(layout, &c.segments).gap <= CERTIFIED {
            best = c;
        }
    }
    best
}

/// A layout segment of twist `t` held for `d`.
#[must_use]
pub fn segment(layout: &Layout, t: Twist, d: f64) -> Segment {
    let w = layout.wheel_speeds_of(&t);
    Segment::from_twist(t, [w[0], w[1], w[2]], d)
}

/// The single spin by `theta` at the fastest pure-spin vertex, if `P` has one
/// whose rate is `max |ω|` (then it is optimal: `T ≥ |θ|/max|ω|`).
fn pure_spin(layout: &Layout, theta: f64) -> Option<Trajectory> {
    let th = wrap_angle(theta);
    let wmax = layout.max_spin();
    let v = layout.vertices().iter().find(|v| {
        v[0].hypot(v[1]) < 1e-12 * layout.size() && (v[2].abs() - wmax).abs() <= 1e-12 * wmax
    })?;
    let w = v[2].abs() * th.signum();
    let seg = segment(layout, Twist { ux: 0.0, uy: 0.0, omega: w }, th.abs() / v[2].abs());
    Some(Trajectory {
        start: Pose::IDENTITY,
        segments: vec![seg],
        family: Family::Spin,
        line: None,
    })
}

/// The segments of an octahedral word.
fn octa_segments(layout: &Layout, o: &octa::Octa, w: &octa::Word) -> Vec<Segment> {
    w.letters[..w.len]
        .iter()
        .map(|&(l, d)| {
            let t = match l {
                octa::Letter::Spin(s) => Twist { ux: 0.0, uy: 0.0, omega: s * o.w },
                octa::Letter::Trans(i) => Twist { ux: o.v[i][0], uy: o.v[i][1], omega: 0.0 },
            };
            segment(layout, t, d)
        })
        .collect()
}

/// The trajectory of `segs` for goal `g`: polished to the goal when its end
/// misses by more than [`ENDPOINT_REL`] of its size, merged, labelled, and
/// given the switching line of its certifying costate.
fn finish(layout: &Layout, segs: Vec<Segment>, g: &Pose) -> Option<Trajectory> {
    let mut t = Trajectory {
        start: Pose::IDENTITY,
        segments: without_residue(segs),
        family: Family::Shuffle,
        line: None,
    };
    t.normalize();
    let miss = t.end_pose_from_identity().distance(g);
    if !(miss <= ENDPOINT_REL * goal_size(g)) {
        t.segments = without_residue(crate::solver::words::polish(&t.segments, g)?);
        t.normalize();
    }
    let mut cert = certificate(layout, &t.segments);
    if !(cert.gap <= CERTIFIED) {
        // A segment far shorter than the rest may be a search's leftover
        // (a few ulps of the goal's scale, not of the trajectory's): the
        // word without it, polished if need be, is kept when it certifies
        // better.
        let total = t.time();
        let mut alt = t.clone();
        alt.segments.retain(|s| s.duration() >= SHORT_REL * total);
        if alt.segments.len() < t.segments.len() && !alt.segments.is_empty() {
            alt.normalize();
            if !(alt.end_pose_from_identity().distance(g) <= ENDPOINT_REL * goal_size(g)) {
                alt.segments = crate::solver::words::polish(&alt.segments, g).unwrap_or_default();
                alt.normalize();
            }
            let c = certificate(layout, &alt.segments);
            if !alt.segments.is_empty() && c.gap < cert.gap {
                (t, cert) = (alt, c);
            }
        }
    }
    t.family = family_of(&t.segments);
    t.line = cert.line();
    Some(t)
}

/// A certificate gap at most this needs no second look in [`finish`].
const CERTIFIED: f64 = 1e-9;
/// Segments shorter than this fraction of an uncertified trajectory are
/// tried without ([`finish`]).
const SHORT_REL: f64 = 1e-9;

/// Segments shorter than this fraction of their trajectory are rounding
/// residue (a search's word whose segment shrank to a few ulps): they move
/// the end by rounding only, but their control need not be a support point
/// of the costate, so they are dropped. The shortest real segments, the
/// pushes of a nearly pure rotation, last `|p|` (1e-12 of the turn and more).
pub const RESIDUE_REL: f64 = 16.0 * f64::EPSILON;

/// `segs` without its rounding residue ([`RESIDUE_REL`]).
fn without_residue(mut segs: Vec<Segment>) -> Vec<Segment> {
    let total: f64 = segs.iter().map(|s| s.duration()).sum();
    segs.retain(|s| s.duration() >= RESIDUE_REL * total);
    segs
}

/// The family label of a layout trajectory (docs/MATH.md §11.7): a lone
/// spin; `Tangent` when it holds a translation (`ω = 0`); otherwise `Roll`
/// when the heading is monotonic and `Shuffle` when it is not.
#[must_use]
pub fn family_of(segs: &[Segment]) -> Family {
    let w: Vec<f64> = segs.iter().map(|s| s.twist().omega).collect();
    if segs.len() == 1 && segs[0].twist().ux == 0.0 && segs[0].twist().uy == 0.0 {
        return Family::Spin;
    }
    if w.contains(&0.0) {
        Family::Tangent
    } else if w.iter().all(|&o| o > 0.0) || w.iter().all(|&o| o < 0.0) {
        Family::Roll
    } else {
        Family::Shuffle
    }
}

/// Time reversal of layout segments: reversed order, every twist negated
/// (`P = −P`); the result reaches the inverse goal.
#[must_use]
pub fn reverse_segments(layout: &Layout, segs: &[Segment]) -> Vec<Segment> {
    segs.iter()
        .rev()
        .map(|s| {
            let t = s.twist();
            segment(layout, Twist { ux: -t.ux, uy: -t.uy, omega: -t.omega }, s.duration())
        })
        .collect()
}

impl Layout {
    /// The costate certifying `traj` (from its start) as an extremal of this
    /// layout, and the largest violation of the support condition along it
    /// (docs/MATH.md §11.2).
    #[must_use]
    pub fn certificate(&self, traj: &Trajectory) -> Certificate {
        certificate(self, traj.segments())
    }
}
