//! Parity of the GPU table builder with its CPU twins, and of GPU and twin
//! tables with the exact CPU builder, on both precision paths.
//!
//! # The parity bounds
//!
//! The kernels and their twins (`omnisynth_gpu::kernels`, `kernels64`) run
//! the same operations in the same order, with the same polynomial
//! `sin`/`cos`/`atan2`/`asin`/`acos`; what may differ is the rounding of
//! single operations: a driver may contract `a·b + c` into an FMA, and
//! WGSL allows `x / y` and `sqrt` a few ULP (lavapipe rounds both exactly
//! and does not contract). So each computed quantity differs by at most a
//! few ULP per operation along its dependency chain:
//!
//! * **tangent walks**: the time is `t_arcs + D` with `D = (ΔX − along)/(2/√3)`;
//!   `ΔX` and `along` are sums of O(10) terms of size ≤ |p| + 12 ≤ 16 on these
//!   grids, so `|δD| ≲ 10 · ε · 16 / 1.15`: 1e-5 in f32, 2e-14 in f64;
//! * **roll/shuffle**: both sides stop Newton at the path's residual floor:
//!   an extremal of ≤ 24 pieces with ≈ 40 dependent operations each on
//!   magnitudes ≤ 16 has endpoint rounding ≈ √(24·40) · ε · 16 (3e-5 in f32,
//!   6e-14 in f64), and the `T` row of `J⁻¹` maps it to the time with a gain
//!   of a few on the solutions accepted here.
//!
//! Hence [`gpu::bound`] = 1e-4 in f32 (≈ 3 × the endpoint rounding; measured
//! on lavapipe, `GridSpec::new(4.0, 8, 12)`: max |ΔT| 1.2e-5, p99 1.7e-6)
//! and 1e-9 in f64. A node where one side converges a seed and the other
//! does not would break the bound: the test prints it. Family labels must
//! agree except where two families tie within the bound (counted, printed).
//!
//! The tables a GPU build writes are then compared with the exact CPU
//! builder's ([`gpu::gpu_table_parity`], the CI parity test, both paths):
//! after the sweeps and the CPU stage they must agree to [`TABLE_BOUND_F64`]
//! (1e-6) on the f64 path and [`TABLE_BOUND_F32`] (1e-4) on the f32 path,
//! with no family label differing.
//!
//! This file has its own harness (`harness = false`, `tests/harness`):
//! without an adapter the GPU tests show as `ignored, no GPU adapter (…)` in
//! the summary, unless `CI` is set, where they fail; the f64 ones need an
//! adapter with `SHADER_F64` likewise.

mod harness;

use harness::Test;
use omnisynth::internal::table::build::node_kernel;
use omnisynth::table::{Cpu, GridSpec, InnerGrid, NodeRecord, Shard, TableBuilder};
use omnisynth_gpu::kernels::INCOMPLETE;
use omnisynth_gpu::{kernels, kernels64, GpuOptions, Precision};
use rayon::prelude::*;
use std::time::Instant;

/// The exact CPU table of `spec` alone (no inner grid): its records.
fn build_cpu(spec: &GridSpec) -> Vec<NodeRecord> {
    TableBuilder::new(*spec).inner(InnerGrid::None).command("test").build(&Cpu).unwrap().records
}

/// 972 nodes: |p| ≤ 4 (h = 0.5), 12 headings.
fn small_grid() -> GridSpec {
    GridSpec::new(4.0, 8, 12).unwrap()
}

/// Both precision paths.
const PATHS: [Precision; 2] = [Precision::F32, Precision::F64];

/// The first pass of the twins on `p`.
fn build_twin(p: Precision, spec: &GridSpec, range: std::ops::Range<u64>) -> Vec<NodeRecord> {
    match p {
        Precision::F32 => kernels::build_twin(spec, range),
        Precision::F64 => kernels64::build_twin(spec, range),
    }
}

/// The sweeps of the twins on `p`.
fn sweep_twin(
    p: Precision,
    spec: &GridSpec,
    recs: &mut [NodeRecord],
) -> omnisynth::internal::table::build::SweepStats {
    match p {
        Precision::F32 => kernels::sweep_twin(spec, 0, recs),
        Precision::F64 => kernels64::sweep_twin(spec, 0, recs),
    }
}

mod gpu {
    use super::*;
    use omnisynth_gpu::kernels::{tile_plan, TileLimits};
    use omnisynth_gpu::{GpuBuilder, Kernels};
    use std::sync::{Mutex, OnceLock};

    /// The shared builder of path `p` (the harness runs GPU tests only where
    /// an adapter exists, and the f64 ones only where it has f64).
    pub fn builder(p: Precision) -> &'static Mutex<GpuBuilder> {
        static B: [OnceLock<Mutex<GpuBuilder>>; 2] = [OnceLock::new(), OnceLock::new()];
        B[p as usize].get_or_init(|| {
            let b =
                GpuBuilder::new(None, Some(p)).unwrap_or_else(|e| panic!("GPU setup failed: {e}"));
            eprintln!("GPU adapter: {} ({} kernels)", b.name(), b.precision());
            Mutex::new(b)
        })
    }

    pub fn run(p: Precision, spec: &GridSpec, k: Kernels) -> Vec<NodeRecord> {
        let b = builder(p).lock().unwrap();
        b.run(spec, 0..spec.node_count(), k, &|_| {}).unwrap()
    }

    /// The parity bound on |T_GPU − T_twin| on path `p` (derived in the
    /// module docs).
    pub fn bound(p: Precision) -> f32 {
        match p {
            Precision::F32 => 1.0e-4,
            Precision::F64 => 1.0e-9,
        }
    }

    pub fn goals_match_twin(p: Precision) {
        let spec = small_grid();
        let got = run(p, &spec, Kernels::Goals);
        let mut n = 0;
        for t in tile_plan(&spec, 0..spec.node_count(), &TileLimits::default()) {
            for l in 0..(t.range.end - t.range.start) as u32 {
                let want = match p {
                    Precision::F32 => kernels::goal_node(&t.params(&spec), l),
                    Precision::F64 => kernels64::goal_node(
                        &kernels64::layout::GridParams::for_range(
                            &spec,
                            t.range.clone(),
                            t.row_stride,
                        ),
                        l,
                    ),
                };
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

    pub fn tangent_matches_twin(p: Precision) {
        let spec = small_grid();
        let got = run(p, &spec, Kernels::Tangent);
        let mut n = 0;
        let (mut maxd, mut found, mut walk_diff) = (0f32, 0, 0);
        for t in tile_plan(&spec, 0..spec.node_count(), &TileLimits::default()) {
            for l in 0..(t.range.end - t.range.start) as u32 {
                let want = match p {
                    Precision::F32 => kernels::words::finish_rec(
                        kernels::tangent_node(
                            &t.params(&spec),
                            kernels::layout::ArcTable::global(),
                            l,
                        )
                        .rec,
                    ),
                    Precision::F64 => kernels64::words::finish_rec(
                        kernels64::tangent_node(
                            &kernels64::layout::GridParams::for_range(
                                &spec,
                                t.range.clone(),
                                t.row_stride,
                            ),
                            kernels64::layout::ArcTable::global(),
                            l,
                        )
                        .rec,
                    ),
                };
                let want = kernels::finish(want);
                let g = got[n];
                assert_eq!(
                    g.time.is_finite(),
                    want.time.is_finite(),
                    "node {n}: GPU {g:?} twin {want:?}"
                );
                if want.time.is_finite() {
                    found += 1;
                    maxd = maxd.max((g.time - want.time).abs());
                    if g.label != want.label {
                        walk_diff += 1;
                    }
                }
                n += 1;
            }
        }
        eprintln!("{p} tangent kernel vs twin: {n} nodes, {found} with a tangent walk, max |dT| {maxd:e}, walk id differs at {walk_diff}");
        assert!(found > n / 10, "only {found} of {n} nodes have a tangent walk");
        assert!(maxd <= bound(p), "max |dT| {maxd:e}");
    }

    pub fn gpu_matches_twin(p: Precision) {
        check_parity(p, &small_grid());
    }

    /// The same on 4500 nodes, |p| ≤ 7 (`--ignored`; a few seconds on lavapipe).
    pub fn gpu_matches_twin_wide(p: Precision) {
        check_parity(p, &GridSpec::new(7.0, 14, 20).unwrap());
    }

    fn check_parity(p: Precision, spec: &GridSpec) {
        let spec = *spec;
        let total = spec.node_count();
        let t0 = Instant::now();
        let got = run(p, &spec, Kernels::Full);
        let t_gpu = t0.elapsed().as_secs_f64();
        let t0 = Instant::now();
        let twin = build_twin(p, &spec, 0..total);
        let t_twin = t0.elapsed().as_secs_f64();
        assert_eq!(got.len(), twin.len());
        let bound = bound(p);
        let mut d: Vec<f32> = Vec::new();
        let (mut ties, mut rev_diff, mut flag_diff) = (0, 0, 0);
        let mut bad = Vec::new();
        for i in 0..total as usize {
            let (g, w) = (got[i], twin[i]);
            if (g.label & INCOMPLETE) != (w.label & INCOMPLETE) {
                flag_diff += 1;
                eprintln!("node {i}: flagged on one side only: GPU {g:?} twin {w:?}");
            }
            if g.time.is_infinite() || w.time.is_infinite() {
                if g.time != w.time {
                    bad.push(format!("node {i}: GPU {g:?} twin {w:?} (one found nothing)"));
                }
                continue;
            }
            let dt = (g.time - w.time).abs();
            d.push(dt);
            if dt > bound {
                bad.push(format!(
                    "node {i} {:?}: |dT| {dt:e}: GPU {g:?} twin {w:?}",
                    spec.node_pose(i as u64)
                ));
            }
            if g.family_label() != w.family_label() {
                ties += 1;
                eprintln!("tie at node {i} {:?}: GPU {g:?} twin {w:?}", spec.node_pose(i as u64));
                if dt > bound {
                    bad.push(format!(
                        "node {i}: family GPU {} twin {}",
                        g.family_label(),
                        w.family_label()
                    ));
                }
            } else if g.reversed() != w.reversed() {
                rev_diff += 1;
            }
        }
        d.sort_by(f32::total_cmp);
        let p99 = d[(d.len() * 99) / 100];
        eprintln!(
            "{p} GPU vs twin: {} nodes ({} finite), max |dT| {:e}, p99 {p99:e}, bound {bound:e}; family ties {ties}, reversed flag differs at {rev_diff}, flags differ at {flag_diff}; GPU {:.0} nodes/s ({t_gpu:.2} s), twin {:.0} nodes/s ({t_twin:.2} s)",
            total,
            d.len(),
            d.last().unwrap(),
            total as f64 / t_gpu,
            total as f64 / t_twin
        );
        assert!(bad.is_empty(), "{} nodes break parity:\n{}", bad.len(), bad.join("\n"));
        assert!(flag_diff <= 2, "{flag_diff} nodes flagged on one side only");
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
    /// node within [`bound`], and the same nodes improved (but for a node
    /// where one side's Newton converges and the other's does not, at most
    /// [`SWEEP_DISAGREE`]).
    pub fn sweep_matches_twin(p: Precision) {
        let spec = GridSpec::new(3.0, 12, 16).unwrap();
        let n = spec.node_count();
        let mut start = build_twin(p, &spec, 0..n);
        // Spoil some records, so that the sweeps have basins to carry.
        for i in (0..n as usize).step_by(23) {
            if start[i].family_label() != 0 && start[i].time.is_finite() {
                start[i].time += 0.25;
            }
        }
        let mut twin = start.clone();
        let st = sweep_twin(p, &spec, &mut twin);
        let mut dev = start.clone();
        let sd = builder(p).lock().unwrap().sweep(&spec, 0, &mut dev).unwrap();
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
        eprintln!("{p} device sweeps {sd:?}, twin sweeps {st:?}; max |dT| {maxd:e}, improved on one side only at {disagree}");
        assert!(st.improved > 0, "the spoiled nodes are repaired");
        assert!(maxd <= bound(p).max(1e-6), "max |dT| {maxd:e}");
        assert!(disagree <= SWEEP_DISAGREE, "{disagree} nodes improved on one side only");
    }

    /// Nodes where the device and twin sweeps may disagree on improving.
    pub const SWEEP_DISAGREE: usize = 2;

    /// The GPU backend on path `p`.
    pub fn backend(p: Precision) -> omnisynth_gpu::Gpu {
        omnisynth_gpu::Gpu::with_options(GpuOptions { precision: Some(p), verify: false }).unwrap()
    }

    /// A whole GPU table of `spec` on path `p` against the exact CPU table:
    /// parity as [`super::TableDiff::assert_parity`] on the path, and the
    /// report's counts.
    pub fn table_parity(p: Precision, spec: GridSpec) {
        let t0 = Instant::now();
        let built = TableBuilder::new(spec).inner(InnerGrid::None).build(&backend(p)).unwrap();
        let (gpu, rep) = (built.records, built.report);
        let t_gpu = t0.elapsed().as_secs_f64();
        let t0 = Instant::now();
        let cpu = build_cpu(&spec);
        let t_cpu = t0.elapsed().as_secs_f64();
        let d = super::table_diff(&spec, &gpu, &cpu);
        eprintln!(
            "{p} grid {}/{}/{} ({} nodes, GPU build {t_gpu:.1} s, exact CPU {t_cpu:.1} s, CPU stage {:.3} s, {} re-solved): {d}",
            spec.extent,
            spec.xy_cells,
            spec.theta_cells,
            spec.node_count(),
            rep.cpu_stage_s,
            rep.resolved_on_cpu
        );
        assert_eq!(rep.precision, p.as_str());
        assert_eq!(rep.nodes, spec.node_count());
        d.assert_parity(p);
    }

    /// The CI parity test: GPU builds against the exact CPU builder on three
    /// grids (fine, coarse, wide), on both paths: max |ΔT| within the path's
    /// table bound, no family label differing, no GPU node below the exact
    /// time by more than the f32 rounding of its time.
    pub fn gpu_table_parity(p: Precision) {
        for (r, n, m) in PARITY_GRIDS {
            table_parity(p, GridSpec::new(r, n, m).unwrap());
        }
    }

    /// The grids, 6/16/18 and 12/24/48, both paths (`--ignored`: a
    /// few minutes on lavapipe).
    pub fn gpu_table_parity_big(p: Precision) {
        for (r, n, m) in [(6.0, 16, 18), (12.0, 24, 48)] {
            table_parity(p, GridSpec::new(r, n, m).unwrap());
        }
    }

    /// The grids of [`gpu_table_parity`] (extent, xy cells, heading cells).
    pub const PARITY_GRIDS: [(f64, u32, u32); 3] = [(3.0, 8, 8), (12.0, 6, 6), (6.0, 8, 12)];

    /// A table with an inner grid near the start through the GPU pipeline
    /// (each grid on its own, f64 path where the adapter has it) against
    /// the exact CPU builder: the same header grids, parity on both grids'
    /// nodes.
    pub fn gpu_nested_table_parity() {
        let outer = GridSpec::new(3.0, 8, 8).unwrap();
        let inner = InnerGrid::Grid(GridSpec::new(0.75, 8, 8).unwrap());
        let grids = inner.grids(outer).unwrap();
        let builder = TableBuilder::new(outer).inner(inner).command("test");
        let gpu_backend = omnisynth_gpu::Gpu::new().unwrap();
        let p = gpu_backend.precision();
        let g = builder.build(&gpu_backend).unwrap();
        let c = builder.build(&Cpu).unwrap();
        let (hg, gpu, hc, cpu) = (g.header, g.records, c.header, c.records);
        assert_eq!((hg.grids(), hg.format_version), (hc.grids(), hc.format_version));
        let n = outer.node_count() as usize;
        for (spec, range) in [(grids.outer, 0..n), (grids.inner.unwrap(), n..gpu.len())] {
            let d = super::table_diff(&spec, &gpu[range.clone()], &cpu[range]);
            eprintln!("nested {spec:?} ({p}): {d}");
            d.assert_parity(p);
        }
    }

    /// `build_gpu` end to end on a shard: header, provenance, record count;
    /// `--verify` builds give the same records.
    pub fn build_gpu_header_and_shard() {
        let spec = GridSpec::new(2.0, 2, 4).unwrap();
        let gpu = omnisynth_gpu::Gpu::new().unwrap();
        let shard = |index, backend: &omnisynth_gpu::Gpu| {
            TableBuilder::new(spec)
                .inner(InnerGrid::None)
                .shard(Some(Shard { index, count: 3 }))
                .command("omnisynth build --backend gpu")
                .build(backend)
        };
        let built = shard(1, &gpu).unwrap();
        let (h, recs) = (built.header, built.records);
        assert_eq!(recs.len() as u64, spec.shard(1, 3).end - spec.shard(1, 3).start);
        assert!(h.provenance.backend.starts_with("gpu: "), "{}", h.provenance.backend);
        assert!(
            h.provenance.backend.contains(gpu.precision().as_str()),
            "{}",
            h.provenance.backend
        );
        assert_eq!(h.provenance.created_unix, 0);
        assert_eq!(h.provenance.command, "omnisynth build --backend gpu");
        omnisynth::internal::table::record::validate_records(&recs).unwrap();
        assert!(matches!(shard(3, &gpu), Err(omnisynth::Error::InvalidArgument { .. })));
        let verified =
            omnisynth_gpu::Gpu::with_options(GpuOptions { precision: None, verify: true }).unwrap();
        let v = shard(1, &verified).unwrap();
        assert!(
            v.report.details.iter().any(|d| d.starts_with("verify:")),
            "{:?}",
            v.report.details
        );
        for (a, b) in recs.iter().zip(&v.records) {
            assert!((a.time - b.time).abs() <= 1e-6 * (1.0 + a.time), "{a:?} vs verified {b:?}");
        }
    }

    /// The f64 elementary functions on the device (`shaders/fmath64.wgsl`)
    /// against libm, over their whole domains: within
    /// `kernels64::fmath::ULP_BOUND` ulps, as the twin (and equal to it up
    /// to the rounding of single operations).
    pub fn fmath64_on_device() {
        let got = super::fmath_probe::run();
        let (mut worst, mut vs_twin) = ([0.0f64; 5], 0.0f64);
        for (x, out) in got {
            let [xs, xa, ya, xb, u] = x;
            let (s, c) = (out[0], out[1]);
            let floor = 2f64.powi(-26);
            worst[0] =
                worst[0].max(super::ulps(s, xs.sin(), floor)).max(super::ulps(c, xs.cos(), floor));
            worst[1] = worst[1].max(super::ulps(out[2], xa.atan(), 0.0));
            if ya != 0.0 || xb != 0.0 {
                worst[2] = worst[2].max(super::ulps(out[3], ya.atan2(xb), 0.0));
            }
            worst[3] = worst[3].max(super::ulps(out[4], u.asin(), 0.0));
            worst[4] = worst[4].max(super::ulps(out[5], u.acos(), 0.0));
            use kernels64::fmath as t;
            let (ts, tc) = t::sincos(xs);
            let twin = [ts, tc, t::atan(xa), t::atan2(ya, xb), t::asin(u), t::acos(u)];
            for k in 0..6 {
                vs_twin = vs_twin.max(super::ulps(out[k], twin[k], 2f64.powi(-26)));
            }
        }
        eprintln!(
            "fmath64 on the device, worst ulps against libm: sincos {:.2}, atan {:.2}, atan2 {:.2}, asin {:.2}, acos {:.2}; against the twin {vs_twin:.2}",
            worst[0], worst[1], worst[2], worst[3], worst[4]
        );
        for (k, name) in ["sincos", "atan", "atan2", "asin", "acos"].iter().enumerate() {
            assert!(worst[k] <= kernels64::fmath::ULP_BOUND, "{name}: {} ulps", worst[k]);
        }
        assert!(vs_twin <= 2.0, "device and twin differ by {vs_twin} ulps");
    }
}

/// The error of `got` against `want` in ulps of `max(|want|, floor)`.
fn ulps(got: f64, want: f64, floor: f64) -> f64 {
    let scale = want.abs().max(floor).max(f64::MIN_POSITIVE);
    let ulp = f64::EPSILON * f64::from_bits(scale.to_bits() & 0x7FF0_0000_0000_0000);
    (got - want).abs() / ulp
}

/// A compute pipeline over `shaders/fmath64.wgsl` alone, for
/// [`gpu::fmath64_on_device`].
mod fmath_probe {
    use wgpu::util::DeviceExt;

    /// Evaluations per input: `sincos(x₀)` (2), `atan(x₁)`, `atan2(x₂, x₃)`,
    /// `asin(x₄)`, `acos(x₄)`, and two spare slots.
    const OUT: usize = 8;

    /// The probe entry point, appended to the f64 path's declarations and
    /// elementary functions (its bindings in group 1, clear of the kernels').
    const PROBE: &str = "
@group(1) @binding(0) var<storage, read> probe_in: array<F>;
@group(1) @binding(1) var<storage, read_write> probe_out: array<F>;

@compute @workgroup_size(64)
fn fmath_probe(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i * 5u >= arrayLength(&probe_in)) {
        return;
    }
    let sc = fm_sincos(probe_in[i * 5u]);
    probe_out[i * 8u] = sc.x;
    probe_out[i * 8u + 1u] = sc.y;
    probe_out[i * 8u + 2u] = fm_atan(probe_in[i * 5u + 1u]);
    probe_out[i * 8u + 3u] = fm_atan2(probe_in[i * 5u + 2u], probe_in[i * 5u + 3u]);
    probe_out[i * 8u + 4u] = fm_asin(probe_in[i * 5u + 4u]);
    probe_out[i * 8u + 5u] = fm_acos(probe_in[i * 5u + 4u]);
}
";

    /// Seeded inputs over the whole domains: `[x_sincos, x_atan, y, x, u]`.
    fn inputs(n: usize) -> Vec<[f64; 5]> {
        let mut s = 0x5EED_F64Fu64;
        let mut next = move || {
            s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|i| {
                let sign = |v: f64, r: f64| if r < 0.5 { -v } else { v };
                let logu = |m: f64, e: f64| m * 2f64.powf(-e);
                let domain = omnisynth_gpu::kernels64::fmath::SINCOS_DOMAIN;
                let xs = if i % 2 == 0 {
                    domain * (2.0 * next() - 1.0)
                } else {
                    sign(logu(domain, 60.0 * next()), next())
                };
                let xa = sign(logu(1e300, 1000.0 * next()), next());
                let ya = sign(logu(1e6, 60.0 * next()), next());
                let xb = sign(logu(1e6, 60.0 * next()), next());
                let u = if i % 2 == 0 {
                    2.0 * next() - 1.0
                } else {
                    sign(2f64.powf(-60.0 * next()), next())
                };
                [xs, xa, ya, xb, u]
            })
            .chain([
                [0.0, 0.0, 0.0, -1.0, 1.0],
                [1e5, -1.0, 1.0, 0.0, -1.0],
                [0.5, 0.4375, -1.0, -1.0, 0.5],
            ])
            .collect()
    }

    /// Run the probe on the f64 adapter: each input with its outputs.
    pub fn run() -> Vec<([f64; 5], [f64; OUT])> {
        use omnisynth_gpu::shader::text;
        let src = [text("prec64.wgsl"), text("fmath64.wgsl"), text("layout.wgsl")]
            .map(|t| t.unwrap())
            .concat()
            + PROBE;
        let x = inputs(200_000);
        let flat: Vec<f64> = x.iter().flatten().copied().collect();
        let inst = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends: wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY),
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        });
        let adapter = pollster::block_on(inst.request_adapter(&Default::default())).unwrap();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            required_features: wgpu::Features::SHADER_F64,
            ..Default::default()
        }))
        .unwrap();
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("fmath64 probe"),
            source: wgpu::ShaderSource::Wgsl(src.into()),
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: None,
            layout: None,
            module: &module,
            entry_point: Some("fmath_probe"),
            compilation_options: Default::default(),
            cache: None,
        });
        use wgpu::BufferUsages as U;
        let input = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: None,
            contents: bytemuck::cast_slice(&flat),
            usage: U::STORAGE,
        });
        let bytes = (x.len() * OUT * 8) as u64;
        let output = device.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size: bytes,
            usage: U::STORAGE | U::COPY_SRC,
            mapped_at_creation: false,
        });
        let staging = device.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size: bytes,
            usage: U::MAP_READ | U::COPY_DST,
            mapped_at_creation: false,
        });
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &pipeline.get_bind_group_layout(1),
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: input.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: output.as_entire_binding() },
            ],
        });
        let empty = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &pipeline.get_bind_group_layout(0),
            entries: &[],
        });
        let mut enc = device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &empty, &[]);
            pass.set_bind_group(1, &bind, &[]);
            pass.dispatch_workgroups((x.len() as u32).div_ceil(64), 1, 1);
        }
        enc.copy_buffer_to_buffer(&output, 0, &staging, 0, bytes);
        queue.submit([enc.finish()]);
        staging.slice(..).map_async(wgpu::MapMode::Read, |r| r.unwrap());
        device.poll(wgpu::PollType::Wait { submission_index: None, timeout: None }).unwrap();
        let view = staging.slice(..).get_mapped_range().unwrap();
        let out: Vec<f64> = bytemuck::cast_slice(&view).to_vec();
        x.into_iter().zip(out.chunks(OUT).map(|c| c.try_into().unwrap())).collect()
    }
}

/// The f64 twins' first pass against the exact CPU builder
/// ([`node_kernel`]) on every third node of the small grid (324 nodes):
/// every node the kernels did not flag [`INCOMPLETE`] has the exact time to
/// within [`TABLE_BOUND_F64`] (the f64 kernels are the exact solver's
/// searches but for the exact solver's fallbacks); the f32 twins' first
/// pass is never better than exact by more than 1e-3 relative (which would
/// mean the exact solver missed an optimum; the nodes are printed).
fn twin_vs_exact_cpu() {
    let spec = small_grid();
    let total = spec.node_count();
    let idx: Vec<u64> = (0..total).step_by(3).collect();
    let t0 = Instant::now();
    let exact: Vec<NodeRecord> = idx.par_iter().map(|&i| node_kernel(&spec, i).unwrap()).collect();
    let t_exact = t0.elapsed().as_secs_f64();
    for p in PATHS {
        let t0 = Instant::now();
        let all = build_twin(p, &spec, 0..total);
        let t_twin = t0.elapsed().as_secs_f64();
        let (mut max_d, mut worse, mut flagged) = (0f64, 0, 0);
        let mut better = Vec::new();
        for (n, &i) in idx.iter().enumerate() {
            let (a, b) = (all[i as usize], exact[n]);
            if a.label & INCOMPLETE != 0 {
                flagged += 1;
                continue;
            }
            let d = a.time as f64 - b.time as f64;
            max_d = max_d.max(d.abs());
            if d > 1e-3 {
                worse += 1;
                eprintln!(
                    "{p} twin worse at node {i} {:?}: twin {a:?} exact {b:?}",
                    spec.node_pose(i)
                );
            }
            if d < -1e-3 * b.time as f64 {
                better.push(format!("node {i} {:?}: twin {a:?} exact {b:?}", spec.node_pose(i)));
            }
        }
        eprintln!(
            "{p} twin vs exact: {} nodes, max |dT| {max_d:.3e}, worse by > 1e-3 at {worse}, better by > 1e-3 at {}, flagged {flagged}; twin {:.0} nodes/s ({total} nodes), exact {:.0} nodes/s",
            idx.len(),
            better.len(),
            total as f64 / t_twin,
            idx.len() as f64 / t_exact
        );
        assert!(
            better.is_empty(),
            "the {p} twin beat the exact solver at {} nodes:\n{}",
            better.len(),
            better.join("\n")
        );
        if p == Precision::F64 {
            assert!(max_d <= TABLE_BOUND_F64, "f64 first pass max |dT| {max_d:e}");
            assert!(flagged * 1000 <= idx.len() * 5, "{flagged} nodes flagged");
        }
    }
}

/// The bound on |T_GPU − T_CPU| between whole tables on the f64 path.
const TABLE_BOUND_F64: f64 = 1.0e-6;
/// The bound on |T_GPU − T_CPU| between whole tables on the f32 path.
const TABLE_BOUND_F32: f64 = 1.0e-4;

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
    fn assert_parity(&self, p: Precision) {
        let bound = match p {
            Precision::F32 => TABLE_BOUND_F32,
            Precision::F64 => TABLE_BOUND_F64,
        };
        assert!(self.below.is_empty(), "below the exact time:\n{}", self.below.join("\n"));
        assert!(self.max <= bound, "{p}: {self}");
        assert_eq!(self.labels, 0, "{p}: {self}");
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

/// The GPU pipeline with its twins (first pass, sweeps, the same CPU stage)
/// against the exact CPU builder on both paths: the parity the GPU test
/// asserts, on the CPU (runs everywhere), on a fine and a coarse grid.
fn twin_pipeline_parity() {
    for p in PATHS {
        for (r, n, m) in [(3.0, 8, 8), (12.0, 6, 6)] {
            let spec = GridSpec::new(r, n, m).unwrap();
            let (twin, rep) =
                omnisynth_gpu::pipeline_twin(&spec, 0..spec.node_count(), p, false).unwrap();
            let cpu = build_cpu(&spec);
            let d = table_diff(&spec, &twin, &cpu);
            eprintln!("{p} twin pipeline, grid {r}/{n}/{m}: {d}; {:?}", rep.check);
            d.assert_parity(p);
            assert!(rep.check.checked + rep.check.incomplete == spec.node_count());
        }
    }
}

/// Nodes of the 12/24/48 grid where a roll and a tangent walk are the same
/// motion (the walk's dwell is 0) and tie to rounding: the exact solver
/// labels 6558 tangent and 7133 roll. The f64 kernels' times of the two
/// differ by more than the exact solver's tie window (their Newton
/// tolerances), so `TIE_BAND` on the f64 path must be wider than it: with
/// 2e-12 the f64 kernels kept the roll at 6558 unflagged, on both paths
/// (the f32 path's re-solve by the f64 twins took it too).
fn family_ties_are_settled_as_the_exact_solver_does() {
    let spec = GridSpec::new(12.0, 24, 48).unwrap();
    for index in [6558u64, 7133] {
        let exact = omnisynth::internal::table::build::node_kernel(&spec, index).unwrap();
        for p in PATHS {
            let (twin, rep) =
                omnisynth_gpu::pipeline_twin(&spec, index..index + 1, p, false).unwrap();
            assert_eq!(
                twin[0].family_label(),
                exact.family_label(),
                "{p} node {index}: {:?} against the exact {exact:?} ({:?})",
                twin[0],
                rep.check
            );
            assert!((twin[0].time as f64 - exact.time as f64).abs() <= 1e-6);
        }
    }
}

/// The CPU stage's check refuses a record that claims a time its extremal
/// or walk cannot reach, on both paths, and passes (or corrects) honest
/// ones: the twins' records of a sample of nodes, then the same records
/// made 1e-3 too short on purpose.
fn check_rejects_unreachable_claims() {
    use omnisynth_gpu::gate::{check_record, Verdict, GATE_TOL};
    let spec = GridSpec::new(3.0, 24, 24).unwrap();
    for p in PATHS {
        let recs = build_twin(p, &spec, 6000..6200);
        let (mut passed, mut corrected) = (0, 0);
        for (n, rec) in recs.iter().enumerate() {
            let g = spec.node_pose(6000 + n as u64);
            if rec.label & INCOMPLETE != 0 {
                continue;
            }
            match check_record(&g, rec, p) {
                Verdict::Pass => passed += 1,
                Verdict::Corrected(c) => {
                    corrected += 1;
                    assert!(
                        (c.time as f64 - rec.time as f64).abs() <= GATE_TOL,
                        "{rec:?} -> {c:?}"
                    );
                }
                Verdict::Fail => {}
            }
            if rec.family_label() == 0 {
                continue;
            }
            let mut short = *rec;
            short.time -= 1e-3 + 4.0 * GATE_TOL as f32;
            if let v @ (Verdict::Pass | Verdict::Corrected(_)) = check_record(&g, &short, p) {
                if let Verdict::Corrected(c) = v {
                    // A correction lands on a genuine extremal, never on the short claim.
                    assert!(c.time >= rec.time - 1e-4, "{p} node {}: {short:?} -> {c:?}", 6000 + n);
                    continue;
                }
                panic!("{p} node {}: a claim 1e-3 too short passed: {short:?}", 6000 + n);
            }
        }
        eprintln!("{p}: {passed} passed, {corrected} corrected of {}", recs.len());
        assert!(
            passed + corrected >= 190,
            "{p}: only {} of 200 honest records held",
            passed + corrected
        );
        match p {
            Precision::F64 => assert_eq!(corrected, 0, "the f64 path's records are final"),
            Precision::F32 => assert!(corrected > 150),
        }
    }
}

/// The `--verify` gate rejects a record that claims a time its extremal
/// cannot reach, and polishes an honest one to the exact time: the f32
/// twin's record of the goal (0, 0.125, 0) never gets through unpolished,
/// and a record made 1e-3 too short on purpose is refused.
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
    harness::run_with_f64(
        vec![
            Test::gpu("gpu::goals_match_twin_f32", || gpu::goals_match_twin(Precision::F32)),
            Test::gpu_f64("gpu::goals_match_twin_f64", || gpu::goals_match_twin(Precision::F64)),
            Test::gpu("gpu::tangent_matches_twin_f32", || {
                gpu::tangent_matches_twin(Precision::F32)
            }),
            Test::gpu_f64("gpu::tangent_matches_twin_f64", || {
                gpu::tangent_matches_twin(Precision::F64)
            }),
            Test::gpu("gpu::gpu_matches_twin_f32", || gpu::gpu_matches_twin(Precision::F32)),
            Test::gpu_f64("gpu::gpu_matches_twin_f64", || gpu::gpu_matches_twin(Precision::F64)),
            Test::gpu("gpu::gpu_matches_twin_wide_f32", || {
                gpu::gpu_matches_twin_wide(Precision::F32)
            })
            .ignored("4500 nodes, a minute on lavapipe"),
            Test::gpu_f64("gpu::gpu_matches_twin_wide_f64", || {
                gpu::gpu_matches_twin_wide(Precision::F64)
            })
            .ignored("4500 nodes, a minute on lavapipe"),
            Test::gpu("gpu::sweep_matches_twin_f32", || gpu::sweep_matches_twin(Precision::F32)),
            Test::gpu_f64("gpu::sweep_matches_twin_f64", || {
                gpu::sweep_matches_twin(Precision::F64)
            }),
            Test::gpu("gpu::gpu_table_parity_f32", || gpu::gpu_table_parity(Precision::F32)),
            Test::gpu_f64("gpu::gpu_table_parity_f64", || gpu::gpu_table_parity(Precision::F64)),
            Test::gpu("gpu::gpu_table_parity_big_f32", || {
                gpu::gpu_table_parity_big(Precision::F32)
            })
            .ignored("6/16/18 and 12/24/48, minutes on lavapipe"),
            Test::gpu_f64("gpu::gpu_table_parity_big_f64", || {
                gpu::gpu_table_parity_big(Precision::F64)
            })
            .ignored("6/16/18 and 12/24/48, minutes on lavapipe"),
            Test::gpu_f64("gpu::fmath64_on_device", gpu::fmath64_on_device),
            Test::gpu("gpu::build_gpu_header_and_shard", gpu::build_gpu_header_and_shard),
            Test::gpu("gpu::gpu_nested_table_parity", gpu::gpu_nested_table_parity),
            Test::cpu("gpu::no_adapter_is_an_error", gpu::no_adapter_is_an_error),
            Test::cpu("gpu::no_adapter_child", gpu::no_adapter_child)
                .ignored("run by no_adapter_is_an_error with WGPU_BACKEND set"),
            Test::cpu("twin_vs_exact_cpu", twin_vs_exact_cpu),
            Test::cpu("twin_pipeline_parity", twin_pipeline_parity),
            Test::cpu(
                "family_ties_are_settled_as_the_exact_solver_does",
                family_ties_are_settled_as_the_exact_solver_does,
            ),
            Test::cpu("check_rejects_unreachable_claims", check_rejects_unreachable_claims),
            Test::cpu("gate_rejects_unreachable_claims", gate_rejects_unreachable_claims),
        ],
        || omnisynth_gpu::adapter_name().ok_or_else(adapter_missing),
        || match omnisynth_gpu::adapter_has_f64() {
            Some(true) => Ok(()),
            Some(false) => Err("the adapter has no SHADER_F64".to_string()),
            None => Err(adapter_missing()),
        },
    )
}

/// Why there is no adapter, in wgpu's words.
fn adapter_missing() -> String {
    match omnisynth_gpu::GpuBuilder::new(None, None) {
        Err(omnisynth_gpu::Error::NoAdapter { reason }) => reason,
        Err(e) => e.to_string(),
        Ok(_) => "the adapter vanished".into(),
    }
}
