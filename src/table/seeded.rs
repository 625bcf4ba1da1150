//! The table-seeded exact re-solve behind [`Table::solve`](super::Table::solve).
//!
//! A query is folded and located in the main grid. A table with cell
//! candidate sets (the `cells` section, docs/MATH.md §10.1) solves the
//! cell's candidates where its set is complete and takes the best
//! ([`solve_candidates`]: each walk by the certified one-walk solve, each
//! roll or shuffle basin by damped Newton refines from its corners'
//! interpolated `(θ0, y0, T)` or its stored seed, everywhere in the cell;
//! a corner basin, or a stored seed in its own boxes, whose refines fail or
//! leave it, and whose Lipschitz floor is below the answer, is refined in
//! its word's durations: taken to be absent where that fails too, and
//! sending the goal to the full solver where a word ties the answer).
//! Elsewhere, and
//! without the section, as before: where the cell's eight
//! corners agree on one candidate (all tangent with one walk id; all roll
//! with lines within [`SEEDED_ROLL_AGREE`] of the nearest corner's; all
//! shuffle with lines and times within [`SEEDED_AGREE`]), that candidate is
//! re-solved exactly: a walk by the certified one-walk solve
//! ([`solve_walk_certified`](crate::solver::tangent::certified::solve_walk_certified);
//! when it is unsure, by [`tangent::solve_walk_id`]), a roll or shuffle by a
//! damped Newton refine from the corners' interpolated `(θ0, y0, T)`.
//! Elsewhere, and when the answer is slower than the interpolated cost by
//! more than [`SEEDED_ACCEPT_REL`], the caller runs the full solver. The
//! argument, and what is proved and what measured, is in docs/MATH.md §10;
//! the rejected alternatives are in docs/design-notes.md.

use super::cells::{mask_of, Candidate, CellSet, CellSets};
use super::grid::{fold, Cell, GridSpec, Locator};
use super::normaliser::{node_ratio, normaliser};
use super::record::NodeRecord;
use crate::model::{wrap_angle, Pose};
use crate::solver::newton::{self, Close};
use crate::solver::solve;
use crate::solver::tangent::certified::{certify_walk, Certified, WalkRoot};
use crate::solver::tangent::{self};
use crate::solver::words;
use crate::trajectory::{Family, Trajectory};

/// Goals nearer the start than this are left to the full solver by
/// [`Table::solve`](super::Table::solve) (its spin and short-word cases).
pub const SEEDED_MIN_RADIUS: f64 = 1e-9;

/// Newton iterations for a roll/shuffle seed interpolated from the corners.
pub const SEEDED_MAX_ITER: usize = 20;

/// Levenberg–Marquardt damping at the start of a roll/shuffle refinement
/// from the corners' interpolated `(θ0, y0, T)`: smaller than the solver's
/// [`newton::LM_MU0`], since these seeds start close (measured:
/// docs/design-notes.md).
pub const SEEDED_LM_MU0: f64 = 1e-6;

/// Shuffle corners agree (share one basin) when their stored `θ0`, `y0`
/// and `T` are all within this of the nearest corner's. The time test
/// matters: two shuffle basins can have switching lines within 0.01 of each
/// other (a regression goal in `tests/table_lookup.rs`: refining from the
/// nearest corner of a cell whose times differ by more than this lands in a
/// basin 5.4e-5 slower than the optimum).
pub const SEEDED_AGREE: f64 = 0.1;

/// Roll corners agree when their stored `θ0` and `y0` are within this of
/// the nearest corner's; times are not compared (in one smooth roll basin
/// they differ by 0.1–0.25). It is half of the 0.4 below which refining
/// from the nearest corner was never slower than the full solver
/// (docs/MATH.md §10, docs/design-notes.md).
pub const SEEDED_ROLL_AGREE: f64 = 0.2;

/// A seeded answer slower than the interpolated cost by more than this
/// fraction is taken to be in the wrong basin (the full solver is used).
pub const SEEDED_ACCEPT_REL: f64 = 0.05;

/// Corner weights below this count as this in [`masked_seed`] (so that a
/// query on the far face of the corners of a mask still gets their mean).
const MIN_MASK_WEIGHT: f64 = 1e-9;

/// The `(θ0, y0, T)` of the corners in `mask` (bit `n` for corner `n`),
/// interpolated at the query with their trilinear weights renormalised,
/// each `θ0` unwrapped next to the heaviest one's: the seed of a basin held
/// by those corners, and of the walk search's Newton iteration (its `θ0`).
/// `None` for an empty mask.
fn masked_seed(corner: &[NodeRecord; 8], weights: &[f64; 8], mask: u8) -> Option<(f64, f64, f64)> {
    let mut r: Option<(usize, f64)> = None;
    for (n, w) in weights.iter().enumerate() {
        if mask >> n & 1 == 1 && r.is_none_or(|(_, b)| *w > b) {
            r = Some((n, *w));
        }
    }
    let r = corner[r?.0];
    let (t0, y0, time) = (r.theta0 as f64, r.y0 as f64, r.time as f64);
    let (mut sw, mut dt0, mut dy0, mut dtime) = (0.0, 0.0, 0.0, 0.0);
    for (n, (o, w)) in corner.iter().zip(weights).enumerate() {
        if mask >> n & 1 == 1 {
            let w = w.max(MIN_MASK_WEIGHT);
            sw += w;
            dt0 += w * wrap_angle(o.theta0 as f64 - t0);
            dy0 += w * (o.y0 as f64 - y0);
            dtime += w * (o.time as f64 - time);
        }
    }
    Some((t0 + dt0 / sw, y0 + dy0 / sw, time + dtime / sw))
}

/// Newton iterations of a basin's second refine (with the solver's damping) and of
/// each corner's refine after it: seeds that converge take three to five, and
/// those that do not should cost little (they are most of a mixed cell's
/// time).
pub const SEEDED_RETRY_ITER: usize = 8;

/// An extremal's `(θ0, y0, T)`: a basin's seed.
type Line = (f64, f64, f64);

/// The best answer of a set's candidates so far: a walk root (its
/// trajectory built only if it wins) or a refined extremal.
enum Best {
    Walk(WalkRoot),
    Generic(Trajectory),
}

impl Best {
    fn time(&self) -> f64 {
        match self {
            Best::Walk(r) => r.time(),
            Best::Generic(t) => t.time(),
        }
    }
}

/// A refined basin whose switching line ends farther than this (in `θ0`
/// or in `y0`) from its seed's has left the seed's basin: a damped Newton
/// step from a seed near a fold of the line-to-goal map can cross into a
/// neighbouring basin (measured: the misses of docs/MATH.md §10.1 moved by
/// 0.1–0.5, the refines that stayed in their basin by under 0.05).
pub const SEEDED_OFF_BASIN: f64 = 0.08;

/// Relative slack of a basin's time floor (`BasinFloors`) for the f32
/// rounding of the stored times (2^-24 relative) and of the distances.
pub const FLOOR_SLACK_REL: f64 = 1e-6;

/// Lower bounds on a basin's time at the goal from where its time is known,
/// by the Lipschitz bound along a branch (docs/MATH.md §10.1: an extremal's
/// time moves by at most `|Δp| + |Δθ|` as the goal moves on one branch).
struct BasinFloors {
    /// `|Δp| + |Δθ|` from the goal to each corner.
    to_corner: [f64; 8],
    /// The largest `|Δp| + |Δθ|` from the goal to a point of its cell.
    to_cell: f64,
}

impl BasinFloors {
    /// The distances of the goal in cell `cc` of grid `spec`.
    fn new(spec: &GridSpec, cc: &CellCorners) -> BasinFloors {
        let c = &cc.cell;
        let (h, dt) = (spec.h(), spec.dtheta());
        let mut to_corner = [0.0; 8];
        for (n, d) in to_corner.iter_mut().enumerate() {
            let (ds, di, dj) = (n / 4, (n / 2) % 2, n % 2);
            let off = |f: f64, one: usize| if one == 1 { 1.0 - f } else { f };
            *d = h * off(c.fx, di).hypot(off(c.fy, dj)) + dt * off(c.ft, ds);
        }
        let far = |f: f64| f.max(1.0 - f);
        let to_cell = h * far(c.fx).hypot(far(c.fy)) + dt * far(c.ft);
        BasinFloors { to_corner, to_cell }
    }

    /// The floor of a basin held by the corners of `mask`: the least of
    /// their stored times less their distances.
    fn of_corners(&self, corner: &[NodeRecord; 8], mask: u8) -> f64 {
        let mut floor = f64::INFINITY;
        for (n, r) in corner.iter().enumerate() {
            if mask >> n & 1 == 1 {
                let t = r.time as f64;
                // A corner without a finite time (no answer) bounds nothing.
                if !t.is_finite() {
                    return f64::NEG_INFINITY;
                }
                floor = floor.min(t - FLOOR_SLACK_REL * (1.0 + t) - self.to_corner[n]);
            }
        }
        floor
    }

    /// The floor of a basin stored as a seed of time `t` found somewhere in
    /// the cell.
    fn of_seed(&self, t: f64) -> f64 {
        if t.is_finite() {
            t - FLOOR_SLACK_REL * (1.0 + t) - self.to_cell
        } else {
            f64::NEG_INFINITY
        }
    }
}

/// What refining one basin candidate gave.
enum Basin {
    /// A trajectory reaching the goal, the fastest of the basin's refines.
    Reached(Trajectory),
    /// Every refine that converged converged to no better than the time to
    /// beat (it cannot win).
    Slower,
    /// No refine converged, or the one that did left its basin without a
    /// better one: the basin's optimum is unknown here (for a corner basin,
    /// and a stored seed in its own boxes, the caller refines its word
    /// unless the basin cannot win); the fastest trajectory a refine found,
    /// if any (a genuine one, off its basin).
    Unsure(Option<Trajectory>),
}

/// True when trajectory `t`'s switching line is within [`SEEDED_OFF_BASIN`]
/// of `seed`'s `(θ0, y0)`.
fn stays_in_basin(t: &Trajectory, seed: (f64, f64, f64)) -> bool {
    t.line().is_some_and(|l| {
        wrap_angle(l.theta0 - seed.0).abs() <= SEEDED_OFF_BASIN
            && (l.y0 - seed.1).abs() <= SEEDED_OFF_BASIN
    })
}

/// Newton iterations of each word of `refine_basin_words` (from a seed's own word,
/// close to its solution: the solver's 30 cost about three times as much
/// on the words that fail, and converged no more of them on the bench's
/// goals).
pub const SEEDED_WORD_ITER: usize = 10;

/// An unsure basin's word that converges to within this fraction of the
/// best time sends the goal to the full solver: the extremals with one
/// switch more or fewer, or of the basins next to it, can be faster by
/// 1e-5 to 1e-4 relative there (measured: docs/MATH.md §10.1).
pub const WORD_TIE_REL: f64 = 1e-3;

/// The relative (and absolute) lengthening of a seed's extremal whose word
/// `refine_basin_words` also tries: a segment about to begin at its end.
pub const WORD_EXTEND: f64 = 0.03;

/// The extremal `seed = (θ0, y0, T)`'s word (its bang-bang segments)
/// refined in its durations to reach `c` ([`words::refine_word`]: the
/// switching points kept on one line, the result certified as an extremal),
/// where Newton in `(θ0, y0, T)` fails: a basin there can be far too thin
/// for it (docs/MATH.md §10.1). Tried as it is and lengthened by
/// [`WORD_EXTEND`] (a segment about to begin at the end); every word that
/// converges is offered to `found`. False when the seed's word is not one the word solve
/// takes (fewer than three segments, or more than [`words::MAX_WORD`]) or
/// the seed's own end is farther than `near` (`|Δp| + |Δθ|`) from `c`: then
/// nothing is known of the basin.
fn refine_basin_words(
    seed: (f64, f64, f64),
    c: &Pose,
    near: f64,
    mut found: impl FnMut(Trajectory),
) -> bool {
    let ext = (seed.0, seed.1, seed.2 * (1.0 + WORD_EXTEND) + WORD_EXTEND);
    for z in [seed, ext] {
        let t = newton::Solution { theta0: z.0, y0: z.1, t: z.2 }.trajectory();
        if z == seed {
            // The word must be one the word solve takes, and start next to
            // the goal: a seed whose own end lies farther than the cell's
            // size (a long extremal, whose end moves by whole radians as its
            // line moves by 0.01) says nothing of the basin here.
            let end = t.end_pose_from_identity();
            let off = (end.x - c.x).hypot(end.y - c.y) + wrap_angle(end.theta - c.theta).abs();
            if !(3..=words::MAX_WORD).contains(&t.segments.len()) || !(off <= near) {
                return false;
            }
        }
        if let Some(w) = words::refine_word_within(&t.segments, c, SEEDED_WORD_ITER) {
            found(w);
        }
    }
    true
}

/// A basin candidate refined towards `c` from `seed`, so that its answer is
/// the basin's own optimum or the caller knows it is not: with the small
/// damping first; then, where that failed or left the basin
/// ([`stays_in_basin`]), with the solver's damping [`newton::LM_MU0`] for
/// at most [`SEEDED_RETRY_ITER`] iterations; then,
/// for a shuffle basin held by several corners (`shuffle_mask`), from each
/// of those corners' own lines, nearest first (a shuffle's basins of
/// attraction are thin: a corner's own line can converge where a closer
/// interpolation does not). Refines give up on solutions no faster than
/// `beat`. A converged refine that left its basin is kept (it is a genuine
/// trajectory) but, with no refine inside the basin, the answer is
/// [`Basin::Unsure`].
fn refine_basin_surely(
    seed: (f64, f64, f64),
    c: &Pose,
    beat: f64,
    corner: &[NodeRecord; 8],
    cc: &CellCorners,
    shuffle_mask: u8,
) -> Basin {
    let mut found: Option<Trajectory> = None;
    let mut slower = false;
    // `None` for a failed refine, else whether it stayed in its basin (a
    // refine abandoned as slower counts as staying: it cannot win).
    let mut take = |r: Close, from: (f64, f64, f64), found: &mut Option<Trajectory>| match r {
        Close::Converged(t) => {
            let inside = stays_in_basin(&t, from);
            if found.as_ref().is_none_or(|f| t.time() < f.time()) {
                *found = Some(t);
            }
            Some(inside)
        }
        Close::Slower => {
            slower = true;
            Some(true)
        }
        Close::Failed => None,
    };
    let first = newton::refine_close_beating(seed, c, SEEDED_MAX_ITER, SEEDED_LM_MU0, beat);
    let mut done = take(first, seed, &mut found) == Some(true);
    if !done {
        // The solver's damping: where the small one failed or left the
        // basin, its answer, wherever it converges, is the basin's (the
        // two dampings' paths agree wherever the basin is wide).
        let b = found.as_ref().map_or(beat, |f| f.time().min(beat));
        let second = newton::refine_close_beating(seed, c, SEEDED_RETRY_ITER, newton::LM_MU0, b);
        done = take(second, seed, &mut found).is_some();
    }
    let mut left = shuffle_mask;
    while !done && left != 0 {
        let n = cc.nearest_in(left);
        left &= !(1 << n);
        let r = corner[n];
        let own = (r.theta0 as f64, r.y0 as f64, r.time as f64);
        let b = found.as_ref().map_or(beat, |f| f.time().min(beat));
        let again = newton::refine_close_beating(own, c, SEEDED_RETRY_ITER, newton::LM_MU0, b);
        done = take(again, own, &mut found).is_some();
    }
    match found {
        Some(t) if done => Basin::Reached(t),
        None if done && slower => Basin::Slower,
        found => Basin::Unsure(found),
    }
}

/// The box of a lattice of `lattice` samples per axis (at least 1) that a
/// goal at the cell fractions of `cell` lies in: `bx + r·(by + r·bθ)`, each
/// `⌊f·r⌋` clamped into `0..r` (the numbering of the seeds' box masks,
/// docs/format.md).
#[inline]
#[must_use]
pub fn box_of(cell: &Cell, lattice: u32) -> u32 {
    let r = lattice.max(1);
    let at = |f: f64| ((f * r as f64) as u32).min(r - 1);
    at(cell.fx) + r * (at(cell.fy) + r * at(cell.ft))
}

/// The fastest trajectory among `candidates` to the canonical goal `c` in
/// the cell of `cc` (its corners' records `corner`), or `None` when none
/// reaches it: each walk by `certify_walk` (by [`tangent::solve_walk_id`]
/// where that is unsure), seeded with the `θ0` of the corners on that walk
/// (of all corners if none is), each basin by a damped Newton refine from
/// its corners' interpolated `(θ0, y0, T)` (`masked_seed`) or its stored
/// seed, everywhere in the cell, those whose box mask holds the goal's box
/// of the set's lattice (`lattice` samples per axis, [`box_of`]) first.
/// A corner basin, or a stored seed whose box mask holds the goal's box,
/// that is unsure (`Basin::Unsure`) with its Lipschitz floor below the best
/// time is refined in its word's durations from its seed and its nearest
/// corner's line (`refine_basin_words`): where none of those converges
/// either, the basin is taken to be absent at `c` (a stored seed unsure
/// outside its boxes is not refined again); where one converges to within
/// [`WORD_TIE_REL`] of the best time, or no word could be tried (too long,
/// or a seed ending away from the cell), `None` (the full solver; the rules
/// are measured: docs/MATH.md §10.1).
/// Every answer is a genuine trajectory reaching `c`, so the best is the
/// optimum whenever the set holds the candidate optimal at `c` and its
/// refine finds it.
pub fn solve_candidates(
    spec: &GridSpec,
    c: &Pose,
    cc: &CellCorners,
    corner: &[NodeRecord; 8],
    candidates: impl Iterator<Item = Candidate> + Clone,
    lattice: u32,
) -> Option<Trajectory> {
    let here = 1u32 << box_of(&cc.cell, lattice);
    let mut best: Option<Best> = None;
    // The times of the words that converged for unsure basins.
    let mut word_times: Vec<f64> = Vec::new();
    let keep = |best: &mut Option<Best>, b: Best| {
        if best.as_ref().is_none_or(|o| b.time() < o.time()) {
            *best = Some(b);
        }
    };
    // The walks first (a certified walk costs well under a microsecond),
    // so that the basins' refines know the time to beat.
    for cand in candidates.clone() {
        let Candidate::Walk(id) = cand else { continue };
        let on_walk = mask_of(corner, |r| r.family() == Some(Family::Tangent) && r.aux() == id);
        let mask = if on_walk == 0 { 0xFF } else { on_walk };
        let seed = masked_seed(corner, &cc.weights, mask).map_or(0.0, |s| s.0);
        match certify_walk(c, id, seed) {
            Certified::Root(root) => keep(&mut best, Best::Walk(root)),
            Certified::NoRoot => {}
            Certified::Unsure => {
                if let Some(r) = tangent::solve_walk_id(c, id) {
                    keep(&mut best, Best::Generic(r.trajectory()));
                }
            }
        }
    }
    // The basins, everywhere in the cell: the box masks record where the
    // synthesis's lattice samples needed a basin, and a basin is optimal on
    // slivers between samples too (docs/MATH.md §10.1), so they only order
    // the work: the basins marked for the goal's box first (they are the
    // likely winners, and a better time to beat makes the others cheaper).
    let floors = BasinFloors::new(spec, cc);
    // Unsure basins that could win: their seeds, the nearest corner's own
    // line for a corner basin (the seed again for a stored one), and their
    // floors.
    let mut unsure: Vec<([Line; 2], f64)> = Vec::new();
    for pass_here in [true, false] {
        for cand in candidates.clone() {
            let (seed, origin, boxes, shuffle_mask, floor) = match cand {
                Candidate::Walk(_) => continue,
                Candidate::Corners { mask, boxes } => {
                    let Some(seed) = masked_seed(corner, &cc.weights, mask) else { continue };
                    let near = corner[cc.nearest_in(mask)];
                    let shuffle = near.family() == Some(Family::Shuffle);
                    let m = if shuffle && mask.count_ones() > 1 { mask } else { 0 };
                    let origin = (near.theta0 as f64, near.y0 as f64, near.time as f64);
                    (seed, origin, boxes, m, floors.of_corners(corner, mask))
                }
                Candidate::Seed { theta0, y0, time, boxes } => {
                    let seed = (theta0 as f64, y0 as f64, time as f64);
                    (seed, seed, boxes, 0, floors.of_seed(seed.2))
                }
            };
            if (boxes & here != 0) != pass_here {
                continue;
            }
            // Whether this basin's being unsure matters: a corner basin's,
            // and a stored seed's in its own boxes. A stored seed tried
            // outside its boxes, where its refines
            // mostly fail because the basin does not reach there, is only a
            // chance of a better answer ([measured]: docs/MATH.md §10.1).
            let may_be_unsure = matches!(cand, Candidate::Corners { .. }) || pass_here;
            let beat = best.as_ref().map_or(f64::INFINITY, Best::time);
            // The basin's time here is at least `floor` (the Lipschitz bound
            // from where its time is known): no refine can win.
            if floor >= beat {
                continue;
            }
            match refine_basin_surely(seed, c, beat, corner, cc, shuffle_mask) {
                Basin::Reached(t) => keep(&mut best, Best::Generic(t)),
                Basin::Slower => {}
                Basin::Unsure(found) => {
                    if may_be_unsure {
                        unsure.push(([seed, origin], floor));
                    }
                    if let Some(t) = found {
                        keep(&mut best, Best::Generic(t));
                    }
                }
            }
        }
    }
    // A basin whose optimum here is unknown matters only if it could beat
    // the answer. Its word (the seed's, and its nearest corner's) is
    // refined in its durations, where the basin can be too thin for Newton
    // in `(θ0, y0, T)`; what converges is a candidate, and a basin none of
    // whose words converge is taken to be absent here ([measured]:
    // docs/MATH.md §10.1).
    for (origins, floor) in unsure {
        if best.as_ref().is_none_or(|b| floor >= b.time()) {
            continue;
        }
        let from = if origins[1] == origins[0] { &origins[..1] } else { &origins[..] };
        let mut tried = false;
        for &o in from {
            tried |= refine_basin_words(o, c, floors.to_cell, |w| {
                word_times.push(w.time());
                keep(&mut best, Best::Generic(w));
            });
        }
        // A basin whose words the word solve does not take: unknown.
        if !tried {
            return None;
        }
    }
    let b = best?;
    // A word within a tie of the answer: its neighbours (a word with one
    // switch more or fewer, or another basin's) may be faster still (measured).
    if word_times.iter().any(|&w| w <= b.time() * (1.0 + WORD_TIE_REL)) {
        return None;
    }
    Some(match b {
        Best::Walk(r) => r.trajectory(),
        Best::Generic(t) => t,
    })
}

/// The corners' stored `(θ0, y0, T)`, interpolated trilinearly at the query
/// (each `θ0` unwrapped next to the nearest corner's `r`): the seed of the
/// walk's Newton iteration (its `θ0`) and of a roll or shuffle refinement.
fn interpolated_seed(
    corner: &[NodeRecord; 8],
    weights: &[f64; 8],
    r: NodeRecord,
) -> (f64, f64, f64) {
    let (t0, y0, time) = (r.theta0 as f64, r.y0 as f64, r.time as f64);
    let (mut dt0, mut dy0, mut dtime) = (0.0, 0.0, 0.0);
    for (o, w) in corner.iter().zip(weights) {
        dt0 += w * wrap_angle(o.theta0 as f64 - t0);
        dy0 += w * (o.y0 as f64 - y0);
        dtime += w * (o.time as f64 - time);
    }
    (t0 + dt0, y0 + dy0, time + dtime)
}

/// The eight corner nodes of a canonical goal's cell (record indices),
/// their trilinear weights, and the nearest corner (L1 distance in cell units).
#[derive(Clone, Copy, Debug)]
pub struct CellCorners {
    /// The located cell.
    pub cell: Cell,
    /// Record indices: slice `k` then `k1`, each `(i, j), (i, j+1), (i+1, j), (i+1, j+1)`.
    pub corners: [usize; 8],
    /// The corners' trilinear weights at the goal.
    pub weights: [f64; 8],
    /// The nearest corner's position in [`CellCorners::corners`].
    pub nearest_corner: usize,
}

impl CellCorners {
    /// The corners of canonical goal `c`'s cell in the main grid of `loc`.
    #[inline]
    #[must_use]
    pub fn of(loc: &Locator, c: &Pose) -> CellCorners {
        CellCorners::at(loc, &loc.locate(c.x, c.y, c.theta))
    }

    /// The corners of a located cell (its fractions give the weights).
    #[inline]
    #[must_use]
    pub fn at(loc: &Locator, cell: &Cell) -> CellCorners {
        let cell = *cell;
        let (b0, b1) = loc.bases(&cell);
        let sy = loc.stride_y();
        let mut out = CellCorners { cell, corners: [0; 8], weights: [0.0; 8], nearest_corner: 0 };
        let mut near_d = f64::INFINITY;
        let mut n = 0;
        for (base, dk) in [(b0, cell.ft), (b1, 1.0 - cell.ft)] {
            for (di, dx) in [(0, cell.fx), (1, 1.0 - cell.fx)] {
                for (dj, dy) in [(0, cell.fy), (sy, 1.0 - cell.fy)] {
                    out.corners[n] = base + di + dj;
                    out.weights[n] = (1.0 - dx) * (1.0 - dy) * (1.0 - dk);
                    if dx + dy + dk < near_d {
                        (out.nearest_corner, near_d) = (n, dx + dy + dk);
                    }
                    n += 1;
                }
            }
        }
        out
    }

    /// The position (in [`CellCorners::corners`]) of the corner of `mask`
    /// nearest the goal (L1 distance in cell units); 0 for an empty mask.
    #[must_use]
    pub fn nearest_in(&self, mask: u8) -> usize {
        let c = &self.cell;
        let dist = |n: usize| {
            let (ds, di, dj) = (n / 4, (n / 2) % 2, n % 2);
            let d = |f: f64, one: usize| if one == 1 { 1.0 - f } else { f };
            d(c.ft, ds) + d(c.fx, di) + d(c.fy, dj)
        };
        (0..8)
            .filter(|n| mask >> n & 1 == 1)
            .min_by(|&a, &b| dist(a).total_cmp(&dist(b)))
            .unwrap_or(0)
    }

    /// The record index of the nearest corner.
    #[inline]
    #[must_use]
    pub fn nearest(&self) -> usize {
        self.corners[self.nearest_corner]
    }

    /// The eight corners' records, in the order of [`CellCorners::corners`].
    ///
    /// All eight loads are issued before anything branches on their values:
    /// after other goals' full solves they miss the cache, and a load behind
    /// a mispredicted branch on an earlier miss waits for it (loading them
    /// one by one while checking agreement cost about 0.1–0.2 µs more per
    /// seeded goal in the per-goal bench).
    #[inline]
    #[must_use]
    pub fn load(&self, records: &[NodeRecord]) -> [NodeRecord; 8] {
        self.corners.map(|i| records[i])
    }

    /// The family all eight corners agree on, if they do: all tangent with
    /// one walk id, all roll with switching lines within
    /// [`SEEDED_ROLL_AGREE`] of the nearest corner's, or all shuffle with
    /// switching lines and times within [`SEEDED_AGREE`] of the nearest
    /// corner's.
    #[must_use]
    pub fn agreed_family(&self, records: &[NodeRecord]) -> Option<Family> {
        self.agreed_family_of(&self.load(records))
    }

    /// [`CellCorners::agreed_family`] of the corners' records ([`CellCorners::load`]).
    #[must_use]
    pub fn agreed_family_of(&self, corner: &[NodeRecord; 8]) -> Option<Family> {
        let r = corner[self.nearest_corner];
        let family = r.family()?;
        let agree = |o: &NodeRecord| {
            o.family() == Some(family)
                && match family {
                    Family::Tangent => o.aux() == r.aux(),
                    Family::Roll => {
                        wrap_angle((o.theta0 - r.theta0) as f64).abs() < SEEDED_ROLL_AGREE
                            && ((o.y0 - r.y0) as f64).abs() < SEEDED_ROLL_AGREE
                    }
                    _ => {
                        wrap_angle((o.theta0 - r.theta0) as f64).abs() < SEEDED_AGREE
                            && ((o.y0 - r.y0) as f64).abs() < SEEDED_AGREE
                            && ((o.time - r.time) as f64).abs() < SEEDED_AGREE
                    }
                }
        };
        corner.iter().all(agree).then_some(family)
    }
}

/// The main grid's interpolated cost at canonical goal `c` (heading in
/// `[−π, π]`), as the lookup interpolates it (`T / B` trilinearly, times `B`
/// at the goal, `B` the lookup's normaliser), from the corners' records that
/// the seeded solve has loaded anyway rather than from the lookup's arrays
/// (a cold read of those cost about 0.5 µs after other goals' full solves).
/// NaN where a corner's time is not finite.
fn interpolated_cost(spec: &GridSpec, corner: &[NodeRecord; 8], cc: &CellCorners, c: &Pose) -> f64 {
    let cell = &cc.cell;
    let mut ratio = 0.0;
    for (n, (o, &w)) in corner.iter().zip(&cc.weights).enumerate() {
        let k = if n < 4 { cell.k } else { cell.k1 };
        let p = spec.node_pose_ijk(cell.i + (n as u32 / 2) % 2, cell.j + n as u32 % 2, k);
        ratio += w * node_ratio(o.time as f64, &p);
    }
    normaliser(c.x, c.y, c.theta) * ratio
}

/// Seeded re-solve of a relative goal from the cell's stored parameters
/// (`records` the table's, `loc` and `spec` its main grid's locator and
/// spec, `cells` its candidate sets if it has them); `None` sends the goal
/// to the full solver.
///
/// With candidate sets, the cell's set is solved ([`solve_in_cell`]).
/// Without, only cells whose eight corners agree are re-solved from the
/// table (see the module docs); a tangent walk is solved by
/// [`certify_walk`], falling back to [`tangent::solve_walk_id`] where that
/// is unsure.
pub(crate) fn solve_seeded(
    loc: &Locator,
    spec: &GridSpec,
    records: &[NodeRecord],
    cells: Option<&CellSets>,
    g: &Pose,
) -> Option<Trajectory> {
    let g = g.wrapped();
    if g.x.hypot(g.y) <= SEEDED_MIN_RADIUS {
        return None;
    }
    let (sym, c) = fold(&g);
    let cc = CellCorners::of(loc, &c);
    let corner = cc.load(records);
    // Complete sets are solved; cells whose set is incomplete, and cells
    // without a set (a table without the section, or a section covering
    // only some cells), re-solve as tables did before the sets (the
    // agreement rule, else the full solver).
    let set = cells.and_then(|sets| sets.set(cc.cell.i, cc.cell.j, cc.cell.k));
    let b = match set {
        Some(set) if !set.incomplete() => solve_in_cell(spec, set, &cc, &corner, &c)?,
        _ => solve_agreed(spec, &cc, &corner, &c)?,
    };
    Some(solve::unfold_owned(b, sym))
}

/// [`Table::solve`](super::Table::solve)'s answer at canonical goal `c` from
/// the candidate set `set` of its cell (`cc`, with corner records `corner`):
/// `None` (the full solver) for a set marked incomplete, when no candidate
/// reaches `c`, or when the best is slower than the interpolated cost by
/// more than [`SEEDED_ACCEPT_REL`] (a safeguard: a complete set never is).
pub(crate) fn solve_in_cell(
    spec: &GridSpec,
    set: CellSet<'_>,
    cc: &CellCorners,
    corner: &[NodeRecord; 8],
    c: &Pose,
) -> Option<Trajectory> {
    if set.incomplete() {
        return None;
    }
    let b = solve_candidates(spec, c, cc, corner, set.candidates(), set.lattice())?;
    accept(spec, cc, corner, c, b)
}

/// `b` unless it is slower than the main grid's interpolated cost by more
/// than [`SEEDED_ACCEPT_REL`] (a different basin) or that cost is NaN.
pub fn accept(
    spec: &GridSpec,
    cc: &CellCorners,
    corner: &[NodeRecord; 8],
    c: &Pose,
    b: Trajectory,
) -> Option<Trajectory> {
    let limit = interpolated_cost(spec, corner, cc, c) * (1.0 + SEEDED_ACCEPT_REL);
    (b.time() <= limit).then_some(b)
}

/// The seeded answer without candidate sets: cells whose eight corners
/// agree on one candidate (see the module docs).
fn solve_agreed(
    spec: &GridSpec,
    cc: &CellCorners,
    corner: &[NodeRecord; 8],
    c: &Pose,
) -> Option<Trajectory> {
    let family = cc.agreed_family_of(corner)?;
    let r = corner[cc.nearest_corner];
    let seed = interpolated_seed(corner, &cc.weights, r);
    let c = *c;
    let b = match family {
        Family::Tangent => match certify_walk(&c, r.aux(), seed.0) {
            Certified::Root(root) => root.trajectory(),
            Certified::NoRoot => return None,
            Certified::Unsure => tangent::solve_walk_id(&c, r.aux())?.trajectory(),
        },
        // Nodes solved through their reversal store the forward
        // trajectory's own switching line, so both refine the same way.
        Family::Roll | Family::Shuffle => {
            newton::refine_close(seed, &c, SEEDED_MAX_ITER, SEEDED_LM_MU0)?
        }
        _ => return None,
    };
    // A seeded answer much slower than the interpolation is a different basin.
    // (A NaN interpolation, from a corner without a time, rejects too.)
    accept(spec, cc, corner, &c, b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use omnisynth_testkit::unit;
    use std::f64::consts::{FRAC_PI_3, PI};

    /// A basin's seed is its corners' records interpolated with renormalised
    /// weights (`θ0` unwrapped next to the heaviest), a single corner's own
    /// record, the mean of the mask where its weights vanish, and nothing
    /// for an empty mask; the nearest corner of a mask is by L1 distance.
    #[test]
    fn masked_seeds_and_nearest_corners() {
        let rec = |t0: f32, y0: f32, t: f32| NodeRecord::new(t, Family::Roll, false, 0, t0, y0);
        let mut corner = [rec(0.0, 0.0, 1.0); 8];
        corner[1] = rec(3.1, 1.0, 2.0);
        corner[3] = rec(-3.1, 0.5, 3.0);
        let mut w = [0.0; 8];
        (w[1], w[3]) = (0.75, 0.25);
        let (t0, y0, t) = masked_seed(&corner, &w, 0b1010).unwrap();
        let want_t0 = 3.1f32 as f64 + 0.25 * wrap_angle(-3.1f32 as f64 - 3.1f32 as f64);
        assert!(
            (t0 - want_t0).abs() < 1e-12 && (y0 - 0.875).abs() < 1e-7 && (t - 2.25).abs() < 1e-7
        );
        assert_eq!(masked_seed(&corner, &w, 0b10).unwrap(), (3.1f32 as f64, 1.0, 2.0));
        let zero = [0.0; 8];
        let (_, y0, t) = masked_seed(&corner, &zero, 0b1010).unwrap();
        assert!((y0 - 0.75).abs() < 1e-7 && (t - 2.5).abs() < 1e-7);
        assert!(masked_seed(&corner, &w, 0).is_none());
        let cell = Cell { i: 0, j: 1, k: 0, k1: 1, fx: 0.9, fy: 0.2, ft: 0.6 };
        let loc = Locator::new(&GridSpec::new(2.0, 4, 8).unwrap());
        let cc = CellCorners::at(&loc, &cell);
        // Corner n = 4·dk + 2·di + dj; (di, dj, dk) = (1, 0, 1) is nearest.
        assert_eq!(cc.nearest_in(0xFF), 6);
        assert_eq!(cc.nearest_in(0b0000_0011), 0);
        assert_eq!(cc.nearest_corner, 6);
    }

    /// The seeded solve's acceptance interpolation, from the corners'
    /// records, is the lookup's `cost` (up to the f32 rounding of the
    /// lookup's stored ratios) on seeded goals beyond the inner grid.
    #[cfg(feature = "embedded-table")]
    #[test]
    fn interpolated_cost_is_the_lookups() {
        let t = super::super::Table::embedded();
        let (spec, loc) = (*t.spec(), Locator::new(t.spec()));
        let mut rng = 0x5EED_1C05;
        for _ in 0..20_000 {
            let r = 0.75 + 11.25 * unit(&mut rng).sqrt();
            let a = FRAC_PI_3 * unit(&mut rng);
            let g = Pose::new(r * a.cos(), r * a.sin(), PI * (2.0 * unit(&mut rng) - 1.0));
            let cc = CellCorners::of(&loc, &g);
            let ours = interpolated_cost(&spec, &cc.load(t.records()), &cc, &g);
            let lookup = t.cost_relative(&g);
            assert!(
                (ours - lookup).abs() <= 1e-6 * lookup,
                "{g:?}: {ours} vs the lookup's {lookup}"
            );
        }
    }
}
