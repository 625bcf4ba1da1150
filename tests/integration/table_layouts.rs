//! Tables of other wheel layouts (format version 3): the shipped X drive and
//! mecanum (0.5, 0.4) tables against the exact solver (node values,
//! interpolation accuracy to the kiwi's targets, the admissible lower bound
//! on 10^5 queries each), the layout check, and small tables of layouts
//! with other wedges (a half plane, the full circle, a rotated one).

use crate::common::Rng;
use omnisynth::table::{Cpu, GridSpec, InnerGrid, Table, TableBuilder};
use omnisynth::{solve_relative_with, solve_with, Error, Layout, Pose};
use rayon::prelude::*;
use std::f64::consts::PI;
use std::sync::OnceLock;

/// p99 and max of the relative error for 0.05 ≤ |p| < 0.5, and for |p| ≥ 0.5
/// (the kiwi's targets, tests/integration/table_lookup.rs).
const NEAR_P99: f64 = 0.01;
const NEAR_MAX: f64 = 0.03;
const FAR_P99: f64 = 0.003;
const FAR_MAX: f64 = 0.02;
/// The mean gap of the lower bound below the exact time must stay below this.
const BOUND_GAP: f64 = 0.01;

fn load(name: &str) -> Table {
    let path = format!("{}/tables/{name}.omt", env!("CARGO_MANIFEST_DIR"));
    Table::load(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn xdrive() -> &'static Table {
    static T: OnceLock<Table> = OnceLock::new();
    T.get_or_init(|| load("xdrive"))
}

fn mecanum() -> &'static Table {
    static T: OnceLock<Table> = OnceLock::new();
    T.get_or_init(|| load("mecanum"))
}

/// `n` seeded goals uniform in the annulus `r0 ≤ |p| < r1` and in heading.
fn goals(seed: u64, n: usize, r0: f64, r1: f64) -> Vec<Pose> {
    let mut rng = Rng(seed);
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let rad = r1 * rng.unit().sqrt();
        let (a, th) = (rng.range(-PI, PI), rng.range(-PI, PI));
        if rad >= r0 && rad < r1 {
            out.push(Pose::new(rad * a.cos(), rad * a.sin(), th));
        }
    }
    out
}

/// Per goal: `|p|`, the relative error of the cost, and the lower bound
/// over the exact time (`solve_with`).
fn rows(t: &Table, goals: &[Pose]) -> Vec<(f64, f64, f64)> {
    let l = t.layout();
    goals
        .par_iter()
        .map(|g| {
            let e = solve_relative_with(l, g).unwrap().time();
            (g.x.hypot(g.y), (t.cost_relative(g) - e).abs() / e, t.lower_bound_relative(g) / e)
        })
        .collect()
}

/// (max, p99) of the relative errors of `rows` with `|p|` in `r0..r1`.
fn max_p99(rows: &[(f64, f64, f64)], r0: f64, r1: f64) -> (f64, f64) {
    let mut rel: Vec<f64> = rows.iter().filter(|r| (r0..r1).contains(&r.0)).map(|r| r.1).collect();
    rel.sort_by(f64::total_cmp);
    (rel[rel.len() - 1], rel[rel.len() * 99 / 100])
}

/// One layout table to the kiwi's accuracy targets near the start and
/// beyond, and its lower bound admissible on 10^5 uniform and 10^4 near
/// queries (bound over exact time at most 1 + 1e-9), its mean gap below
/// [`BOUND_GAP`].
fn accuracy_and_bound(name: &str, t: &Table, seed: u64) {
    let mut all = rows(t, &goals(seed, 10_000, 0.05, 0.5));
    all.extend(rows(t, &goals(seed + 1, 100_000, 0.0, t.spec().extent)));
    let (nmax, np99) = max_p99(&all, 0.05, 0.5);
    let (fmax, fp99) = max_p99(&all, 0.5, f64::INFINITY);
    let bad = all.iter().filter(|r| r.2 > 1.0 + 1e-9).count();
    let gap = all.iter().map(|r| 1.0 - r.2).sum::<f64>() / all.len() as f64;
    println!(
        "{name}: 0.05 <= |p| < 0.5: max {:.3}% p99 {:.3}%; |p| >= 0.5: max {:.3}% p99 {:.3}%; lower bound: {bad} violations in {}, mean gap {:.3}%",
        100.0 * nmax,
        100.0 * np99,
        100.0 * fmax,
        100.0 * fp99,
        all.len(),
        100.0 * gap
    );
    assert_eq!(bad, 0, "{name}: the lower bound exceeds the exact time on {bad} queries");
    assert!(gap < BOUND_GAP, "{name}: mean lower-bound gap {gap}");
    assert!(np99 <= NEAR_P99 && nmax <= NEAR_MAX, "{name} near: p99 {np99}, max {nmax}");
    assert!(fp99 <= FAR_P99 && fmax <= FAR_MAX, "{name} far: p99 {fp99}, max {fmax}");
}

#[test]
fn xdrive_table_accuracy_and_bound() {
    assert!(xdrive().check_layout(&Layout::xdrive()).is_ok());
    accuracy_and_bound("xdrive", xdrive(), 0x7AB1_2001);
}

#[test]
fn mecanum_table_accuracy_and_bound() {
    assert!(mecanum().check_layout(&Layout::mecanum(0.5, 0.4).unwrap()).is_ok());
    accuracy_and_bound("mecanum", mecanum(), 0x7AB1_3001);
}

/// 1,500 random nodes of each grid of the shipped layout tables hold the
/// layout solver's time at the node's goal.
#[test]
fn layout_table_nodes_equal_solve_with() {
    for t in [xdrive(), mecanum()] {
        let g = t.grids();
        let (outer, all) = (g.outer_count(), g.node_count());
        let mut rng = Rng(0x7AB1_2002);
        let mut idx: Vec<u64> = (0..1500).map(|_| rng.next_u64() % outer).collect();
        idx.extend((0..1500).map(|_| outer + rng.next_u64() % (all - outer)));
        let bad: Vec<String> = idx
            .par_iter()
            .filter_map(|&i| {
                let goal = t.node_pose(i);
                let exact = solve_relative_with(t.layout(), &goal).unwrap().time();
                let rec = t.records()[i as usize].time as f64;
                let tol = 1e-6 * exact + f32::EPSILON as f64 * exact.max(1e-3);
                ((rec - exact).abs() > tol).then(|| format!("node {i} {goal:?}: {rec} vs {exact}"))
            })
            .collect();
        assert!(bad.is_empty(), "{:?}: {}", t.layout().spec(), bad.join("\n"));
    }
}

/// A lookup or a seeded solve with another layout than the table's is an
/// error naming both; with its own it answers as the table does, and
/// `Table::solve` on a layout table is the layout's exact solve.
#[test]
fn layout_checks_name_both_layouts() {
    let x = xdrive();
    let (s, g) = (Pose::new(0.5, -0.2, 0.3), Pose::new(2.0, 1.0, -1.0));
    let kiwi = Table::embedded();
    for (t, wrong) in
        [(kiwi, Layout::xdrive()), (x, Layout::kiwi()), (x, Layout::mecanum(0.5, 0.4).unwrap())]
    {
        let errs = [
            t.cost_for(&wrong, &s, &g).unwrap_err(),
            t.lower_bound_for(&wrong, &s, &g).unwrap_err(),
            t.solve_for(&wrong, &s, &g).unwrap_err(),
        ];
        for e in errs {
            assert!(matches!(e, Error::LayoutMismatch { .. }), "{e}");
            let m = e.to_string();
            assert!(
                m.contains(&t.layout().spec().to_string()) && m.contains(&wrong.spec().to_string()),
                "{m}"
            );
        }
    }
    let xd = Layout::xdrive();
    assert_eq!(x.cost_for(&xd, &s, &g).unwrap(), x.cost(&s, &g).unwrap());
    // The X drive's rows in another order and signs are the same polytope.
    let mut rows = xd.rows_of_m().to_vec();
    rows.reverse();
    rows[0] = rows[0].map(|v| -v);
    assert!(x.check_layout(&Layout::rows(&rows).unwrap()).is_ok());
    let seeded = x.solve_for(&xd, &s, &g).unwrap();
    let exact = solve_with(&xd, &s, &g).unwrap();
    assert_eq!(seeded.time(), exact.time());
    assert!(seeded.end_pose().distance(&g) < 1e-7);
    assert!(x.solve_seeded(&s.relative(&g)).is_none());
    // Outside the extent: the layout's exact time, not the kiwi's.
    let far = Pose::new(30.0, -4.0, 1.0);
    let want = solve_relative_with(&xd, &far).unwrap().time();
    assert_eq!(x.cost(&Pose::IDENTITY, &far).unwrap(), want);
    assert_eq!(x.cost_relative(&far), want);
    assert!(x.lower_bound_relative(&far) <= want);
    assert!(x.lower_bound_relative(&Pose::new(2e6, 0.0, 0.0)).is_nan());
}

/// Small tables of layouts with other wedges — a lone mirror (the half
/// plane), no symmetry (the full circle) and the kiwi's D3 turned by 10°
/// (a wedge that does not start at 0) — built on the CPU: at every stored
/// node in the wedge the interpolated cost is the node's time, the family
/// is the node's time.
#[test]
fn small_tables_of_other_wedges() {
    for l in [
        Layout::omni(&[60.0, 135.0, 225.0, 300.0]).unwrap(),
        Layout::omni(&[0.0, 100.0, 250.0]).unwrap(),
        Layout::omni(&[10.0, 130.0, 250.0]).unwrap(),
    ] {
        let spec = GridSpec::new(1.5, 4, 8).unwrap();
        let built =
            TableBuilder::new(spec).inner(InnerGrid::None).layout(l.clone()).build(&Cpu).unwrap();
        assert_eq!(built.header.format_version, 3);
        let t = built.into_table().unwrap();
        assert!(t.check_layout(&l).is_ok());
        let w = omnisynth::internal::table::wedge::Wedge::of(&l);
        let mut checked = 0;
        for n in 0..t.grids().node_count() {
            let p = t.node_pose(n);
            if p.x.hypot(p.y) > spec.extent || w.distance(p.x, p.y, spec.extent) > 1e-12 {
                continue;
            }
            // Nodes on the wedge's edges may fold onto their mirror images (the same time).
            let rec = t.records()[n as usize];
            let c = t.cost_relative(&p);
            assert!(
                (c - rec.time as f64).abs() <= 1e-5 * (1.0 + c),
                "{:?} node {n} {p:?}: {c} vs {}",
                l.spec(),
                rec.time
            );
            checked += 1;
        }
        assert!(checked > 20, "{:?}: {checked} nodes", l.spec());
    }
}

/// A backend that builds the kiwi only (as the GPU's).
struct KiwiOnly;

impl omnisynth::table::Backend for KiwiOnly {
    fn name(&self) -> String {
        "kiwi-only".into()
    }
    fn build_grid(
        &self,
        spec: &GridSpec,
        range: std::ops::Range<u64>,
        progress: &(dyn Fn(u64) + Sync),
    ) -> omnisynth::Result<(Vec<omnisynth::table::NodeRecord>, omnisynth::table::BuildReport)> {
        Cpu.build_grid(spec, range, progress)
    }
}

/// A backend without layout kernels builds the kiwi and refuses other
/// layouts with an error naming itself and the layout.
#[test]
fn kiwi_only_backends_refuse_other_layouts() {
    let spec = GridSpec::new(1.0, 2, 4).unwrap();
    assert!(TableBuilder::new(spec).inner(InnerGrid::None).build(&KiwiOnly).is_ok());
    let e = TableBuilder::new(spec)
        .inner(InnerGrid::None)
        .layout(Layout::xdrive())
        .build(&KiwiOnly)
        .unwrap_err();
    assert!(matches!(e, Error::Backend { .. }), "{e}");
    let m = e.to_string();
    assert!(m.contains("kiwi-only") && m.contains("xdrive") && m.contains("cpu"), "{m}");
}

/// The shipped layout tables record the commands tables/README.md documents
/// (so the documented command rebuilds them), and their layouts.
#[test]
fn shipped_tables_record_the_documented_commands() {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tables/README.md")).unwrap();
    for (name, t) in [("xdrive", xdrive()), ("mecanum", mecanum())] {
        let out = format!("--out tables/{name}.omt");
        let line = readme
            .lines()
            .find(|l| l.starts_with("cargo run --release -- build") && l.contains(&out))
            .unwrap_or_else(|| panic!("tables/README.md has no build command for {name}"));
        let want = format!("omnisynth {}", line.trim_start_matches("cargo run --release -- "));
        assert_eq!(t.data().header.provenance.command, want, "{name}");
        assert_eq!(t.data().header.format_version, 3);
    }
    assert!(mecanum().check_layout(&Layout::mecanum(0.5, 0.4).unwrap()).is_ok());
}
