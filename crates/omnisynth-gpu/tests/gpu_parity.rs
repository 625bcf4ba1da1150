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
//! Without an adapter the GPU tests print `skipping: no GPU adapter (…)` and
//! pass, unless `CI` is set, where they fail.

use omnisynth::table::{node_kernel, GridSpec, NodeRecord};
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

    /// The shared builder, or `None` (skip) when there is no adapter; with
    /// `CI` set a missing adapter fails the test.
    pub fn builder() -> Option<&'static Mutex<GpuBuilder>> {
        static B: OnceLock<Option<Mutex<GpuBuilder>>> = OnceLock::new();
        B.get_or_init(|| match GpuBuilder::new(None) {
            Ok(b) => {
                eprintln!("GPU adapter: {}", b.name());
                Some(Mutex::new(b))
            }
            Err(e) => {
                let msg = e.to_string();
                if !msg.contains("no GPU adapter") {
                    panic!("GPU setup failed: {msg}");
                }
                if std::env::var_os("CI").is_some() {
                    panic!("CI is set but there is no GPU adapter ({msg}); install a Vulkan driver (e.g. mesa-vulkan-drivers for lavapipe)");
                }
                eprintln!("skipping: no GPU adapter ({msg})");
                None
            }
        })
        .as_ref()
    }

    pub fn run(spec: &GridSpec, k: Kernels) -> Option<Vec<NodeRecord>> {
        let b = builder()?;
        let b = b.lock().unwrap();
        Some(b.run(spec, 0..spec.node_count(), k, &|_| {}).unwrap())
    }

    #[test]
    fn goals_match_twin() {
        let spec = small_grid();
        let Some(got) = run(&spec, Kernels::Goals) else { return };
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

    #[test]
    fn tangent_matches_twin() {
        let spec = small_grid();
        let Some(got) = run(&spec, Kernels::Tangent) else { return };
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

    #[test]
    fn gpu_matches_twin() {
        check_parity(&small_grid());
    }

    /// The same on 4500 nodes, |p| ≤ 7 (`--ignored`; a few seconds on lavapipe).
    #[test]
    #[ignore]
    fn gpu_matches_twin_wide() {
        check_parity(&GridSpec::new(7.0, 14, 20).unwrap());
    }

    fn check_parity(spec: &GridSpec) {
        let spec = *spec;
        let total = spec.node_count();
        let t0 = Instant::now();
        let Some(got) = run(&spec, Kernels::Full) else { return };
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
    #[test]
    fn no_adapter_is_an_error() {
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

    #[test]
    #[ignore = "run by no_adapter_is_an_error with WGPU_BACKEND set"]
    fn no_adapter_child() {
        assert_eq!(omnisynth_gpu::adapter_name(), None);
        let spec = GridSpec::new(1.0, 2, 4).unwrap();
        match omnisynth_gpu::build_gpu(&spec, None, "test", &|_| {}) {
            Err(e @ omnisynth_gpu::Error::NoAdapter { .. }) => {
                let m = e.to_string();
                assert!(m.contains("no GPU adapter found ("), "{m}");
                eprintln!("as expected: {m}");
            }
            other => panic!(
                "expected Error::NoAdapter, got {:?}",
                other.map(|(h, r)| (h.provenance, r.len()))
            ),
        }
    }

    /// `build_gpu` end to end on a shard: header, provenance, record count.
    #[test]
    fn build_gpu_header_and_shard() {
        if builder().is_none() {
            return;
        }
        let spec = GridSpec::new(2.0, 2, 4).unwrap();
        let (h, recs) =
            omnisynth_gpu::build_gpu(&spec, Some((1, 3)), "omnisynth build --backend gpu", &|_| {})
                .unwrap();
        assert_eq!(recs.len() as u64, spec.shard(1, 3).end - spec.shard(1, 3).start);
        assert!(h.provenance.backend.starts_with("gpu: "), "{}", h.provenance.backend);
        assert_eq!(h.provenance.created_unix, 0);
        assert_eq!(h.provenance.command, "omnisynth build --backend gpu");
        omnisynth::table::record::validate_records(&recs).unwrap();
        assert!(matches!(
            omnisynth_gpu::build_gpu(&spec, Some((3, 3)), "x", &|_| {}),
            Err(omnisynth_gpu::Error::Library(omnisynth::Error::InvalidArgument { .. }))
        ));
    }
}

/// The twin against the exact CPU builder ([`node_kernel`]) on every third
/// node of the small grid (324 nodes). Prints max |ΔT| and the nodes where
/// the twin is worse by more than 1e-3 (expected: the twin skips the exact
/// solver's short words and some of its seeding; see `omnisynth_gpu::kernels`);
/// fails only if the twin is ever *better* than exact by more than 1e-3
/// relative, which would mean the exact solver missed an optimum (the nodes
/// are printed). Nodes the exact solver fails on are printed and skipped.
#[test]
fn twin_vs_exact_cpu() {
    let spec = small_grid();
    let total = spec.node_count();
    let idx: Vec<u64> = (0..total).step_by(3).collect();
    let _ = (ArcTable::global(), AtlasTables::global(), omnisynth::atlas::Atlas::global());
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
#[test]
#[ignore]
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
