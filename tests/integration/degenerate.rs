//! Degenerate goals (issue 21): goals whose tangent walk search meets a
//! continuum of roots, where a walk's offset residual vanishes on a whole
//! interval of start progress because the walk's first and last pieces and
//! its interior make one motion (a one-segment roll that is also a
//! zero-dwell walk). The root scans split such intervals to their deepest
//! level and took 0.2–0.6 s per goal; they now take each run as one root.
//! The answers are unchanged (pinned below: the times are the rolls' closed
//! forms, or the values the solver gave before the change, bit for bit),
//! and the scans' cost is bounded (counted residual evaluations, not a
//! clock).

use crate::common::{angle_gap, integrate_relative, Rng};
use omnisynth::internal::solver::tangent::{scan_evaluations, WalkSearch};
use omnisynth::internal::symmetry::Sym;
use omnisynth::{solve_relative, Pose};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_3, FRAC_PI_6, PI};

/// Relative tolerance of the times and end poses.
const REL: f64 = 1e-12;

/// Residual evaluations that the tangent search of a degenerate goal may
/// take: ordinary goals take about 500 (1,500 at most on 2,000 seeded goals
/// of the |p| ≤ 11 disc), the degenerate ones below up to about 7,000;
/// splitting a flat run took more than 1.5 million.
const MAX_EVALUATIONS: u64 = 20_000;

/// The degenerate goals found on the 12/24/48 table grid and on the lattice
/// of x, y multiples of ½ and θ multiples of π/4 and π/6 (the slowest 10 of
/// 12,500), with their optimal times: the one-segment rolls of `3π/2` and
/// `π`, and two goals whose flat walk is not the winner (times as solved
/// before the change, which agree with the change's to the last bit).
fn goals() -> [(Pose, f64, bool); 9] {
    [
        (Pose::new(4.0, 4.0, -FRAC_PI_2), 1.5 * PI, true),
        (Pose::new(4.0, -4.0, FRAC_PI_2), 1.5 * PI, true),
        (Pose::new(4.0, 4.0, -FRAC_PI_2).inverse(), 1.5 * PI, true),
        (Pose::new(-4.0, 0.0, FRAC_PI_3), PI, true),
        (Pose::new(-4.0, 0.0, -FRAC_PI_3), PI, true),
        (Pose::new(4.0, 4.0, FRAC_PI_6), 4.711_708_701_180_145, false),
        (Pose::new(4.0, -4.0, -FRAC_PI_6), 4.711_708_701_180_145, false),
        (Pose::new(4.0, 4.0, 5.0 * FRAC_PI_6), 5.524_587_012_163_429, false),
        (Pose::new(4.0, -4.0, -5.0 * FRAC_PI_6), 5.524_587_012_163_429, false),
    ]
}

/// Each degenerate goal is solved with its known time, by a trajectory that
/// ends at the goal (integrated independently); the rolls are one segment.
/// The same goals are in `benches/solve.rs` (`degenerate`), for their speed.
#[test]
fn degenerate_goals_keep_their_optimal_times() {
    for (g, want, roll) in goals() {
        let t = solve_relative(&g).unwrap();
        assert!((t.time() - want).abs() <= REL * want, "{g:?}: T = {}, want {want}", t.time());
        let (x, y, th) = integrate_relative(t.segments());
        let miss = (x - g.x).hypot(y - g.y) + angle_gap(th, g.theta);
        assert!(miss <= 1e-9, "{g:?}: the trajectory ends {miss} away");
        if roll {
            // A roll, whichever family the tie names (a zero-dwell tangent
            // walk is the same motion).
            assert_eq!(t.segments().len(), 1, "{g:?}: a roll is one segment");
            assert!((t.segments()[0].duration() - want).abs() <= REL * want);
        }
        // Time reversal: the same optimum.
        let back = solve_relative(&g.inverse()).unwrap().time();
        assert!((back - want).abs() <= REL * want, "{g:?}: reversed T = {back}");
    }
}

/// The tangent search of each degenerate goal (in its canonical frame, for
/// the goal and its reversal, as the solver runs it) evaluates the offset
/// residual at most [`MAX_EVALUATIONS`] times: a flat run is one root, not
/// a full binary split to the scans' deepest level.
#[test]
fn degenerate_goals_scan_few_residuals() {
    for (g, _, _) in goals() {
        for q in [g, g.inverse().wrapped()] {
            let (_, c) = Sym::canonicalize(&q.wrapped());
            let n = scan_evaluations(&c, WalkSearch::default());
            assert!(n <= MAX_EVALUATIONS, "{q:?}: {n} residual evaluations");
        }
    }
}

/// Ordinary goals are unaffected: seeded goals of the |p| ≤ 11 disc also
/// stay under the bound (the bound is not so loose that any scan passes:
/// their median is about 500).
#[test]
fn ordinary_goals_scan_few_residuals() {
    let mut rng = Rng::new(0x5EED_0021);
    let mut counts: Vec<u64> = (0..200)
        .map(|_| {
            let (x, y, th) = rng.disc_goal(11.0);
            let (_, c) = Sym::canonicalize(&Pose::new(x, y, th));
            scan_evaluations(&c, WalkSearch::default())
        })
        .collect();
    counts.sort_unstable();
    assert!(counts[199] <= MAX_EVALUATIONS, "max {}", counts[199]);
    assert!(counts[100] * 10 <= MAX_EVALUATIONS, "median {}", counts[100]);
}
