//! The one-command GPU benchmark and parity check for real hardware.
//!
//! ```text
//! cargo run --release -p omnisynth-gpu --example gpu_bench            # ≥ 10^7 nodes
//! cargo run --release -p omnisynth-gpu --example gpu_bench -- --tiny  # CI (lavapipe)
//! cargo run --release -p omnisynth-gpu --example gpu_bench -- --grid 12,96,48
//! ```
//!
//! Builds a whole table with the GPU backend ([`omnisynth_gpu::build_range_on`]:
//! first pass, f32 neighbour sweeps, f64 gate), then on a sample of the same
//! grid times the GPU's first pass, the f32 CPU twin and the exact CPU
//! builder, diffs the GPU table against the exact records on the sample
//! (max |ΔT|, label mismatches, nodes below exact), and prints nodes/s for
//! each, the per-kernel times (wall clock per pass: `tangent_node` alone,
//! then `tangent_node` + `refine_node`, and the sweeps) and the sweep and
//! gate counts. The default grid (extent 12, 240 xy cells, 200 heading
//! cells: 10,122,000 nodes) is sized to finish within 8 minutes on one H100
//! with a 16-core host (the CPU's f64 gate and sweep dominate). Exits 2 when
//! there is no GPU adapter, 1 when the sample breaks parity (max |ΔT| > 1e-4
//! or a family label differs).

use omnisynth::internal::table::build::node_kernel;
use omnisynth::table::{GridSpec, NodeRecord};
use omnisynth_gpu::{kernels, GpuBuilder, Kernels};
use rayon::prelude::*;
use std::process::ExitCode;
use std::time::Instant;

/// The default grid: ≥ 10^7 nodes.
const FULL_GRID: (f64, u32, u32) = (12.0, 240, 200);
/// The CI grid (`--tiny`).
const TINY_GRID: (f64, u32, u32) = (3.0, 8, 8);
/// Sample nodes for the twin, the exact builder and the diff (at most).
const SAMPLE: u64 = 20_000;
/// The parity bound of the sample diff.
const BOUND: f64 = 1.0e-4;

fn parse_grid(s: &str) -> Option<(f64, u32, u32)> {
    let v: Vec<&str> = s.split(',').collect();
    match v.as_slice() {
        [r, n, m] => Some((r.parse().ok()?, n.parse().ok()?, m.parse().ok()?)),
        _ => None,
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut grid = FULL_GRID;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--tiny" => grid = TINY_GRID,
            "--grid" => match it.next().and_then(|s| parse_grid(s)) {
                Some(g) => grid = g,
                None => {
                    eprintln!("--grid takes R,N,M (extent, xy cells, heading cells)");
                    return ExitCode::from(64);
                }
            },
            other => {
                eprintln!("unknown argument {other} (expected --tiny or --grid R,N,M)");
                return ExitCode::from(64);
            }
        }
    }
    let spec = match GridSpec::new(grid.0, grid.1, grid.2) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("invalid grid: {e}");
            return ExitCode::from(64);
        }
    };
    let builder = match GpuBuilder::new(None) {
        Ok(b) => b,
        Err(omnisynth_gpu::Error::NoAdapter { reason }) => {
            println!("NO GPU ADAPTER: {reason}");
            println!("this benchmark needs one (on a machine without a GPU, Mesa's lavapipe: apt-get install mesa-vulkan-drivers)");
            return ExitCode::from(2);
        }
        Err(e) => {
            println!("GPU setup failed: {e}");
            return ExitCode::from(2);
        }
    };
    match run(&spec, &builder) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            println!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn rate(n: u64, s: f64) -> f64 {
    if s > 0.0 {
        n as f64 / s
    } else {
        f64::INFINITY
    }
}

fn run(spec: &GridSpec, b: &GpuBuilder) -> Result<bool, Box<dyn std::error::Error>> {
    let total = spec.node_count();
    let cores = rayon::current_num_threads();
    println!("adapter: {}", b.name());
    println!(
        "grid: extent {}, {} xy cells, {} heading cells: {total} nodes; {cores} CPU threads",
        spec.extent, spec.xy_cells, spec.theta_cells
    );
    // Warm the shared tables so no timing below pays for them.
    let _ = (kernels::layout::ArcTable::global(), kernels::layout::AtlasTables::global());

    // Compile the pipelines (drivers do it at the first dispatch).
    let t0 = Instant::now();
    let _ = b.run(spec, 0..1, Kernels::Full, &|_| {})?;
    let _ = b.sweep(spec, 0, &mut [NodeRecord { time: 1.0, theta0: 0.0, y0: 0.0, label: 1 }])?;
    println!("pipeline warm-up (first dispatches): {:.2} s", t0.elapsed().as_secs_f64());

    // 1. The whole table through the GPU backend.
    let t0 = Instant::now();
    let (table, rep) = omnisynth_gpu::pipeline_on(b, spec, 0..total, &|_| {})?;
    let t_build = t0.elapsed().as_secs_f64();
    let g = rep.gate;
    println!(
        "\n== GPU build of the whole grid: {t_build:.2} s ({:.0} nodes/s end to end)",
        rate(total, t_build)
    );
    println!(
        "   first pass (tangent_node + refine_node, read-back): {:.2} s ({:.0} nodes/s)",
        rep.first_pass_s,
        rate(total, rep.first_pass_s)
    );
    println!(
        "   f32 sweeps (sweep_node): {} sweeps, {} nodes improved, {:.2} s",
        rep.gpu_sweeps.sweeps, rep.gpu_sweeps.improved, rep.gpu_sweep_s
    );
    println!(
        "   CPU f64 gate + sweep: {:.2} s: passed {}, failed {}, words-flagged {} (re-solved exactly: {:.2}%), f64 sweep {} sweeps / {} improved, suspects {}",
        rep.gate_s,
        g.passed,
        g.failed,
        g.words,
        100.0 * (g.failed + g.words + g.suspects) as f64 / total as f64,
        g.sweep.sweeps,
        g.sweep.improved,
        g.suspects
    );

    // 2. The same contiguous sample through the GPU's first pass (tangent
    //    alone, then both kernels) and through the f32 twin.
    let n = total.min(SAMPLE);
    let start = (total - n) / 2;
    let sample = start..start + n;
    let t0 = Instant::now();
    let _ = b.run(spec, sample.clone(), Kernels::Tangent, &|_| {})?;
    let t_tan = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let gpu_first = b.run(spec, sample.clone(), Kernels::Full, &|_| {})?;
    let t_full = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let twin = kernels::build_twin(spec, sample.clone());
    let t_twin = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let exact: Vec<NodeRecord> =
        sample.clone().into_par_iter().map(|i| node_kernel(spec, i)).collect::<Result<_, _>>()?;
    let t_exact = t0.elapsed().as_secs_f64();
    let first_d = gpu_first
        .iter()
        .zip(&twin)
        .filter(|(a, b)| a.time.is_finite() && b.time.is_finite())
        .map(|(a, b)| (a.time - b.time).abs())
        .fold(0f32, f32::max);
    println!("\n== sample: nodes {}..{} ({n} nodes)", sample.start, sample.end);
    println!("   GPU first pass: {:.0} nodes/s ({t_full:.3} s; tangent_node {t_tan:.3} s, refine_node {:.3} s)", rate(n, t_full), (t_full - t_tan).max(0.0));
    println!("   f32 twin ({cores} threads): {:.0} nodes/s ({t_twin:.3} s); GPU vs twin first pass max |dT| {first_d:e}", rate(n, t_twin));
    println!(
        "   exact CPU builder ({cores} threads): {:.0} nodes/s ({t_exact:.3} s)",
        rate(n, t_exact)
    );

    // 3. The GPU table against the exact records on the sample.
    let (mut max, mut labels, mut below, mut worst) = (0f64, 0u64, 0u64, start);
    for (k, (a, e)) in table[start as usize..(start + n) as usize].iter().zip(&exact).enumerate() {
        let d = if a.time == e.time { 0.0 } else { a.time as f64 - e.time as f64 };
        if !(d.abs() <= max) {
            max = d.abs();
            worst = start + k as u64;
        }
        if a.family_label() != e.family_label() {
            labels += 1;
        }
        if d < -2.0 * e.time as f64 * f32::EPSILON as f64 {
            below += 1;
        }
    }
    println!("\n== parity of the GPU table with the exact records on the sample");
    println!("   max |dT| {max:e} (node {worst}, goal {:?}), label mismatches {labels}, below exact {below} (a sweep can beat a single exact solve)", spec.node_pose(worst));
    let ok = max <= BOUND && labels == 0;
    println!(
        "PARITY {}: max |dT| {max:e} (bound {BOUND:e}), label mismatches {labels}",
        if ok { "OK" } else { "FAILED" }
    );
    Ok(ok)
}
