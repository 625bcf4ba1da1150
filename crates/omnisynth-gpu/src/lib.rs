//! The GPU table builder (feature `gpu`): WGSL compute kernels dispatched
//! through wgpu, tile by tile.
//!
//! The kernels evaluate every node in f32 (see [`crate::kernels`] for the
//! algorithm and its CPU twins): spin, the tangent walks, and the
//! roll/shuffle search from atlas and tangent seeds, for the goal and its
//! time reversal; then neighbour sweeps ([`kernels::sweep`]) carry basins
//! the first pass missed from node to node. The kernels skip the exact
//! solver's "short words" step and accept Newton at an f32 residual, so the
//! CPU then checks every record in f64 ([`gate`]): each is polished to the
//! exact solver's tolerance or re-solved exactly, and the f64 sweep of the
//! CPU builder runs over the result. All wgpu code is in one private module,
//! `device`.
//!
//! The WGSL lives in `shaders/`, one file per stage (`layout`, `fmath`,
//! `common`, `tangent`, `refine`, `sweep`, `entry`), joined in that order
//! into one module by [`shader`] ([`shader::SOURCE`] is what the pipelines,
//! the naga tests and the benches compile). Each stage file `X.wgsl` has its
//! f32 CPU twin in [`kernels`]`::X`, function for function under the same
//! names; `tests/wgsl.rs` checks the pairing both ways, with the constants
//! and struct layouts ([`kernels`] has the table and the two naming rules).

#![deny(missing_docs)]

mod backend;
#[cfg(feature = "device")]
mod device;
pub mod error;
pub mod gate;
pub mod kernels;
pub mod shader;

pub use crate::error::{Error, Result};
#[cfg(feature = "device")]
pub use backend::Gpu;
pub use backend::{resolve, Resolved, Twin};
#[cfg(feature = "device")]
pub use device::{GpuBuilder, Kernels};
use gate::GateStats;
use omnisynth::internal::table::build::SweepStats;
use omnisynth::table::{BuildReport, GridSpec, NodeRecord};
use std::ops::Range;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::Instant;

/// Run `f`, turning a panic inside wgpu into [`Error::Device`].
#[cfg_attr(not(feature = "device"), allow(dead_code))]
fn guarded<T>(what: &str, f: impl FnOnce() -> Result<T>) -> Result<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => {
            let msg = omnisynth::internal::panic_message(&*p);
            Err(Error::Device { what: what.to_string(), message: format!("panicked: {msg}") })
        }
    }
}

/// Name (with backend and device type) of the GPU adapter the builder would
/// use, or `None` when there is none (always `None` without the feature
/// `device`).
#[cfg(not(feature = "device"))]
pub fn adapter_name() -> Option<String> {
    None
}

/// Name (with backend and device type) of the GPU adapter the builder would
/// use, or `None` when there is none.
#[cfg(feature = "device")]
pub fn adapter_name() -> Option<String> {
    guarded("probing adapters", || {
        device::probe_adapter().map_err(|reason| Error::NoAdapter { reason })
    })
    .ok()
}

/// Evaluate the nodes `range` of `spec` on the GPU with `kernels`
/// (`Kernels::Full` gives table records; the others are for tests).
#[cfg(feature = "device")]
pub fn run_range(
    spec: &GridSpec,
    range: Range<u64>,
    kernels: Kernels,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<NodeRecord>> {
    guarded("GPU build", || GpuBuilder::new(None)?.run(spec, range, kernels, progress))
}

/// What a GPU build did after its first pass, and where the time went.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GpuReport {
    /// The f32 neighbour sweeps on the device ([`kernels::sweep`]).
    pub gpu_sweeps: SweepStats,
    /// The f64 gate, sweep and suspect re-solves on the CPU ([`gate`]).
    pub gate: GateStats,
    /// Wall-clock seconds of the first pass (tangent and refine kernels, read-back).
    pub first_pass_s: f64,
    /// Wall-clock seconds of the device sweeps.
    pub gpu_sweep_s: f64,
    /// Wall-clock seconds of the CPU gate and f64 sweeps.
    pub gate_s: f64,
}

impl GpuReport {
    /// Add another grid's report (sweep counts are the larger of the two:
    /// the grids sweep independently; times add).
    pub fn add(&mut self, o: &GpuReport) {
        self.gpu_sweeps.add(&o.gpu_sweeps);
        self.gate.add(&o.gate);
        self.first_pass_s += o.first_pass_s;
        self.gpu_sweep_s += o.gpu_sweep_s;
        self.gate_s += o.gate_s;
    }

    /// The library's report of `nodes` nodes built this way, on `adapter`
    /// (`None` for the twins), with the pass timings and gate counts as
    /// detail lines.
    #[must_use]
    pub fn to_build_report(&self, nodes: u64, adapter: Option<&str>) -> BuildReport {
        let g = &self.gate;
        BuildReport {
            nodes,
            wall_s: self.first_pass_s + self.gpu_sweep_s + self.gate_s,
            device_s: if adapter.is_some() { self.first_pass_s + self.gpu_sweep_s } else { 0.0 },
            cpu_stage_s: self.gate_s,
            resolved_on_cpu: g.failed + g.words + g.suspects,
            sweeps: self.gpu_sweeps.sweeps.max(g.sweep.sweeps),
            improved: self.gpu_sweeps.improved + g.sweep.improved,
            precision: "f32".to_string(),
            adapter: adapter.map(str::to_string),
            details: vec![
                format!(
                    "{}: first pass {:.2} s; f32 neighbour sweeps: {} sweeps, {} nodes improved ({:.2} s)",
                    if adapter.is_some() { "gpu" } else { "twins" },
                    self.first_pass_s,
                    self.gpu_sweeps.sweeps,
                    self.gpu_sweeps.improved,
                    self.gpu_sweep_s
                ),
                format!(
                    "cpu: f64 gate passed {} nodes, failed {}, words-flagged {} (both re-solved exactly); \
                     f64 sweep: {} sweeps, {} nodes improved; {} suspects re-solved ({:.2} s)",
                    g.passed,
                    g.failed,
                    g.words,
                    g.sweep.sweeps,
                    g.sweep.improved,
                    g.suspects,
                    self.gate_s
                ),
            ],
        }
    }
}

/// The records of the nodes `range` of `spec` through the whole GPU
/// pipeline on the builder `b` (first pass, device sweeps, CPU gate and f64
/// sweep), with the report.
#[cfg(feature = "device")]
pub fn pipeline_on(
    b: &GpuBuilder,
    spec: &GridSpec,
    range: Range<u64>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Vec<NodeRecord>, GpuReport)> {
    let first = range.start;
    let mut report = GpuReport::default();
    let t0 = Instant::now();
    let mut records = guarded("GPU build", || b.run(spec, range, Kernels::Full, progress))?;
    report.first_pass_s = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    report.gpu_sweeps = guarded("GPU sweeps", || b.sweep(spec, first, &mut records))?;
    report.gpu_sweep_s = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    report.gate = gate::gate_and_sweep(spec, first, &mut records)?;
    report.gate_s = t0.elapsed().as_secs_f64();
    Ok((records, report))
}

/// The GPU pipeline computed on the CPU, step for step: the twins' first
/// pass ([`kernels::build_twin`]) and sweeps ([`kernels::sweep_twin`]), then
/// the same gate; for checking the pipeline where no adapter exists.
pub fn pipeline_twin(spec: &GridSpec, range: Range<u64>) -> Result<(Vec<NodeRecord>, GpuReport)> {
    spec.validate()?;
    spec.check_range(&range)?;
    let first = range.start;
    let mut report = GpuReport::default();
    let t0 = Instant::now();
    let mut records = kernels::build_twin(spec, range);
    report.first_pass_s = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    report.gpu_sweeps = kernels::sweep_twin(spec, first, &mut records);
    report.gpu_sweep_s = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    report.gate = gate::gate_and_sweep(spec, first, &mut records)?;
    report.gate_s = t0.elapsed().as_secs_f64();
    Ok((records, report))
}
