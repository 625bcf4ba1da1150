//! The shipped default table against the exact solver: node values, the
//! admissible lower bound, interpolation accuracy and the seeded re-solve.

mod common;
use common::Rng;
use omnisynth::table::Table;
use omnisynth::{solve_relative, Pose};
use rayon::prelude::*;

fn table() -> &'static Table {
    Table::embedded()
}

#[test]
fn node_values_equal_solve() {
    let t = table();
    let spec = *t.spec();
    let mut rng = Rng(0x7AB1_0001);
    let idx: Vec<u64> = (0..2000).map(|_| rng.next_u64() % spec.node_count()).collect();
    let bad: Vec<String> = idx
        .par_iter()
        .filter_map(|&i| {
            let rec = t.records()[i as usize];
            let exact = solve_relative(&spec.node_pose(i)).unwrap().time();
            let tol = 1e-6 * exact + f32::EPSILON as f64 * exact.max(1e-3);
            ((rec.time as f64 - exact).abs() > tol)
                .then(|| format!("node {i}: table {} vs solve {exact}", rec.time))
        })
        .collect();
    assert!(bad.is_empty(), "{} of 2000 nodes differ:\n{}", bad.len(), bad.join("\n"));
}

/// A global check of every node: the triangle inequality with a translate-
/// then-spin path gives `T(n) ≤ T(m) + |p_n − p_m| + |θ_n − θ_m|` for any two
/// nodes, so a node that the solver got wrong (a missed optimum) stands out
/// against its six neighbours.
#[test]
fn every_node_is_lipschitz_consistent_with_its_neighbours() {
    let t = table();
    let s = *t.spec();
    let (nx, ny, nt) = (s.nx(), s.ny(), s.nt());
    let time = |i: u32, j: u32, k: u32| t.records()[s.index(i, j, k) as usize].time as f64;
    let bad: Vec<String> = (0..nt)
        .into_par_iter()
        .flat_map_iter(|k| {
            let mut out = Vec::new();
            for j in 0..ny {
                for i in 0..nx {
                    let a = s.node_pose_ijk(i, j, k);
                    let ta = time(i, j, k);
                    for (di, dj, dk) in [
                        (1i32, 0i32, 0i32),
                        (0, 1, 0),
                        (0, 0, 1),
                        (-1, 0, 0),
                        (0, -1, 0),
                        (0, 0, -1),
                    ] {
                        let (ii, jj) = (i as i32 + di, j as i32 + dj);
                        if ii < 0 || jj < 0 || ii >= nx as i32 || jj >= ny as i32 {
                            continue;
                        }
                        let kk = (k as i32 + dk).rem_euclid(nt as i32) as u32;
                        let b = s.node_pose_ijk(ii as u32, jj as u32, kk);
                        let d = (a.x - b.x).hypot(a.y - b.y)
                            + omnisynth::model::wrap_angle(a.theta - b.theta).abs();
                        let tb = time(ii as u32, jj as u32, kk);
                        if ta > tb + d + 1e-5 {
                            out.push(format!("node {a:?}: T = {ta} > {tb} + {d}"));
                        }
                    }
                }
            }
            out
        })
        .collect();
    assert!(
        bad.is_empty(),
        "{} node/neighbour pairs break the bound:\n{}",
        bad.len(),
        bad[..bad.len().min(20)].join("\n")
    );
}

/// 100,000 seeded random queries inside the extent: the lower bound never
/// exceeds the exact time, and the interpolation error is reported.
#[test]
fn lower_bound_is_admissible_and_interpolation_error() {
    let t = table();
    let r = t.spec().extent;
    let mut rng = Rng(0x7AB1_0002);
    let goals: Vec<Pose> = (0..100_000)
        .map(|_| {
            // uniform in the disc of radius r, uniform heading
            let rad = r * rng.unit().sqrt();
            let a = rng.range(-std::f64::consts::PI, std::f64::consts::PI);
            Pose::new(
                rad * a.cos(),
                rad * a.sin(),
                rng.range(-std::f64::consts::PI, std::f64::consts::PI),
            )
        })
        .collect();
    let rows: Vec<(f64, f64, f64, f64)> = goals
        .par_iter()
        .map(|g| {
            let exact = solve_relative(g).unwrap().time();
            (g.x.hypot(g.y), exact, t.cost_relative(g), t.lower_bound_relative(g))
        })
        .collect();
    let violations: Vec<&(f64, f64, f64, f64)> = rows.iter().filter(|r| r.3 > r.1 + 1e-9).collect();
    for (name, near) in [("|p| < 0.5", true), ("|p| >= 0.5", false)] {
        let mut rel: Vec<f64> = rows
            .iter()
            .filter(|r| (r.0 < 0.5) == near)
            .map(|r| (r.2 - r.1).abs() / r.1.max(1e-9))
            .collect();
        rel.sort_by(|a, b| a.total_cmp(b));
        let n = rel.len();
        let mean = rel.iter().sum::<f64>() / n as f64;
        println!(
            "interpolation error {name}: n = {n}, max {:.3}%, p99 {:.3}%, mean {:.3}%",
            100.0 * rel[n - 1],
            100.0 * rel[(n * 99) / 100],
            100.0 * mean
        );
        if !near {
            assert!(rel[(n * 99) / 100] <= 0.01, "p99 relative error above 1% for |p| >= 0.5");
        }
    }
    let gap: f64 =
        rows.iter().map(|r| (r.1 - r.3) / r.1.max(1e-9)).sum::<f64>() / rows.len() as f64;
    println!(
        "lower bound: 0 violations required, {} found; mean relative gap {:.2}%",
        violations.len(),
        100.0 * gap
    );
    assert!(
        violations.is_empty(),
        "lower_bound > solve on {} queries, e.g. {:?}",
        violations.len(),
        violations.first()
    );
}

#[test]
fn seeded_solve_matches_the_exact_solver() {
    let t = table();
    let mut rng = Rng(0x7AB1_0003);
    let r = t.spec().extent * 0.95;
    let goals: Vec<Pose> = (0..2000)
        .map(|_| Pose::new(rng.range(-r, r) * 0.7, rng.range(-r, r) * 0.7, rng.range(-3.1, 3.1)))
        .collect();
    let res: Vec<(f64, f64, f64)> = goals
        .par_iter()
        .map(|g| {
            let a = t.solve(&Pose::IDENTITY, g).unwrap();
            let e = a.end_pose().wrapped().distance(&g.wrapped());
            (a.time(), solve_relative(g).unwrap().time(), e)
        })
        .collect();
    let worse = res.iter().filter(|r| r.0 > r.1 + 1e-9).count();
    let better = res.iter().filter(|r| r.0 < r.1 - 1e-9).count();
    let off = res.iter().filter(|r| r.2 > 1e-7).count();
    println!(
        "Table::solve vs solve on 2000 goals: {worse} slower, {better} faster, {off} off-goal"
    );
    assert_eq!(off, 0, "Table::solve trajectories must reach their goals");
    assert!(
        better == 0,
        "the seeded solve beat the exact solver on {better} goals: the exact solver missed them"
    );
    assert!(
        worse * 100 <= res.len(),
        "seeded solve slower than exact on {worse} of {} goals",
        res.len()
    );
}

#[test]
fn outside_the_extent_is_exact_not_clamped() {
    let t = table();
    let g = Pose::new(t.spec().extent + 5.0, 1.0, 0.4);
    let c = t.cost(&Pose::IDENTITY, &g).unwrap();
    let exact = solve_relative(&g).unwrap().time();
    assert!((c - exact).abs() < 1e-12);
    assert!(t.lower_bound(&Pose::IDENTITY, &g).unwrap() <= exact);
    assert!(t.cost(&Pose::IDENTITY, &Pose::new(f64::NAN, 0.0, 0.0)).is_err());
}
