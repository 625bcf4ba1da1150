//! The shipped default table against the exact solver: node values, the
//! admissible lower bound, interpolation accuracy and the seeded re-solve.

use crate::common::{angle_diff, integrate_independent, Rng};
use omnisynth::internal::symmetry::Sym;
use omnisynth::internal::table::grid::fold;
use omnisynth::table::{NodeRecord, Table};
use omnisynth::{solve_relative, Pose};
use rayon::prelude::*;
use std::f64::consts::{FRAC_PI_3, PI};

fn table() -> &'static Table {
    Table::embedded()
}

/// 2,000 random nodes of the main grid and 1,000 of the inner grid hold the
/// exact solver's time.
#[test]
fn node_values_equal_solve() {
    let t = table();
    let grids = t.grids();
    let (outer, inner) = (grids.outer_count(), grids.node_count() - grids.outer_count());
    assert!(inner > 0, "the default table has an inner grid near the start");
    let mut rng = Rng(0x7AB1_0001);
    let mut idx: Vec<u64> = (0..2000).map(|_| rng.next_u64() % outer).collect();
    idx.extend((0..1000).map(|_| outer + rng.next_u64() % inner));
    let bad: Vec<String> = idx
        .par_iter()
        .filter_map(|&i| {
            let rec = t.records()[i as usize];
            let exact = solve_relative(&grids.node_pose(i)).unwrap().time();
            let tol = 1e-6 * exact + f32::EPSILON as f64 * exact.max(1e-3);
            ((rec.time as f64 - exact).abs() > tol)
                .then(|| format!("node {i}: table {} vs solve {exact}", rec.time))
        })
        .collect();
    assert!(bad.is_empty(), "{} of 3000 nodes differ:\n{}", bad.len(), bad.join("\n"));
}

/// A global check of every node: the triangle inequality with a translate-
/// then-spin path gives `T(n) ≤ T(m) + |p_n − p_m| + |θ_n − θ_m|` for any two
/// nodes, so a node that the solver got wrong (a missed optimum) stands out
/// against its six neighbours (in the main grid and in the inner grid).
#[test]
fn every_node_is_lipschitz_consistent_with_its_neighbours() {
    let t = table();
    let g = t.grids();
    let (outer, inner) = t.records().split_at(g.outer_count() as usize);
    let mut bad = lipschitz_breaks(&g.outer, outer);
    bad.extend(lipschitz_breaks(&g.inner.expect("an inner grid"), inner));
    assert!(
        bad.is_empty(),
        "{} node/neighbour pairs break the bound:\n{}",
        bad.len(),
        bad[..bad.len().min(20)].join("\n")
    );
}

/// The node/neighbour pairs of one grid (its records in its index order)
/// that break `T(n) ≤ T(m) + |p_n − p_m| + |θ_n − θ_m|`.
fn lipschitz_breaks(s: &omnisynth::table::GridSpec, recs: &[NodeRecord]) -> Vec<String> {
    let (nx, ny, nt) = (s.nx(), s.ny(), s.nt());
    let time = |i: u32, j: u32, k: u32| recs[s.index(i, j, k) as usize].time as f64;
    (0..nt)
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
                            + omnisynth::internal::model::wrap_angle(a.theta - b.theta).abs();
                        let tb = time(ii as u32, jj as u32, kk);
                        if ta > tb + d + 1e-5 {
                            out.push(format!("node {a:?}: T = {ta} > {tb} + {d}"));
                        }
                    }
                }
            }
            out
        })
        .collect()
}

/// `n` seeded random goals uniform in the annulus `r0 ≤ |p| < r1` and in heading.
fn goals(seed: u64, n: usize, r0: f64, r1: f64) -> Vec<Pose> {
    let mut rng = Rng(seed);
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let rad = r1 * rng.unit().sqrt();
        let a = rng.range(-PI, PI);
        let th = rng.range(-PI, PI);
        if rad >= r0 && rad < r1 {
            out.push(Pose::new(rad * a.cos(), rad * a.sin(), th));
        }
    }
    out
}

/// Relative errors of `cost_relative` against `solve` on `goals`: their
/// (max, p99, mean) over the goals `solve` answers, and the goals it refused.
/// Also asserts that the lower bound is admissible on every goal.
fn interpolation_error(name: &str, goals: &[Pose]) -> ((f64, f64, f64), Vec<Pose>) {
    let t = table();
    let res: Vec<(Pose, Option<f64>)> = goals
        .par_iter()
        .map(|g| {
            let exact = solve_relative(g).ok().map(|s| s.time());
            if let Some(e) = exact {
                let lb = t.lower_bound_relative(g);
                assert!(lb <= e + 1e-9, "{g:?}: lower bound {lb} above the exact time {e}");
            }
            (*g, exact.map(|e| (t.cost_relative(g) - e).abs() / e))
        })
        .collect();
    let refused: Vec<Pose> = res.iter().filter(|r| r.1.is_none()).map(|r| r.0).collect();
    let mut rel: Vec<f64> = res.iter().filter_map(|r| r.1).collect();
    rel.sort_by(|a, b| a.total_cmp(b));
    let n = rel.len();
    let (max, p99, mean) = (rel[n - 1], rel[(n * 99) / 100], rel.iter().sum::<f64>() / n as f64);
    println!(
        "interpolation error {name}: n = {n}, max {:.3}%, p99 {:.3}%, mean {:.4}%; solve refused {} goals: {refused:?}",
        100.0 * max,
        100.0 * p99,
        100.0 * mean,
        refused.len()
    );
    ((max, p99, mean), refused)
}

/// Near the start (0.05 ≤ |p| < 0.5), where planners' short edges are: the
/// default table's inner grid (h/4 = 0.03125 out to |p| = 0.75) and the
/// normalised interpolation follow the cone of `T` to issue 12's p99 ≤ 1% and
/// max ≤ 3% (the main grid alone, h = 0.125 and 7.5°: p99 1.67%, max 3.70%;
/// plain trilinear interpolation of `T` on it: p99 8.3%, max 69%).
#[test]
fn interpolation_error_near_the_start() {
    let ((max, p99, _), refused) =
        interpolation_error("0.05 <= |p| < 0.5", &goals(0x7AB1_0004, 10_000, 0.05, 0.5));
    // The exact solver answers every goal (it once refused a few near ones,
    // e.g. (−0.237, 0.116, 0.005): regression goals in tests/facts.rs).
    assert!(refused.is_empty(), "solve refused {} near goals: {refused:?}", refused.len());
    assert!(p99 <= NEAR_P99, "p99 {:.3}% above {:.1}%", 100.0 * p99, 100.0 * NEAR_P99);
    assert!(max <= NEAR_MAX, "max {:.3}% above {:.1}%", 100.0 * max, 100.0 * NEAR_MAX);
}

/// p99 of the relative error for 0.05 ≤ |p| < 0.5 (issue 12's target).
const NEAR_P99: f64 = 0.01;
/// Max of the relative error for 0.05 ≤ |p| < 0.5 (issue 12's target).
const NEAR_MAX: f64 = 0.03;
/// The cost blends from the inner grid to the main grid over the inner
/// disc's outer shell, so it has no step at the inner grid's extent: on
/// 2,000 seeded goals just inside and just outside `|p| = R_in` the two
/// costs agree to 1e-7, and at the shell's inner edge the blend is the
/// inner grid's value alone.
#[test]
fn cost_is_continuous_at_the_inner_grid_edge() {
    let t = table();
    let r_in = t.grids().inner.expect("an inner grid").extent;
    let mut rng = Rng(0x7AB1_0005);
    let mut worst: f64 = 0.0;
    for _ in 0..2000 {
        let (a, th) = (rng.range(-PI, PI), rng.range(-PI, PI));
        let at = |r: f64| t.cost_relative(&Pose::new(r * a.cos(), r * a.sin(), th));
        let (inside, outside) = (at(r_in * (1.0 - 1e-12)), at(r_in * (1.0 + 1e-12)));
        worst = worst.max((inside - outside).abs() / outside);
    }
    assert!(worst < 1e-7, "the cost steps by {worst:e} (relative) at |p| = {r_in}");
}

/// p99 of the relative error for |p| ≥ 0.5 (issue 12's target).
const FAR_P99: f64 = 0.003;
/// Max of the relative error for |p| ≥ 0.5 (issue 12's target).
const FAR_MAX: f64 = 0.02;

/// 100,000 seeded random queries uniform in the disc of the extent and in
/// heading: the lower bound never exceeds the exact time and its mean gap is
/// below 0.5%; the interpolation error for |p| ≥ 0.5 is asserted.
#[test]
fn lower_bound_is_admissible_and_interpolation_error_beyond_half() {
    let t = table();
    let r = t.spec().extent;
    let all = goals(0x7AB1_0002, 100_000, 0.0, r);
    let rows: Vec<(f64, f64, f64, f64)> = all
        .par_iter()
        .map(|g| {
            let exact = solve_relative(g).unwrap().time();
            (g.x.hypot(g.y), exact, t.cost_relative(g), t.lower_bound_relative(g))
        })
        .collect();
    let violations: Vec<&(f64, f64, f64, f64)> = rows.iter().filter(|r| r.3 > r.1 + 1e-9).collect();
    let mut rel: Vec<f64> =
        rows.iter().filter(|r| r.0 >= 0.5).map(|r| (r.2 - r.1).abs() / r.1).collect();
    rel.sort_by(|a, b| a.total_cmp(b));
    let n = rel.len();
    let (max, p99) = (rel[n - 1], rel[(n * 99) / 100]);
    println!(
        "interpolation error |p| >= 0.5: n = {n}, max {:.3}%, p99 {:.3}%, mean {:.4}%",
        100.0 * max,
        100.0 * p99,
        100.0 * rel.iter().sum::<f64>() / n as f64
    );
    let gap: f64 =
        rows.iter().map(|r| (r.1 - r.3) / r.1.max(1e-9)).sum::<f64>() / rows.len() as f64;
    println!(
        "lower bound: 0 violations required, {} found; mean relative gap {:.3}%",
        violations.len(),
        100.0 * gap
    );
    assert!(
        violations.is_empty(),
        "lower_bound > solve on {} queries, e.g. {:?}",
        violations.len(),
        violations.first()
    );
    assert!(gap < 0.005, "mean lower-bound gap {:.3}% not below 0.5%", 100.0 * gap);
    assert!(p99 <= FAR_P99, "p99 {:.3}% above {:.1}% for |p| >= 0.5", 100.0 * p99, 100.0 * FAR_P99);
    assert!(max <= FAR_MAX, "max {:.3}% above {:.1}% for |p| >= 0.5", 100.0 * max, 100.0 * FAR_MAX);
}

/// The lookup's fold and the solver's `Sym::canonicalize` agree: the same
/// canonical goal up to rounding off the wedge's edges, and in every case a
/// goal in the wedge that the returned element maps the input to.
#[test]
fn fold_matches_sym_canonicalize() {
    let mut rng = Rng(0x7AB1_0005);
    for _ in 0..100_000 {
        let g = Pose::new(rng.range(-20.0, 20.0), rng.range(-20.0, 20.0), rng.range(-PI, PI));
        let (s, c) = fold(&g);
        let (s2, c2) = Sym::canonicalize(&g);
        assert!(s.apply_goal(&g).distance(&c) < 1e-12, "{g:?}: {s:?} does not give {c:?}");
        let ang = c.y.atan2(c.x);
        assert!((-1e-12..=FRAC_PI_3 + 1e-12).contains(&ang), "{g:?} folds to {c:?}");
        let edge = c.y.abs() < 1e-9 || (ang - FRAC_PI_3).abs() < 1e-9;
        if !edge {
            assert_eq!(s, s2, "{g:?}");
            assert!(c.distance(&c2) < 1e-12, "{g:?}: {c:?} vs {c2:?}");
        }
    }
    // On the edges both are canonical goals with the same optimal time.
    for g in
        [Pose::new(2.0, 0.0, -0.7), Pose::new(-1.0, 3f64.sqrt(), 0.4), Pose::new(-1.0, 0.0, 1.1)]
    {
        let (a, b) = (fold(&g).1, Sym::canonicalize(&g).1);
        let (ta, tb) = (solve_relative(&a).unwrap().time(), solve_relative(&b).unwrap().time());
        assert!((ta - tb).abs() < 1e-9, "{g:?}: {a:?} {ta} vs {b:?} {tb}");
    }
}

/// Goals on which an earlier `Table::solve` (trying each corner's candidate
/// and keeping the best) returned a slower local optimum than `solve`: a
/// shuffle basin 7e-5 slower, and walks 70/5 at the corners of cells where
/// walk 6 (or another) is optimal on a sliver; and goals that rules tried
/// while the unsure basins' word refine was developed got wrong.
const SEEDED_REGRESSIONS: [(f64, f64, f64); 19] = [
    (0.08452945925834003, -2.356216715630192, 0.11068183636907797),
    (-5.033514623343531, -7.769944271025353, 0.9700439717323011),
    (-5.314634797136953, 8.09440536389963, -0.988229553241374),
    (-6.418641519974787, -9.393100958911594, 3.102757558627028),
    (-3.6810472341543474, 9.323414351971365, 3.1354275790044825),
    (5.725577942247741, 9.226195875574017, 0.9869693517193986),
    (-11.333075953176731, -0.45865613055940424, -0.9933597404221401),
    (-4.877370623025979, -7.195884262255402, -3.0972967652937924),
    // A shuffle cell whose corners share the switching line but whose times
    // differ by more than SEEDED_AGREE: refining from the nearest corner
    // finds a basin 5.4e-5 slower (2.136378 vs 2.136324).
    (-1.1195483289991568, -1.4535080755893919, 0.7724780970785462),
    // Goals that rules for unsure basins tried before the word refine's
    // (docs/MATH.md §10.1) got wrong, by 5e-5 to 1.7e-2: a shuffle basin
    // too thin for Newton from its corner (its word converges); shuffle
    // corner basins whose straight-path continuation stalled though they
    // reach the goal; rolls whose seed's word converges to a neighbour with
    // one switch fewer or more; rolls next to θ = ±π; a shuffle whose
    // corner basin's refine lands on a neighbour 1.6e-5 slower; long rolls
    // whose stored seeds end far from the goal.
    (3.9523136898354103, 3.879202732487593, 0.5059592841492173),
    (-2.1818551816466507, -1.4044583109360855, 0.4434067389557401),
    (-2.5143878629170158, 1.6177655978687568, -0.30281165143002875),
    (-1.844242335536499, 0.8455578637510358, 2.3426413559402324),
    (2.538168170535777, -2.382748811327116, -2.578718598510168),
    (-2.65219021765908, -0.9228048694217638, -3.1358783793686147),
    (6.366101993316059, -7.383496806789417, 3.137788879901775),
    (2.5034182541050005, -2.612740842265822, -0.4092678732552719),
    (0.14780934432980128, -9.386637342855472, 3.1097971472460264),
    (-1.0779672980979675, -9.193669366370917, 3.136257403008069),
];

/// `Table::solve` is exact: the same time as `solve` (relative 1e-9) on 10^4
/// seeded random goals uniform in the extent and on the regression goals,
/// every trajectory reaching its goal under the independent integrator.
#[test]
fn seeded_solve_matches_the_exact_solver() {
    let t = table();
    let mut all = goals(0x7AB1_0003, 10_000, 0.0, t.spec().extent);
    all.extend(SEEDED_REGRESSIONS.iter().map(|&(x, y, th)| Pose::new(x, y, th)));
    let bad = crate::common::table_solve_disagreements(t, &all);
    println!("Table::solve vs solve on {} goals: {} differ", all.len(), bad.len());
    assert!(bad.is_empty(), "{} goals differ:\n{}", bad.len(), bad.join("\n"));
}

/// The roll cells re-solved from the table are exact: on 4,000 seeded goals
/// in cells whose corners agree on a roll (their switching lines within
/// `SEEDED_ROLL_AGREE`; their times are not compared), `Table::solve`
/// returns a roll with the exact solver's time, reaching the goal under the
/// independent integrator. (With the line test dropped, refining from the
/// corners lands in a slower roll basin on a third of the cells whose lines
/// differ by more than 0.6.)
#[test]
fn seeded_rolls_match_the_exact_solver() {
    use omnisynth::internal::table::grid::Locator;
    use omnisynth::internal::table::seeded::CellCorners;
    use omnisynth::Family;
    let t = table();
    let loc = Locator::new(t.spec());
    let rolls: Vec<Pose> = goals(0x7AB1_0011, 60_000, 0.0, t.spec().extent)
        .into_iter()
        .filter(|g| {
            let (_, c) = fold(&g.wrapped());
            CellCorners::of(&loc, &c).agreed_family(t.records()) == Some(Family::Roll)
        })
        .take(4000)
        .collect();
    assert_eq!(rolls.len(), 4000, "too few goals in agreeing roll cells");
    let seeded: Vec<_> = rolls.par_iter().map(|g| (g, t.solve_seeded(g))).collect();
    let answered = seeded.iter().filter(|(_, a)| a.is_some()).count();
    let bad: Vec<String> = seeded
        .par_iter()
        .filter_map(|(g, a)| {
            let a = a.as_ref()?;
            let exact = solve_relative(g).unwrap().time();
            let (x, y, th) = integrate_independent(a.segments());
            let off = (x - g.x).hypot(y - g.y) + angle_diff(th, g.theta).abs();
            ((a.time() - exact).abs() > 1e-9 * exact.max(1.0)
                || off > 1e-7
                || a.family() != Family::Roll)
                .then(|| {
                    format!(
                        "{g:?}: seeded {:?} {} vs solve {exact}, off by {off:e}",
                        a.family(),
                        a.time()
                    )
                })
        })
        .collect();
    println!("{answered} of {} goals in agreeing roll cells re-solved from the table", rolls.len());
    assert!(answered * 100 >= rolls.len() * 98, "only {answered} answered from the table");
    assert!(bad.is_empty(), "{} goals differ:\n{}", bad.len(), bad.join("\n"));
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
