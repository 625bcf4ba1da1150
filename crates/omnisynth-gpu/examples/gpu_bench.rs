//! The one-command GPU benchmark and parity check for real hardware.
//!
//! ```text
//! cargo run --release -p omnisynth-gpu --example gpu_bench            # ≥ 10^7 nodes
//! cargo run --release -p omnisynth-gpu --example gpu_bench -- --tiny  # CI (lavapipe)
//! cargo run --release -p omnisynth-gpu --example gpu_bench -- --grid 12,96,48
//! cargo run --release -p omnisynth-gpu --example gpu_bench -- --tiny --precision f32
//! ```
//!
//! Builds a whole table with the GPU backend ([`omnisynth_gpu::pipeline_on`]:
//! the kernels, the device sweeps, the CPU stage), on the adapter's best
//! precision path (f64 where it has `SHADER_F64`) or the one `--precision`
//! names, and prints the build report the CLI's `--report` writes (nodes,
//! wall, device and CPU-stage seconds, nodes re-solved on the CPU,
//! precision, adapter). Then, on a sample of the same grid, it times the
//! GPU's first pass, the CPU twin and the exact CPU builder, and from
//! those the CPU stage's ceiling on a build's speed-up: the exact CPU
//! builder's time for the whole grid (its rate on the sample) over the CPU
//! stage's time, the speed-up of a GPU build on an infinitely fast device
//! with this host. Last it diffs the GPU table against the exact records on
//! the sample (max |ΔT|, label mismatches, nodes below exact). The default
//! grid (extent 12, 240 xy cells, 200 heading cells: 10,122,000 nodes) is
//! sized for real hardware. Exits 2 when there is no GPU adapter, 1 when
//! the sample breaks parity (max |ΔT| above the path's bound, 1e-6 in f64
//! and 1e-4 in f32, or a family label differs).

use omnisynth::internal::table::build::node_kernel;
use omnisynth::table::{GridSpec, NodeRecord};
use omnisynth_gpu::{kernels, kernels64, GpuBuilder, Kernels, Precision};
use rayon::prelude::*;
use std::process::ExitCode;
use std::time::Instant;

/// The default grid: ≥ 10^7 nodes.
const FULL_GRID: (f64, u32, u32) = (12.0, 240, 200);
/// The CI grid (`--tiny`).
const TINY_GRID: (f64, u32, u32) = (3.0, 8, 8);
/// Sample nodes for the twin, the exact builder and the diff (at most).
const SAMPLE: u64 = 20_000;
/// The parity bound of the sample diff on a path.
fn bound(p: Precision) -> f64 {
    match p {
        Precision::F32 => 1.0e-4,
        Precision::F64 => 1.0e-6,
    }
}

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
    let mut precision = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--tiny" => grid = TINY_GRID,
            "--precision" => match it.next().map(|s| s.parse::<Precision>()) {
                Some(Ok(p)) => precision = Some(p),
                _ => {
                    eprintln!("--precision takes f32 or f64");
                    return ExitCode::from(64);
                }
            },
            "--grid" => match it.next().and_then(|s| parse_grid(s)) {
                Some(g) => grid = g,
                None => {
                    eprintln!("--grid takes R,N,M (extent, xy cells, heading cells)");
                    return ExitCode::from(64);
                }
            },
            other => {
                eprintln!("unknown argument {other} (expected --tiny, --grid R,N,M or --precision f32|f64)");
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
    let builder = match GpuBuilder::new(None, precision) {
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
    let p = b.precision();
    println!("adapter: {} ({p} kernels)", b.name());
    println!(
        "grid: extent {}, {} xy cells, {} heading cells: {total} nodes; {cores} CPU threads",
        spec.extent, spec.xy_cells, spec.theta_cells
    );
    // Warm the shared tables so no timing below pays for them.
    let _ = (kernels::layout::ArcTable::global(), kernels::layout::AtlasTables::global());
    let _ = kernels64::layout::ArcTable::global();

    // Compile the pipelines (drivers do it at the first dispatch).
    let t0 = Instant::now();
    let _ = b.run(spec, 0..1, Kernels::Full, &|_| {})?;
    let _ = b.sweep(spec, 0, &mut [NodeRecord { time: 1.0, theta0: 0.0, y0: 0.0, label: 1 }])?;
    println!("pipeline warm-up (first dispatches): {:.2} s", t0.elapsed().as_secs_f64());

    // 1. The whole table through the GPU backend.
    let t0 = Instant::now();
    let (table, rep) = omnisynth_gpu::pipeline_on(b, spec, 0..total, false, &|_| {})?;
    let t_build = t0.elapsed().as_secs_f64();
    let report = rep.to_build_report(total, Some(b.name()));
    let c = rep.check;
    println!(
        "\n== GPU build of the whole grid: {t_build:.2} s ({:.0} nodes/s end to end), {p} path",
        rate(total, t_build)
    );
    println!(
        "   first pass (tangent_node + refine_node + words_node, read-back): {:.2} s ({:.0} nodes/s)",
        rep.first_pass_s,
        rate(total, rep.first_pass_s)
    );
    println!(
        "   device sweeps (sweep_node): {} sweeps, {} nodes improved, {:.2} s",
        rep.gpu_sweeps.sweeps, rep.gpu_sweeps.improved, rep.gpu_sweep_s
    );
    println!(
        "   CPU stage: {:.3} s: {} records checked in f64, {} corrected; re-solved exactly {} ({} flagged by the kernels, {} failing the check: {:.3}% of nodes)",
        rep.gate_s,
        c.checked,
        c.corrected,
        c.resolved(),
        c.incomplete,
        c.failed,
        100.0 * c.resolved() as f64 / total as f64
    );
    println!("   report: nodes {}, wall {:.2} s, device {:.2} s, CPU stage {:.3} s, re-solved on the CPU {}, precision {}, adapter {}",
        report.nodes, report.wall_s, report.device_s, report.cpu_stage_s, report.resolved_on_cpu, report.precision, report.adapter.as_deref().unwrap_or("-"));

    // 2. The same contiguous sample through the GPU's first pass (tangent
    //    alone, then all three kernels), the CPU twin and the exact builder.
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
    let twin = match p {
        Precision::F32 => kernels::build_twin(spec, sample.clone()),
        Precision::F64 => kernels64::build_twin(spec, sample.clone()),
    };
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
    let exact_whole = t_exact * total as f64 / n as f64;
    println!("\n== sample: nodes {}..{} ({n} nodes)", sample.start, sample.end);
    println!("   GPU first pass: {:.0} nodes/s ({t_full:.3} s; tangent_node {t_tan:.3} s, refine_node + words_node {:.3} s)", rate(n, t_full), (t_full - t_tan).max(0.0));
    println!("   {p} twin ({cores} threads): {:.0} nodes/s ({t_twin:.3} s); GPU vs twin first pass max |dT| {first_d:e}", rate(n, t_twin));
    println!(
        "   exact CPU builder ({cores} threads): {:.0} nodes/s ({t_exact:.3} s; the whole grid ≈ {exact_whole:.2} s)",
        rate(n, t_exact)
    );
    println!(
        "   CPU stage {:.3} s = {:.2}% of the exact CPU build: a GPU build on this host is at most {:.0}x faster than the exact CPU builder, however fast the device",
        rep.gate_s,
        100.0 * rep.gate_s / exact_whole,
        exact_whole / rep.gate_s.max(1e-9)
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
    let ok = max <= bound(p) && labels == 0;
    println!(
        "PARITY {}: max |dT| {max:e} (bound {:e}), label mismatches {labels}",
        if ok { "OK" } else { "FAILED" },
        bound(p)
    );
    Ok(ok)
}
