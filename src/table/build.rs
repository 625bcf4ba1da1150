//! The CPU table builder: every node of the grid solved exactly, in parallel.
//!
//! The per-node evaluation is one pure function, [`node_kernel`]: the node's
//! goal, the exact solver (every candidate family), and the record that stores
//! the optimal time, the optimal family and the parameters that let
//! [`Table::solve`](super::Table::solve) re-solve nearby goals fast. The rayon
//! loop in [`build_range`] calls it; so do the tests that compare nodes with
//! `solve`, and the GPU parity tests compare the GPU kernels' f32 twin with it.

use super::grid::GridSpec;
use super::header::{Header, Provenance};
use super::record::NodeRecord;
use crate::error::{Error, Result};
use crate::solve::solve_relative_detailed;
use rayon::prelude::*;
use std::ops::Range;
use std::sync::atomic::{AtomicU64, Ordering};

/// Where a table is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// The exact f64 solver on all CPU cores.
    Cpu,
    /// The GPU compute kernels (feature `gpu`).
    Gpu,
    /// A GPU adapter if one is found, the CPU otherwise.
    Auto,
}

impl std::str::FromStr for Backend {
    type Err = Error;
    fn from_str(s: &str) -> Result<Backend> {
        match s {
            "cpu" => Ok(Backend::Cpu),
            "gpu" => Ok(Backend::Gpu),
            "auto" => Ok(Backend::Auto),
            other => Err(Error::invalid(
                "backend",
                format!("unknown backend `{other}` (expected cpu, gpu or auto)"),
            )),
        }
    }
}

/// Nodes handed to one rayon task (and progress granularity).
const CHUNK: usize = 64;

/// The record of one node: the exact optimum at the node's goal.
pub fn node_kernel(spec: &GridSpec, index: u64) -> Result<NodeRecord> {
    let goal = spec.node_pose(index);
    let solved = solve_relative_detailed(&goal)?;
    let t = &solved.trajectory;
    let line = t.line.unwrap_or(crate::trajectory::SwitchingLine { theta0: 0.0, y0: 0.0 });
    Ok(NodeRecord::new(
        t.time() as f32,
        t.family,
        solved.reversed,
        solved.walk.unwrap_or(0),
        line.theta0 as f32,
        line.y0 as f32,
    ))
}

/// Solve the nodes `range` on all cores; `progress` is called with the number
/// of nodes finished since its last call.
pub fn build_range(
    spec: &GridSpec,
    range: Range<u64>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<NodeRecord>> {
    spec.validate()?;
    spec.check_range(&range)?;
    let idx: Vec<u64> = range.collect();
    let done = AtomicU64::new(0);
    let out: Result<Vec<Vec<NodeRecord>>> = idx
        .par_chunks(CHUNK)
        .map(|chunk| {
            let v: Result<Vec<NodeRecord>> = chunk.iter().map(|&i| node_kernel(spec, i)).collect();
            done.fetch_add(chunk.len() as u64, Ordering::Relaxed);
            progress(chunk.len() as u64);
            v
        })
        .collect();
    Ok(out?.into_iter().flatten().collect())
}

/// Build a whole table (or one shard `k` of `n`) on the CPU: the header and the records.
pub fn build_cpu(
    spec: &GridSpec,
    shard: Option<(u64, u64)>,
    command: &str,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Header, Vec<NodeRecord>)> {
    spec.validate()?;
    let range = spec.shard_range(shard)?;
    let first = range.start;
    let records = build_range(spec, range, progress)?;
    let mut header = Header::new(*spec, Provenance::new("cpu", command));
    header.provenance.created_unix = 0; // reproducible bytes: the build time is not recorded
    header.first_node = first;
    header.node_count = records.len() as u64;
    Ok((header, records))
}

/// Records (indices into `records`, which hold nodes `first..`) whose time
/// breaks the triangle-inequality bound `T(n) ≤ T(m) + |p_n − p_m| + |θ_n − θ_m|`
/// against a grid neighbour `m` in the same range, or is not finite: nodes
/// where a solver missed the optimum. Approximate builders (the GPU kernels)
/// re-solve these exactly.
pub fn suspect_nodes(spec: &GridSpec, first: u64, records: &[NodeRecord]) -> Vec<usize> {
    let end = first + records.len() as u64;
    (0..records.len())
        .into_par_iter()
        .filter(|&r| {
            let t = records[r].time as f64;
            if !t.is_finite() {
                return true;
            }
            let idx = first + r as u64;
            let (i, j, k) = spec.ijk(idx);
            let a = spec.node_pose_ijk(i, j, k);
            let (nx, ny, nt) = (spec.nx() as i64, spec.ny() as i64, spec.nt() as i64);
            [(1i64, 0i64, 0i64), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
                .iter()
                .any(|&(di, dj, dk)| {
                    let (ii, jj) = (i as i64 + di, j as i64 + dj);
                    if ii < 0 || jj < 0 || ii >= nx || jj >= ny {
                        return false;
                    }
                    let kk = (k as i64 + dk).rem_euclid(nt);
                    let m = spec.index(ii as u32, jj as u32, kk as u32);
                    if m < first || m >= end {
                        return false;
                    }
                    let tm = records[(m - first) as usize].time as f64;
                    let b = spec.node_pose_ijk(ii as u32, jj as u32, kk as u32);
                    let d = (a.x - b.x).hypot(a.y - b.y)
                        + crate::model::wrap_angle(a.theta - b.theta).abs();
                    t > tm + d + 1e-4 * (1.0 + t)
                })
        })
        .collect()
}
