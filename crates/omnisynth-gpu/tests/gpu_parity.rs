//! Parity of the GPU table builder with its CPU twin, and of the twin with
//! the exact CPU builder.
//!
//! # The parity bound
//!
//! The kernels and their twins (`omnisynth_gpu::kernels`) run the same f32
//! operations in the same order, with the same polynomial `sin`/`cos`/
//! `atan2`/`asin`; what may differ is the rounding of single operations: a
//! driver may contract `a·b + c` into an FMA, and WGSL allows `x / y` and
//! `sqrt` a few ULP. So each computed quantity differs by at most a few ULP
//! per operation along its dependency chain:
//!
//! * **tangent walks**: the time is `t_arcs + D` with `D = (ΔX − along)/(2/√3)`;
//!   `ΔX` and `along` are sums of O(10) terms of size ≤ |p| + 12 ≤ 16 on this
//!   grid, so `|δD| ≲ 10 · 2⁻²⁴ · 16 / 1.15 ≈ 1e-5`, and the bisected start
//!   progress moves by `δf/|f'|` with `δf` of the same size;
//! * **roll/shuffle**: both sides stop Newton at an f32 residual floor: an
//!   extremal of ≤ 24 pieces with ≈ 40 dependent operations each on
//!   magnitudes ≤ 16 has endpoint rounding ≈ √(24·40) · 2⁻²⁴ · 16 ≈ 3e-5
//!   (random-walk accumulation), and the `T` row of `J⁻¹` maps it to the time
//!   with a gain of a few on the solutions accepted here.
//!
//! Hence `BOUND = 1e-4` (≈ 3 × the endpoint rounding). Measured on lavapipe
//! (llvmpipe, Vulkan 1.3) on `GridSpec::new(4.0, 8, 12)`: max |ΔT| 1.2e-5,
//! p99 1.7e-6. A node where one side converges a seed and the other does
//! not would break the bound: the test prints it. Family labels must agree
//! except where two families tie within the bound (counted and printed).
//!
//! The tables a GPU build writes are then compared with the exact CPU
//! builder's ([`gpu::gpu_table_parity`], the CI parity test): after the
//! sweeps and the f64 gate they must agree to `TABLE_BOUND = 1e-4` with no
//! family label differing.
//!
//! This file has its own harness (`harness = false`, `tests/harness`):
//! without an adapter the GPU tests show as `ignored, no GPU adapter (…)` in
//! the summary, unless `CI` is set, where they fail.

mod harness;

use harness::Test;
use omnisynth::internal::table::build::node_kernel;
use omnisynth::table::{Cpu, GridSpec, InnerGrid, NodeRecord, Shard, TableBuilder};

/// The exact CPU table of `spec` alone (no inner grid): its records.
fn build_cpu(spec: &GridSpec) -> Vec<NodeRecord> {
    TableBuilder::new(*spec).inner(InnerGrid::None).command("test").build(&Cpu).unwrap().records
}
use omnisynth_gpu::kernels::{
    self,
    layout::{ArcTable, AtlasTables},
};
use rayon::prelude::*;
use std::time::Instant;

/// 972 nodes: |p| ≤ 4 (h = 0.5), 12 headings.
fn small_grid() -> GridSpec {
    GridSpec::new(4.0, 8, 12).unwrap()
}

mod gpu {
    use super::*;
    use omnisynth_gpu::kernels::{tile_plan, TileLimits};
    use omnisynth_gpu::{GpuBuilder, Kernels};
    use std::sync::{Mutex, OnceLock};

    /// The shared builder (the harness runs GPU tests only where an adapter exists).
    pub fn builder() -> &'static Mutex<GpuBuilder> {
        static B: OnceLock<Mutex<GpuBuilder>> = OnceLock::new();
        B.get_or_init(|| {
            let b = GpuBuilder::new(None).unwrap_or_else(|e| panic!("GPU setup failed: {e}"));
            eprintln!("GPU adapter: {}", b.name());
            Mutex::new(b)
        })
    }

    pub fn run(spec: &GridSpec, k: Kernels) -> Vec<NodeRecord> {
        let b = builder().lock().unwrap();
        b.run(spec, 0..spec.node_count(), k, &|_| {}).unwrap()
    }

    pub fn goals_match_twin() {
        let spec = small_grid();
        let got = run(&spec, Kernels::Goals);
        let mut n = 0;
        for t in tile_plan(&spec, 0..spec.node_count(), &TileLimits::default()) {
            let p = t.params(&spec);
            for l in 0..p.count {
                let want = kernels::goal_node(&p, l);
                let g = got[n];
                assert_eq!(g.label, want.label);
                for (a, b) in [(g.time, want.time), (g.theta0, want.theta0), (g.y0, want.y0)] {
                    assert!((a - b).abs() <= 1e-6 * (1.0 + b.abs()), "node {n}: {g:?} vs {want:?}");
                }
                n += 1;
            }
        }
        assert_eq!(n, got.len());
    }

    pub fn tangent_matches_twin() {
        let spec = small_grid();
        let got = run(&spec, Kernels::Tangent);
        let arcs = ArcTable::global();
        let mut n = 0;
        let (mut maxd, mut found, mut walk_diff) = (0f32, 0, 0);
        for t in tile_plan(&spec, 0..spec.node_count(), &TileLimits::default()) {
            let p = t.params(&spec);
            for l in 0..p.count {
                let want = kernels::tangent_node(&p, arcs, l).rec;
                let g = got[n];
                assert_eq!(
                    g.time >= kernels::BIG,
                    want.time >= kernels::BIG,
                    "node {n}: GPU {g:?} twin {want:?}"
                );
                if want.time < kernels::BIG {
                    found += 1;
                    maxd = maxd.max((g.time - want.time).abs());
                    if g.label != want.label {
                        walk_diff += 1;
                    }
                }
                n += 1;
            }
        }
        eprintln!("tangent kernel vs twin: {n} nodes, {found} with a tangent walk, max |dT| {maxd:e}, walk id differs at {walk_diff}");
        assert!(maxd <= 1e-4);
    }

    /// The parity bound on |T_GPU − T_twin| (derived in the module docs).
    pub const BOUND: f32 = 1.0e-4;

    pub fn gpu_matches_twin() {
        check_parity(&small_grid());
    }

    /// The same on 4500 nodes, |p| ≤ 7 (`--ignored`; a few seconds on lavapipe).
    pub fn gpu_matches_twin_wide() {
        check_parity(&GridSpec::new(7.0, 14, 20).unwrap());
    }

    fn check_parity(spec: &GridSpec) {
        let spec = *spec;
        let total = spec.node_count();
        let t0 = Instant::now();
        let got = run(&spec, Kernels::Full);
        let t_gpu = t0.elapsed().as_secs_f64();
        let t0 = Instant::now();
        let twin = kernels::build_twin(&spec, 0..total);
        let t_twin = t0.elapsed().as_secs_f64();
        assert_eq!(got.len(), twin.len());
        let arcs = ArcTable::global();
        let plan = tile_plan(&spec, 0..total, &TileLimits::default());
        let mut d: Vec<f32> = Vec::new();
        let (mut ties, mut rev_diff) = (0, 0);
        let mut bad = Vec::new();
        let mut n = 0usize;
        for t in &plan {
            let p = t.params(&spec);
            for l in 0..p.count {
                let (g, w) = (got[n], twin[n]);
                let i = t.range.start + l as u64;
                if g.time.is_infinite() || w.time.is_infinite() {
                    if g.time != w.time {
                        bad.push(format!("node {i}: GPU {g:?} twin {w:?} (one found nothing)"));
                    }
                    n += 1;
                    continue;
                }
                let dt = (g.time - w.time).abs();
                d.push(dt);
                if dt > BOUND {
                    bad.push(format!(
                        "node {i} {:?}: |dT| {dt:e}: GPU {g:?} twin {w:?}",
                        spec.node_pose(i)
                    ));
                }
                if g.family_label() != w.family_label() {
                    // Allowed only where two families tie within the bound.
                    let tan = kernels::tangent_node(&p, arcs, l).rec.time;
                    let tie = dt <= BOUND
                        && (g.family_label() != 3 && w.family_label() != 3
                            || (tan - w.time).abs() <= BOUND);
                    if tie {
                        ties += 1;
                        eprintln!(
                            "tie at node {i} {:?}: GPU {g:?} twin {w:?} (tangent {tan})",
                            spec.node_pose(i)
                        );
                    } else {
                        bad.push(format!(
                            "node {i}: family GPU {} twin {} (GPU {g:?} twin {w:?})",
                            g.family_label(),
                            w.family_label()
                        ));
                    }
                } else if g.reversed() != w.reversed() {
                    rev_diff += 1;
                }
                n += 1;
            }
        }
        d.sort_by(f32::total_cmp);
        let p99 = d[(d.len() * 99) / 100];
        eprintln!(
            "GPU vs twin: {} nodes ({} finite), max |dT| {:e}, p99 {p99:e}, bound {BOUND:e}; family ties {ties}, reversed flag differs at {rev_diff}; GPU {:.0} nodes/s ({t_gpu:.2} s), twin {:.0} nodes/s ({t_twin:.2} s)",
            total,
            d.len(),
            d.last().unwrap(),
            total as f64 / t_gpu,
            total as f64 / t_twin
        );
        assert!(bad.is_empty(), "{} nodes break parity:\n{}", bad.len(), bad.join("\n"));
    }

    /// `build_gpu` without an adapter: `Error::Gpu("no GPU adapter found (…)")`,
    /// no panic. Run in a child process whose `WGPU_BACKEND` names a backend
    /// this platform lacks.
    pub fn no_adapter_is_an_error() {
        let backend = if cfg!(windows) { "metal" } else { "dx12" };
        let out = std::process::Command::new(std::env::current_exe().unwrap())
            .args(["--ignored", "--exact", "gpu::no_adapter_child", "--nocapture"])
            .env("WGPU_BACKEND", backend)
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stderr).to_string()
            + &String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success() && text.contains("1 passed"), "child failed:\n{text}");
    }

    pub fn no_adapter_child() {
        assert_eq!(omnisynth_gpu::adapter_name(), None);
        let spec = GridSpec::new(1.0, 2, 4).unwrap();
        match omnisynth_gpu::Gpu::new() {
            Err(e @ omnisynth_gpu::Error::NoAdapter { .. }) => {
                let m = e.to_string();
                assert!(m.contains("no GPU adapter found ("), "{m}");
                eprintln!("as expected: {m}");
            }
            Err(other) => panic!("expected Error::NoAdapter, got {other:?}"),
            Ok(g) => panic!("expected Error::NoAdapter, got the adapter {}", g.adapter()),
        }
        // Asked for by name, the GPU backend is the same error; `auto` falls back.
        let e = omnisynth_gpu::resolve("gpu".parse().unwrap()).err().unwrap().to_string();
        assert!(e.contains("no GPU adapter found ("), "{e}");
        let auto = omnisynth_gpu::resolve("auto".parse().unwrap()).unwrap();
        assert_eq!(auto.backend.name(), "cpu");
        let built = TableBuilder::new(spec).build(auto.backend.as_ref()).unwrap();
        assert_eq!(built.records.len() as u64, spec.node_count());
    }

    /// The device's neighbour sweeps against the twin's, from the same
    /// first-pass records (the twin's, so that both start equal): every
    /// node within [`BOUND`], and the same nodes improved (but for a node
    /// where one side's f32 Newton converges and the other's does not, at
    /// most [`SWEEP_DISAGREE`]).
    pub fn sweep_matches_twin() {
        let spec = GridSpec::new(3.0, 12, 16).unwrap();
        let n = spec.node_count();
        let start = kernels::build_twin(&spec, 0..n);
        let mut twin = start.clone();
        let st = kernels::sweep_twin(&spec, 0, &mut twin);
        let mut dev = start.clone();
        let sd = builder().lock().unwrap().sweep(&spec, 0, &mut dev).unwrap();
        let (mut maxd, mut disagree) = (0f32, 0);
        for i in 0..n as usize {
            let (a, b, s0) = (dev[i], twin[i], start[i]);
            if (a != s0) != (b != s0) {
                disagree += 1;
                eprintln!("node {i}: start {s0:?} device {a:?} twin {b:?}");
                continue;
            }
            if a.time.is_finite() && b.time.is_finite() {
                maxd = maxd.max((a.time - b.time).abs());
            } else {
                assert_eq!(a.time, b.time, "node {i}");
            }
        }
        eprintln!("device sweeps {sd:?}, twin sweeps {st:?}; max |dT| {maxd:e}, improved on one side only at {disagree}");
        assert!(st.improved > 0, "this grid has nodes the first pass misses");
        assert!(maxd <= BOUND, "max |dT| {maxd:e}");
        assert!(disagree <= SWEEP_DISAGREE, "{disagree} nodes improved on one side only");
    }

    /// Nodes where the device and twin sweeps may disagree on improving.
    pub const SWEEP_DISAGREE: usize = 2;

    /// The CI parity test: `build_gpu` against the exact CPU builder on three
    /// grids (fine, coarse, wide): max |ΔT| ≤ [`TABLE_BOUND`] and no family
    /// label differing; no GPU node below the exact time by more than the
    /// f32 rounding of its time.
    pub fn gpu_table_parity() {
        for (r, n, m) in PARITY_GRIDS {
            let spec = GridSpec::new(r, n, m).unwrap();
            let t0 = Instant::now();
            let gpu_backend = omnisynth_gpu::Gpu::new().unwrap();
            let built = TableBuilder::new(spec).inner(InnerGrid::None).build(&gpu_backend).unwrap();
            let (gpu, rep) = (built.records, built.report);
            let t_gpu = t0.elapsed().as_secs_f64();
            let cpu = build_cpu(&spec);
            let d = super::table_diff(&spec, &gpu, &cpu);
            eprintln!(
                "grid {r}/{n}/{m} ({} nodes, GPU build {t_gpu:.1} s): {d}; {rep:?}",
                spec.node_count()
            );
            d.assert_parity();
        }
    }

    /// The grids of [`gpu_table_parity`] (extent, xy cells, heading cells).
    pub const PARITY_GRIDS: [(f64, u32, u32); 3] = [(3.0, 8, 8), (12.0, 6, 6), (6.0, 8, 12)];

    /// A table with an inner grid near the start through the GPU pipeline
    /// (each grid on its own) against the exact CPU builder: the same
    /// header grids, parity on both grids' nodes.
    pub fn gpu_nested_table_parity() {
        let outer = GridSpec::new(3.0, 8, 8).unwrap();
        let inner = InnerGrid::Grid(GridSpec::new(0.75, 8, 8).unwrap());
        let grids = inner.grids(outer).unwrap();
        let builder = TableBuilder::new(outer).inner(inner).command("test");
        let g = builder.build(&omnisynth_gpu::Gpu::new().unwrap()).unwrap();
        let c = builder.build(&Cpu).unwrap();
        let (hg, gpu, hc, cpu) = (g.header, g.records, c.header, c.records);
        assert_eq!((hg.grids(), hg.format_version), (hc.grids(), hc.format_version));
        let n = outer.node_count() as usize;
        for (spec, range) in [(grids.outer, 0..n), (grids.inner.unwrap(), n..gpu.len())] {
            let d = super::table_diff(&spec, &gpu[range.clone()], &cpu[range]);
            eprintln!("nested {spec:?}: {d}");
            d.assert_parity();
        }
    }

    /// `build_gpu` end to end on a shard: header, provenance, record count.
    pub fn build_gpu_header_and_shard() {
        let spec = GridSpec::new(2.0, 2, 4).unwrap();
        let gpu = omnisynth_gpu::Gpu::new().unwrap();
        let shard = |index| {
            TableBuilder::new(spec)
                .inner(InnerGrid::None)
                .shard(Some(Shard { index, count: 3 }))
                .command("omnisynth build --backend gpu")
                .build(&gpu)
        };
        let built = shard(1).unwrap();
        let (h, recs) = (built.header, built.records);
        assert_eq!(recs.len() as u64, spec.shard(1, 3).end - spec.shard(1, 3).start);
        assert!(h.provenance.backend.starts_with("gpu: "), "{}", h.provenance.backend);
        assert_eq!(h.provenance.created_unix, 0);
        assert_eq!(h.provenance.command, "omnisynth build --backend gpu");
        omnisynth::internal::table::record::validate_records(&recs).unwrap();
        assert!(matches!(shard(3), Err(omnisynth::Error::InvalidArgument { .. })));
    }
}

/// The twin against the exact CPU builder ([`node_kernel`]) on every third
/// node of the small grid (324 nodes). Prints max |ΔT| and the nodes where
/// the twin is worse by more than 1e-3 (expected: the twin skips the exact
/// solver's short words and some of its seeding; see `omnisynth_gpu::kernels`);
/// fails only if the twin is ever *better* than exact by more than 1e-3
/// relative, which would mean the exact solver missed an optimum (the nodes
/// are printed). Nodes the exact solver fails on are printed and skipped.
fn twin_vs_exact_cpu() {
    let spec = small_grid();
    let total = spec.node_count();
    let idx: Vec<u64> = (0..total).step_by(3).collect();
    let _ = (
        ArcTable::global(),
        AtlasTables::global(),
        omnisynth::internal::solver::atlas::Atlas::global(),
    );
    let t0 = Instant::now();
    let all = kernels::build_twin(&spec, 0..total);
    let t_twin = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let exact: Vec<Option<NodeRecord>> =
        idx.par_iter().map(|&i| node_kernel(&spec, i).ok()).collect();
    let t_exact = t0.elapsed().as_secs_f64();
    let (mut max_d, mut worse, mut labels, mut failed) = (0f64, 0, 0, 0);
    let mut better = Vec::new();
    for (n, &i) in idx.iter().enumerate() {
        let a = all[i as usize];
        let Some(b) = exact[n] else {
            failed += 1;
            eprintln!("exact solver failed at node {i} {:?}; twin {a:?}", spec.node_pose(i));
            continue;
        };
        let d = a.time as f64 - b.time as f64;
        max_d = max_d.max(d.abs());
        if d > 1e-3 {
            worse += 1;
            eprintln!("twin worse at node {i} {:?}: twin {a:?} exact {b:?}", spec.node_pose(i));
        }
        if d < -1e-3 * b.time as f64 {
            better.push(format!("node {i} {:?}: twin {a:?} exact {b:?}", spec.node_pose(i)));
        }
        if a.family_label() != b.family_label() {
            labels += 1;
        }
    }
    eprintln!(
        "twin vs exact: {} nodes, max |dT| {max_d:.3e}, twin worse by > 1e-3 at {worse}, better by > 1e-3 at {}, family differs at {labels}, exact failed at {failed}; twin {:.0} nodes/s ({total} nodes), exact {:.0} nodes/s",
        idx.len(),
        better.len(),
        total as f64 / t_twin,
        idx.len() as f64 / t_exact
    );
    assert!(
        better.is_empty(),
        "the twin beat the exact solver at {} nodes:\n{}",
        better.len(),
        better.join("\n")
    );
}

/// A wider comparison (4500 nodes, |p| ≤ 7; about a minute): `--ignored`.
fn twin_vs_exact_wide() {
    let spec = GridSpec::new(7.0, 14, 20).unwrap();
    let total = spec.node_count();
    let idx: Vec<u64> = (0..total).step_by(7).collect();
    let t0 = Instant::now();
    let all = kernels::build_twin(&spec, 0..total);
    let t_twin = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let exact: Vec<Option<NodeRecord>> =
        idx.par_iter().map(|&i| node_kernel(&spec, i).ok()).collect();
    let t_exact = t0.elapsed().as_secs_f64();
    let (mut worse, mut better, mut fail, mut maxd) = (0, 0, 0, 0f64);
    let mut ds = Vec::new();
    for (n, &i) in idx.iter().enumerate() {
        let a = all[i as usize];
        let Some(b) = exact[n] else {
            fail += 1;
            continue;
        };
        let d = a.time as f64 - b.time as f64;
        ds.push(d.abs());
        if d > 1e-3 {
            worse += 1;
            eprintln!("worse {i} {:?} twin {a:?} exact {b:?}", spec.node_pose(i));
        }
        if d < -1e-3 {
            better += 1;
            eprintln!("BETTER {i} {:?} twin {a:?} exact {b:?}", spec.node_pose(i));
        }
        if d.abs() < 1e-3 {
            maxd = maxd.max(d.abs());
        }
    }
    ds.sort_by(f64::total_cmp);
    eprintln!("wide: {} nodes, worse {worse}, better {better}, exact failed {fail}, max |d| among agreeing {maxd:e}, median {:e}; twin {} nodes/s ({total} nodes {t_twin:.1}s), exact {} nodes/s", idx.len(), ds[ds.len()/2], total as f64 / t_twin, idx.len() as f64 / t_exact);
}

/// The bound on |T_GPU − T_CPU| between whole tables (after the gate).
const TABLE_BOUND: f64 = 1.0e-4;

/// Two tables compared node by node.
struct TableDiff {
    max: f64,
    worst: u64,
    labels: usize,
    below: Vec<String>,
}

impl std::fmt::Display for TableDiff {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "max |dT| {:e} (node {}), label mismatches {}, below exact {}",
            self.max,
            self.worst,
            self.labels,
            self.below.len()
        )
    }
}

impl TableDiff {
    fn assert_parity(&self) {
        assert!(self.below.is_empty(), "below the exact time:\n{}", self.below.join("\n"));
        assert!(self.max <= TABLE_BOUND, "{self}");
        assert_eq!(self.labels, 0, "{self}");
    }
}

/// Compare `a` (a GPU or twin table) with `b` (the exact CPU table).
fn table_diff(spec: &GridSpec, a: &[NodeRecord], b: &[NodeRecord]) -> TableDiff {
    assert_eq!(a.len(), b.len());
    let mut d = TableDiff { max: 0.0, worst: 0, labels: 0, below: Vec::new() };
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        let dt = if x.time == y.time { 0.0 } else { x.time as f64 - y.time as f64 };
        if !(dt.abs() <= d.max) {
            d.max = dt.abs();
            d.worst = i as u64;
        }
        if x.family_label() != y.family_label() {
            d.labels += 1;
            eprintln!("label differs at node {i} {:?}: {x:?} vs {y:?}", spec.node_pose(i as u64));
        }
        // Two f32 roundings (ours and the reference's) at most.
        if dt < -2.0 * (y.time as f64) * f32::EPSILON as f64 {
            d.below.push(format!("node {i} {:?}: {x:?} vs exact {y:?}", spec.node_pose(i as u64)));
        }
    }
    d
}

/// The GPU pipeline with its twins (first pass, sweeps, the same f64 gate)
/// against the exact CPU builder: the parity the GPU test asserts, on the
/// CPU (runs everywhere), on a fine and a coarse grid.
fn twin_pipeline_parity() {
    for (r, n, m) in [(3.0, 8, 8), (12.0, 6, 6)] {
        let spec = GridSpec::new(r, n, m).unwrap();
        let (twin, rep) = omnisynth_gpu::pipeline_twin(&spec, 0..spec.node_count()).unwrap();
        let cpu = build_cpu(&spec);
        let d = table_diff(&spec, &twin, &cpu);
        eprintln!("twin pipeline, grid {r}/{n}/{m}: {d}; {rep:?}");
        d.assert_parity();
    }
}

/// The gate rejects a record that claims a time its extremal cannot reach,
/// and polishes an honest one to the exact time: the twin's record of the
/// goal (0, 0.125, 0) (f32 time 0.124391 on the first pass, below the exact
/// 0.124575) never gets through unpolished, and a record made 1e-3 too short
/// on purpose is refused.
fn gate_rejects_unreachable_claims() {
    use omnisynth::internal::model::Pose;
    use omnisynth_gpu::gate::{gate_record, GATE_TOL};
    let spec = GridSpec::new(3.0, 24, 24).unwrap();
    let goal = Pose::new(0.0, 0.125, 0.0);
    let (i, j, k) = (0, 2, 12);
    let idx = spec.index(i, j, k);
    assert!(spec.node_pose(idx).distance(&goal) < 1e-12);
    let twin = kernels::build_twin(&spec, idx..idx + 1)[0];
    let exact = omnisynth::solve(&Pose::IDENTITY, &goal).unwrap().time();
    eprintln!("goal (0, 0.125, 0): twin {twin:?}, exact {exact}");
    match gate_record(&goal, &twin) {
        Some(r) => assert!(r.time as f64 >= exact - 2.0 * exact * f32::EPSILON as f64, "{r:?}"),
        None => eprintln!("refused (re-solved exactly)"),
    }
    // Honest records of a sample of nodes pass and polish to within GATE_TOL.
    let recs = kernels::build_twin(&spec, 6000..6200);
    let mut passed = 0;
    for (n, rec) in recs.iter().enumerate() {
        let g = spec.node_pose(6000 + n as u64);
        if let Some(p) = gate_record(&g, rec) {
            passed += 1;
            assert!((p.time as f64) <= rec.time as f64 + GATE_TOL, "{rec:?} -> {p:?}");
            let mut short = *rec;
            short.time -= 1e-3 + 4.0 * GATE_TOL as f32;
            if let Some(q) = gate_record(&g, &short) {
                panic!("node {}: a claim 1e-3 too short passed: {short:?} -> {q:?}", 6000 + n);
            }
        }
    }
    assert!(passed >= 180, "only {passed} of 200 honest records passed the gate");
}

fn main() {
    harness::run(
        vec![
            Test::gpu("gpu::goals_match_twin", gpu::goals_match_twin),
            Test::gpu("gpu::tangent_matches_twin", gpu::tangent_matches_twin),
            Test::gpu("gpu::gpu_matches_twin", gpu::gpu_matches_twin),
            Test::gpu("gpu::gpu_matches_twin_wide", gpu::gpu_matches_twin_wide)
                .ignored("4500 nodes, a few seconds on lavapipe"),
            Test::gpu("gpu::sweep_matches_twin", gpu::sweep_matches_twin),
            Test::gpu("gpu::gpu_table_parity", gpu::gpu_table_parity),
            Test::gpu("gpu::build_gpu_header_and_shard", gpu::build_gpu_header_and_shard),
            Test::gpu("gpu::gpu_nested_table_parity", gpu::gpu_nested_table_parity),
            Test::cpu("gpu::no_adapter_is_an_error", gpu::no_adapter_is_an_error),
            Test::cpu("gpu::no_adapter_child", gpu::no_adapter_child)
                .ignored("run by no_adapter_is_an_error with WGPU_BACKEND set"),
            Test::cpu("twin_vs_exact_cpu", twin_vs_exact_cpu),
            Test::cpu("twin_vs_exact_wide", twin_vs_exact_wide).ignored("about a minute"),
            Test::cpu("twin_pipeline_parity", twin_pipeline_parity),
            Test::cpu("gate_rejects_unreachable_claims", gate_rejects_unreachable_claims),
        ],
        || omnisynth_gpu::adapter_name().ok_or_else(adapter_missing),
    )
}

/// Why there is no adapter, in wgpu's words.
fn adapter_missing() -> String {
    match omnisynth_gpu::GpuBuilder::new(None) {
        Err(omnisynth_gpu::Error::NoAdapter { reason }) => reason,
        Err(e) => e.to_string(),
        Ok(_) => "the adapter vanished".into(),
    }
}
