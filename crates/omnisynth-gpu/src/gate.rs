//! After the f32 kernels: the feasibility gate, the f64 neighbour sweep and
//! the suspect-node check, on the CPU.
//!
//! A record the f32 kernels wrote is a claim: "this extremal (or this walk)
//! reaches the node's goal in this time". The gate checks it in f64:
//!
//! 1. **re-integration** — a roll/shuffle record's stored `(θ0, y0, T)` is
//!    integrated in f64 ([`omnisynth::internal::solver::extremal::endpoint_of`]); its end must
//!    lie within [`MISS_BOUND`] of the goal (the f32 Newton's acceptance
//!    residual plus the f32 rounding of the integration and of the stored
//!    parameters). A tangent record's walk must have a root of non-negative
//!    dwell in f64 ([`omnisynth::internal::solver::tangent::solve_walk_id`]).
//! 2. **polish** — the record is refined in f64 to the exact solver's
//!    tolerance ([`polish_candidate`]); the polished time may exceed the f32
//!    one by at most [`GATE_TOL`] (the time the goal error of step 1 can be
//!    worth: the optimal time is 1-Lipschitz in position and heading).
//!
//! A record that passes is replaced by its polished f64 record, so the table
//! holds the exact time of the basin the kernels found (never below the
//! optimum by more than the f32 rounding of the stored time). A record that
//! fails is re-solved exactly ([`node_kernel`]), and so is a record the
//! kernels flagged with [`WORDS_HINT`] (a nearly feasible tangent walk: the
//! exact solver's short-words step, which the kernels lack, may beat it). Then the f64 sweep
//! ([`sweep_f64`], the CPU builder's consistency pass) runs over the whole
//! range (f32 Newton stalls on some seeds that f64 Newton converges from,
//! so the f32 sweeps alone leave a few basins unpropagated), and nodes that still break the triangle inequality
//! against a neighbour ([`suspect_nodes`]) are re-solved exactly, with
//! another sweep from them, at most [`SUSPECT_ROUNDS`] times.

use crate::error::Result;
use crate::kernels::{ACCEPT, WORDS_HINT};
use omnisynth::internal::solver::extremal::endpoint_of;
use omnisynth::internal::table::build::{
    node_kernel, polish_candidate, suspect_nodes, sweep_f64, SweepStats,
};
use omnisynth::internal::table::grid::GridSpec;
use omnisynth::internal::table::record::NodeRecord;
use omnisynth::Family;
use rayon::prelude::*;

/// The f32 rounding of an integrated extremal's end (≤ 24 pieces of ≈ 40
/// dependent operations on magnitudes ≤ 16, accumulated as a random walk:
/// `√(24·40) · 2⁻²⁴ · 16 ≈ 3e-5`; see `tests/gpu_parity.rs`).
pub const ENDPOINT_ROUNDING: f32 = 3.0e-5;
/// Largest f64 distance (position plus heading) from the goal of the end of a
/// stored f32 extremal that the gate accepts: the f32 Newton's acceptance
/// residual [`ACCEPT`] (a Euclidean norm, so at most `√2` times that in the
/// position-plus-heading distance) plus twice the endpoint rounding (the
/// kernel's integration and the rounding of the stored `θ0, y0, T`, whose
/// derivatives are of the same size).
pub const MISS_BOUND: f64 = 1.5 * ACCEPT as f64 + 2.0 * ENDPOINT_ROUNDING as f64;
/// Largest excess of the polished f64 time over the f32 time the gate
/// accepts: the f32 extremal ends within [`MISS_BOUND`] of the goal, and the
/// optimal time is 1-Lipschitz in position plus heading (the triangle
/// inequality of [`suspect_nodes`]), so an honest f32 time is at most that
/// much below the exact time of its basin; twice that, for the rounding of
/// the comparison itself.
pub const GATE_TOL: f64 = 2.0 * MISS_BOUND;
/// Rounds of "re-solve the suspects exactly, sweep from them".
pub const SUSPECT_ROUNDS: u32 = 4;

/// What the CPU did to a GPU (or twin) table after the kernels.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GateStats {
    /// Records that passed the gate (replaced by their polished f64 record).
    pub passed: u64,
    /// Records that failed it (re-solved exactly).
    pub failed: u64,
    /// Records the kernels flagged with [`WORDS_HINT`] (re-solved exactly:
    /// the exact solver's short-words step may beat them; counted apart
    /// from `passed` and `failed`).
    pub words: u64,
    /// The f64 sweeps: over the range, then from the re-solved suspects.
    pub sweep: SweepStats,
    /// Nodes re-solved exactly because they broke the triangle inequality
    /// after the sweep.
    pub suspects: u64,
}

impl GateStats {
    /// Add another grid's gate (see [`SweepStats::add`]).
    pub fn add(&mut self, o: &GateStats) {
        self.passed += o.passed;
        self.failed += o.failed;
        self.words += o.words;
        self.sweep.add(&o.sweep);
        self.suspects += o.suspects;
    }
}

/// The gate's verdict on one record at `goal`: the polished record, or
/// `None` (re-solve).
#[must_use]
pub fn gate_record(
    goal: &omnisynth::internal::model::Pose,
    rec: &NodeRecord,
) -> Option<NodeRecord> {
    let rec = &NodeRecord { label: rec.label & !WORDS_HINT, ..*rec };
    let t32 = rec.time as f64;
    if !t32.is_finite() {
        return None;
    }
    if matches!(rec.family(), Some(Family::Roll | Family::Shuffle)) {
        let end = endpoint_of(rec.theta0 as f64, rec.y0 as f64, t32)?;
        if end.distance(goal) > MISS_BOUND {
            return None;
        }
    }
    let (t64, polished) = polish_candidate(goal, rec, goal)?;
    (t64 <= t32 + GATE_TOL).then_some(polished)
}

/// Gate every record (nodes `first..` of `spec`), re-solve the failures
/// exactly, sweep in f64 from them and re-solve the suspects (see the module
/// docs).
pub fn gate_and_sweep(
    spec: &GridSpec,
    first: u64,
    records: &mut [NodeRecord],
) -> Result<GateStats> {
    let verdicts: Vec<Option<NodeRecord>> = records
        .par_iter()
        .enumerate()
        .map(|(r, rec)| {
            if rec.label & WORDS_HINT != 0 {
                return None;
            }
            gate_record(&spec.node_pose(first + r as u64), rec)
        })
        .collect();
    let mut stats = GateStats::default();
    let mut failed = Vec::new();
    let mut words = Vec::new();
    for (r, v) in verdicts.into_iter().enumerate() {
        if records[r].label & WORDS_HINT != 0 {
            words.push(r);
            continue;
        }
        match v {
            Some(rec) => {
                records[r] = rec;
                stats.passed += 1;
            }
            None => failed.push(r),
        }
    }
    stats.failed = failed.len() as u64;
    stats.words = words.len() as u64;
    failed.extend(words);
    resolve(spec, first, records, &failed)?;
    stats.sweep = sweep_f64(spec, first, records, None);
    let mut fix = suspect_nodes(spec, first, records);
    stats.suspects += fix.len() as u64;
    for round in 0..SUSPECT_ROUNDS {
        if fix.is_empty() {
            break;
        }
        resolve(spec, first, records, &fix)?;
        let active = around(spec, first, records.len(), &fix);
        if !active.is_empty() {
            let s = sweep_f64(spec, first, records, Some(active));
            stats.sweep.sweeps += s.sweeps;
            stats.sweep.improved += s.improved;
            stats.sweep.replacements += s.replacements;
        }
        if round + 1 == SUSPECT_ROUNDS {
            break;
        }
        fix = suspect_nodes(spec, first, records);
        stats.suspects += fix.len() as u64;
    }
    Ok(stats)
}

/// Solve the nodes `which` (indices into `records`) exactly.
fn resolve(spec: &GridSpec, first: u64, records: &mut [NodeRecord], which: &[usize]) -> Result<()> {
    let fixed: omnisynth::Result<Vec<NodeRecord>> =
        which.par_iter().map(|&r| node_kernel(spec, first + r as u64)).collect();
    for (&r, rec) in which.iter().zip(fixed?) {
        records[r] = rec;
    }
    Ok(())
}

/// The nodes `which` and their face neighbours in the range.
fn around(spec: &GridSpec, first: u64, len: usize, which: &[usize]) -> Vec<usize> {
    let mut v: Vec<usize> = crate::kernels::host::next_active(spec, first, len, which)
        .into_iter()
        .map(|l| l as usize)
        .chain(which.iter().copied())
        .collect();
    v.sort_unstable();
    v.dedup();
    v
}
