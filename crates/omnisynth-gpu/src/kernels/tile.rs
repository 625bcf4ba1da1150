//! Splitting a node range into GPU dispatches ("tiles").

use super::layout::GridParams;
use omnisynth::internal::table::grid::GridSpec;
use omnisynth::internal::table::record::NodeRecord;
use std::ops::Range;

/// Invocations per workgroup (WGSL `@workgroup_size`).
pub const WORKGROUP_SIZE: u32 = 64;
/// Hard cap of nodes per tile: keeps `rem_base + l` within `u32` (see [`GridParams`]).
pub const MAX_TILE_NODES: u64 = 1 << 28;

/// What bounds a tile.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TileLimits {
    /// Largest buffer the device accepts (bytes).
    pub max_buffer_size: u64,
    /// Largest storage-buffer binding (bytes).
    pub max_storage_binding: u64,
    /// Largest workgroup count per dispatch dimension.
    pub max_workgroups_per_dim: u32,
    /// Watchdog-friendly cap: nodes per dispatch (one submit each).
    pub max_nodes_per_dispatch: u32,
    /// Invocations per workgroup.
    pub workgroup_size: u32,
    /// Bytes of the largest per-node buffer (the tangent seeds:
    /// [`super::TAN_SEEDS`] `+` [`super::WORD_SEEDS`] seeds).
    pub bytes_per_node: u64,
}

/// Bytes per node of the largest per-node buffer.
pub const BYTES_PER_NODE: u64 = (super::TAN_SEEDS + super::WORD_SEEDS) as u64
    * std::mem::size_of::<super::layout::TanSeed>() as u64;

impl Default for TileLimits {
    /// WebGPU's default limits and `2¹⁷` nodes per dispatch.
    fn default() -> Self {
        TileLimits {
            max_buffer_size: 256 << 20,
            max_storage_binding: 128 << 20,
            max_workgroups_per_dim: 65_535,
            max_nodes_per_dispatch: 1 << 17,
            workgroup_size: WORKGROUP_SIZE,
            bytes_per_node: BYTES_PER_NODE,
        }
    }
}

impl TileLimits {
    /// Most nodes one tile may hold under these limits (at least 1).
    pub fn max_tile_nodes(&self) -> u64 {
        let rec = self.bytes_per_node.max(NodeRecord::SIZE as u64);
        let wg = self.workgroup_size.max(1) as u64;
        let dim = self.max_workgroups_per_dim.max(1) as u64;
        (self.max_nodes_per_dispatch as u64)
            .min(self.max_buffer_size / rec)
            .min(self.max_storage_binding / rec)
            .min(wg * dim * dim)
            .clamp(1, MAX_TILE_NODES)
    }
}

/// One dispatch: a contiguous node range and its workgroup grid.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Tile {
    /// Global node indices.
    pub range: Range<u64>,
    /// Workgroups in x and y (`x · y · workgroup_size ≥` the node count).
    pub groups: [u32; 2],
    /// Invocations per row: `groups[0] · workgroup_size`.
    pub row_stride: u32,
}

impl Tile {
    /// Nodes in the tile.
    pub fn len(&self) -> u64 {
        self.range.end - self.range.start
    }

    /// True for an empty tile (never produced by [`tile_plan`]).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The tile's uniform parameters.
    pub fn params(&self, spec: &GridSpec) -> GridParams {
        GridParams::for_range(spec, self.range.clone(), self.row_stride)
    }
}

/// Split `range` into tiles that fit `limits`: contiguous, disjoint, in
/// order, covering the range exactly; a 2-D workgroup grid where one
/// dimension would exceed `max_workgroups_per_dim`.
pub fn tile_plan(spec: &GridSpec, range: Range<u64>, limits: &TileLimits) -> Vec<Tile> {
    let _ = spec;
    let cap = limits.max_tile_nodes();
    let wg = limits.workgroup_size.max(1) as u64;
    let dim = limits.max_workgroups_per_dim.max(1) as u64;
    let mut out = Vec::new();
    let mut at = range.start;
    while at < range.end {
        let n = (range.end - at).min(cap);
        let groups = n.div_ceil(wg);
        let gx = groups.min(dim);
        let gy = groups.div_ceil(gx);
        out.push(Tile {
            range: at..at + n,
            groups: [gx as u32, gy as u32],
            row_stride: (gx * wg) as u32,
        });
        at += n;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::common::node_ijk;
    use super::*;

    fn check(spec: &GridSpec, range: Range<u64>, limits: &TileLimits) -> usize {
        let plan = tile_plan(spec, range.clone(), limits);
        let mut at = range.start;
        for t in &plan {
            assert_eq!(t.range.start, at, "tiles must be contiguous and disjoint");
            assert!(!t.is_empty());
            let n = t.len();
            assert!(n <= limits.max_nodes_per_dispatch as u64);
            let b = n * limits.bytes_per_node;
            assert!(b <= limits.max_buffer_size && b <= limits.max_storage_binding);
            assert!(t.groups[0] >= 1 && t.groups[1] >= 1);
            assert!(
                t.groups[0] <= limits.max_workgroups_per_dim
                    && t.groups[1] <= limits.max_workgroups_per_dim
            );
            let inv = t.groups[0] as u64 * t.groups[1] as u64 * limits.workgroup_size as u64;
            assert!(inv >= n, "dispatch covers the tile");
            assert!(
                inv - n < t.groups[0] as u64 * limits.workgroup_size as u64,
                "at most one partial row"
            );
            assert_eq!(t.row_stride as u64, t.groups[0] as u64 * limits.workgroup_size as u64);
            // first and last node decode as the grid does
            let p = t.params(spec);
            assert_eq!(p.count as u64, n);
            for (l, idx) in [(0u32, t.range.start), ((n - 1) as u32, t.range.end - 1)] {
                let (i, j, k) = node_ijk(&p, l);
                assert_eq!((i, j, k), spec.ijk(idx), "node {idx}");
            }
            at = t.range.end;
        }
        assert_eq!(at, range.end, "plan covers the range");
        plan.len()
    }

    #[test]
    fn plan_for_a_billion_nodes() {
        let spec = GridSpec::new(12.0, 1000, 1200).unwrap();
        let total = spec.node_count();
        assert!(total >= 1_000_000_000, "{total}");
        let lim = TileLimits::default();
        let n = check(&spec, 0..total, &lim);
        assert_eq!(n as u64, total.div_ceil(lim.max_tile_nodes()));
        // shards, odd ranges
        for k in 0..7 {
            check(&spec, spec.shard(k, 7), &lim);
        }
        check(&spec, 12_345..987_654_321, &lim);
        // tight limits: small buffers, few workgroups per dimension (2-D dispatch)
        let tight = TileLimits {
            max_buffer_size: 1 << 22,
            max_storage_binding: 1 << 21,
            max_workgroups_per_dim: 40,
            max_nodes_per_dispatch: 1 << 20,
            workgroup_size: 64,
            bytes_per_node: BYTES_PER_NODE,
        };
        let plan = tile_plan(&spec, 5..2_000_005, &tight);
        assert!(plan.iter().any(|t| t.groups[1] > 1), "2-D dispatch expected");
        check(&spec, 5..2_000_005, &tight);
        assert!(tile_plan(&spec, 10..10, &lim).is_empty());
    }

    #[test]
    fn biggest_grid_slices_fit_u32() {
        let spec = GridSpec::new(1.0, 65_535, 4).unwrap();
        assert!(spec.slice_len() < u32::MAX as u64 - MAX_TILE_NODES);
        let total = spec.node_count();
        let lim = TileLimits::default();
        let plan = tile_plan(&spec, total - 3 * lim.max_tile_nodes() - 17..total, &lim);
        for t in &plan {
            let p = t.params(&spec);
            assert_eq!(node_ijk(&p, p.count - 1), spec.ijk(t.range.end - 1));
        }
    }
}
