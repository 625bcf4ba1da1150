//! The GPU pipeline as a table [`Backend`] ([`Gpu`], and its CPU twin
//! [`Twin`]), and [`resolve`]: the one place where a backend name
//! (`cpu`, `gpu`, `auto`) becomes a backend, for the CLI and Python alike.

use crate::{pipeline_twin, Error, GpuOptions, Precision};
use omnisynth::table::{Backend, BackendChoice, BuildReport, Cpu, GridSpec, NodeRecord};
use std::ops::Range;

/// A library error for a GPU-crate error (library errors pass through).
fn library_error(e: Error) -> omnisynth::Error {
    match e {
        Error::Library(l) => l,
        other => {
            omnisynth::Error::Backend { backend: "gpu".to_string(), message: other.to_string() }
        }
    }
}

/// The GPU pipeline on one adapter: the kernels (f64 where the adapter has
/// it) and device sweeps, then the CPU's checks and the re-solves of what
/// the kernels could not settle ([`crate::gate`]).
#[cfg(feature = "device")]
pub struct Gpu {
    builder: crate::GpuBuilder,
    verify: bool,
}

#[cfg(feature = "device")]
impl Gpu {
    /// Open the adapter the builder uses, on its best precision path
    /// ([`Error::NoAdapter`] when there is none).
    pub fn new() -> crate::Result<Gpu> {
        Gpu::with_options(GpuOptions::default())
    }

    /// Open the adapter with `opts` (a precision path it lacks is
    /// [`Error::Unsupported`]).
    pub fn with_options(opts: GpuOptions) -> crate::Result<Gpu> {
        crate::guarded("opening the GPU", || {
            Ok(Gpu { builder: crate::GpuBuilder::new(None, opts.precision)?, verify: opts.verify })
        })
    }

    /// The adapter, described.
    #[must_use]
    pub fn adapter(&self) -> &str {
        self.builder.name()
    }

    /// The precision path of the kernels.
    #[must_use]
    pub fn precision(&self) -> Precision {
        self.builder.precision()
    }

    /// [`Backend::build_grid`] with the GPU's own report.
    pub fn pipeline(
        &self,
        spec: &GridSpec,
        range: Range<u64>,
        progress: &(dyn Fn(u64) + Sync),
    ) -> crate::Result<(Vec<NodeRecord>, crate::GpuReport)> {
        crate::pipeline_on(&self.builder, spec, range, self.verify, progress)
    }
}

/// Nodes per chunk of a streaming GPU build not given a chunk size
/// (`Backend::chunk_nodes`): 2^19, so that a table up to the default
/// table's size (428,016 nodes) is one chunk, swept on the device alone;
/// the host holds about 0.8 KB per node of a chunk (about 420 MB at this
/// size, measured on lavapipe).
pub const GPU_CHUNK_NODES: u64 = 1 << 19;

#[cfg(feature = "device")]
impl Backend for Gpu {
    fn name(&self) -> String {
        format!("gpu: {} ({} kernels)", self.builder.name(), self.builder.precision())
    }

    fn build_grid(
        &self,
        spec: &GridSpec,
        range: Range<u64>,
        progress: &(dyn Fn(u64) + Sync),
    ) -> omnisynth::Result<(Vec<NodeRecord>, BuildReport)> {
        let (records, r) = self.pipeline(spec, range, progress).map_err(library_error)?;
        let report = r.to_build_report(records.len() as u64, Some(self.builder.name()));
        Ok((records, report))
    }

    fn sweeps_within_chunks(&self) -> bool {
        !self.verify
    }

    fn chunk_nodes(&self) -> Option<u64> {
        Some(GPU_CHUNK_NODES)
    }

    fn provenance(&self, report: &BuildReport) -> String {
        format!(
            "{} (+ exact cpu for {} of {} nodes)",
            self.name(),
            report.resolved_on_cpu,
            report.nodes
        )
    }
}

/// The GPU pipeline computed on the CPU by the kernels' twins
/// ([`crate::kernels`] on the f32 path, [`crate::kernels64`] on the f64
/// path), step for step, then the same CPU stage: a GPU build without an
/// adapter, for checking the pipeline.
#[derive(Clone, Copy, Debug)]
pub struct Twin {
    /// The precision path the twins compute.
    pub precision: Precision,
    /// Run the `--verify` pass too.
    pub verify: bool,
}

impl Default for Twin {
    /// The f64 path, no `--verify` pass.
    fn default() -> Twin {
        Twin { precision: Precision::F64, verify: false }
    }
}

impl Backend for Twin {
    fn name(&self) -> String {
        format!("gpu twins ({}, cpu)", self.precision)
    }

    fn build_grid(
        &self,
        spec: &GridSpec,
        range: Range<u64>,
        progress: &(dyn Fn(u64) + Sync),
    ) -> omnisynth::Result<(Vec<NodeRecord>, BuildReport)> {
        let n = range.end - range.start;
        let (records, r) =
            pipeline_twin(spec, range, self.precision, self.verify).map_err(library_error)?;
        progress(n);
        Ok((records, r.to_build_report(n, None)))
    }

    fn sweeps_within_chunks(&self) -> bool {
        !self.verify
    }
}

/// A resolved backend, and a note for people about how it was chosen (e.g.
/// `using GPU adapter …`, `no GPU adapter found; building on the CPU`).
pub struct Resolved {
    /// The backend to build with.
    pub backend: Box<dyn Backend>,
    /// How it was chosen, when that is worth saying.
    pub note: Option<String>,
}

/// The backend `choice` names: `cpu` is the exact [`Cpu`] backend; `gpu`
/// opens the adapter (an error when there is none, or when this build has
/// no GPU support); `auto` opens the adapter if there is one and falls back
/// to the CPU otherwise. GPU backends take their best precision path.
pub fn resolve(choice: BackendChoice) -> omnisynth::Result<Resolved> {
    resolve_with(choice, GpuOptions::default())
}

/// [`resolve`] with the GPU backend's options (`opts` does not change the
/// CPU backend, which is exact).
pub fn resolve_with(choice: BackendChoice, opts: GpuOptions) -> omnisynth::Result<Resolved> {
    match choice {
        BackendChoice::Cpu => Ok(Resolved { backend: Box::new(Cpu), note: None }),
        BackendChoice::Gpu => open_gpu(opts).map_err(|e| match e {
            Some(e) => library_error(e),
            None => omnisynth::Error::Backend {
                backend: "gpu".to_string(),
                message: NO_GPU_SUPPORT.to_string(),
            },
        }),
        BackendChoice::Auto => Ok(open_gpu(opts).unwrap_or_else(|e| Resolved {
            backend: Box::new(Cpu),
            note: Some(match e {
                Some(_) => "no GPU adapter found; building on the CPU".to_string(),
                None => format!("{NO_GPU_SUPPORT}; building on the CPU"),
            }),
        })),
    }
}

/// What builds without the feature `device` say about the GPU.
const NO_GPU_SUPPORT: &str =
    "this build has no GPU support (feature `gpu`); rebuild with it or use the cpu backend";

/// The GPU backend, or why not: `Some(error)` from the device, `None` when
/// this build has no GPU support.
#[cfg(feature = "device")]
fn open_gpu(opts: GpuOptions) -> std::result::Result<Resolved, Option<Error>> {
    let gpu = Gpu::with_options(opts).map_err(Some)?;
    let note = Some(format!(
        "using GPU adapter {} ({} kernels{})",
        gpu.adapter(),
        gpu.precision(),
        if opts.verify { ", verified by the exact CPU builder's f64 sweep" } else { "" }
    ));
    Ok(Resolved { backend: Box::new(gpu), note })
}

/// Without the feature `device` there is no GPU.
#[cfg(not(feature = "device"))]
fn open_gpu(opts: GpuOptions) -> std::result::Result<Resolved, Option<Error>> {
    let _ = opts;
    Err(None)
}
