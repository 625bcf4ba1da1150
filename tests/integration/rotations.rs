//! Nearly pure rotations and the whole goal plane (issue 19).
//!
//! A rotation in place with a little drift in the position, `|p| ~ 1e-10`
//! and any heading, came back a full turn too slow or failed: the
//! spin–arc–spin word of the optimum got no switching line (its arc is
//! `O(|p|)` long), and below about `1e-10·|θ|` a spin that misses the
//! position undercut the optimum. Seeded goals over the plane
//! `log10|p| ∈ [−12, 6] × θ ∈ [−π, π]` (a few more with `|p|` from 0 to
//! 1e-12) are checked, per goal, with the independent integrator of
//! the testkit:
//!
//! - `solve` answers; its trajectory ends within [`END_REL`] of the goal's
//!   size `max(|p|, |θ|)`; its time lies within the bounds
//!   `max(|θ|, 0.75|p|) ≤ T ≤ |p| + |θ|` (to [`TIGHT_REL`] of the size) and
//!   equals the time of the reversed goal, `T(q) = T(q⁻¹)` (to
//!   [`TIGHT_REL`] of the size);
//! - `Table::solve` answers for the goal and for its reversal with `solve`'s
//!   time (to [`END_REL`], the seeded re-solve's precision) and ends within
//!   [`END_REL`];
//! - `Table::lower_bound` is at most `T` (to [`TIGHT_REL`]); `Table::cost`
//!   is exact outside the table's extent and within the table's stated
//!   accuracy inside ([`NEAR_MAX`]), nearly pure rotations included.
//!
//! And along shrinking positions at a fixed bearing and heading, `T − |θ|`
//! follows the first-order optimum `γ(p)` of the linearised problem, computed
//! here independently of the solver, down to the solver's tie tolerance.

use crate::common::{angle_gap, integrate_relative, Rng};
use omnisynth::internal::model::{goal_size, wrap_angle};
use omnisynth::table::Table;
use omnisynth::{solve, Pose, Trajectory};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::f64::consts::PI;

/// Every trajectory ends within this fraction of the goal's size (issue 19).
const END_REL: f64 = 1e-9;
/// The bounds, time reversal and the table's lower bound hold to this
/// fraction of the goal's size: the solver's tie tolerance
/// (`TIE_REL`, src/solver/limits.rs, 1e-12) with a margin of 5. (On 200,000
/// seeded plane goals the largest reversal gap was 1.2e-12 of the size;
/// before issue 19 a spin that ignored the position came out up to
/// `29·|p|` below `|θ|` at `|p| ~ 1e-12`.)
const TIGHT_REL: f64 = 5e-12;
/// The default table's stated interpolation accuracy (tests/table_lookup.rs,
/// issue 12), held per goal: at most 3% for `|p| < 0.5`. (Its 2% for
/// `|p| ≥ 0.5` is the maximum over that test's 99,840 seeded queries, not a
/// bound: `(−0.40227, 0.64703, 0.043886)` of the CI sweep here is 2.03%
/// off, and the long sweep finds 2.32%, so every goal is held to 3%; the
/// p99 targets, 1% and 0.3%, are for queries uniform in the disc and are
/// printed, not asserted, on these sweeps.)
const NEAR_MAX: f64 = 0.03;
/// Below this goal size the table states no accuracy (its inner grid's
/// cells are 0.03 wide): `Table::cost` is not compared there.
const TABLE_MIN_SIZE: f64 = 0.05;
/// Goals in the CI sweep.
const CI_GOALS: usize = 20_000;
/// Goals in the long sweep (`cargo test --release --test rotations -- --ignored`).
const LONG_GOALS: usize = 200_000;

/// Seeded goals: `|p|` log-uniform over `[1e-12, 1e6]`, bearing and heading
/// uniform; every 50th goal has `|p|` log-uniform in `[1e-20, 1e-12]`, and
/// every 200th has `p = 0` (pure rotations).
fn plane_goals(seed: u64, n: usize) -> Vec<Pose> {
    let mut rng = Rng(seed);
    (0..n)
        .map(|k| {
            let r = if k % 200 == 0 {
                0.0
            } else if k % 50 == 0 {
                10f64.powf(rng.range(-20.0, -12.0))
            } else {
                10f64.powf(rng.range(-12.0, 6.0))
            };
            let b = rng.range(-PI, PI);
            Pose::new(r * b.cos(), r * b.sin(), rng.range(-PI, PI))
        })
        .collect()
}

/// How far the trajectory, integrated independently, ends from `g`.
fn end_gap(t: &Trajectory, g: &Pose) -> f64 {
    let (x, y, th) = integrate_relative(t.segments());
    (x - g.x).hypot(y - g.y).max(angle_gap(th, g.theta).abs())
}

/// Where the default table states an accuracy for `Table::cost`.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Region {
    /// `|p| < 0.05` (goal size at least [`TABLE_MIN_SIZE`]): nearly pure
    /// rotations, held to the near-start maximum.
    Spin,
    /// `0.05 ≤ |p| < 0.5`.
    Near,
    /// `|p| ≥ 0.5`, inside the extent.
    Far,
}

/// The failed checks of one goal: the check's name and what was found.
type Failures = Vec<(&'static str, String)>;

/// The failed checks of one goal, and the relative error of `Table::cost`
/// where the table states an accuracy.
fn check_goal(g: &Pose, table: &Table) -> (Failures, Option<(Region, f64)>) {
    let mut bad = Vec::new();
    let size = goal_size(g);
    let (p, th) = (g.x.hypot(g.y), wrap_angle(g.theta).abs());
    let tight = TIGHT_REL * size;
    let t = match solve(&Pose::IDENTITY, g) {
        Ok(t) => t,
        Err(e) => return (vec![("failing", e.to_string())], None),
    };
    let time = t.time();
    let end = end_gap(&t, g);
    if !(end <= END_REL * size) {
        bad.push(("endpoint", format!("ends {:.1e} of its size away", end / size)));
    }
    let (lower, upper) = (th.max(0.75 * p), p + th);
    if !(time >= lower - tight && time <= upper + tight) {
        bad.push(("bounds", format!("T = {time:.15} outside [{lower:.15}, {upper:.15}]")));
    }
    match solve(&Pose::IDENTITY, &g.inverse()) {
        Ok(r) if (r.time() - time).abs() <= tight => {}
        Ok(r) => bad.push(("reversal", format!("T = {time:.15}, reversed {:.15}", r.time()))),
        Err(e) => bad.push(("reversal", format!("reversed: {e}"))),
    }
    // The seeded re-solve refines to the search's acceptance (1e-10 of the
    // size), so its time is held to END_REL, as in tests/table_lookup.rs.
    let seeded = |q: &Pose| {
        let ts = table.solve(&Pose::IDENTITY, q).map_err(|e| e.to_string())?;
        let end = end_gap(&ts, q);
        if end <= END_REL * size {
            Ok(ts.time())
        } else {
            Err(format!("T = {:.15} ends {:.1e} of its size away", ts.time(), end / size))
        }
    };
    match (seeded(g), seeded(&g.inverse())) {
        (Ok(a), Ok(b)) if (a - time).abs() <= END_REL * size && (b - a).abs() <= END_REL * size => {
        }
        other => bad.push(("Table::solve", format!("{other:?} (and reversed), T = {time:.15}"))),
    }
    match table.lower_bound(&Pose::IDENTITY, g) {
        Ok(lb) if lb <= time + tight => {}
        other => bad.push(("lower_bound", format!("{other:?} above T = {time:.15}"))),
    }
    let mut stated = None;
    match table.cost(&Pose::IDENTITY, g) {
        Ok(c) if !table.covers(g) => {
            if !((c - time).abs() <= 1e-12 * time) {
                bad.push(("cost", format!("{c:.15} outside the extent, T = {time:.15}")));
            }
        }
        Ok(c) => {
            let err = (c - time).abs() / time;
            let region = match p {
                _ if size < TABLE_MIN_SIZE => None,
                p if p < 0.05 => Some(Region::Spin),
                p if p < 0.5 => Some(Region::Near),
                _ => Some(Region::Far),
            };
            stated = region.map(|r| (r, err));
            if region.is_some() && !(err <= NEAR_MAX) {
                bad.push(("cost", format!("{c:.15}, T = {time:.15}: {:.2}% off", 100.0 * err)));
            }
        }
        Err(e) => bad.push(("cost", e.to_string())),
    }
    (bad, stated)
}

/// Check every goal of a seeded plane sweep, print the per-decade counts
/// of `|p|` and the table's cost errors, and assert that no check failed.
fn plane_sweep(seed: u64, n: usize) {
    let table = Table::embedded();
    let goals = plane_goals(seed, n);
    let results: Vec<_> = goals
        .par_iter()
        .map(|g| {
            let p = g.x.hypot(g.y);
            let decade = if p > 0.0 { (p.log10().floor() as i32).max(-13) } else { -99 };
            let (bad, stated) = check_goal(g, table);
            (decade, *g, bad, stated)
        })
        .collect();
    const CHECKS: [&str; 7] =
        ["failing", "endpoint", "bounds", "reversal", "Table::solve", "lower_bound", "cost"];
    let mut rows: BTreeMap<i32, (usize, [usize; 7])> = BTreeMap::new();
    let mut failures = Vec::new();
    for (d, g, bad, _) in &results {
        let row = rows.entry(*d).or_default();
        row.0 += 1;
        for (name, what) in bad {
            row.1[CHECKS.iter().position(|c| c == name).unwrap()] += 1;
            failures
                .push(format!("Pose::new({:e}, {:e}, {:e}): {name}: {what}", g.x, g.y, g.theta));
        }
    }
    eprintln!("{n} goals (seed {seed:#x}), per decade of |p| (-99: p = 0, -13: below 1e-12):");
    eprintln!("decade  goals  {}", CHECKS.join("  "));
    for (d, (count, c)) in &rows {
        eprintln!("1e{d:<4} {count:>6}  {c:?}");
    }
    // The regions' p99 and max (the stated p99 targets are for queries
    // uniform in the disc, not in log |p|: reported, not asserted).
    for region in [Region::Spin, Region::Near, Region::Far] {
        let mut errs: Vec<f64> =
            results.iter().filter_map(|r| r.3.filter(|s| s.0 == region).map(|s| s.1)).collect();
        errs.sort_by(f64::total_cmp);
        assert!(errs.len() >= 100, "too few goals in {region:?}: {}", errs.len());
        let (p99, max) = (errs[errs.len() * 99 / 100], errs[errs.len() - 1]);
        eprintln!(
            "Table::cost {region:?}: {} goals, p99 {:.3}%, max {:.3}%",
            errs.len(),
            100.0 * p99,
            100.0 * max
        );
    }
    assert!(
        failures.is_empty(),
        "{} failed checks:\n{}",
        failures.len(),
        failures[..failures.len().min(30)].join("\n")
    );
}

/// 20,000 seeded goals over the whole plane.
#[test]
fn whole_plane_is_solved_optimally() {
    plane_sweep(0x0019_0001, CI_GOALS);
}

/// 200,000 seeded goals over the whole plane (a few minutes on two cores).
#[test]
#[ignore = "long: run with --ignored before changing the solver"]
fn whole_plane_is_solved_optimally_long() {
    plane_sweep(0x0019_0002, LONG_GOALS);
}

/// The first-order optimal excess `T − |θ|` of a goal `(p, θ)` with `|p| ≪
/// |θ|`, from the linearised problem, independently of the solver: with
/// wheel speeds `v_i = s(1 − δ_i)` (`s` the sign of the turn, `δ_i ∈ [0, 2]`)
/// the robot turns at `s(1 − Σδ_i/3)`, so `T = |θ| + ∫Σδ_i/3`, and it
/// translates at `−(2s/3)·Σ δ_i w_i(φ)` with `w_i(φ) = (−sin(φ + a_i),
/// cos(φ + a_i))` at heading `φ`. Per unit of excess time, pushing wheel `i`
/// moves by `−2s·w_i(φ)`, a point of the circle of radius 2; the heading
/// sweeps `[0, θ]`, so the excess is `|p|` over the radius, along the
/// bearing `β`, of the convex hull of the three arcs these pushes trace
/// (each `|θ|` long, their starts 120° apart): 2 where `β` lies on an arc
/// (`γ = |p|/2`), else the chord across the gap `g = 120° − |θ|` after an
/// arc, at distance `2 cos(g/2)` from the centre: `γ = |p|·cos(x − g/2) /
/// (2 cos(g/2))`, `x` the angle from the arc's end to `β`.
fn first_order_excess(p: (f64, f64), theta: f64) -> f64 {
    let (r, bearing) = (p.0.hypot(p.1), p.1.atan2(p.0));
    let turn_offset = if theta > 0.0 { PI } else { 0.0 };
    let gap = 2.0 * PI / 3.0 - theta.abs();
    let mut gamma = 0.5 * r;
    for a in [0.0, 2.0 * PI / 3.0, 4.0 * PI / 3.0] {
        let start = a + PI / 2.0 + turn_offset;
        // The arc spans `start + [min(0, θ), max(0, θ)]`.
        let end = start + theta.max(0.0);
        let x = (bearing - end).rem_euclid(2.0 * PI);
        if gap > 0.0 && x < gap {
            gamma = r * (x - 0.5 * gap).cos() / (2.0 * (0.5 * gap).cos());
        }
    }
    gamma
}

/// `|T − |θ| − γ(p)| ≤ SECOND_ORDER·|p|²` plus the tie tolerance, along
/// shrinking positions (measured: below 0.1 for `|p| ≤ 1e-2`).
const SECOND_ORDER: f64 = 0.5;

/// For `|p| → 0` at a fixed bearing and heading, `T → |θ|` continuously:
/// `T − |θ|` lies in `[0, |p|]`, shrinks with `|p|` and is the first-order
/// optimum `γ(p)` of the linearised problem (half of `|p|` where a single
/// wheel can push along the bearing during the turn, more for short turns)
/// to second order, down to `|p| = 1e-12`, where it is within the tie
/// tolerance of the spin (issue 19: at `|p| ≈ 1e-10` the times were a full
/// turn too slow or missing, below it a spin undercut `|θ|`).
#[test]
fn nearly_pure_rotations_tend_continuously_to_the_spin() {
    let mut rng = Rng(0x0019_0003);
    let cases: Vec<(f64, f64)> = (0..24)
        .map(|_| {
            let b = rng.range(-PI, PI);
            let th = rng.range(0.2, PI - 0.05) * if rng.unit() < 0.5 { -1.0 } else { 1.0 };
            (b, th)
        })
        .collect();
    let bad: Vec<String> = cases
        .par_iter()
        .flat_map_iter(|&(b, th)| {
            let gamma_unit = first_order_excess((b.cos(), b.sin()), th);
            let mut out = Vec::new();
            let mut last = f64::INFINITY;
            // |p| = 1e-2 … 1e-12, four per decade.
            for k in 8..=48 {
                let r = 10f64.powf(-(k as f64) / 4.0);
                let g = Pose::new(r * b.cos(), r * b.sin(), th);
                let tie = TIGHT_REL * goal_size(&g);
                let tag = format!("Pose::new({:e}, {:e}, {th:e})", g.x, g.y);
                let Ok(t) = solve(&Pose::IDENTITY, &g) else {
                    out.push(format!("{tag}: no solution"));
                    continue;
                };
                let excess = t.time() - th.abs();
                let want = gamma_unit * r;
                if !(excess >= -tie && excess <= r + tie) {
                    out.push(format!("{tag}: T − |θ| = {excess:e} outside [0, |p| = {r:e}]"));
                }
                if !(excess <= last + tie) {
                    out.push(format!("{tag}: T − |θ| = {excess:e} grew from {last:e}"));
                }
                if !((excess - want).abs() <= SECOND_ORDER * r * r + tie) {
                    out.push(format!("{tag}: T − |θ| = {excess:e}, first order {want:e}"));
                }
                last = excess;
            }
            out
        })
        .collect();
    assert!(bad.is_empty(), "{} failures:\n{}", bad.len(), bad.join("\n"));
}

/// The goals of issue 19, found by `omnisynth solve --batch`: a full turn
/// too slow (`|θ| + 2π`) or `NoSolution`. Each is solved within its bounds,
/// with the time of its reversal, and ends at the goal.
#[test]
fn reported_rotations() {
    let table = Table::embedded();
    for (x, y, th) in [
        (2.7337779416138433e-10, -3.0348974847766556e-10, -2.0920365965222665),
        (3.426193221678916e-10, -1.911342501518823e-10, -2.3180324552250964),
        (1.207047428129344e-10, 3.334426205043659e-10, 1.357405993607422),
        (-3.514418493838346e-10, 4.7352324209328285e-11, -1.357405993607422),
    ] {
        let g = Pose::new(x, y, th);
        let (bad, _) = check_goal(&g, table);
        assert!(bad.is_empty(), "{g:?}: {bad:?}");
    }
}
