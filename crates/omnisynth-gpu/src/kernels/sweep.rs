//! Twin of the `sweep_node` kernel: the neighbour sweep that follows the
//! first pass.
//!
//! Optimal basins are connected, so a basin one node's own seeds missed is
//! found next door: every active node retries the stored roll/shuffle
//! extremal of each of its six face neighbours — the neighbour's line
//! `(θ0, y0)` and duration, mapped into the node's canonical frame, and its
//! time reversal (the same line seen from the neighbour's goal, direction
//! flipped) towards the node's reversed goal — by the first pass's damped
//! Newton ([`super::refine::try_seed`]), and keeps the best. A tangent neighbour's
//! start line and time seed the same search (next to a tangent optimum whose
//! dwell turns negative lies a shuffle or roll through nearly the same
//! line); its walk is not retried, the first pass solved every walk at every
//! node (the f64 sweep of [`omnisynth::internal::table::build::sweep_f64`] retries
//! walk ids exactly). A sweep is a Jacobi step: it reads the window's records as they
//! were before it and writes one record per active node; the host replaces
//! the records that changed and makes their neighbours the next sweep's
//! active nodes, until none changes or [`MAX_SWEEPS`] have run
//! ([`sweep_twin`] here, `GpuBuilder::sweep` on the GPU).

use super::common::{apply_line, canonicalize, inverse, node_goal, node_ijk};
use super::fmath::{sincos, wrap, PI};
use super::layout::GridParams;
use super::refine::{generic_record, reversed_record, try_seed};
use super::tile::{TileLimits, MAX_TILE_NODES};
use super::{finish, BIG, SPIN_EPS};
use omnisynth::internal::table::build::{neighbour, SweepStats};
use omnisynth::internal::table::grid::GridSpec;
use omnisynth::internal::table::record::NodeRecord;
use rayon::prelude::*;
use std::ops::Range;

/// Most sweeps after the first pass (the f64 sweep's bound: a basin moves
/// one cell per sweep either way).
pub const MAX_SWEEPS: u32 = omnisynth::internal::table::build::MAX_SWEEPS;
/// A sweep replaces a record only when the neighbour's seed is faster by
/// more than this: the parity bound between GPU and exact tables. A seed of
/// the node's own basin re-converges within the f32 Newton acceptance
/// residual of the same time, and must not count as an improvement.
pub const SWEEP_MARGIN: f32 = 1.0e-4;
/// "No such neighbour" from [`neighbour_local`].
pub const NO_NODE: u32 = 0xFFFF_FFFF;

/// The local index of face neighbour `face` (0..6: i+1, i−1, j+1, j−1, k+1,
/// k−1; the heading wraps) of the window's local node `l`, or [`NO_NODE`]
/// when it lies outside the grid or the window `0..p.count`.
pub fn neighbour_local(p: &GridParams, l: u32, face: u32) -> u32 {
    let (i, j, k) = node_ijk(p, l);
    let wrap_span = (p.nt - 1) * p.slice_len;
    let mut m = NO_NODE;
    if face == 0 {
        if i + 1 < p.nx {
            m = l + 1;
        }
    } else if face == 1 {
        if i > 0 {
            m = l - 1;
        }
    } else if face == 2 {
        if j + 1 < p.ny {
            m = l + p.nx;
        }
    } else if face == 3 {
        if j > 0 && l >= p.nx {
            m = l - p.nx;
        }
    } else if face == 4 {
        if k + 1 < p.nt {
            m = l + p.slice_len;
        } else if l >= wrap_span {
            m = l - wrap_span;
        }
    } else if k > 0 {
        if l >= p.slice_len {
            m = l - p.slice_len;
        }
    } else {
        m = l + wrap_span;
    }
    if m >= p.count || m == l {
        return NO_NODE;
    }
    m
}

/// The `sweep_node` kernel's twin: the record of the window's local node `l`
/// after retrying its neighbours' extremals (`recs` are the window's records,
/// "no candidate" as [`BIG`]); the node's own record when none is faster by
/// more than [`SWEEP_MARGIN`].
pub fn sweep_node(p: &GridParams, recs: &[NodeRecord], l: u32) -> NodeRecord {
    let own = recs[l as usize];
    let g = node_goal(p, l);
    if (g.x * g.x + g.y * g.y).sqrt() <= SPIN_EPS {
        return own;
    }
    let cn = canonicalize(g);
    let c = cn.c;
    if (c.x * c.x + c.y * c.y).sqrt() > p.generic_radius {
        return own;
    }
    let ci = inverse(c);
    let cr = canonicalize(ci);
    let mut best = own.time;
    let mut rec = own;
    for face in 0..6u32 {
        let m = neighbour_local(p, l, face);
        if m == NO_NODE {
            continue;
        }
        let nr = recs[m as usize];
        let fam = nr.label & 0xFF;
        if fam == 0 || nr.time >= BIG {
            continue;
        }
        // The neighbour's extremal, its line in this node's canonical frame.
        let (th, y) = apply_line(cn.rot, cn.reflect, nr.theta0, nr.y0);
        let sol = try_seed([th, y, nr.time], c, &mut best, SWEEP_MARGIN);
        if sol.ok {
            rec = generic_record(sol, cn);
        }
        // Its time reversal: the line seen from the neighbour's goal,
        // direction flipped, towards this node's reversed goal.
        let gm = node_goal(p, m);
        let (s, co) = sincos(nr.theta0);
        let ey = nr.y0 + s * gm.x + co * gm.y;
        let et = wrap(nr.theta0 + gm.th + PI);
        let (t1, y1) = apply_line(cn.rot, cn.reflect, et, -ey);
        let (t2, y2) = apply_line(cr.rot, cr.reflect, t1, y1);
        let sol = try_seed([t2, y2, nr.time], cr.c, &mut best, SWEEP_MARGIN);
        if sol.ok {
            rec = reversed_record(sol, cr, ci, cn);
        }
    }
    rec
}

/// A stored record as the sweep kernel reads it: `+∞` becomes [`BIG`].
#[inline]
pub fn unfinish(mut r: NodeRecord) -> NodeRecord {
    if !(r.time < BIG) {
        r.time = BIG;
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
    let run = run_sweeps(spec, first, records, max_input, |p, input, active| {
        Ok::<_, std::convert::Infallible>(
            active.par_iter().map(|&l| sweep_node(p, input, l)).collect(),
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

    /// Face neighbours in a window decode to the grid's own neighbours.
    #[test]
    fn local_neighbours_match_the_grid() {
        let spec = GridSpec::new(3.0, 6, 5).unwrap();
        let total = spec.node_count();
        let p = GridParams::for_range(&spec, 0..total, 0);
        for l in 0..total as u32 {
            for f in 0..6 {
                let want = neighbour(&spec, l as u64, f as usize).map(|m| m as u32);
                let got = neighbour_local(&p, l, f);
                assert_eq!(got, want.unwrap_or(NO_NODE), "node {l} face {f}");
            }
        }
    }
}
