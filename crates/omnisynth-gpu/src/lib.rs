//! The GPU table builder (feature `gpu`): the WGSL kernels of
//! `shaders/table.wgsl` dispatched through wgpu, tile by tile.
//!
//! The kernels evaluate every node in f32 (see [`crate::kernels`] for the
//! algorithm and its CPU twins): spin, the tangent walks, and the
//! roll/shuffle search from atlas and tangent seeds, for the goal and its
//! time reversal. They skip the exact solver's "short words" step and accept
//! Newton at an f32 residual, so a GPU table can be slightly worse (larger
//! times) than a CPU-exact one, mostly at tiny goals; `omnisynth diff` of the
//! two tables measures it. All wgpu code is in one private module, `device`.

#![deny(missing_docs)]

mod device;
pub mod error;
pub mod gate;
pub mod kernels;

pub use crate::error::{Error, Result};
pub use device::{GpuBuilder, Kernels};
use omnisynth::table::grid::GridSpec;
use omnisynth::table::header::{Header, Provenance};
use omnisynth::table::record::NodeRecord;
use std::ops::Range;
use std::panic::{catch_unwind, AssertUnwindSafe};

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

/// Build a whole table (or shard `k` of `n`) on the GPU: the header (backend
/// `"gpu: <adapter>"`, `created_unix = 0`) and the records. Without an
/// adapter this returns [`Error::NoAdapter`].
pub fn build_gpu(
    spec: &GridSpec,
    shard: Option<(u64, u64)>,
    command: &str,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Header, Vec<NodeRecord>)> {
    spec.validate()?;
    let range = spec.shard_range(shard)?;
    let first = range.start;
    guarded("GPU build", || {
        let b = GpuBuilder::new(None)?;
        let mut records = b.run(spec, range, Kernels::Full, progress)?;
        // Nodes the f32 kernels could not solve (no converged candidate: the
        // kernels skip the exact solver's duration-space words) are solved
        // exactly on the CPU, so a GPU table has no holes.
        let fixed = resolve_unsolved(spec, first, &mut records)?;
        let mut backend = format!("gpu: {}", b.name());
        if fixed > 0 {
            backend.push_str(&format!(" (+ exact cpu for {fixed} suspect nodes)"));
        }
        let mut header = Header::new(*spec, Provenance::new(backend, command));
        header.provenance.created_unix = 0;
        header.first_node = first;
        header.node_count = records.len() as u64;
        Ok((header, records))
    })
}

/// Replace suspect records — non-finite (the GPU found no trajectory) or
/// breaking the triangle-inequality bound against a neighbour (a missed
/// basin; see [`suspect_nodes`](omnisynth::table::build::suspect_nodes)) — by the
/// exact CPU solver's; returns how many there were.
fn resolve_unsolved(spec: &GridSpec, first: u64, records: &mut [NodeRecord]) -> Result<usize> {
    use rayon::prelude::*;
    let bad = omnisynth::table::build::suspect_nodes(spec, first, records);
    let fixed: omnisynth::Result<Vec<NodeRecord>> = bad
        .par_iter()
        .map(|&i| omnisynth::table::build::node_kernel(spec, first + i as u64))
        .collect();
    for (&i, r) in bad.iter().zip(fixed?) {
        records[i] = r;
    }
    Ok(bad.len())
}
