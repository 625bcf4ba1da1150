//! Goals near the start (issue 13): a seeded sweep over scales 1e-12 … 1 of
//! random directions with heading 0, tiny and random, pure rotations, and
//! positions on the symmetry axes. Every goal is solved (never
//! `NoSolution`), its trajectory — integrated independently — ends within
//! 1e-9 of the goal's size, and its time respects the valid bounds
//! `max(|θ|, 0.75|p|) ≤ T ≤ |p| + |θ|`, time reversal `T(q) = T(q⁻¹)` and the
//! scale limit `T(s·q)/s → first_order_time(q)`. The default table's `cost`,
//! `lower_bound` and `solve` are checked on the same goals.

use crate::common::{angle_gap, integrate_relative, Rng};
use omnisynth::internal::model::{first_order_time, goal_size};
use omnisynth::{solve_relative, Pose};
use rayon::prelude::*;
use std::f64::consts::{PI, TAU};

/// Relative tolerance of every check (end pose, bounds, reversal).
const REL: f64 = 1e-9;
/// `|T(s·q)/s − first_order_time(q)| ≤ SCALE_LIMIT_C · s · first_order_time(q)`
/// (plus [`REL`]): T/s converges linearly in s (measured constant ≈ 0.03).
const SCALE_LIMIT_C: f64 = 0.5;

/// A goal and whether its whole pose scales with `s` (so the scale limit applies).
struct Goal {
    pose: Pose,
    /// The goal at unit scale, when the pose is `s` times it.
    unit: Option<Pose>,
}

fn goals(s: f64, seed: u64) -> Vec<Goal> {
    let mut rng = Rng(seed);
    let mut out = Vec::new();
    let scaled = |q: Pose| Goal { pose: Pose::new(s * q.x, s * q.y, s * q.theta), unit: Some(q) };
    for _ in 0..6 {
        let a = TAU * rng.unit();
        let (c, sn) = (a.cos(), a.sin());
        // pure translation, tiny heading, random heading
        out.push(scaled(Pose::new(c, sn, 0.0)));
        out.push(scaled(Pose::new(c, sn, rng.range(-1.0, 1.0))));
        out.push(Goal { pose: Pose::new(s * c, s * sn, rng.range(-PI, PI)), unit: None });
    }
    // pure rotations
    out.push(scaled(Pose::new(0.0, 0.0, 1.0)));
    out.push(scaled(Pose::new(0.0, 0.0, -1.0)));
    // the symmetry axes of D3 and their bisectors (wheel-at-rest and slide
    // directions), heading 0 and ±s
    for k in 0..12 {
        let a = k as f64 * PI / 6.0;
        for th in [0.0, 1.0, -1.0] {
            out.push(scaled(Pose::new(a.cos(), a.sin(), th)));
        }
    }
    out
}

#[test]
fn tiny_goals_are_solved_exactly_at_every_scale() {
    let table = omnisynth::table::Table::embedded();
    let scales: Vec<i32> = (0..=12).collect();
    let report: Vec<(i32, Vec<String>, f64, f64)> = scales
        .par_iter()
        .map(|&e| {
            let s = 10f64.powi(-e);
            let mut errs = Vec::new();
            let mut worst_end: f64 = 0.0;
            let mut worst_table: f64 = 0.0;
            for (k, goal) in goals(s, 0x7171_0000 + e as u64).iter().enumerate() {
                let g = goal.pose;
                let size = goal_size(&g);
                let tag = format!("1e-{e} goal {k} Pose::new({:e}, {:e}, {:e})", g.x, g.y, g.theta);
                let t = match solve_relative(&g) {
                    Ok(t) => t,
                    Err(err) => {
                        errs.push(format!("{tag}: {err}"));
                        continue;
                    }
                };
                let time = t.time();
                // end pose, integrated independently
                let (x, y, th) = integrate_relative(t.segments());
                let end = (x - g.x).hypot(y - g.y).max(angle_gap(th, g.theta).abs()) / size;
                worst_end = worst_end.max(end);
                if !(end <= REL) {
                    errs.push(format!("{tag}: ends {end:e} of its size away ({})", t.structure()));
                }
                // bounds
                let p = g.x.hypot(g.y);
                let th_abs = omnisynth::internal::model::wrap_angle(g.theta).abs();
                let lower = th_abs.max(0.75 * p);
                if !(time >= lower * (1.0 - REL) && time <= (p + th_abs) * (1.0 + REL)) {
                    errs.push(format!("{tag}: T = {time:e} outside [{lower:e}, {:e}]", p + th_abs));
                }
                // time reversal
                match solve_relative(&g.inverse()) {
                    Ok(r) if (r.time() - time).abs() <= REL * size => {}
                    Ok(r) => errs.push(format!("{tag}: T = {time:e}, reversed {:e}", r.time())),
                    Err(err) => errs.push(format!("{tag}: reversed goal: {err}")),
                }
                // scale limit
                if let Some(q) = goal.unit {
                    let fo = first_order_time(&q);
                    let gap = (time / s - fo).abs();
                    if !(gap <= SCALE_LIMIT_C * s * fo + REL * fo) {
                        errs.push(format!("{tag}: T/s = {:.12} vs first-order {fo:.12}", time / s));
                    }
                }
                // the table on the same goal
                let cost = table.cost_relative(&g);
                if !(cost >= 0.0 && cost.is_finite()) {
                    errs.push(format!("{tag}: table cost {cost}"));
                }
                worst_table = worst_table.max((cost - time).abs() / time.max(f64::MIN_POSITIVE));
                let lb = table.lower_bound_relative(&g);
                if !(lb <= time * (1.0 + REL)) {
                    errs.push(format!("{tag}: table lower bound {lb:e} above T = {time:e}"));
                }
                match table.solve(&Pose::IDENTITY, &g) {
                    Ok(ts) => {
                        let (x, y, th) = integrate_relative(ts.segments());
                        let end = (x - g.x).hypot(y - g.y).max(angle_gap(th, g.theta).abs());
                        if !((ts.time() - time).abs() <= REL * size && end <= REL * size) {
                            errs.push(format!(
                                "{tag}: Table::solve T = {:e} (exact {time:e}), end off {:e}",
                                ts.time(),
                                end / size
                            ));
                        }
                    }
                    Err(err) => errs.push(format!("{tag}: Table::solve: {err}")),
                }
            }
            (e, errs, worst_end, worst_table)
        })
        .collect();
    let mut all = Vec::new();
    for (e, errs, worst_end, worst_table) in &report {
        eprintln!(
            "scale 1e-{e}: worst relative end {worst_end:.1e}, table cost worst relative gap {worst_table:.1e}, {} failures",
            errs.len()
        );
        all.extend(errs.iter().cloned());
    }
    assert!(all.is_empty(), "{} failures:\n{}", all.len(), all.join("\n"));
}

#[test]
fn below_the_identity_size_is_no_motion() {
    for g in [Pose::new(3e-13, -3e-13, 0.0), Pose::new(0.0, 0.0, 4.9e-13), Pose::IDENTITY] {
        let t = solve_relative(&g).unwrap();
        assert!(t.segments().is_empty(), "{g:?}: {:?}", t.segments());
        assert_eq!(t.time(), 0.0);
    }
    // Just above it, a real (tiny) motion.
    let g = Pose::new(2e-12, 0.0, 0.0);
    let t = solve_relative(&g).unwrap();
    let (x, y, _) = integrate_relative(t.segments());
    assert!((x - g.x).hypot(y - g.y) <= REL * 2e-12, "{:?}", t.segments());
}

#[test]
fn reported_tiny_goals() {
    // issue 13: wrong direction at 1e-9, below the optimum at 1e-7, no
    // solution at |p| ≈ 1e-3 heading 0, stalls near 1e-7.
    let s3 = 3f64.sqrt() / 2.0;
    for (g, want) in [
        (Pose::new(1e-9, 0.0, 0.0), Some(s3 * 1e-9)),
        (Pose::new(1e-7, 0.0, 0.0), Some(s3 * 1e-7)),
        (Pose::new(0.0, 1e-6, 0.0), None),
        (Pose::new(-4.189e-4, 1.034e-4, 0.0), None),
        (Pose::new(-2.904e-4, -1.260e-4, 0.0), None),
        (Pose::new(3e-7, 1e-7, -2e-7), None),
        (Pose::new(3e-8, 1e-8, 1e-8), None),
    ] {
        let t = solve_relative(&g).unwrap_or_else(|e| panic!("{g:?}: {e}"));
        let (x, y, th) = integrate_relative(t.segments());
        let size = goal_size(&g);
        let end = (x - g.x).hypot(y - g.y).max(angle_gap(th, g.theta).abs());
        assert!(end <= REL * size, "{g:?}: end off by {:e} of its size", end / size);
        if let Some(w) = want {
            assert!((t.time() - w).abs() <= REL * w, "{g:?}: T = {:e}, want {w:e}", t.time());
        }
    }
}
