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
//! line); its walk is also solved at the node, with a finer scan
//! ([`SWEEP_SAMPLES`] samples per interval) than the
//! first pass's, as the f64 sweep of
//! [`omnisynth::internal::table::build::sweep_f64`] retries walk ids. A
//! sweep is a Jacobi step: it reads the window's records as they
//! were before it and writes one record per active node; the host replaces
//! the records that changed and makes their neighbours the next sweep's
//! active nodes, until none changes or [`super::host::MAX_SWEEPS`] have
//! run. That loop is host code ([`super::host::run_sweeps`]), run by
//! [`super::host::sweep_twin`] on the CPU and `GpuBuilder::sweep` on the GPU.
//!
//! WGSL twin: `shaders/sweep.wgsl` (`sweep_eval` there is [`sweep_node`]
//! here, the entry point `sweep_node` is in `shaders/entry.wgsl`).

use super::common::{apply_line, canonicalize, inverse, node_goal, node_ijk, rec_of, unfold_line};
use super::fmath::{sincos, wrap};
use super::layout::{ArcTable, GridParams};
use super::refine::{generic_record, reversed_record, try_seed};
use super::tangent::{empty_best, solve_walk};
use super::words::finish_rec;
use super::{BIG, F, INCOMPLETE, NO_NODE, PI, SPIN_EPS, SWEEP_MARGIN, SWEEP_REL, SWEEP_SAMPLES};
use omnisynth::internal::table::record::NodeRecord;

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
/// after retrying its neighbours' records (`recs` are the window's records,
/// "no candidate" as [`BIG`]); the node's own record when none is faster by
/// more than the margin `SWEEP_MARGIN·(1 + SWEEP_REL·T)` (a seed of the
/// node's own basin re-converges to the same time within the path's
/// rounding, and must not count as an improvement).
pub fn sweep_node(p: &GridParams, arcs: &ArcTable, recs: &[NodeRecord], l: u32) -> NodeRecord {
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
    let mut best = own.time as F;
    let margin = SWEEP_MARGIN * (1.0 + SWEEP_REL * best);
    let mut rec = rec_of(best, own.theta0 as F, own.y0 as F, own.label);
    let mut changed = false;
    for face in 0..6u32 {
        let m = neighbour_local(p, l, face);
        if m == NO_NODE {
            continue;
        }
        let nr = recs[m as usize];
        let fam = nr.label & 0xFF;
        if fam == 0 || nr.time as F >= BIG {
            continue;
        }
        let (nt, nth, ny) = (nr.time as F, nr.theta0 as F, nr.y0 as F);
        // The neighbour's walk, solved here.
        if fam == 3 {
            let mut tb = empty_best();
            tb.time = best - margin;
            solve_walk(arcs, c, nr.label >> 16, SWEEP_SAMPLES, &mut tb);
            if tb.walk != NO_NODE {
                best = tb.time;
                let (th, y) = unfold_line(cn.rot, cn.reflect, tb.theta0, tb.y0);
                rec = rec_of(tb.time, th, y, 3 | (tb.walk << 16));
                changed = true;
            }
        }
        // The neighbour's extremal, its line in this node's canonical frame.
        let (th, y) = apply_line(cn.rot, cn.reflect, nth, ny);
        let sol = try_seed([th, y, nt], c, &mut best, margin);
        if sol.win {
            rec = generic_record(sol, cn);
            changed = true;
        }
        // Its time reversal: the line seen from the neighbour's goal,
        // direction flipped, towards this node's reversed goal.
        let gm = node_goal(p, m);
        let (s, co) = sincos(nth);
        let ey = ny + s * gm.x + co * gm.y;
        let et = wrap(nth + gm.th + PI);
        let (t1, y1) = apply_line(cn.rot, cn.reflect, et, -ey);
        let (t2, y2) = apply_line(cr.rot, cr.reflect, t1, y1);
        let sol = try_seed([t2, y2, nt], cr.c, &mut best, margin);
        if sol.win {
            rec = reversed_record(sol, cr, ci, cn);
            changed = true;
        }
    }
    if !changed {
        return own;
    }
    let mut out = finish_rec(rec);
    out.label |= own.label & INCOMPLETE;
    out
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
