//! The CPU table builder: every node of the grid solved exactly, in parallel.
//!
//! The per-node evaluation is one pure function, [`node_kernel`]: the node's
//! goal, the exact solver (every candidate family), and the record that stores
//! the optimal time, the optimal family and the parameters that let
//! [`Table::solve`](super::Table::solve) re-solve nearby goals fast. The rayon
//! loop in [`build_range`] calls it; so do the tests that compare nodes with
//! `solve`, and the GPU parity tests compare the GPU kernels' f32 twin with it.

use super::grid::GridSpec;
use super::record::NodeRecord;
use super::wedge::{Geometry, Wedge};
use crate::error::{Error, Result};
use crate::layout::Layout;
use crate::model::{wrap_angle, Pose};
use crate::solver::layouts::solve_relative_with;
use crate::solver::newton;
use crate::solver::solve::{solve_relative_detailed, unfold_owned};
use crate::solver::tangent;
use crate::symmetry::{reverse_segments, Sym};
use crate::trajectory::{Family, SwitchingLine, Trajectory};
use rayon::prelude::*;
use std::ops::Range;

/// Nodes handed to one rayon task (and progress granularity).
const CHUNK: usize = 64;

/// The record of one node: the exact optimum at the node's goal.
pub fn node_kernel(spec: &GridSpec, index: u64) -> Result<NodeRecord> {
    let goal = spec.node_pose(index);
    let solved = solve_relative_detailed(&goal)?;
    Ok(record_of(&solved.trajectory, solved.reversed, solved.walk))
}

/// The stored form of a solved trajectory (from the identity): its time, family,
/// reversal flag, walk id and switching line.
fn record_of(t: &Trajectory, reversed: bool, walk: Option<u16>) -> NodeRecord {
    let line = t.line.unwrap_or(SwitchingLine { theta0: 0.0, y0: 0.0 });
    NodeRecord::new(
        t.time() as f32,
        t.family,
        reversed,
        walk.unwrap_or(0),
        line.theta0 as f32,
        line.y0 as f32,
    )
}

/// Solve the nodes `range` on all cores; `progress` is called with the number
/// of nodes finished since its last call.
pub fn build_range(
    spec: &GridSpec,
    range: Range<u64>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<NodeRecord>> {
    solve_nodes(spec, range, progress, &|i| node_kernel(spec, i))
}

/// The records `kernel(i)` of the nodes `range` of `spec`, in index order,
/// computed in chunks on all cores; `progress` gets each finished chunk's size.
fn solve_nodes(
    spec: &GridSpec,
    range: Range<u64>,
    progress: &(dyn Fn(u64) + Sync),
    kernel: &(dyn Fn(u64) -> Result<NodeRecord> + Sync),
) -> Result<Vec<NodeRecord>> {
    spec.validate()?;
    spec.check_range(&range)?;
    let mut out = reserve_records(range.end - range.start)?;
    let chunks = (range.end - range.start).div_ceil(CHUNK as u64);
    let parts: Result<Vec<Vec<NodeRecord>>> = (0..chunks)
        .into_par_iter()
        .map(|c| {
            let a = range.start + c * CHUNK as u64;
            let b = (a + CHUNK as u64).min(range.end);
            let v: Result<Vec<NodeRecord>> = (a..b).map(kernel).collect();
            progress(b - a);
            v
        })
        .collect();
    for p in parts? {
        out.extend_from_slice(&p);
    }
    Ok(out)
}

/// The record of node `index` of grid `spec` of a table of `layout` (a
/// layout other than the kiwi): the layout's exact optimum
/// ([`solve_relative_with`]) at the node's goal ([`Geometry`]), with its
/// family and the switching line of its certifying costate; no walk id, no
/// reversal flag.
pub fn layout_node_kernel(
    layout: &Layout,
    spec: &GridSpec,
    geom: &Geometry,
    index: u64,
) -> Result<NodeRecord> {
    let goal = geom.node_pose(spec, index);
    let t = solve_relative_with(layout, &goal)?;
    Ok(record_of(&t, false, None))
}

/// [`build_range`] for a table of `layout` ([`layout_node_kernel`]), on all
/// cores. The nodes are the layout's own exact answers; there is no
/// neighbour sweep (the layout solvers take no seeds).
pub fn build_layout_range(
    layout: &Layout,
    spec: &GridSpec,
    range: Range<u64>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<NodeRecord>> {
    let geom = Geometry::new(spec, &Wedge::of(layout));
    solve_nodes(spec, range, progress, &|i| layout_node_kernel(layout, spec, &geom, i))
}

/// An empty vector with room for `n` records, or an error (not an abort)
/// when the memory cannot be had: builders hold a whole table or shard in
/// memory, 16 bytes a node, and call this before any work.
pub fn reserve_records(n: u64) -> Result<Vec<NodeRecord>> {
    let too_big = || {
        Error::invalid(
            "grid",
            format!(
                "{n} nodes need {:.1} GB of memory for their records, more than can be allocated here; build the table in shards and merge them",
                n as f64 * NodeRecord::SIZE as f64 / 1e9
            ),
        )
    };
    let n = usize::try_from(n).map_err(|_| too_big())?;
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|_| too_big())?;
    Ok(v)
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

/// Newton iterations when a stored record's parameters are polished in f64.
pub const POLISH_ITERS: usize = 30;
/// A polished duration may exceed the candidate's by at most this before
/// Newton gives up (the exact solver's seed slack).
pub const POLISH_SLACK: f64 = 0.6;
/// Most neighbour sweeps of [`sweep_f64`] (a basin moves one cell per sweep).
pub const MAX_SWEEPS: u32 = 32;
/// A sweep replaces a node's record only when the new time is shorter by more
/// than this relative amount (well above the f32 rounding of a stored time,
/// 6e-8 relative, so that rounding never counts as an improvement).
pub const SWEEP_GAIN: f64 = 1.0e-6;

/// The face neighbours `(di, dj, dk)` a sweep reads.
const FACES: [(i64, i64, i64); 6] =
    [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)];

/// The grid index of the face neighbour `face` of node `index`, if it exists
/// (headings wrap; x and y do not).
#[must_use]
pub fn neighbour(spec: &GridSpec, index: u64, face: usize) -> Option<u64> {
    let (i, j, k) = spec.ijk(index);
    let (di, dj, dk) = FACES[face];
    let (ii, jj) = (i as i64 + di, j as i64 + dj);
    if ii < 0 || jj < 0 || ii >= spec.nx() as i64 || jj >= spec.ny() as i64 {
        return None;
    }
    let kk = (k as i64 + dk).rem_euclid(spec.nt() as i64);
    let m = spec.index(ii as u32, jj as u32, kk as u32);
    (m != index).then_some(m)
}

/// The switching line of the time reversal of the extremal with line
/// `(θ0, y0)` that ends at `end_goal`: the same line seen from the end, its
/// direction flipped (the reversal reaches `end_goal⁻¹`).
fn reversed_line(theta0: f64, y0: f64, end_goal: &Pose) -> (f64, f64) {
    let end = Pose::new(0.0, y0, theta0).compose(end_goal);
    (wrap_angle(end.theta + std::f64::consts::PI), -end.y)
}

/// The time reversal of a trajectory from the identity, with its line.
fn reverse_trajectory(t: &Trajectory) -> Trajectory {
    let line = t.line.map(|l| {
        let (theta0, y0) = reversed_line(l.theta0, l.y0, &t.end_pose_from_identity());
        SwitchingLine { theta0, y0 }
    });
    Trajectory {
        start: Pose::IDENTITY,
        segments: reverse_segments(&t.segments),
        family: t.family,
        line,
    }
}

/// Refine the generic extremal `(θ0, y0, T)` (a line of the frame of `goal`)
/// towards `goal` in f64, in the goal's canonical frame; the trajectory in the
/// goal's frame.
fn refine_generic(goal: &Pose, theta0: f64, y0: f64, t: f64) -> Option<Trajectory> {
    let (sym, c) = Sym::canonicalize(goal);
    let (th, y) = sym.apply_line(theta0, y0);
    let sol = newton::refine((th, y, t), &c, POLISH_ITERS, t + POLISH_SLACK)?;
    Some(unfold_owned(sol.trajectory(), sym))
}

/// The exact (f64) record of the basin of `cand`, a record whose parameters
/// belong to the goal `from` (the node's own goal when checking a node, a
/// neighbour's when seeding from it), at the goal `goal`: the tangent walk
/// `cand.aux()` solved exactly, or the generic extremal `(θ0, y0, T)` refined
/// by Newton to the solver's tolerance (through the time reversal when the
/// record is flagged reversed, the other direction if that fails). Returns
/// the f64 time and the record, or `None` when the candidate does not lead
/// to a trajectory reaching `goal` (a spin record away from a pure rotation,
/// a walk with no root of non-negative dwell, Newton not converging).
///
/// Every returned record is a genuine trajectory: its time is never below
/// the optimum by more than the solver's tolerance.
#[must_use]
pub fn polish_candidate(goal: &Pose, cand: &NodeRecord, from: &Pose) -> Option<(f64, NodeRecord)> {
    let goal = goal.wrapped();
    let t_cand = cand.time as f64;
    if !t_cand.is_finite() || !goal.is_finite() {
        return None;
    }
    let (traj, reversed, walk) = match cand.family()? {
        Family::Spin => {
            let s = solve_relative_detailed(&goal).ok()?;
            if s.trajectory.family != Family::Spin {
                return None;
            }
            (s.trajectory, s.reversed, s.walk)
        }
        Family::Tangent => {
            let (sym, c) = Sym::canonicalize(&goal);
            let root = tangent::solve_walk_id(&c, cand.aux())?;
            (unfold_owned(root.trajectory(), sym), false, root.walk_id())
        }
        Family::Roll | Family::Shuffle => polish_generic(&goal, cand, from)?,
    };
    let time = traj.time();
    time.is_finite().then(|| (time, record_of(&traj, reversed, walk)))
}

/// The generic extremal of a record's line and duration refined towards
/// `goal`: directly, or through the time reversal (first when the record is
/// flagged reversed), the other way if the first fails.
fn polish_generic(
    goal: &Pose,
    cand: &NodeRecord,
    from: &Pose,
) -> Option<(Trajectory, bool, Option<u16>)> {
    let (th, y, t) = (cand.theta0 as f64, cand.y0 as f64, cand.time as f64);
    let direct = || refine_generic(goal, th, y, t).map(|t| (t, false, None));
    let backward = || {
        let (rt, ry) = reversed_line(th, y, &from.wrapped());
        let inv = goal.inverse().wrapped();
        refine_generic(&inv, rt, ry, t).map(|t| (reverse_trajectory(&t), true, None))
    };
    if cand.reversed() {
        backward().or_else(direct)
    } else {
        direct().or_else(backward)
    }
}

/// A neighbour's record `cand` (parameters of the goal `from`) as a seed at
/// `goal`, for [`sweep_f64`]: [`polish_candidate`], and for a tangent record
/// also its line and duration as a roll/shuffle seed (the neighbour of a
/// tangent optimum whose dwell would turn negative is a shuffle or roll
/// through nearly the same line); the faster of the two.
#[must_use]
pub fn sweep_candidate(goal: &Pose, cand: &NodeRecord, from: &Pose) -> Option<(f64, NodeRecord)> {
    let polished = polish_candidate(goal, cand, from);
    if cand.family() != Some(Family::Tangent) || !(cand.time as f64).is_finite() {
        return polished;
    }
    let generic = polish_generic(&goal.wrapped(), cand, from).and_then(|(traj, reversed, walk)| {
        let time = traj.time();
        time.is_finite().then(|| (time, record_of(&traj, reversed, walk)))
    });
    match (polished, generic) {
        (Some(a), Some(b)) => Some(if b.0 < a.0 { b } else { a }),
        (a, b) => a.or(b),
    }
}

/// Neighbour records whose line lies this close (in `θ0` and `y0`) to the
/// node's own, with the same label, are taken to be of the node's basin and
/// not retried by [`sweep_f64`] (neighbouring nodes of one basin differ by
/// about a grid spacing times the line's slope; the exact solver skips seeds
/// within 0.03 of a converged solution).
pub const SAME_BASIN: f64 = 0.05;

/// True when the neighbour's record `cand` is of the same family, direction
/// and (for tangents) walk as `own`, with a line within [`SAME_BASIN`].
pub fn same_basin(own: &NodeRecord, cand: &NodeRecord) -> bool {
    own.label == cand.label
        && own.time.is_finite()
        && wrap_angle(own.theta0 as f64 - cand.theta0 as f64).abs() < SAME_BASIN
        && ((own.y0 - cand.y0) as f64).abs() < SAME_BASIN
}

/// What a neighbour sweep did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SweepStats {
    /// Sweeps run (the last one found nothing to improve, unless the bound
    /// [`MAX_SWEEPS`] stopped them).
    pub sweeps: u32,
    /// Distinct nodes some sweep improved.
    pub improved: u64,
    /// Record replacements over all sweeps (a node may improve twice).
    pub replacements: u64,
}

impl SweepStats {
    /// Add another grid's sweep (the sweep count is the larger of the two:
    /// the grids sweep independently).
    pub fn add(&mut self, o: &SweepStats) {
        self.sweeps = self.sweeps.max(o.sweeps);
        self.improved += o.improved;
        self.replacements += o.replacements;
    }
}

/// One node's step of a neighbour sweep: node `first + r` of `spec` (its
/// record `snapshot[r]`, of the records of nodes `first..`) retries the
/// stored record of each of its face neighbours in the range as a seed
/// ([`sweep_candidate`]); the best record when it beats the node's own by
/// more than [`SWEEP_GAIN`], else `None`. [`sweep_f64`] and the streaming
/// builder's sweep (`stream::sweep`) both step with this.
#[must_use]
pub fn sweep_node(
    spec: &GridSpec,
    first: u64,
    snapshot: &[NodeRecord],
    r: usize,
) -> Option<NodeRecord> {
    let end = first + snapshot.len() as u64;
    let index = first + r as u64;
    let goal = spec.node_pose(index);
    let own = snapshot[r].time as f64;
    let mut best: Option<(f64, NodeRecord)> = None;
    for face in 0..FACES.len() {
        let Some(m) = neighbour(spec, index, face).filter(|m| (first..end).contains(m)) else {
            continue;
        };
        let cand = &snapshot[(m - first) as usize];
        if same_basin(&snapshot[r], cand) {
            continue;
        }
        let Some((t, rec)) = sweep_candidate(&goal, cand, &spec.node_pose(m)) else {
            continue;
        };
        let bar = best.as_ref().map_or(own - SWEEP_GAIN * (1.0 + own.abs()), |b| b.0);
        if t < bar || (own.is_infinite() && best.is_none()) {
            best = Some((t, rec));
        }
    }
    best.map(|(_, rec)| rec)
}

/// The number of face neighbours of a node ([`neighbour`]'s `face` is below it).
pub const FACE_COUNT: usize = FACES.len();

/// The f64 neighbour sweep: every node of `active` (indices into `records`,
/// which hold nodes `first..` of `spec`; `None` = all) retries the stored
/// record of each of its six face neighbours in the range as a seed
/// ([`sweep_candidate`]) and keeps the best; then the neighbours of the nodes
/// that improved are swept again, until no node improves or [`MAX_SWEEPS`]
/// sweeps have run. Optimal basins are connected, so a basin one node
/// missed is found next door. Sweeps are Jacobi steps (each reads the
/// previous sweep's records), so the result does not depend on thread count.
pub fn sweep_f64(
    spec: &GridSpec,
    first: u64,
    records: &mut [NodeRecord],
    active: Option<Vec<usize>>,
) -> SweepStats {
    let end = first + records.len() as u64;
    let mut active = active.unwrap_or_else(|| (0..records.len()).collect());
    let mut stats = SweepStats::default();
    let mut touched = vec![false; records.len()];
    while !active.is_empty() && stats.sweeps < MAX_SWEEPS {
        stats.sweeps += 1;
        let snapshot: &[NodeRecord] = records;
        let better: Vec<(usize, NodeRecord)> = active
            .par_iter()
            .filter_map(|&r| sweep_node(spec, first, snapshot, r).map(|rec| (r, rec)))
            .collect();
        stats.replacements += better.len() as u64;
        let mut next = Vec::new();
        for &(r, rec) in &better {
            records[r] = rec;
            if !touched[r] {
                touched[r] = true;
                stats.improved += 1;
            }
            let index = first + r as u64;
            for face in 0..FACES.len() {
                if let Some(m) = neighbour(spec, index, face).filter(|m| (first..end).contains(m)) {
                    next.push((m - first) as usize);
                }
            }
        }
        next.sort_unstable();
        next.dedup();
        active = next;
    }
    stats
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A build too large for memory is an error naming the way out, not an
    /// abort (2^60 records overflow the address space on any machine).
    #[test]
    fn oversized_builds_are_errors() {
        let e = reserve_records(1 << 60).unwrap_err().to_string();
        assert!(e.contains("1152921504606846976 nodes") && e.contains("shards"), "{e}");
        assert_eq!(reserve_records(10).unwrap().capacity(), 10);
    }

    /// Polishing an exact record reproduces its time (never lower), and the
    /// f64 sweep restores nodes whose times were made worse on purpose from
    /// their neighbours' records, to the exact solver's times.
    #[test]
    fn polish_reproduces_exact_and_sweep_repairs() {
        let spec = GridSpec::new(3.0, 6, 8).unwrap();
        let n = spec.node_count() as usize;
        let exact = build_range(&spec, 0..n as u64, &|_| {}).unwrap();
        let mut polished = 0;
        for (i, r) in exact.iter().enumerate() {
            let g = spec.node_pose(i as u64);
            if let Some((t, p)) = polish_candidate(&g, r, &g) {
                polished += 1;
                let t0 = r.time as f64;
                assert!((t - t0).abs() <= 1e-5 * (1.0 + t0), "node {i}: {r:?} -> {p:?}");
                assert!(t >= t0 - 2.0 * t0 * f32::EPSILON as f64, "node {i}: {t} below {t0}");
            }
        }
        assert!(polished >= n * 9 / 10, "only {polished} of {n} exact records polish");
        let mut bad = exact.clone();
        let spoiled: Vec<usize> =
            (0..n).step_by(17).filter(|&i| exact[i].family_label() != 0).collect();
        for &i in &spoiled {
            bad[i].time += 0.5;
        }
        let s = sweep_f64(&spec, 0, &mut bad, None);
        assert!(s.improved as usize >= spoiled.len() * 9 / 10, "{s:?}, {} spoiled", spoiled.len());
        for &i in &spoiled {
            let (a, b) = (bad[i].time as f64, exact[i].time as f64);
            assert!(
                a <= b + 1e-5 * (1.0 + b),
                "node {i} not repaired: {:?} vs {:?}",
                bad[i],
                exact[i]
            );
        }
        assert!(bad.iter().zip(&exact).all(|(a, b)| a.time as f64 >= b.time as f64 - 1e-3));
    }
}
