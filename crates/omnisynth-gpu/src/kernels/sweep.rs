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
//! active nodes, until none changes or [`super::host::MAX_SWEEPS`] have
//! run. That loop is host code ([`super::host::run_sweeps`]), run by
//! [`super::host::sweep_twin`] on the CPU and `GpuBuilder::sweep` on the GPU.
//!
//! WGSL twin: `shaders/sweep.wgsl` (`sweep_eval` there is [`sweep_node`]
//! here, the entry point `sweep_node` is in `shaders/entry.wgsl`).

use super::common::{apply_line, canonicalize, inverse, node_goal, node_ijk};
use super::fmath::{sincos, wrap, PI};
use super::layout::GridParams;
use super::refine::{generic_record, reversed_record, try_seed};
use super::{BIG, SPIN_EPS};
use omnisynth::internal::table::record::NodeRecord;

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

#[cfg(test)]
mod tests {
    use super::*;
    use omnisynth::internal::table::build::neighbour;
    use omnisynth::internal::table::grid::GridSpec;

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
