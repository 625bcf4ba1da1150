//! The table-seeded exact re-solve behind [`Table::solve`](super::Table::solve).
//!
//! A query is folded and located in the main grid. Where the cell's eight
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

use super::grid::{fold, Cell, GridSpec, Locator};
use super::normaliser::{node_ratio, normaliser};
use super::record::NodeRecord;
use crate::model::{wrap_angle, Pose};
use crate::solver::newton;
use crate::solver::solve;
use crate::solver::tangent::certified::{certify_walk, Certified};
use crate::solver::tangent::{self};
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
    #[must_use]
    pub fn of(loc: &Locator, c: &Pose) -> CellCorners {
        let cell = loc.locate(c.x, c.y, c.theta);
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
/// spec); `None` sends the goal to the full solver.
///
/// Only cells whose eight corners agree are re-solved from the table (see
/// the module docs); a tangent walk is solved by [`solve_walk`], falling back
/// to [`tangent::solve_walk_id`] where that is unsure.
pub(crate) fn solve_seeded(
    loc: &Locator,
    spec: &GridSpec,
    records: &[NodeRecord],
    g: &Pose,
) -> Option<Trajectory> {
    let g = g.wrapped();
    if g.x.hypot(g.y) <= SEEDED_MIN_RADIUS {
        return None;
    }
    let (sym, c) = fold(&g);
    let cc = CellCorners::of(loc, &c);
    let corner = cc.load(records);
    let family = cc.agreed_family_of(&corner)?;
    let r = corner[cc.nearest_corner];
    let seed = interpolated_seed(&corner, &cc.weights, r);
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
    let limit = interpolated_cost(spec, &corner, &cc, &c) * (1.0 + SEEDED_ACCEPT_REL);
    if !(b.time() <= limit) {
        return None;
    }
    Some(solve::unfold_owned(b, sym))
}

#[cfg(test)]
mod tests {
    use super::*;
    use omnisynth_testkit::unit;
    use std::f64::consts::{FRAC_PI_3, PI};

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
