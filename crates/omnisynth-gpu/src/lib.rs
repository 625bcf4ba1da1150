//! The GPU table builder (feature `gpu`): WGSL compute kernels dispatched
//! through wgpu, tile by tile, in f64 where the adapter has `SHADER_F64`
//! and in f32 otherwise.
//!
//! The kernels evaluate every node ([`kernels`] has the algorithm and its
//! CPU twins): spin, the tangent walks, the roll/shuffle search from atlas
//! and tangent seeds for the goal and its time reversal, and the exact
//! solver's short words; then neighbour sweeps ([`kernels::sweep`]) carry
//! basins the first pass missed from node to node. Both precision paths
//! compile the same kernels ([`shader`]: the stage files are written in a
//! scalar type `F`): on the f64 path the kernels meet the exact solver's
//! tolerances and their records are final, on the f32 path they are
//! corrected in f64 on the host. The CPU stage after the kernels is small
//! either way ([`gate`]): every record is checked by re-integrating it in
//! f64 (and, on the f32 path, given one f64 Newton correction), and only
//! nodes the kernels flagged [`kernels::INCOMPLETE`] or whose record fails
//! the check are re-solved by the exact solver. `--verify` builds
//! ([`GpuOptions::verify`]) also run the exact CPU builder's f64 sweep over
//! every node. All wgpu code is in one private module, `device`.
//!
//! The WGSL lives in `shaders/`, one file per stage (`prec32`/`prec64`,
//! `fmath`/`fmath64`, `layout`, `common`, `tangent`, `refine`, `words`,
//! `sweep`, `entry`), joined in that order into one module per path by
//! [`shader`] ([`shader::source`] is what the pipelines, the naga tests and
//! the benches compile). Each stage file `X.wgsl` has its CPU twin in
//! [`kernels`]`::X` (f32) and [`kernels64`]`::X` (f64, the same Rust file),
//! function for function under the same names; `tests/wgsl.rs` checks the
//! pairing both ways, with the constants and struct layouts ([`kernels`]
//! has the table and the two naming rules).

#![deny(missing_docs)]

mod backend;
#[cfg(feature = "device")]
mod device;
pub mod error;
pub mod gate;
// The twins are compiled for two scalar types: a cast is a no-op in one of them.
#[allow(clippy::unnecessary_cast)]
pub mod kernels;
#[allow(clippy::unnecessary_cast)]
pub mod kernels64;
pub mod shader;

pub use crate::error::{Error, Result};
#[cfg(feature = "device")]
pub use backend::Gpu;
pub use backend::{resolve, resolve_with, Resolved, Twin};
#[cfg(feature = "device")]
pub use device::{GpuBuilder, Kernels};
use gate::{CheckStats, GateStats};
use omnisynth::internal::table::build::SweepStats;
use omnisynth::table::{BuildReport, GridSpec, NodeRecord};
use std::ops::Range;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::Instant;

/// The arithmetic of a GPU build's kernels: a precision path.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Precision {
    /// f32 kernels (every adapter); the host corrects their records in f64.
    F32,
    /// f64 kernels (adapters with `SHADER_F64`: NVIDIA and AMD Vulkan,
    /// lavapipe); their records are final.
    F64,
}

impl Precision {
    /// `"f32"` or `"f64"`.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        }
    }
}

impl std::fmt::Display for Precision {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for Precision {
    type Err = omnisynth::Error;
    fn from_str(s: &str) -> omnisynth::Result<Precision> {
        match s {
            "f32" => Ok(Precision::F32),
            "f64" => Ok(Precision::F64),
            other => Err(omnisynth::Error::InvalidArgument {
                name: "precision",
                message: format!("unknown GPU precision `{other}` (expected f32 or f64)"),
            }),
        }
    }
}

/// How a GPU build runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GpuOptions {
    /// The precision path: `None` takes f64 where the adapter has it, f32
    /// otherwise; `Some(F64)` on an adapter without f64 is an error.
    pub precision: Option<Precision>,
    /// Also run the exact CPU builder's checks over every node after the
    /// kernels: every record polished in f64, the f64 neighbour sweep, the
    /// triangle-inequality suspects re-solved ([`gate::gate_and_sweep`]).
    /// A build whose CPU stage is as long as the kernels' work, to verify
    /// them.
    pub verify: bool,
}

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
        device::probe_adapter().map(|(name, _)| name).map_err(|reason| Error::NoAdapter { reason })
    })
    .ok()
}

/// Whether the adapter the builder would use has f64 kernels
/// (`SHADER_F64`), or `None` when there is no adapter.
#[cfg(feature = "device")]
pub fn adapter_has_f64() -> Option<bool> {
    guarded("probing adapters", || {
        device::probe_adapter().map(|(_, f64)| f64).map_err(|reason| Error::NoAdapter { reason })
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
    guarded("GPU build", || GpuBuilder::new(None, None)?.run(spec, range, kernels, progress))
}

/// What a GPU build did, and where the time went.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GpuReport {
    /// The precision path of the kernels.
    pub precision: Precision,
    /// The neighbour sweeps on the device ([`kernels::sweep`]).
    pub gpu_sweeps: SweepStats,
    /// The CPU stage: checks, corrections, re-solves ([`gate::check`]).
    pub check: CheckStats,
    /// The `--verify` pass, when it ran ([`gate::gate_and_sweep`]).
    pub verify: Option<GateStats>,
    /// Wall-clock seconds of the first pass (the kernels, read-back).
    pub first_pass_s: f64,
    /// Wall-clock seconds of the device sweeps.
    pub gpu_sweep_s: f64,
    /// Wall-clock seconds of the CPU stage (checks and re-solves; the
    /// `--verify` pass included).
    pub gate_s: f64,
}

impl GpuReport {
    /// An empty report of a build on `precision`.
    #[must_use]
    pub fn new(precision: Precision) -> GpuReport {
        GpuReport {
            precision,
            gpu_sweeps: SweepStats::default(),
            check: CheckStats::default(),
            verify: None,
            first_pass_s: 0.0,
            gpu_sweep_s: 0.0,
            gate_s: 0.0,
        }
    }

    /// Add another grid's report (sweep counts are the larger of the two:
    /// the grids sweep independently; times add).
    pub fn add(&mut self, o: &GpuReport) {
        self.gpu_sweeps.add(&o.gpu_sweeps);
        self.check.add(&o.check);
        match (&mut self.verify, &o.verify) {
            (Some(a), Some(b)) => a.add(b),
            (None, Some(b)) => self.verify = Some(*b),
            _ => {}
        }
        self.first_pass_s += o.first_pass_s;
        self.gpu_sweep_s += o.gpu_sweep_s;
        self.gate_s += o.gate_s;
    }

    /// Nodes the exact solver re-solved on the CPU.
    #[must_use]
    pub fn resolved_on_cpu(&self) -> u64 {
        let v = self.verify.map_or(0, |g| g.failed + g.words + g.suspects);
        self.check.resolved() + v
    }

    /// The library's report of `nodes` nodes built this way, on `adapter`
    /// (`None` for the twins), with the pass timings and counts as detail
    /// lines.
    #[must_use]
    pub fn to_build_report(&self, nodes: u64, adapter: Option<&str>) -> BuildReport {
        let c = &self.check;
        let mut details = vec![
            format!(
                "{} ({} path): first pass {:.2} s; neighbour sweeps: {} sweeps, {} nodes improved ({:.2} s)",
                if adapter.is_some() { "gpu" } else { "twins" },
                self.precision,
                self.first_pass_s,
                self.gpu_sweeps.sweeps,
                self.gpu_sweeps.improved,
                self.gpu_sweep_s
            ),
            format!(
                "cpu: {} records checked in f64 ({} corrected), {} ties between families decided; \
                 re-solved: {} flagged by the kernels, {} failing the check ({} by the f64 twins, {} by \
                 the exact solver); sweep from them: {} nodes improved ({:.3} s)",
                c.checked,
                c.corrected,
                c.ties,
                c.incomplete,
                c.failed,
                c.twin,
                c.resolved() - c.twin,
                c.sweep.improved,
                self.gate_s
            ),
        ];
        if let Some(g) = &self.verify {
            details.push(format!(
                "verify: f64 gate passed {} nodes, failed {} (re-solved exactly); f64 sweep: {} sweeps, \
                 {} nodes improved; {} suspects re-solved",
                g.passed, g.failed, g.sweep.sweeps, g.sweep.improved, g.suspects
            ));
        }
        BuildReport {
            nodes,
            wall_s: self.first_pass_s + self.gpu_sweep_s + self.gate_s,
            device_s: if adapter.is_some() { self.first_pass_s + self.gpu_sweep_s } else { 0.0 },
            cpu_stage_s: self.gate_s,
            resolved_on_cpu: self.resolved_on_cpu(),
            sweeps: self
                .gpu_sweeps
                .sweeps
                .max(c.sweep.sweeps)
                .max(self.verify.map_or(0, |g| g.sweep.sweeps)),
            improved: self.gpu_sweeps.improved
                + c.sweep.improved
                + self.verify.map_or(0, |g| g.sweep.improved),
            precision: self.precision.as_str().to_string(),
            adapter: adapter.map(str::to_string),
            details,
        }
    }
}

/// The CPU stage of a pipeline after its first pass and sweeps: the check
/// ([`gate::check`]) and, with `verify`, the full f64 gate.
fn cpu_stage(
    spec: &GridSpec,
    first: u64,
    records: &mut [NodeRecord],
    alts: &[NodeRecord],
    report: &mut GpuReport,
    verify: bool,
) -> Result<()> {
    let t0 = Instant::now();
    report.check = gate::check(spec, first, records, alts, report.precision)?;
    if verify {
        report.verify = Some(gate::gate_and_sweep(spec, first, records)?);
    }
    report.gate_s = t0.elapsed().as_secs_f64();
    Ok(())
}

/// The records of the nodes `range` of `spec` through the whole GPU
/// pipeline on the builder `b` (first pass, device sweeps, the CPU stage),
/// with the report.
#[cfg(feature = "device")]
pub fn pipeline_on(
    b: &GpuBuilder,
    spec: &GridSpec,
    range: Range<u64>,
    verify: bool,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Vec<NodeRecord>, GpuReport)> {
    let first = range.start;
    let mut report = GpuReport::new(b.precision());
    let t0 = Instant::now();
    let (mut records, alts) =
        guarded("GPU build", || b.run_full(spec, range, Kernels::Full, progress))?;
    report.first_pass_s = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    report.gpu_sweeps = guarded("GPU sweeps", || b.sweep(spec, first, &mut records))?;
    report.gpu_sweep_s = t0.elapsed().as_secs_f64();
    cpu_stage(spec, first, &mut records, &alts, &mut report, verify)?;
    Ok((records, report))
}

/// The GPU pipeline computed on the CPU, step for step on `precision`: the
/// twins' first pass and sweeps ([`kernels::build_twin`] and
/// [`kernels::sweep_twin`], or those of [`kernels64`]), then the same CPU
/// stage; for checking the pipeline where no adapter exists.
pub fn pipeline_twin(
    spec: &GridSpec,
    range: Range<u64>,
    precision: Precision,
    verify: bool,
) -> Result<(Vec<NodeRecord>, GpuReport)> {
    spec.validate()?;
    spec.check_range(&range)?;
    let first = range.start;
    let mut report = GpuReport::new(precision);
    let t0 = Instant::now();
    let (mut records, alts) = match precision {
        Precision::F32 => kernels::build_twin_full(spec, range),
        Precision::F64 => kernels64::build_twin_full(spec, range),
    };
    report.first_pass_s = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    report.gpu_sweeps = match precision {
        Precision::F32 => kernels::sweep_twin(spec, first, &mut records),
        Precision::F64 => kernels64::sweep_twin(spec, first, &mut records),
    };
    report.gpu_sweep_s = t0.elapsed().as_secs_f64();
    cpu_stage(spec, first, &mut records, &alts, &mut report, verify)?;
    Ok((records, report))
}
