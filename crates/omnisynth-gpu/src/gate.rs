//! After the kernels: the CPU stage of a GPU build.
//!
//! A record the kernels wrote is a claim: "this extremal (or this walk)
//! reaches the node's goal in this time". In a normal build the CPU checks
//! every claim cheaply, in f64, and re-solves only what the kernels could
//! not settle ([`check`]):
//!
//! * **the f64 path** — the kernels met the exact solver's tolerances, so
//!   their records are final: a roll or shuffle record's stored
//!   `(θ0, y0, T)` is re-integrated once ([`endpoint_of`]) and must end
//!   within [`MISS_F64`] of the goal (the f32 rounding of the stored
//!   parameters, times the map's gain; a record beyond it gets one f64
//!   Newton step and passes when that lands on the stored time); a tangent
//!   record's start line is put back on its walk (one Newton step on the
//!   walk's offset equation from the stored start) and the walk's time
//!   there must be the stored time to [`TIME_ULPS_F64`] f32 ulps, with a
//!   dwell that is not negative;
//! * **the f32 path** — up to [`CORRECT_STEPS`] undamped f64 Newton steps
//!   from the stored f32 parameters to the exact solver's tolerance (the
//!   re-integrations of the check), and the record is replaced by the
//!   corrected one (time, line, and the family of the corrected line),
//!   provided the time moved by at most [`GATE_TOL`] (the f32 rounding of
//!   the stored parameters alone can make the f32 extremal miss the goal by
//!   1e-3 where the map is steep, gains of a few hundred; Newton recovers
//!   those in three steps); a tangent record's walk is solved to the exact
//!   tolerance from its stored start and its time stored likewise.
//!
//! Records the kernels flagged [`TIE`] — a candidate of another family came
//! within the path's `TIE_BAND` of the winner, and the exact solver's
//! choice between near-equal candidates is by its tie window, then order
//! and segment count — come with the tying candidate: on the f32 path both
//! are solved in f64 and the faster kept when they differ by more than
//! [`TIE_DECIDE`]; on the f64 path (whose band is the exact solver's tie
//! window) and when too close, the node is re-solved. Nodes the kernels
//! flagged [`INCOMPLETE`] (no candidate, or word candidates dropped that
//! could have won) and records that fail the check are re-solved too: on
//! the f32 path first by the f64 twins (the f64 kernels on the CPU, which
//! settle most of them in a millisecond), then by the exact solver
//! ([`node_kernel`]); the f64 sweep ([`sweep_f64`]) runs over the neighbours
//! of those that became faster.
//!
//! `--verify` builds also run the exact CPU builder's full consistency pass
//! ([`gate_and_sweep`]): every record polished in f64 ([`polish_candidate`])
//! — its time may rise by at most [`GATE_TOL`] — or re-solved, the f64
//! neighbour sweep over the whole range, and nodes that still break the
//! triangle inequality against a neighbour ([`suspect_nodes`]) re-solved
//! exactly and swept from, at most [`SUSPECT_ROUNDS`] times.

use crate::error::Result;
use crate::kernels::{ACCEPT, INCOMPLETE, TIE};
use crate::Precision;
use omnisynth::internal::model::{goal_size, wrap_angle, Pose};
use omnisynth::internal::solver::extremal::{
    endpoint_and_jacobian, endpoint_of, lambda0, LAMBDA_TANGENT,
};
use omnisynth::internal::solver::tangent::graph::walk_interior;
use omnisynth::internal::solver::tangent::{arcs, walk_of_id, Arc, DWELL_SPEED};
use omnisynth::internal::symmetry::Sym;
use omnisynth::internal::table::build::{
    node_kernel, polish_candidate, same_basin, suspect_nodes, sweep_f64, SweepStats, SWEEP_GAIN,
};
use omnisynth::internal::table::grid::GridSpec;
use omnisynth::internal::table::record::NodeRecord;
use omnisynth::Family;
use rayon::prelude::*;
use std::f64::consts::{FRAC_PI_3, TAU};

/// The f32 rounding of an integrated extremal's end (≤ 24 pieces of ≈ 40
/// dependent operations on magnitudes ≤ 16, accumulated as a random walk:
/// `√(24·40) · 2⁻²⁴ · 16 ≈ 3e-5`; see `tests/gpu_parity.rs`).
pub const ENDPOINT_ROUNDING: f32 = 3.0e-5;
/// Largest f64 distance (position plus heading) from the goal of the end of a
/// stored f32 extremal that the f32 path accepts: the f32 Newton's acceptance
/// residual [`ACCEPT`] (a Euclidean norm, so at most `√2` times that in the
/// position-plus-heading distance) plus twice the endpoint rounding (the
/// kernel's integration and the rounding of the stored `θ0, y0, T`, whose
/// derivatives are of the same size).
pub const MISS_BOUND: f64 = 1.5 * ACCEPT as f64 + 2.0 * ENDPOINT_ROUNDING as f64;
/// Largest excess of the corrected (or polished) f64 time over the f32 time
/// accepted: the f32 extremal ends within [`MISS_BOUND`] of the goal, and the
/// optimal time is 1-Lipschitz in position plus heading (the triangle
/// inequality of [`suspect_nodes`]), so an honest f32 time is at most that
/// much below the exact time of its basin; twice that, for the rounding of
/// the comparison itself.
pub const GATE_TOL: f64 = 2.0 * MISS_BOUND;
/// Largest distance from the goal of the re-integrated end of a record of
/// the f64 path: the f32 rounding of its stored parameters (half an ulp of
/// values up to 16, `4.8e-7`) times a gain of the map `(θ0, y0, T) → goal`
/// of up to 40. A record beyond it is not wrong yet: it gets one Newton step.
pub const MISS_F64: f64 = 2.0e-5;
/// A record's time agrees with the time the check finds for its extremal or
/// walk when they differ by at most this many f32 ulps (the f64 path: the
/// stored time is the f32 rounding of the kernels' f64 time).
pub const TIME_ULPS_F64: f64 = 2.0;
/// Most undamped f64 Newton steps of a check (they start within the f32
/// rounding of the solution: one or two suffice).
pub const CORRECT_STEPS: usize = 4;
/// A Newton step of a check shorter than this (in each of `θ0`, `y0`, `T`)
/// ends the correction: the error after it is of the order of its square
/// times the map's curvature, below 1e-11.
pub const STEP_DONE: f64 = 1e-6;
/// A corrected extremal ends within this fraction of the goal's size (the
/// exact solver's acceptance, [`omnisynth::internal::solver::newton::ACCEPT_REL`]).
pub const CORRECT_ACCEPT: f64 = omnisynth::internal::solver::newton::ACCEPT_REL;
/// Absolute floor of [`CORRECT_ACCEPT`] (its `ACCEPT_FLOOR`).
pub const CORRECT_FLOOR: f64 = omnisynth::internal::solver::newton::ACCEPT_FLOOR;
/// A tangent walk's offset residual is solved to this (relative to the
/// goal's size at most 1, plus its position's extent), as the exact walk
/// search's `ROOT_TOL`.
pub const WALK_ROOT_TOL: f64 = 1e-9;
/// A stored start progress this far outside its arc (rounding) is clamped.
pub const PROGRESS_SLACK: f64 = 1e-5;
/// Step of the offset residual's difference quotient.
pub const WALK_STEP: f64 = 1e-7;
/// Two candidates of a tie whose f64 times differ by at most this
/// (relative to `1 + T`) are too close to decide: the f64 Newton's own
/// residual (`ACCEPT_REL`, 1e-10 of the goal's size) moves a time that much.
pub const TIE_DECIDE: f64 = 1e-9;
/// Rounds of "re-solve the suspects exactly, sweep from them" (`--verify`).
pub const SUSPECT_ROUNDS: u32 = 4;

/// What the CPU stage of a normal build did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CheckStats {
    /// Records checked (every record the kernels wrote but the flagged ones).
    pub checked: u64,
    /// Records replaced by their f64 correction (the f32 path).
    pub corrected: u64,
    /// Ties between families ([`TIE`]) decided here: both candidates solved
    /// in f64, the faster kept (the f32 path).
    pub ties: u64,
    /// Nodes the kernels flagged [`INCOMPLETE`], or ties too close to
    /// decide (re-solved).
    pub incomplete: u64,
    /// Records that failed the check (re-solved).
    pub failed: u64,
    /// Of the re-solved nodes, those the f64 twins settled (the f32 path);
    /// the others were re-solved by the exact solver.
    pub twin: u64,
    /// The f64 sweep from the re-solved nodes.
    pub sweep: SweepStats,
}

impl CheckStats {
    /// Nodes re-solved by the exact solver.
    #[must_use]
    pub fn resolved(&self) -> u64 {
        self.incomplete + self.failed
    }

    /// Add another grid's stage (see [`SweepStats::add`]).
    pub fn add(&mut self, o: &CheckStats) {
        self.checked += o.checked;
        self.corrected += o.corrected;
        self.ties += o.ties;
        self.twin += o.twin;
        self.incomplete += o.incomplete;
        self.failed += o.failed;
        self.sweep.add(&o.sweep);
    }
}

/// The check's verdict on one record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Verdict {
    /// The record holds as it is.
    Pass,
    /// The record holds, corrected to this one.
    Corrected(NodeRecord),
    /// The record does not hold: re-solve the node.
    Fail,
}

/// The check of one record `rec` at `goal` on `precision` (see the module
/// docs).
#[must_use]
pub fn check_record(goal: &Pose, rec: &NodeRecord, precision: Precision) -> Verdict {
    let t = rec.time as f64;
    if !t.is_finite() || rec.label & omnisynth::internal::table::record::LABEL_RESERVED_MASK != 0 {
        return Verdict::Fail;
    }
    match rec.family() {
        Some(Family::Spin) => {
            let g = goal.wrapped();
            let spin = g.x.hypot(g.y) <= 1e-9 && (t - g.theta.abs()).abs() <= 1e-6 * (1.0 + t);
            if spin {
                Verdict::Pass
            } else {
                Verdict::Fail
            }
        }
        Some(Family::Tangent) => check_tangent(goal, rec, precision),
        Some(Family::Roll | Family::Shuffle) => check_generic(goal, rec, precision),
        None => Verdict::Fail,
    }
}

/// `a x = b` (Cramer's rule, the f64 kernels' own); `None` when singular
/// or not finite.
fn solve3(a: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let (x, ok) = crate::kernels64::refine::solve3(a, b);
    ok.then_some(x)
}

/// The extremal `z = (θ0, y0, T)` corrected towards `goal` by undamped f64
/// Newton steps, until it ends within the exact solver's acceptance, or
/// until a step is shorter than [`STEP_DONE`] (Newton converges
/// quadratically from the f32 rounding of a solution: the next residual is
/// of the order of that step squared, far below the acceptance, and need
/// not be integrated again).
fn newton_correct(mut z: [f64; 3], goal: &Pose) -> Option<[f64; 3]> {
    let accept = (CORRECT_ACCEPT * goal_size(goal)).max(CORRECT_FLOOR);
    for _ in 0..=CORRECT_STEPS {
        let (e, jac) = endpoint_and_jacobian(z[0], z[1], z[2])?;
        let r = [e.x - goal.x, e.y - goal.y, wrap_angle(e.theta - goal.theta)];
        if (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt() < accept {
            return Some(z);
        }
        let d = solve3(jac, [-r[0], -r[1], -r[2]])?;
        for k in 0..3 {
            z[k] += d[k];
        }
        if !(z[2] >= 0.0) {
            return None;
        }
        if d[0].abs().max(d[1].abs()).max(d[2].abs()) <= STEP_DONE {
            return Some(z);
        }
    }
    None
}

/// An f32 ulp of `t`.
fn ulp32(t: f64) -> f64 {
    f64::from(f32::EPSILON) * t.abs().max(f64::from(f32::MIN_POSITIVE))
}

/// The extremal of a roll or shuffle record corrected to the exact
/// solver's tolerance by f64 Newton steps: its f64 time and record (the
/// family of the corrected line).
fn claim_generic(goal: &Pose, rec: &NodeRecord) -> Option<(f64, NodeRecord)> {
    let z = [rec.theta0 as f64, rec.y0 as f64, rec.time as f64];
    let c = newton_correct(z, goal)?;
    if c[1].abs() > 2.0 {
        return None;
    }
    let family = if lambda0(c[1], c[0]) > LAMBDA_TANGENT { Family::Roll } else { Family::Shuffle };
    let r = NodeRecord::new(c[2] as f32, family, rec.reversed(), 0, c[0] as f32, c[1] as f32);
    Some((c[2], r))
}

/// [`check_record`] of a roll or shuffle record.
fn check_generic(goal: &Pose, rec: &NodeRecord, precision: Precision) -> Verdict {
    let goal = goal.wrapped();
    let t = rec.time as f64;
    match precision {
        Precision::F64 => {
            let Some(end) = endpoint_of(rec.theta0 as f64, rec.y0 as f64, t) else {
                return Verdict::Fail;
            };
            if end.distance(&goal) <= MISS_F64 {
                return Verdict::Pass;
            }
            match claim_generic(&goal, rec) {
                Some((c, _)) if (c - t).abs() <= TIME_ULPS_F64 * ulp32(t) => Verdict::Pass,
                _ => Verdict::Fail,
            }
        }
        Precision::F32 => match claim_generic(&goal, rec) {
            Some((c, r)) if c <= t + GATE_TOL => Verdict::Corrected(r),
            _ => Verdict::Fail,
        },
    }
}

/// One walk at one goal: its fixed terms and the residual, dwell and time
/// of its root at a start progress.
struct WalkAt<'a> {
    first: &'a Arc,
    last: &'a Arc,
    interior_t: f64,
    x_last_node: f64,
    a: f64,
    b: f64,
    c: Pose,
}

impl WalkAt<'_> {
    /// `(offset residual, dwell, time, start line)` at start progress `u0`.
    fn at(&self, u0: f64) -> (f64, f64, f64, (f64, f64)) {
        let w1 = (self.a + self.b * u0).clamp(0.0, FRAC_PI_3);
        let (s, st, ct) = self.first.state_at(u0);
        let e = self.last.pose_at(w1);
        let c = &self.c;
        let f = e.y - s.y - (c.x * st + c.y * ct);
        let along = c.x * ct - c.y * st;
        let dwell = ((self.x_last_node + e.x) - s.x - along) / DWELL_SPEED;
        let t_arcs =
            (self.first.time() - self.first.time_at(u0)) + self.interior_t + self.last.time_at(w1);
        (f, dwell, t_arcs + dwell.max(0.0), (s.theta, s.y))
    }
}

/// The walk of a tangent record, from its stored start, solved by Newton on
/// the offset equation in f64: its f64 time and record.
fn claim_tangent(goal: &Pose, rec: &NodeRecord) -> Option<(f64, NodeRecord)> {
    let walk = walk_of_id(rec.aux())?;
    let (heading, interior_t, interior_x) = walk_interior(&walk);
    let len = walk.len();
    let a = arcs();
    let (sym, c) = Sym::canonicalize(&goal.wrapped());
    let (th, _) = sym.apply_line(rec.theta0 as f64, rec.y0 as f64);
    let first = &a[walk[0]];
    let last = &a[walk[len - 1]];
    let (d0, dn) = (first.dir as f64, last.dir as f64);
    let mut u0 = d0 * (th - first.from as f64 * FRAC_PI_3);
    u0 -= TAU * (u0 / TAU).round();
    if !(-PROGRESS_SLACK..=FRAC_PI_3 + PROGRESS_SLACK).contains(&u0) {
        return None;
    }
    let u0 = u0.clamp(0.0, FRAC_PI_3);
    let size = goal_size(&c);
    let root_tol = WALK_ROOT_TOL * (size.min(1.0) + c.x.abs() + c.y.abs()) + 4e-15;
    let dwell_tol = 1e-12 * size.min(1.0) + 4e-15;
    // The heading equation's turn count m: the one that puts the end
    // progress on the last arc.
    let mut best: Option<(f64, f64, f64, (f64, f64))> = None;
    for m in -2..=2 {
        let target = c.theta + TAU * m as f64 - heading;
        let walk_at = WalkAt {
            first,
            last,
            interior_t,
            x_last_node: first.delta_x() + interior_x,
            a: dn * target,
            b: dn * d0,
            c,
        };
        let w1 = walk_at.a + walk_at.b * u0;
        if !(-PROGRESS_SLACK..=FRAC_PI_3 + PROGRESS_SLACK).contains(&w1) {
            continue;
        }
        // Newton on the offset residual from the stored start.
        let mut u = u0;
        let mut r = walk_at.at(u);
        for _ in 0..CORRECT_STEPS {
            if r.0.abs() <= root_tol {
                break;
            }
            // A one-sided difference quotient, away from the nearer end.
            let h = if u + WALK_STEP <= FRAC_PI_3 { WALK_STEP } else { -WALK_STEP };
            let slope = (walk_at.at(u + h).0 - r.0) / h;
            if !(slope.abs() > 0.0) {
                break;
            }
            u = (u - r.0 / slope).clamp(0.0, FRAC_PI_3);
            r = walk_at.at(u);
        }
        if r.0.abs() <= root_tol && r.1 >= -dwell_tol && best.is_none_or(|b| r.2 < b.2) {
            best = Some(r);
        }
    }
    let (_, _, time, line) = best?;
    let (t0, y0) = sym.inverse().apply_line(line.0, line.1);
    let r = NodeRecord::new(time as f32, Family::Tangent, false, rec.aux(), t0 as f32, y0 as f32);
    Some((time, r))
}

/// [`check_record`] of a tangent record.
fn check_tangent(goal: &Pose, rec: &NodeRecord, precision: Precision) -> Verdict {
    let stored = rec.time as f64;
    let Some((time, r)) = claim_tangent(goal, rec) else { return Verdict::Fail };
    match precision {
        Precision::F64 if (time - stored).abs() <= TIME_ULPS_F64 * ulp32(stored) => Verdict::Pass,
        Precision::F32 if (time - stored).abs() <= GATE_TOL => Verdict::Corrected(r),
        _ => Verdict::Fail,
    }
}

/// A record's claim solved in f64 ([`claim_generic`], [`claim_tangent`];
/// a spin's time is its own): the f64 time and the record.
fn claim(goal: &Pose, rec: &NodeRecord) -> Option<(f64, NodeRecord)> {
    match rec.family()? {
        Family::Spin => match check_record(goal, rec, Precision::F64) {
            Verdict::Pass => Some((rec.time as f64, *rec)),
            _ => None,
        },
        Family::Tangent => claim_tangent(goal, rec),
        Family::Roll | Family::Shuffle => claim_generic(&goal.wrapped(), rec),
    }
}

/// The check's outcome at one node.
enum Outcome {
    /// The record holds as it is.
    Keep,
    /// The record holds, corrected to this one.
    Correct(NodeRecord),
    /// A tie between families decided in f64: this record.
    Decided(NodeRecord),
    /// Flagged by the kernels (or a tie too close to decide): re-solve.
    Flagged,
    /// The record failed the check: re-solve.
    Failed,
}

/// The outcome of the record `rec` (with the tying candidate `alt`) at
/// `goal` on `precision`.
fn outcome(
    goal: &Pose,
    rec: &NodeRecord,
    alt: Option<&NodeRecord>,
    precision: Precision,
) -> Outcome {
    if rec.label & INCOMPLETE != 0 {
        return Outcome::Flagged;
    }
    if rec.label & TIE != 0 {
        // On the f64 path the kernels' f64 times put the two within the
        // exact solver's tie window, where it decides by order and segment
        // count; on the f32 path both are solved in f64 here first.
        let (Precision::F32, Some(alt)) = (precision, alt) else { return Outcome::Flagged };
        let own = NodeRecord { label: rec.label & !TIE, ..*rec };
        let (Some((t1, r1)), Some((t2, r2))) = (claim(goal, &own), claim(goal, alt)) else {
            return Outcome::Flagged;
        };
        if (t1 - t2).abs() <= TIE_DECIDE * (1.0 + t1.min(t2)) {
            return Outcome::Flagged;
        }
        return Outcome::Decided(if t1 < t2 { r1 } else { r2 });
    }
    match check_record(goal, rec, precision) {
        Verdict::Pass => Outcome::Keep,
        Verdict::Corrected(r) => Outcome::Correct(r),
        Verdict::Fail => Outcome::Failed,
    }
}

/// The CPU stage of a normal build over `records` (nodes `first..` of
/// `spec`, from the kernels of `precision`, with `alts` the tying
/// candidates of the records flagged [`TIE`], or empty): check every
/// record, apply the corrections, decide the ties, re-solve the flagged
/// and failed nodes (on the f32 path first by the f64 twins, exactly where
/// those cannot settle them either) and sweep in f64 from the ones that
/// became faster (see the module docs).
pub fn check(
    spec: &GridSpec,
    first: u64,
    records: &mut [NodeRecord],
    alts: &[NodeRecord],
    precision: Precision,
) -> Result<CheckStats> {
    let outcomes: Vec<Outcome> = records
        .par_iter()
        .enumerate()
        .map(|(r, rec)| outcome(&spec.node_pose(first + r as u64), rec, alts.get(r), precision))
        .collect();
    let mut stats = CheckStats::default();
    let mut fix = Vec::new();
    for (r, o) in outcomes.into_iter().enumerate() {
        match o {
            Outcome::Keep => stats.checked += 1,
            Outcome::Correct(rec) => {
                stats.checked += 1;
                stats.corrected += 1;
                records[r] = rec;
            }
            Outcome::Decided(rec) => {
                stats.ties += 1;
                records[r] = rec;
            }
            Outcome::Flagged => {
                stats.incomplete += 1;
                fix.push(r);
            }
            Outcome::Failed => {
                stats.checked += 1;
                stats.failed += 1;
                fix.push(r);
            }
        }
    }
    if !fix.is_empty() {
        let before: Vec<NodeRecord> = fix.iter().map(|&r| records[r]).collect();
        if precision == Precision::F32 {
            stats.twin = resolve_by_twin(spec, first, records, &mut fix);
        }
        resolve(spec, first, records, &fix)?;
        // Only a node made faster has a basin to carry; on the f32 path one
        // whose re-solve kept the kernels' basin carries nothing the device
        // sweeps did not (its time only lost the f32 kernels' error).
        let faster: Vec<usize> = fix
            .iter()
            .zip(&before)
            .filter(|&(&r, old_rec)| {
                let (old, new) = (old_rec.time as f64, records[r].time as f64);
                let kept = NodeRecord { label: old_rec.label & !(INCOMPLETE | TIE), ..*old_rec };
                !(new >= old - SWEEP_GAIN * (1.0 + old.abs()))
                    && (precision != Precision::F32 || !same_basin(&kept, &records[r]))
            })
            .map(|(&r, _)| r)
            .collect();
        let active = crate::kernels::host::next_active(spec, first, records.len(), &faster);
        let active: Vec<usize> = active.into_iter().map(|l| l as usize).collect();
        if !active.is_empty() {
            stats.sweep = sweep_f64(spec, first, records, Some(active));
        }
    }
    Ok(stats)
}

/// Re-solve the nodes `fix` (indices into `records`) by the f64 twins
/// ([`crate::kernels64::node_twin`]: the f64 kernels on the CPU), keeping
/// the records they settle (no flag, and their f64 check passes): `fix`
/// keeps the others, for the exact solver. How many were settled.
fn resolve_by_twin(
    spec: &GridSpec,
    first: u64,
    records: &mut [NodeRecord],
    fix: &mut Vec<usize>,
) -> u64 {
    use crate::kernels64::{layout, node_twin};
    let arcs = layout::ArcTable::global();
    let atlas = layout::AtlasTables::global();
    let view = atlas.view();
    let settled: Vec<Option<NodeRecord>> = fix
        .par_iter()
        .map(|&r| {
            let i = first + r as u64;
            let p = layout::GridParams::for_range(spec, i..i + 1, 0);
            let (rec, _) = node_twin(&p, arcs, &view, 0);
            let clean = rec.label & (INCOMPLETE | TIE) == 0;
            let holds =
                matches!(check_record(&spec.node_pose(i), &rec, Precision::F64), Verdict::Pass);
            (clean && holds).then_some(rec)
        })
        .collect();
    let mut n = 0;
    let mut left = Vec::new();
    for (&r, s) in fix.iter().zip(settled) {
        match s {
            Some(rec) => {
                records[r] = rec;
                n += 1;
            }
            None => left.push(r),
        }
    }
    *fix = left;
    n
}

/// What the `--verify` pass did to a GPU (or twin) table.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GateStats {
    /// Records that passed the gate (replaced by their polished f64 record).
    pub passed: u64,
    /// Records that failed it (re-solved exactly).
    pub failed: u64,
    /// Records still flagged [`INCOMPLETE`] (re-solved exactly; none after
    /// [`check`]).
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

/// The `--verify` gate's verdict on one record at `goal`: the polished
/// record, or `None` (re-solve).
#[must_use]
pub fn gate_record(goal: &Pose, rec: &NodeRecord) -> Option<NodeRecord> {
    let rec = &NodeRecord { label: rec.label & !(INCOMPLETE | TIE), ..*rec };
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

/// The `--verify` pass: gate every record (nodes `first..` of `spec`),
/// re-solve the failures exactly, sweep in f64 from them and re-solve the
/// suspects (see the module docs).
pub fn gate_and_sweep(
    spec: &GridSpec,
    first: u64,
    records: &mut [NodeRecord],
) -> Result<GateStats> {
    let verdicts: Vec<Option<NodeRecord>> = records
        .par_iter()
        .enumerate()
        .map(|(r, rec)| {
            if rec.label & INCOMPLETE != 0 {
                return None;
            }
            gate_record(&spec.node_pose(first + r as u64), rec)
        })
        .collect();
    let mut stats = GateStats::default();
    let mut failed = Vec::new();
    let mut words = Vec::new();
    for (r, v) in verdicts.into_iter().enumerate() {
        if records[r].label & INCOMPLETE != 0 {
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
