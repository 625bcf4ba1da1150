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

mod device;
pub mod error;
pub mod gate;
pub mod kernels;
pub mod shader;

pub use crate::error::{Error, Result};
pub use device::{GpuBuilder, Kernels};
use gate::GateStats;
use omnisynth::table::build::SweepStats;
use omnisynth::table::grid::GridSpec;
use omnisynth::table::header::{Header, Provenance};
use omnisynth::table::nested::TableGrids;
use omnisynth::table::record::NodeRecord;
use std::ops::Range;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::Instant;

/// Run `f`, turning a panic inside wgpu into [`Error::Device`].
fn guarded<T>(what: &str, f: impl FnOnce() -> Result<T>) -> Result<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown panic".into());
            Err(Error::Device { what: what.to_string(), message: format!("panicked: {msg}") })
        }
    }
}

/// Name (with backend and device type) of the GPU adapter the builder would
/// use, or `None` when there is none.
pub fn adapter_name() -> Option<String> {
    guarded("probing adapters", || {
        device::probe_adapter().map_err(|reason| Error::NoAdapter { reason })
    })
    .ok()
}

/// Evaluate the nodes `range` of `spec` on the GPU with `kernels`
/// (`Kernels::Full` gives table records; the others are for tests).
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
pub struct BuildReport {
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

impl BuildReport {
    /// Add another grid's report (sweep counts are the larger of the two:
    /// the grids sweep independently; times add).
    pub fn add(&mut self, o: &BuildReport) {
        self.gpu_sweeps.add(&o.gpu_sweeps);
        self.gate.add(&o.gate);
        self.first_pass_s += o.first_pass_s;
        self.gpu_sweep_s += o.gpu_sweep_s;
        self.gate_s += o.gate_s;
    }
}

/// Build a whole table (or shard `k` of `n`) on the GPU: the header (backend
/// `"gpu: <adapter>"`, `created_unix = 0`) and the records. Without an
/// adapter this returns [`Error::NoAdapter`].
pub fn build_gpu(
    spec: &GridSpec,
    shard: Option<(u64, u64)>,
    command: &str,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Header, Vec<NodeRecord>)> {
    build_gpu_with_report(spec, shard, command, progress).map(|(h, r, _)| (h, r))
}

/// [`build_gpu`] with its [`BuildReport`]: the first pass on the device, the
/// f32 neighbour sweeps on the device until no node improves, then on the
/// CPU the f64 feasibility gate (every record polished exactly or re-solved),
/// the f64 sweep and the suspect-node re-solves ([`gate::gate_and_sweep`]).
pub fn build_gpu_with_report(
    spec: &GridSpec,
    shard: Option<(u64, u64)>,
    command: &str,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Header, Vec<NodeRecord>, BuildReport)> {
    build_gpu_grids(&TableGrids::from(spec), shard, command, progress)
}

/// [`build_gpu_with_report`] for a main grid and an optional inner grid
/// ([`TableGrids`]; or shard `k` of `n` of their combined index): each
/// grid's part of the range goes through the whole pipeline on its own
/// grid, and the reports add up.
pub fn build_gpu_grids(
    grids: &TableGrids,
    shard: Option<(u64, u64)>,
    command: &str,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Header, Vec<NodeRecord>, BuildReport)> {
    grids.validate()?;
    let range = grids.shard_range(shard)?;
    let mut records = omnisynth::table::build::reserve_records(range.end - range.start)?;
    let parts = grids.parts(&range);
    let (b, records, report) = guarded("GPU build", move || {
        let b = GpuBuilder::new(None)?;
        let mut report = BuildReport::default();
        for (_, spec, _, local) in parts {
            let (mut part, r) = build_range_on(&b, &spec, local, progress)?;
            report.add(&r);
            records.append(&mut part);
        }
        Ok((b.name().to_string(), records, report))
    })?;
    let g = &report.gate;
    let backend = format!(
        "gpu: {b} (+ exact cpu for {} of {} nodes: {} failed the f64 gate, {} words-flagged, {} suspects)",
        g.failed + g.words + g.suspects,
        records.len(),
        g.failed,
        g.words,
        g.suspects
    );
    let mut header = Header::nested(*grids, Provenance::new(backend, command));
    header.provenance.created_unix = 0;
    header.first_node = range.start;
    header.node_count = records.len() as u64;
    Ok((header, records, report))
}

/// The records of the nodes `range` of `spec` through the whole GPU
/// pipeline on the builder `b` (first pass, device sweeps, CPU gate and f64
/// sweep), with the report; [`build_gpu_with_report`] without the header.
pub fn build_range_on(
    b: &GpuBuilder,
    spec: &GridSpec,
    range: Range<u64>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Vec<NodeRecord>, BuildReport)> {
    let first = range.start;
    let mut report = BuildReport::default();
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

/// The GPU build computed on the CPU, step for step: the twins' first pass
/// ([`kernels::build_twin`]) and sweeps ([`kernels::sweep_twin`]), then the
/// same gate; for checking the pipeline where no adapter exists.
pub fn build_twin_table(
    spec: &GridSpec,
    range: Range<u64>,
) -> Result<(Vec<NodeRecord>, BuildReport)> {
    spec.validate()?;
    spec.check_range(&range)?;
    let first = range.start;
    let mut report = BuildReport::default();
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
