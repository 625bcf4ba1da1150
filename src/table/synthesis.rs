//! The build step of the cell candidate sets (docs/MATH.md §10): for every
//! cell of a table's main grid, the candidates optimal somewhere inside it.
//!
//! Per cell (in parallel; each cell depends only on the records, so the
//! result does not depend on the thread count):
//!
//! 1. the corners' candidates: their walks, and their roll/shuffle basins
//!    (corners whose lines agree as in the seeded solve's agreement rule);
//! 2. a lattice of samples inside the cell, each solved by the full solver
//!    and by the walk search. Every walk whose time at a sample is within the
//!    level's *margin* of the optimum there joins the set: an extremal's time
//!    moves by at most `|Δp| + |Δθ|` between goals on one branch, so a walk
//!    optimal anywhere in a sample's box is within twice the box's radius of
//!    the optimum at the sample (the margin) unless its root is born inside
//!    the box. At every sample the set is then solved as `Table::solve` will
//!    solve it ([`seeded::solve_candidates`]); where that misses the optimum,
//!    the sample's optimum joins (its walk, or its generic extremal as a
//!    stored seed);
//! 3. a coarse lattice first; where the set has more than one candidate
//!    after it, a finer one, which replaces the coarse margin walks by its
//!    own (a smaller margin) and re-checks every sample;
//! 4. the set is marked incomplete where its completeness cannot be argued:
//!    cells near the start (tiny goals, crowded optima), a sample whose
//!    optimum the set cannot reproduce (no line to seed from, Newton not
//!    converging), a sample where it is *faster* than the full solver (which
//!    `Table::solve` must equal), or more than [`MAX_CANDIDATES`] candidates.

use super::cells::{Candidate, CellCounts, CellSets, CellSetsBuilder, MAX_LATTICE};
use super::format::TableData;
use super::grid::{Cell, GridSpec, Locator};
use super::header::CELLS_FORMAT_VERSION;
use super::record::NodeRecord;
use super::seeded::{self, CellCorners, SEEDED_AGREE, SEEDED_ROLL_AGREE};
use crate::error::{Error, Result};
use crate::model::{wrap_angle, Pose};
use crate::solver::atlas::Atlas;
use crate::solver::newton;
use crate::solver::solve::solve_relative_detailed;
use crate::solver::tangent::certified::{solve_walk_certified, WalkAnswer};
use crate::solver::tangent::graph::{arcs, walk_arcs_of_id, walk_interior};
use crate::solver::tangent::{self, walk_id, TangentRoot, WalkSearch};
use crate::trajectory::Family;
use rayon::prelude::*;
use std::f64::consts::FRAC_PI_3;
use std::f64::consts::PI;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// Cells with a point nearer the start than this are marked incomplete: the
/// solver's tiny-goal and crowded-start cases (scaled solves, scaled atlas
/// seeds, hundreds of seeds) cannot be reproduced from a cell's seeds, and a
/// lattice cannot sample goal sizes over many decades.
pub const NEAR_START_RADIUS: f64 = 0.25;

/// Most candidates in a complete set (a cell needing more is marked
/// incomplete: the full solver is then faster).
pub const MAX_CANDIDATES: usize = 16;

/// A sample's runtime answer equals the full solver's when their times
/// differ by at most this, relative to `max(T, 1)` (ten times tighter than
/// the tests' 1e-9).
pub const VERIFY_REL: f64 = 1e-10;

/// Cells per rayon task (and per progress report).
const CELL_CHUNK: usize = 16;

/// The sampling of one level: `per_axis³` samples at the centres of the
/// cell's sub-boxes (fractions `(a + ½)/per_axis`), walks within `margin` of
/// a sample's optimum joining the set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Level {
    /// Samples per axis.
    pub per_axis: u32,
    /// The walk margin (model time units).
    pub margin: f64,
}

impl Level {
    /// The level with `per_axis` samples per axis on grid `spec` and the
    /// margin of the Lipschitz argument: twice the largest `|Δp| + |Δθ|`
    /// from a sample to a point of its box, `(√2·h + Δθ)/per_axis`.
    #[must_use]
    pub fn lipschitz(spec: &GridSpec, per_axis: u32) -> Level {
        let margin = (std::f64::consts::SQRT_2 * spec.h() + spec.dtheta()) / per_axis as f64;
        Level { per_axis, margin }
    }
}

/// How the sets are synthesised.
#[derive(Clone, Debug, PartialEq)]
pub struct SynthesisOptions {
    /// The lattices, coarse to fine; each after the first runs only where
    /// the set has more than one candidate after the previous one.
    pub levels: Vec<Level>,
    /// See [`NEAR_START_RADIUS`].
    pub near_start_radius: f64,
    /// See [`MAX_CANDIDATES`].
    pub max_candidates: usize,
    /// A set of tangent walks alone is refined when it has more candidates
    /// than this ([`REFINE_ABOVE`]).
    pub refine_above: usize,
}

/// See [`SynthesisOptions::refine_above`].
pub const REFINE_ABOVE: usize = 4;

/// Samples per axis of the default coarse and fine lattices.
pub const DEFAULT_LATTICES: [u32; 2] = [2, 3];

impl SynthesisOptions {
    /// The default for grid `spec`: lattices of [`DEFAULT_LATTICES`] with
    /// their Lipschitz margins ([`Level::lipschitz`]).
    #[must_use]
    pub fn for_grid(spec: &GridSpec) -> SynthesisOptions {
        SynthesisOptions {
            levels: DEFAULT_LATTICES.iter().map(|&r| Level::lipschitz(spec, r)).collect(),
            near_start_radius: NEAR_START_RADIUS,
            max_candidates: MAX_CANDIDATES,
            refine_above: REFINE_ABOVE,
        }
    }
}

/// Why a cell's set is marked incomplete.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Incomplete {
    /// The cell reaches within [`NEAR_START_RADIUS`] of the start.
    NearStart,
    /// At a sample the set could not reproduce the optimum.
    Unreproduced,
    /// At a sample the set found a faster trajectory than the full solver.
    FasterThanSolve,
    /// More than [`MAX_CANDIDATES`] candidates.
    TooMany,
}

/// What the synthesis found in one cell.
#[derive(Clone, Debug, PartialEq)]
pub struct CellOutcome {
    /// The candidates (walks first, then basins).
    pub candidates: Vec<Candidate>,
    /// Why the set is incomplete, if it is.
    pub incomplete: Option<Incomplete>,
    /// Samples solved by the full solver.
    pub samples: u32,
    /// Lattice levels run.
    pub levels: u32,
    /// Samples per axis of the last level run: the lattice of the seeds'
    /// box masks.
    pub lattice: u32,
}

/// What the synthesis of a whole grid did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SynthesisReport {
    /// The sets' counts.
    pub counts: CellCounts,
    /// Samples solved by the full solver.
    pub samples: u64,
    /// Cells sampled on the finer lattices.
    pub refined: u64,
    /// Incomplete cells near the start.
    pub near_start: u64,
    /// Incomplete cells where a sample's optimum could not be reproduced.
    pub unreproduced: u64,
    /// Incomplete cells where the set beat the full solver at a sample.
    pub faster_than_solve: u64,
    /// Incomplete cells with too many candidates.
    pub too_many: u64,
    /// Wall-clock seconds.
    pub wall_s: f64,
}

/// The candidate sets of the main grid `spec` from its records (in grid
/// order), on all cores; `progress` is called with the number of cells
/// finished since its last call.
#[must_use]
pub fn synthesize(
    spec: &GridSpec,
    records: &[NodeRecord],
    opts: &SynthesisOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> (CellSets, SynthesisReport) {
    let t0 = Instant::now();
    let loc = Locator::new(spec);
    let (nx, ny, nt) = super::cells::cell_dims(spec);
    let cells: Vec<(u32, u32, u32)> =
        (0..nt).flat_map(|k| (0..ny).flat_map(move |j| (0..nx).map(move |i| (i, j, k)))).collect();
    let done = AtomicU64::new(0);
    let outcomes: Vec<Option<CellOutcome>> = cells
        .par_chunks(CELL_CHUNK)
        .flat_map_iter(|chunk| {
            let v: Vec<Option<CellOutcome>> = chunk
                .iter()
                .map(|&(i, j, k)| synthesize_cell(spec, &loc, records, (i, j, k), opts))
                .collect();
            done.fetch_add(chunk.len() as u64, Ordering::Relaxed);
            progress(chunk.len() as u64);
            v
        })
        .collect();
    let mut b = CellSetsBuilder::new(spec);
    let mut report = SynthesisReport::default();
    for (&(i, j, k), o) in cells.iter().zip(&outcomes) {
        let Some(o) = o else { continue };
        b.put((i, j, k), &o.candidates, o.incomplete.is_some(), o.lattice);
        report.samples += o.samples as u64;
        report.refined += u64::from(o.levels > 1);
        match o.incomplete {
            Some(Incomplete::NearStart) => report.near_start += 1,
            Some(Incomplete::Unreproduced) => report.unreproduced += 1,
            Some(Incomplete::FasterThanSolve) => report.faster_than_solve += 1,
            Some(Incomplete::TooMany) => report.too_many += 1,
            None => {}
        }
    }
    let sets = b.finish();
    report.counts = sets.counts();
    report.wall_s = t0.elapsed().as_secs_f64();
    (sets, report)
}

/// The cell candidate sets of a whole table (its main grid's records), for
/// a table built without them: `data` with the sets and format version 4,
/// ready to write. Errors for a shard ([`Error::IsShard`]) and for a table
/// of another layout than the kiwi ([`Error::LayoutMismatch`]: the sets are
/// the kiwi's walks and basins).
pub fn with_cells(
    mut data: TableData,
    opts: &SynthesisOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(TableData, SynthesisReport)> {
    let h = &data.header;
    if !h.is_whole() {
        return Err(Error::IsShard {
            first_node: h.first_node,
            node_count: h.node_count,
            total: h.grids().node_count(),
        });
    }
    if let Some(l) = &h.layout {
        return Err(Error::LayoutMismatch {
            table: l.spec.to_string(),
            given: "kiwi (cell candidate sets are synthesised for kiwi tables only)".into(),
        });
    }
    let spec = *data.spec();
    let (sets, report) =
        synthesize(&spec, &data.records()[..spec.node_count() as usize], opts, progress);
    data.header.format_version = CELLS_FORMAT_VERSION;
    data.cells = Some(sets);
    Ok((data, report))
}

/// True when canonical goals (the closed 60° wedge, `|p| ≤ R`) reach the
/// rectangle `[x0, x1] × [y0, y1]`, with a margin of `slack`.
fn reaches(x0: f64, x1: f64, y0: f64, y1: f64, extent: f64, slack: f64) -> bool {
    let yl = y0.max(0.0);
    y1 >= -slack && yl <= 3f64.sqrt() * x1 + slack && x0.max(0.0).hypot(yl) <= extent + slack
}

/// True when canonical goals reach `p` (up to rounding).
fn canonical(p: &Pose, extent: f64) -> bool {
    let eps = 1e-12 * (1.0 + extent);
    p.y >= -eps && p.y <= 3f64.sqrt() * p.x + eps && p.x.hypot(p.y) <= extent
}

/// A sample of a cell: its goal, its fractions, and the optimum there.
struct Sample {
    goal: Pose,
    cell: Cell,
    /// The full solver's time.
    time: f64,
    /// The full solver's switching line and family when its optimum is not
    /// a tangent walk (a roll/shuffle seed), `None` otherwise or without a line.
    generic: Option<(f64, f64, Family)>,
    /// Walk roots within the largest margin of the optimum: `(id, time,
    /// handoff partners)`, their time extended to negative dwells (arcs plus
    /// dwell, see [`sample`]).
    walks: Vec<(u16, f64, Vec<u16>)>,
    /// Feasible walk roots `(id, time)` (dwell ≥ 0), the best per walk.
    feasible: Vec<(u16, f64)>,
    /// The goal is one `Table::solve` answers in this cell.
    reachable: bool,
    /// The lines and times of the negative-dwell walk roots (seeds of the
    /// generic search, as in the solver).
    negative: Vec<(f64, f64, f64)>,
    /// The lines and times of feasible walk roots within the largest margin
    /// of the optimum whose dwell is below [`HANDOFF_DWELL`].
    thin_dwell: Vec<(f64, f64, f64)>,
    /// Generic extremals within the largest margin of the optimum
    /// ([`near_generic`]), once computed.
    near_generic: Option<Vec<(f64, f64, f64)>>,
}

/// The set of one cell `(i, j, k)` of the main grid `spec` (`loc` its
/// locator, `records` its records); `None` for a cell canonical goals never
/// reach (docs/MATH.md §10 for the argument).
#[must_use]
pub fn synthesize_cell(
    spec: &GridSpec,
    loc: &Locator,
    records: &[NodeRecord],
    (i, j, k): (u32, u32, u32),
    opts: &SynthesisOptions,
) -> Option<CellOutcome> {
    let (h, dt) = (spec.h(), spec.dtheta());
    let (x0, y0) = (i as f64 * h, (j as f64 - 1.0) * h);
    let slack = 1e-9 * (1.0 + spec.extent);
    if j == 0 || !reaches(x0, x0 + h, y0, y0 + h, spec.extent, slack) {
        return None;
    }
    let k1 = if k + 1 == spec.theta_cells { 0 } else { k + 1 };
    let mut out =
        CellOutcome { candidates: Vec::new(), incomplete: None, samples: 0, levels: 0, lattice: 0 };
    if x0.hypot(y0.max(0.0)) < opts.near_start_radius {
        out.incomplete = Some(Incomplete::NearStart);
        return Some(out);
    }
    let base = Cell { i, j, k, k1, fx: 0.0, fy: 0.0, ft: 0.0 };
    let corners_at = |c: &Cell| CellCorners::at(loc, c);
    let cc0 = corners_at(&base);
    let corner = cc0.load(records);
    // The corners' walks, and later the samples' optima the set missed (as
    // walks, or seeds tried everywhere): needed in the whole cell.
    let (mut fixed, corner_basins) = corner_candidates(&corner);
    // This level's corner basins, tried in the boxes where they matter.
    let mut basins: Vec<Candidate> = Vec::new();
    let mut samples: Vec<Sample> = Vec::new();
    // The current level's margin candidates: walks, and basins as seeds.
    let mut margin: Vec<Candidate> = Vec::new();
    let max_margin = opts.levels.iter().map(|l| l.margin).fold(0.0, f64::max);
    // Cells where a roll or shuffle is optimal at a corner or a sample also
    // look for every generic extremal within the margin at their samples.
    let mut generic = !corner_basins.is_empty();
    for (n, level) in opts.levels.iter().enumerate() {
        if n > 0 && !needs_refining(&assemble(&fixed, &basins, &margin), opts) {
            break;
        }
        out.levels += 1;
        // This level's margin candidates and boxes replace the previous level's.
        margin.clear();
        let r = level.per_axis.clamp(1, MAX_LATTICE);
        out.lattice = r;
        // A corner basin is tried at least in the boxes holding its corners.
        basins = corner_basins
            .iter()
            .map(|&mask| Candidate::Corners { mask, boxes: corner_boxes(mask, &base, r) })
            .collect();
        let first_new = samples.len();
        for a in 0..r {
            for b in 0..r {
                for c in 0..r {
                    let f = |m: u32| (m as f64 + 0.5) / r as f64;
                    let cell = Cell { fx: f(a), fy: f(b), ft: f(c), ..base };
                    let goal = Pose::new(
                        x0 + cell.fx * h,
                        y0 + cell.fy * h,
                        -PI + (k as f64 + cell.ft) * dt,
                    );
                    let Some(s) = sample(goal, cell, spec.extent, max_margin) else {
                        // The full solver failed (never seen): nothing to argue with.
                        out.incomplete = Some(Incomplete::Unreproduced);
                        continue;
                    };
                    out.samples += 1;
                    samples.push(s);
                }
            }
        }
        generic |= samples.iter().any(|s| s.generic.is_some());
        if generic {
            for s in samples.iter_mut().filter(|s| s.near_generic.is_none()) {
                s.near_generic = Some(near_generic(&s.goal, s.time, max_margin, &s.negative));
            }
        }
        for s in &samples[first_new..] {
            let here = 1u32 << seeded::box_of(&s.cell, r);
            let within = |t: f64| (t - s.time).abs() <= level.margin;
            for (id, t, partners) in &s.walks {
                // Optimal somewhere in the sample's box means within the
                // margin of the optimum at the sample, on either side (a
                // negative-dwell root's time may be below it).
                if !within(*t) {
                    continue;
                }
                for &w in std::iter::once(id).chain(partners) {
                    let c = Candidate::Walk(w);
                    if !margin.contains(&c) && !fixed.contains(&c) {
                        margin.push(c);
                    }
                }
            }
            // The basins the set holds are tried in this box when their
            // extremal here is within the margin.
            let cc = corners_at(&s.cell);
            let time_of = |c: &Candidate| {
                seeded::solve_candidates(
                    spec,
                    &s.goal,
                    &cc,
                    &corner,
                    [everywhere(*c)].into_iter(),
                    r,
                )
                .map_or(f64::INFINITY, |b| b.time())
            };
            let mut reached: Vec<f64> = Vec::new();
            let same = |u: f64, t: f64| (u - t).abs() <= VERIFY_REL * t.max(1.0);
            // Each corner basin followed from its nearest corner to the
            // sample: where it arrives within the margin, the basin is
            // needed in this box, through its own seed where that reaches the
            // same extremal, else through the one followed here.
            let mut followed: Vec<(f64, f64, f64)> = Vec::new();
            for b in basins.iter_mut() {
                let Candidate::Corners { mask, boxes } = b else { continue };
                let n = cc.nearest_in(*mask);
                let Some(z) = follow(spec, &base, &corner[n], n, &s.goal) else { continue };
                if !within(z.2) {
                    continue;
                }
                let own = seeded::solve_candidates(
                    spec,
                    &s.goal,
                    &cc,
                    &corner,
                    [Candidate::Corners { mask: *mask, boxes: EVERYWHERE }].into_iter(),
                    r,
                )
                .map_or(f64::INFINITY, |t| t.time());
                if same(own, z.2) {
                    *boxes |= here;
                    reached.push(z.2);
                } else {
                    followed.push(z);
                }
            }
            for b in margin.iter_mut() {
                if matches!(b, Candidate::Walk(_)) {
                    continue;
                }
                let t = time_of(b);
                if let (true, Candidate::Corners { boxes, .. } | Candidate::Seed { boxes, .. }) =
                    (within(t), b)
                {
                    *boxes |= here;
                    reached.push(t);
                }
            }
            reached.extend(fixed.iter().filter(|c| !matches!(c, Candidate::Walk(_))).map(time_of));
            // A walk whose dwell is nearly used up at the sample hands over,
            // where it would turn negative, to the roll or shuffle through
            // nearly the same line (docs/MATH.md §5): its line joins as a seed.
            for &(theta0, y0, t) in &s.thin_dwell {
                if !within(t) {
                    continue;
                }
                let near = |c: &Candidate| match *c {
                    Candidate::Seed { theta0: a, y0: b, .. } => {
                        wrap_angle(a as f64 - theta0).abs() < GENERIC_BASIN
                            && (b as f64 - y0).abs() < GENERIC_BASIN
                    }
                    _ => false,
                };
                if fixed.iter().any(near) {
                    continue;
                }
                match margin.iter_mut().find(|c| near(c)) {
                    Some(Candidate::Seed { boxes, .. }) => *boxes |= here,
                    _ => margin.push(Candidate::Seed {
                        theta0: theta0 as f32,
                        y0: y0 as f32,
                        time: t as f32,
                        boxes: here,
                    }),
                }
            }
            // Every roll or shuffle within the margin that no basin of the
            // set reaches here joins as a seed for this box.
            for &(theta0, y0, t) in followed.iter().chain(s.near_generic.iter().flatten()) {
                if !within(t) || reached.iter().any(|&u| same(u, t)) {
                    continue;
                }
                reached.push(t);
                margin.push(Candidate::Seed {
                    theta0: theta0 as f32,
                    y0: y0 as f32,
                    time: t as f32,
                    boxes: here,
                });
            }
        }
        // Every sample so far is solved with the current set; where that
        // misses the optimum, the sample's optimum joins the fixed candidates.
        for s in samples.iter().filter(|s| s.reachable) {
            let cc = corners_at(&s.cell);
            let set = assemble(&fixed, &basins, &margin);
            if check(spec, &cc, &corner, s, &set, r) == Check::Slower {
                match optimum_candidate(s) {
                    Some(c) if !fixed.contains(&c) => fixed.push(c),
                    _ => {}
                }
            }
        }
    }
    // Seeds tried everywhere get the final lattice's whole mask.
    let all = (1u32 << out.lattice.max(1).pow(3)) - 1;
    out.candidates = assemble(&fixed, &basins, &margin)
        .into_iter()
        .map(|c| match c {
            Candidate::Seed { theta0, y0, time, boxes } => {
                Candidate::Seed { theta0, y0, time, boxes: boxes & all }
            }
            Candidate::Corners { mask, boxes } => Candidate::Corners { mask, boxes: boxes & all },
            c => c,
        })
        .collect();
    // The final set, at every sample.
    for s in samples.iter().filter(|s| s.reachable) {
        let verdict =
            match check(spec, &corners_at(&s.cell), &corner, s, &out.candidates, out.lattice) {
                Check::Equal => continue,
                Check::Faster => Incomplete::FasterThanSolve,
                Check::Slower => Incomplete::Unreproduced,
            };
        out.incomplete.get_or_insert(verdict);
    }
    if out.incomplete.is_none() && out.candidates.len() > opts.max_candidates {
        out.incomplete = Some(Incomplete::TooMany);
    }
    Some(out)
}

/// True when a set after a lattice level is sampled on the next, finer one:
/// it holds a roll or shuffle basin and another candidate (the finer
/// lattice checks the refines at more points and narrows the basins' boxes),
/// or more than [`SynthesisOptions::refine_above`] candidates (the finer
/// lattice's smaller margin may drop some).
fn needs_refining(set: &[Candidate], opts: &SynthesisOptions) -> bool {
    let generic = set.iter().any(|c| !matches!(c, Candidate::Walk(_)));
    (generic && set.len() > 1) || set.len() > opts.refine_above
}

/// The set of the fixed candidates, the corner basins and the margin
/// candidates: walks first (in order of first appearance), then basins.
fn assemble(fixed: &[Candidate], basins: &[Candidate], margin: &[Candidate]) -> Vec<Candidate> {
    let walk = |c: &&Candidate| matches!(c, Candidate::Walk(_));
    let all = || fixed.iter().chain(basins).chain(margin);
    let mut v: Vec<Candidate> = all().filter(walk).copied().collect();
    v.extend(all().filter(|c| !walk(c)).copied());
    v
}

/// The boxes of a lattice of `r` per axis that hold the corners in `mask`
/// (corner `n = 4·dk + 2·di + dj` at fractions `(di, dj, dk)`).
fn corner_boxes(mask: u8, base: &Cell, r: u32) -> u32 {
    (0..8u32).filter(|n| mask >> n & 1 == 1).fold(0, |m, n| {
        let at =
            Cell { fx: ((n >> 1) & 1) as f64, fy: (n & 1) as f64, ft: (n >> 2) as f64, ..*base };
        m | 1 << seeded::box_of(&at, r)
    })
}

/// The corners' candidates: their distinct walks, and the corner masks of
/// their roll and shuffle basins, corners grouped by the seeded solve's
/// agreement rule (lines within [`SEEDED_ROLL_AGREE`] for rolls; lines and
/// times within [`SEEDED_AGREE`] for shuffles) with complete linkage.
fn corner_candidates(corner: &[NodeRecord; 8]) -> (Vec<Candidate>, Vec<u8>) {
    let (mut walks, mut basins) = (Vec::new(), Vec::new());
    let mut grouped = 0u8;
    for (n, r) in corner.iter().enumerate() {
        match r.family() {
            Some(Family::Tangent) if !walks.contains(&Candidate::Walk(r.aux())) => {
                walks.push(Candidate::Walk(r.aux()));
            }
            Some(Family::Roll | Family::Shuffle) if grouped >> n & 1 == 0 => {
                // Complete linkage: a corner joins the group when it agrees
                // with every member (agreement is not transitive).
                let mut mask = 1u8 << n;
                for (m, o) in corner.iter().enumerate().skip(n + 1) {
                    let fits = grouped >> m & 1 == 0
                        && (0..8).filter(|q| mask >> q & 1 == 1).all(|q| same_basin(&corner[q], o));
                    if fits {
                        mask |= 1 << m;
                    }
                }
                grouped |= mask;
                basins.push(mask);
            }
            _ => {}
        }
    }
    (walks, basins)
}

/// The ids of every walk of two to four arcs (the walk search's default).
fn short_walk_ids() -> impl Iterator<Item = u16> {
    (0u16..3).flat_map(|code| {
        (0u16..12).flat_map(move |first| {
            (0u16..1 << (code + 1)).map(move |bits| first | code << 4 | bits << 6)
        })
    })
}

/// The time of a walk's full interior arcs (all but the first and last): a
/// lower bound of its roots' times.
fn interior_time(id: u16) -> f64 {
    walk_arcs_of_id(id).map_or(f64::INFINITY, |(w, n)| walk_interior(&w[..n]).1)
}

/// True when two roll or shuffle records are taken to share a basin: the
/// same family, lines within [`SEEDED_ROLL_AGREE`] for rolls, lines and
/// times within [`SEEDED_AGREE`] for shuffles (the seeded solve's agreement
/// rule, docs/MATH.md §10).
fn same_basin(a: &NodeRecord, b: &NodeRecord) -> bool {
    let close = |tol: f64| {
        wrap_angle((a.theta0 - b.theta0) as f64).abs() < tol && ((a.y0 - b.y0) as f64).abs() < tol
    };
    match a.family() {
        _ if a.family() != b.family() => false,
        Some(Family::Roll) => close(SEEDED_ROLL_AGREE),
        Some(Family::Shuffle) => {
            close(SEEDED_AGREE) && ((a.time - b.time) as f64).abs() < SEEDED_AGREE
        }
        _ => false,
    }
}

/// Solve a sample: the full solver's optimum, and every walk's roots within
/// `margin` of it (the walk search's roots, and the certified best root of
/// every walk of up to four arcs, which misses no root where the search's
/// sampling can miss a pair of close ones); `None` when the full solver fails.
fn sample(goal: Pose, cell: Cell, extent: f64, margin: f64) -> Option<Sample> {
    let sol = solve_relative_detailed(&goal).ok()?;
    let time = sol.trajectory.time();
    let (_, mut roots) = tangent::best_tangent(&goal, WalkSearch::default());
    for id in short_walk_ids().filter(|&id| interior_time(id) <= time + margin) {
        match solve_walk_certified(&goal, id, 0.0) {
            WalkAnswer::Root(r) => roots.push(r),
            WalkAnswer::NoRoot => {}
            WalkAnswer::Unsure => roots.extend(tangent::solve_walk_id(&goal, id)),
        }
    }
    let mut walks: Vec<(u16, f64, Vec<u16>)> = Vec::new();
    let mut feasible: Vec<(u16, f64)> = Vec::new();
    let dwell_tol = tangent::walk::dwell_tolerance(&goal);
    for r in &roots {
        let Some(id) = r.walk_id() else { continue };
        // The root's time continued to negative dwells, arcs plus dwell: a
        // smooth function of the goal along the root's branch, with the
        // extremals' Lipschitz bound (docs/MATH.md §10), equal to the time
        // where the dwell is not negative.
        let t = r.time + r.dwell.min(0.0);
        if (t - time).abs() <= margin {
            walks.push((id, t, handoff_partners(r)));
        }
        if r.dwell >= -dwell_tol {
            match feasible.iter_mut().find(|w| w.0 == id) {
                Some(w) => w.1 = w.1.min(r.time),
                None => feasible.push((id, r.time)),
            }
        }
    }
    // The solver's own walk (its last resort searches walks of five arcs).
    if let (Family::Tangent, Some(id)) = (sol.trajectory.family(), sol.walk) {
        feasible.push((id, time));
    }
    let generic = match (sol.trajectory.family(), sol.trajectory.line()) {
        (f @ (Family::Roll | Family::Shuffle), Some(l)) => Some((l.theta0, l.y0, f)),
        _ => None,
    };
    let thin_dwell = roots
        .iter()
        .filter(|r| r.dwell >= -dwell_tol && r.dwell < HANDOFF_DWELL)
        .filter(|r| r.time - time <= margin)
        .map(|r| (r.line.theta0, r.line.y0, r.time))
        .collect();
    let negative = roots
        .iter()
        .filter(|r| r.dwell < 0.0)
        .map(|r| (r.line.theta0, r.line.y0, r.time))
        .collect();
    Some(Sample {
        goal,
        cell,
        time,
        generic,
        walks,
        feasible,
        reachable: canonical(&goal, extent),
        negative,
        thin_dwell,
        near_generic: None,
    })
}

/// A feasible walk root with less dwell than this at a sample brings in the
/// roll or shuffle through its line as a seed: where its dwell would turn
/// negative, that extremal takes over.
pub const HANDOFF_DWELL: f64 = 0.2;

/// Steps of `follow` from a corner to a sample.
pub const FOLLOW_STEPS: usize = 4;

/// The roll or shuffle of corner `n`'s record `rec` (the cell of `base` in
/// grid `spec`) followed to `goal` by continuation: refined at the corner's
/// own goal, then along the straight path to `goal` in [`FOLLOW_STEPS`]
/// steps, each refine seeded with the previous step's extremal; `None`
/// where a step does not converge (the branch ends, or folds).
fn follow(
    spec: &GridSpec,
    base: &Cell,
    rec: &NodeRecord,
    n: usize,
    goal: &Pose,
) -> Option<(f64, f64, f64)> {
    let (di, dj, dk) = (((n >> 1) & 1) as f64, (n & 1) as f64, (n >> 2) as f64);
    let (h, dt) = (spec.h(), spec.dtheta());
    let from = Pose::new(
        (base.i as f64 + di) * h,
        (base.j as f64 - 1.0 + dj) * h,
        -PI + (base.k as f64 + dk) * dt,
    );
    let mut z = (rec.theta0 as f64, rec.y0 as f64, rec.time as f64);
    for step in 0..=FOLLOW_STEPS {
        let f = step as f64 / FOLLOW_STEPS as f64;
        let g = Pose::new(
            from.x + f * (goal.x - from.x),
            from.y + f * (goal.y - from.y),
            from.theta + f * (goal.theta - from.theta),
        );
        let sol = newton::refine(z, &g, GENERIC_NEWTON_ITERS, z.2 + GENERIC_SEED_SLACK)?;
        z = (sol.theta0, sol.y0, sol.t);
    }
    Some(z)
}

/// Atlas and tangent seeds refined per goal by [`near_generic`], at most.
pub const MAX_GENERIC_SEEDS: usize = 40;

/// Seeds whose duration exceeds the optimum plus the margin by more than
/// this are not refined by [`near_generic`] (the solver's seed slack).
pub const GENERIC_SEED_SLACK: f64 = 0.6;

/// Seeds this close (in `θ0`, `y0`, and twice this in `T`) to a converged
/// solution are skipped by [`near_generic`] (the solver's basin).
pub const GENERIC_BASIN: f64 = 0.03;

/// The roll and shuffle extremals reaching `g` in at most `best + margin`:
/// the generic search of the solver (its atlas seeds and the negative-dwell
/// walk roots `negative`, refined by damped Newton, nearest in time first)
/// keeping every converged solution near the optimum rather than the best.
pub fn near_generic(
    g: &Pose,
    best: f64,
    margin: f64,
    negative: &[(f64, f64, f64)],
) -> Vec<(f64, f64, f64)> {
    let mut seeds = Vec::new();
    Atlas::global().seeds_scaled(g, &mut seeds);
    seeds.extend_from_slice(negative);
    seeds.sort_by(|a, b| a.2.total_cmp(&b.2));
    let cap = best + margin;
    let mut found: Vec<(f64, f64, f64)> = Vec::new();
    let mut kept = Vec::new();
    for &(th, y0, t) in
        seeds.iter().take_while(|s| s.2 <= cap + GENERIC_SEED_SLACK).take(MAX_GENERIC_SEEDS)
    {
        let near = |&(a, b, c): &(f64, f64, f64)| {
            wrap_angle(a - th).abs() < GENERIC_BASIN
                && (b - y0).abs() < GENERIC_BASIN
                && (c - t).abs() < 2.0 * GENERIC_BASIN
        };
        if found.iter().any(near) {
            continue;
        }
        // Seeds converging to solutions slower than the cap are abandoned
        // early, as the solver's are (their basin is known all the same).
        let sol = match newton::refine_rough(
            (th, y0, t),
            g,
            GENERIC_NEWTON_ITERS,
            cap + GENERIC_SEED_SLACK,
            cap,
        ) {
            newton::Refined::Converged(sol) => sol,
            newton::Refined::Slower(sol) => {
                found.push((sol.theta0, sol.y0, sol.t));
                continue;
            }
            newton::Refined::Failed => continue,
        };
        found.push((sol.theta0, sol.y0, sol.t));
        let dup = kept
            .iter()
            .any(|k: &(f64, f64, f64)| (k.2 - sol.t).abs() <= VERIFY_REL * sol.t.max(1.0));
        if sol.t <= cap && sol.family() != Family::Spin && !dup {
            kept.push((sol.theta0, sol.y0, sol.t));
        }
    }
    kept
}

/// Newton iterations per seed of [`near_generic`] (the solver's).
const GENERIC_NEWTON_ITERS: usize = 30;

/// A root's start or end progress this close to an end of its arc's range
/// `[0, π/3]` brings in the walk it turns into there (its *handoff
/// partner*): the walk without its first or last arc, or with one more arc
/// before or after. Their times agree at the handoff, where one walk's root
/// leaves its range as the other's enters.
pub const HANDOFF_PROGRESS: f64 = 0.15;

/// The handoff partners of a root whose start progress `u0` or end
/// progress `w1` is within [`HANDOFF_PROGRESS`] of an end of `[0, π/3]`.
fn handoff_partners(r: &TangentRoot) -> Vec<u16> {
    let (w, n) = (&r.walk, r.walk.len());
    let a = arcs();
    let mut out = Vec::new();
    let mut push = |v: Vec<usize>| out.extend(walk_id(&v));
    if n >= 3 && r.u0 > FRAC_PI_3 - HANDOFF_PROGRESS {
        push(w[1..].to_vec());
    }
    if n >= 3 && r.w1 < HANDOFF_PROGRESS {
        push(w[..n - 1].to_vec());
    }
    if n < tangent::graph::MAX_WALK_ARCS && r.u0 < HANDOFF_PROGRESS {
        let node = a[w[0]].from;
        for before in (0..12).filter(|&b| a[b].to() == node) {
            push(std::iter::once(before).chain(w.iter().copied()).collect());
        }
    }
    if n < tangent::graph::MAX_WALK_ARCS && r.w1 > FRAC_PI_3 - HANDOFF_PROGRESS {
        let node = a[w[n - 1]].to();
        for after in [2 * node, 2 * node + 1] {
            push(w.iter().copied().chain(std::iter::once(after)).collect());
        }
    }
    out
}

/// The candidate of a sample's optimum: the walk whose root reaches the
/// optimal time, else the generic extremal as a stored seed.
fn optimum_candidate(s: &Sample) -> Option<Candidate> {
    let tol = VERIFY_REL * s.time.max(1.0);
    if let Some(&(id, _)) = s.feasible.iter().find(|w| (w.1 - s.time).abs() <= tol) {
        return Some(Candidate::Walk(id));
    }
    let (theta0, y0, _) = s.generic?;
    Some(Candidate::Seed {
        theta0: theta0 as f32,
        y0: y0 as f32,
        time: s.time as f32,
        boxes: EVERYWHERE,
    })
}

/// A sample's runtime answer against the full solver.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Check {
    /// The same time (within [`VERIFY_REL`]).
    Equal,
    /// Slower, or no answer.
    Slower,
    /// Faster than the full solver.
    Faster,
}

/// The box mask of a seed tried in every box (clipped to the final lattice).
const EVERYWHERE: u32 = u32::MAX;

/// `c`, a stored seed tried in every box.
fn everywhere(c: Candidate) -> Candidate {
    match c {
        Candidate::Seed { theta0, y0, time, .. } => {
            Candidate::Seed { theta0, y0, time, boxes: EVERYWHERE }
        }
        c => c,
    }
}

/// Solve `set` (seeds' boxes on a lattice of `lattice` per axis) at the
/// sample as `Table::solve` does and compare.
fn check(
    spec: &GridSpec,
    cc: &CellCorners,
    corner: &[NodeRecord; 8],
    s: &Sample,
    set: &[Candidate],
    lattice: u32,
) -> Check {
    let tol = VERIFY_REL * s.time.max(1.0);
    let got = seeded::solve_candidates(spec, &s.goal, cc, corner, set.iter().copied(), lattice)
        .and_then(|t| seeded::accept(spec, cc, corner, &s.goal, t))
        .map_or(f64::INFINITY, |t| t.time());
    if got < s.time - tol {
        Check::Faster
    } else if got <= s.time + tol {
        Check::Equal
    } else {
        Check::Slower
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::tangent::certified::solve_walk_certified;
    use omnisynth_testkit::unit;

    /// A goal uniform in the wedge's annulus `1 ≤ |p| ≤ 11`, any heading.
    fn wedge_goal(rng: &mut u64) -> Pose {
        let r = 1.0 + 10.0 * unit(rng);
        let a = FRAC_PI_3 * unit(rng);
        Pose::new(r * a.cos(), r * a.sin(), PI * (2.0 * unit(rng) - 1.0))
    }

    /// `q` moved by `|Δp| = |Δθ| = d` in a seeded direction.
    fn moved(q: &Pose, d: f64, rng: &mut u64) -> Pose {
        let a = std::f64::consts::TAU * unit(rng);
        let s = if unit(rng) < 0.5 { -1.0 } else { 1.0 };
        Pose::new(q.x + d * a.cos(), q.y + d * a.sin(), q.theta + s * d)
    }

    /// The Lipschitz lemma of docs/MATH.md §10.1: along a branch, a walk's
    /// time moves by at most `|Δp| + |Δθ|`, also continued to negative
    /// dwells, and so does a roll's or shuffle's refined to a nearby goal.
    /// (The first-order bound integrates exactly along the straight path.)
    #[test]
    fn extremal_times_are_lipschitz_along_a_branch() {
        let mut rng = 0x5EED_11B5;
        let (mut walks, mut negative, mut generic) = (0, 0, 0);
        for _ in 0..150 {
            let q = wedge_goal(&mut rng);
            let d = 1e-3;
            let q2 = moved(&q, d, &mut rng);
            let bound = |t1: f64, t2: f64| (t1 - t2).abs() <= 2.0 * d * (1.0 + 1e-9) + 1e-12;
            for id in short_walk_ids() {
                let (WalkAnswer::Root(a), WalkAnswer::Root(b)) =
                    (solve_walk_certified(&q, id, 0.0), solve_walk_certified(&q2, id, 0.0))
                else {
                    continue;
                };
                // The same branch: the start progress moved continuously.
                if (a.u0 - b.u0).abs() < 1e-2 {
                    walks += 1;
                    assert!(bound(a.time, b.time), "walk {id} at {q:?}: {} vs {}", a.time, b.time);
                }
            }
            let ((_, ra), (_, rb)) = (
                tangent::best_tangent(&q, WalkSearch::default()),
                tangent::best_tangent(&q2, WalkSearch::default()),
            );
            for a in ra.iter().filter(|r| r.dwell < 0.0) {
                let same = |b: &&TangentRoot| b.walk == a.walk && (a.u0 - b.u0).abs() < 1e-2;
                if let Some(b) = rb.iter().find(same) {
                    negative += 1;
                    let (ta, tb) = (a.time + a.dwell, b.time + b.dwell.min(0.0));
                    assert!(bound(ta, tb), "negative-dwell {:?} at {q:?}: {ta} vs {tb}", a.walk);
                }
            }
            let sol = solve_relative_detailed(&q).unwrap().trajectory;
            if let (Family::Roll | Family::Shuffle, Some(l)) = (sol.family(), sol.line()) {
                let seed = (l.theta0, l.y0, sol.time());
                if let Some(b) = newton::refine(seed, &q2, 30, f64::INFINITY) {
                    generic += 1;
                    assert!(bound(sol.time(), b.t), "generic at {q:?}: {} vs {}", sol.time(), b.t);
                }
            }
        }
        assert!(walks > 100 && negative > 200 && generic > 30, "{walks} {negative} {generic}");
    }

    /// The margin is twice the largest `|Δp| + |Δθ|` from a sample to a
    /// point of its box (checked at the box's corners, where it peaks).
    #[test]
    fn margins_cover_the_sample_boxes() {
        let spec = GridSpec::new(12.0, 96, 48).unwrap();
        for r in [1, 2, 3, 4] {
            let l = Level::lipschitz(&spec, r);
            let (hx, ht) = (spec.h() / (2.0 * r as f64), spec.dtheta() / (2.0 * r as f64));
            let far = hx.hypot(hx) + ht;
            assert!((l.margin - 2.0 * far).abs() < 1e-15, "{r}: {} vs {}", l.margin, 2.0 * far);
        }
        let l = Level::lipschitz(&spec, 2).margin;
        assert!((l - 0.1538).abs() < 1e-4, "{l}");
    }

    /// The walk ids of two to four arcs are the walk search's: 168 distinct
    /// valid ids whose walks have those lengths.
    #[test]
    fn short_walks_are_the_searchs() {
        let ids: Vec<u16> = short_walk_ids().collect();
        assert_eq!(ids.len(), 168);
        let mut sorted = ids.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), 168);
        for id in ids {
            assert!(super::super::cells::walk_is_valid(id), "{id}");
            let w = tangent::walk_of_id(id).unwrap();
            assert!((2..=4).contains(&w.len()) && walk_id(&w) == Some(id));
        }
    }

    /// A root near an end of its progress range brings in the walk it turns
    /// into there: the walk without its first arc (start used up), without
    /// its last arc (end just begun), or with an arc before (start at the
    /// node) or after (end at the node); none in the middle of the range.
    #[test]
    fn handoff_partners_are_the_neighbouring_walks() {
        let a = arcs();
        let walk = vec![6, 4, 2];
        let root = |u0: f64, w1: f64| TangentRoot {
            time: 1.0,
            dwell: 0.0,
            line: crate::trajectory::SwitchingLine { theta0: 0.0, y0: 0.0 },
            walk: walk.clone(),
            u0,
            w1,
            end_line: crate::trajectory::SwitchingLine { theta0: 0.0, y0: 0.0 },
        };
        assert!(handoff_partners(&root(0.5, 0.5)).is_empty());
        let ids = |v: &[usize]| walk_id(v).unwrap();
        assert_eq!(handoff_partners(&root(FRAC_PI_3 - 0.01, 0.5)), vec![ids(&walk[1..])]);
        assert_eq!(handoff_partners(&root(0.5, 0.01)), vec![ids(&walk[..2])]);
        let before = handoff_partners(&root(0.01, 0.5));
        assert_eq!(before.len(), 2);
        for id in before {
            let w = tangent::walk_of_id(id).unwrap();
            assert_eq!(&w[1..], &walk[..]);
            assert_eq!(a[w[0]].to(), a[walk[0]].from);
        }
        let after = handoff_partners(&root(0.5, FRAC_PI_3 - 0.01));
        assert_eq!(after.len(), 2);
        for id in after {
            let w = tangent::walk_of_id(id).unwrap();
            assert_eq!(&w[..3], &walk[..]);
            assert_eq!(a[w[3]].from, a[walk[2]].to());
        }
    }
}
