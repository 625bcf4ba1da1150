//! The host side of the twins: code that runs only on the CPU and has no
//! WGSL counterpart (unlike the twin modules [`super::fmath`],
//! [`super::common`], [`super::tangent`], [`super::refine`] and
//! [`super::sweep`], whose functions pair one to one with those of
//! `shaders/`, checked by `tests/wgsl.rs`).
//!
//! * The first pass on the CPU ([`build_twin`], [`node_twin`]): the nodes of
//!   a range tiled as the GPU dispatches them, each through
//!   [`super::tangent_node`], [`super::refine_node`] and
//!   [`super::words_node`], and [`finish`], the stored form of a kernel's
//!   record.
//! * The sweep loop shared by the device and the twin ([`run_sweeps`]): the
//!   sweep windows ([`sweep_windows`]), the active nodes of each sweep
//!   ([`next_active`]), the replacement of changed records
//!   ([`apply_sweep`]); [`sweep_twin`] runs it with [`super::sweep_node`] on
//!   the CPU, `GpuBuilder::sweep` with the `sweep_node` kernel.

use super::layout::{self, ArcTable, AtlasTables, GridParams};
use super::tile::{tile_plan, TileLimits, MAX_TILE_NODES};
use super::{refine_node, sweep_node, tangent_node, words_node, BIG, F};
use omnisynth::internal::table::build::{neighbour, SweepStats};
use omnisynth::internal::table::grid::GridSpec;
use omnisynth::internal::table::record::NodeRecord;
use rayon::prelude::*;
use std::ops::Range;

/// The stored form of a kernel's record: the "no candidate" time [`BIG`]
/// becomes `+∞`.
#[inline]
pub fn finish(mut r: NodeRecord) -> NodeRecord {
    if r.time as F >= BIG {
        r.time = f32::INFINITY;
    }
    r
}

/// One node through the three twins: what the GPU writes for it, its
/// record and the tying candidate (both in their stored form).
pub fn node_twin(
    p: &GridParams,
    arcs: &ArcTable,
    atlas: &layout::AtlasView<'_>,
    l: u32,
) -> (NodeRecord, NodeRecord) {
    let t = tangent_node(p, arcs, l);
    let o = words_node(p, arcs, l, &t, refine_node(p, atlas, l, &t));
    (finish(o.rec), finish(o.alt))
}

/// The GPU builder's result computed on the CPU: the nodes `range` of
/// `spec` through the twins, in parallel, tiled exactly as the GPU
/// dispatches: the records and the tying candidates ([`super::TIE`]).
pub fn build_twin_full(spec: &GridSpec, range: Range<u64>) -> (Vec<NodeRecord>, Vec<NodeRecord>) {
    let arcs = ArcTable::global();
    let atlas = AtlasTables::global();
    let view = atlas.view();
    let mut out = Vec::with_capacity((range.end - range.start) as usize);
    let mut alts = Vec::with_capacity((range.end - range.start) as usize);
    for tile in tile_plan(spec, range, &TileLimits::default()) {
        let p = tile.params(spec);
        let v: Vec<(NodeRecord, NodeRecord)> =
            (0..p.count).into_par_iter().map(|l| node_twin(&p, arcs, &view, l)).collect();
        for (r, a) in v {
            out.push(r);
            alts.push(a);
        }
    }
    (out, alts)
}

/// The records of [`build_twin_full`].
pub fn build_twin(spec: &GridSpec, range: Range<u64>) -> Vec<NodeRecord> {
    build_twin_full(spec, range).0
}

/// Most sweeps after the first pass (the f64 sweep's bound: a basin moves
/// one cell per sweep either way).
pub const MAX_SWEEPS: u32 = omnisynth::internal::table::build::MAX_SWEEPS;

/// A stored record as the sweep kernel reads it: `+∞` becomes [`BIG`].
#[inline]
pub fn unfinish(mut r: NodeRecord) -> NodeRecord {
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !((r.time as F) < BIG) {
        r.time = BIG as f32;
    }
    r
}

/// The next sweep's active nodes (indices into the range `first..first +
/// len`): the face neighbours of the nodes that just changed.
pub fn next_active(spec: &GridSpec, first: u64, len: usize, changed: &[usize]) -> Vec<u32> {
    let end = first + len as u64;
    let mut next: Vec<u32> = changed
        .iter()
        .flat_map(|&r| (0..6).filter_map(move |f| neighbour(spec, first + r as u64, f)))
        .filter(|m| (first..end).contains(m))
        .map(|m| (m - first) as u32)
        .collect();
    next.sort_unstable();
    next.dedup();
    next
}

/// One window of a sweep: the nodes whose records it may replace (`out`)
/// and the nodes it reads (`input`: `out` and up to one heading slice on
/// either side, so every face neighbour but the heading wrap's is present).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SweepWindow {
    /// Global indices of the nodes the window sweeps.
    pub out: Range<u64>,
    /// Global indices of the records the window reads (`⊇ out`).
    pub input: Range<u64>,
}

/// Split `range` into sweep windows reading at most `max_input` records
/// each: one window when the range fits (every neighbour present, the
/// heading wrap included), else windows of `max_input − 2·slice` swept nodes
/// with a one-slice halo (at least one node each).
pub fn sweep_windows(spec: &GridSpec, range: Range<u64>, max_input: u64) -> Vec<SweepWindow> {
    let len = range.end - range.start;
    if len == 0 {
        return Vec::new();
    }
    let cap = max_input.min(MAX_TILE_NODES);
    if len <= cap {
        return vec![SweepWindow { out: range.clone(), input: range }];
    }
    let halo = spec.slice_len();
    let step = cap.saturating_sub(2 * halo).max(1);
    let mut out = Vec::new();
    let mut at = range.start;
    while at < range.end {
        let b = (at + step).min(range.end);
        let input = at.saturating_sub(halo).max(range.start)..(b + halo).min(range.end);
        out.push(SweepWindow { out: at..b, input });
        at = b;
    }
    out
}

/// Run sweeps over `records` (nodes `first..` of `spec`, as stored: no
/// candidate = `+∞`) until no record changes or [`MAX_SWEEPS`]: every node
/// is active in the first sweep, the neighbours of the changed ones in the
/// next. `eval(params, input, active)` computes one window's sweep: the new
/// record of each active node (local indices into `input`, the window's
/// records with `+∞` as [`BIG`]); [`sweep_twin`] evaluates with
/// [`sweep_node`] on the CPU, `GpuBuilder::sweep` on the device. Each sweep
/// is a Jacobi step over the whole range (windows read the records as they
/// were before it).
pub fn run_sweeps<E>(
    spec: &GridSpec,
    first: u64,
    records: &mut [NodeRecord],
    max_input: u64,
    mut eval: impl FnMut(&GridParams, &[NodeRecord], &[u32]) -> Result<Vec<NodeRecord>, E>,
) -> Result<SweepStats, E> {
    let range = first..first + records.len() as u64;
    let windows = sweep_windows(spec, range, max_input);
    let mut window: Vec<NodeRecord> = records.iter().map(|&r| unfinish(r)).collect();
    let mut active: Vec<u32> = (0..records.len() as u32).collect();
    let mut stats = SweepStats::default();
    let mut touched = vec![false; records.len()];
    while !active.is_empty() && stats.sweeps < MAX_SWEEPS {
        stats.sweeps += 1;
        let mut all_active = Vec::new();
        let mut all_out = Vec::new();
        for w in &windows {
            let (a, b) = ((w.out.start - first) as u32, (w.out.end - first) as u32);
            let base = (w.input.start - first) as u32;
            let lo = active.partition_point(|&r| r < a);
            let hi = active.partition_point(|&r| r < b);
            if lo == hi {
                continue;
            }
            let local: Vec<u32> = active[lo..hi].iter().map(|&r| r - base).collect();
            let p = GridParams::for_range(spec, w.input.clone(), 0);
            let input = &window[base as usize..(w.input.end - first) as usize];
            let out = eval(&p, input, &local)?;
            all_active.extend_from_slice(&active[lo..hi]);
            all_out.extend(out);
        }
        let changed = apply_sweep(&mut window, &all_active, &all_out, &mut touched, &mut stats);
        active = next_active(spec, first, records.len(), &changed);
    }
    for (r, w) in records.iter_mut().zip(&window) {
        *r = finish(*w);
    }
    Ok(stats)
}

/// The GPU's sweeps computed on the CPU ([`run_sweeps`] with [`sweep_node`]
/// in parallel), windows planned as for the default tile limits.
pub fn sweep_twin(spec: &GridSpec, first: u64, records: &mut [NodeRecord]) -> SweepStats {
    let max_input = TileLimits::default().max_storage_binding / NodeRecord::SIZE as u64;
    let arcs = ArcTable::global();
    let run = run_sweeps(spec, first, records, max_input, |p, input, active| {
        Ok::<_, std::convert::Infallible>(
            active.par_iter().map(|&l| sweep_node(p, arcs, input, l)).collect(),
        )
    });
    match run {
        Ok(s) => s,
        Err(e) => match e {},
    }
}

/// Write a sweep's output `out` (one record per `active` node) into the
/// window, count it in `stats` and return the nodes that changed.
pub fn apply_sweep(
    window: &mut [NodeRecord],
    active: &[u32],
    out: &[NodeRecord],
    touched: &mut [bool],
    stats: &mut SweepStats,
) -> Vec<usize> {
    let mut changed = Vec::new();
    for (&l, &r) in active.iter().zip(out) {
        let l = l as usize;
        if r != window[l] {
            window[l] = r;
            changed.push(l);
            if !touched[l] {
                touched[l] = true;
                stats.improved += 1;
            }
        }
    }
    stats.replacements += changed.len() as u64;
    changed
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Windows partition the range, read a one-slice halo inside it, and fit
    /// the input bound; one window when the range fits.
    #[test]
    fn windows_tile_the_range() {
        let spec = GridSpec::new(3.0, 12, 16).unwrap();
        let s = spec.slice_len();
        let total = spec.node_count();
        assert_eq!(sweep_windows(&spec, 0..total, total).len(), 1);
        for (range, cap) in [(0..total, 4 * s), (s / 2..total - 7, 3 * s + 5), (10..20, 5)] {
            let w = sweep_windows(&spec, range.clone(), cap);
            let mut at = range.start;
            for win in &w {
                assert_eq!(win.out.start, at);
                assert!(win.out.end > win.out.start);
                assert!(win.input.start <= win.out.start && win.input.end >= win.out.end);
                assert!(win.input.start >= range.start && win.input.end <= range.end);
                assert!(win.input.end - win.input.start <= cap.max(2 * s + 1), "{win:?}");
                at = win.out.end;
            }
            assert_eq!(at, range.end);
        }
    }
}
