//! A table's grids: the main grid and an optional finer *inner* grid near the start.
//!
//! The optimal time has a cone at the start, so it is not smooth on the main
//! grid's scale where both `|p|` and `|θ|` are small, which is where a
//! planner's short edges are. An inner grid over the same canonical wedge,
//! with a smaller extent and a finer spacing (by default `R_in = 6h` with
//! spacing `h/4`, [`TableGrids::auto`]), follows it: the lookups use it for
//! `|p| ≤ R_in`, blended linearly to the main grid over the outermost
//! [`BLEND_WIDTH`] of its disc (docs/MATH.md §8).
//!
//! A file stores the main grid's records first, then the inner grid's (each
//! in its own [`GridSpec::index`] order; docs/format.md). Shards are
//! contiguous ranges of that combined index ([`TableGrids::shard`]); builders
//! split a range into its parts ([`TableGrids::parts`]) and build each on its
//! own grid.

use super::grid::GridSpec;
use crate::error::{fmt_num, Error, Result};
use crate::model::Pose;
use std::ops::Range;

/// Fraction of the inner grid's extent over which the lookups blend from the
/// inner to the main grid (`|p|` from `(1 − BLEND_WIDTH)·R_in` to `R_in`).
pub const BLEND_WIDTH: f64 = 0.2;

/// [`TableGrids::auto`]'s inner extent in main-grid spacings (`R_in = 6h`:
/// the near-start region `|p| < 0.5` of the default table plus a margin).
pub const AUTO_INNER_CELLS: u32 = 6;

/// [`TableGrids::auto`]'s refinement: the inner spacing is `h / AUTO_REFINE`.
pub const AUTO_REFINE: u32 = 4;

/// Main grids with fewer cells than this get no inner grid from
/// [`TableGrids::auto`] (the inner disc would cover most of the table).
pub const AUTO_MIN_CELLS: u32 = 16;

/// The grids of one table: the main grid and an optional inner grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TableGrids {
    /// The main grid, over the whole extent.
    pub outer: GridSpec,
    /// The finer grid near the start, if any.
    pub inner: Option<GridSpec>,
}

/// Which of a table's grids a node belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// The main grid.
    Outer,
    /// The inner grid.
    Inner,
}

impl From<GridSpec> for TableGrids {
    fn from(outer: GridSpec) -> TableGrids {
        TableGrids { outer, inner: None }
    }
}

impl From<&GridSpec> for TableGrids {
    fn from(outer: &GridSpec) -> TableGrids {
        TableGrids { outer: *outer, inner: None }
    }
}

impl TableGrids {
    /// Validated grids (see [`TableGrids::validate`]).
    ///
    /// # Examples
    /// ```
    /// use omnisynth::table::{GridSpec, TableGrids};
    /// # fn main() -> Result<(), omnisynth::Error> {
    /// let outer = GridSpec::new(12.0, 96, 48)?;
    /// let grids = TableGrids::auto(outer);
    /// assert_eq!(grids.inner, Some(GridSpec::new(0.75, 24, 48)?));
    /// assert_eq!(grids.node_count(), outer.node_count() + 25 * 23 * 48);
    /// # Ok(())
    /// # }
    /// ```
    pub fn new(outer: GridSpec, inner: Option<GridSpec>) -> Result<TableGrids> {
        let g = TableGrids { outer, inner };
        g.validate()?;
        Ok(g)
    }

    /// The main grid with the default inner grid: extent
    /// [`AUTO_INNER_CELLS`]`·h`, spacing `h / `[`AUTO_REFINE`], the main
    /// grid's heading cells; none for main grids of fewer than
    /// [`AUTO_MIN_CELLS`] cells.
    #[must_use]
    pub fn auto(outer: GridSpec) -> TableGrids {
        let inner = (outer.xy_cells >= AUTO_MIN_CELLS).then(|| GridSpec {
            extent: AUTO_INNER_CELLS as f64 * outer.h(),
            xy_cells: AUTO_INNER_CELLS * AUTO_REFINE,
            theta_cells: outer.theta_cells,
        });
        TableGrids { outer, inner }
    }

    /// Both grids are valid, the inner extent is below the main one, its
    /// spacings are no coarser than the main grid's, and the combined node
    /// count stays below [`MAX_NODES`](super::grid::MAX_NODES).
    pub fn validate(&self) -> Result<()> {
        self.outer.validate()?;
        if let Some(inner) = &self.inner {
            inner
                .validate()
                .map_err(|e| Error::invalid("inner grid", format!("inner grid: {e}")))?;
            if !(inner.extent < self.outer.extent) {
                return Err(Error::invalid(
                    "inner grid",
                    format!(
                        "inner grid: its extent {} must be below the main grid's {}",
                        fmt_num(inner.extent),
                        fmt_num(self.outer.extent)
                    ),
                ));
            }
            if inner.h() > self.outer.h() || inner.dtheta() > self.outer.dtheta() {
                return Err(Error::invalid(
                    "inner grid",
                    format!(
                        "inner grid: its spacings (h {}, Δθ {}) must be no coarser than the main grid's (h {}, Δθ {})",
                        inner.h(),
                        inner.dtheta(),
                        self.outer.h(),
                        self.outer.dtheta()
                    ),
                ));
            }
            if self.node_count() > super::grid::MAX_NODES {
                return Err(Error::invalid(
                    "grid",
                    format!(
                        "{} nodes in all, more than the limit {}",
                        self.node_count(),
                        super::grid::MAX_NODES
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Nodes of the main grid (the inner grid's come after them).
    #[must_use]
    pub fn outer_count(&self) -> u64 {
        self.outer.node_count()
    }

    /// Nodes of both grids.
    #[must_use]
    pub fn node_count(&self) -> u64 {
        self.outer_count().saturating_add(self.inner.map_or(0, |g| g.node_count()))
    }

    /// The grid and the grid's own index of table node `index` (which must
    /// be below [`TableGrids::node_count`]).
    #[must_use]
    pub fn locate_node(&self, index: u64) -> (Part, &GridSpec, u64) {
        let n = self.outer_count();
        match &self.inner {
            Some(inner) if index >= n => (Part::Inner, inner, index - n),
            _ => (Part::Outer, &self.outer, index),
        }
    }

    /// The goal at table node `index`.
    #[must_use]
    pub fn node_pose(&self, index: u64) -> Pose {
        let (_, spec, local) = self.locate_node(index);
        spec.node_pose(local)
    }

    /// The parts of a table node range: for each grid it meets, the grid,
    /// the table index of the grid's first node, and the range in the grid's
    /// own indices (in table order).
    #[must_use]
    pub fn parts(&self, range: &Range<u64>) -> Vec<(Part, GridSpec, u64, Range<u64>)> {
        let n = self.outer_count();
        let mut out = Vec::with_capacity(2);
        if range.start < n.min(range.end) {
            out.push((Part::Outer, self.outer, 0, range.start..range.end.min(n)));
        }
        if let Some(inner) = self.inner {
            let (a, b) = (range.start.max(n), range.end.min(self.node_count()));
            if a < b {
                out.push((Part::Inner, inner, n, a - n..b - n));
            }
        }
        out
    }

    /// Shard `k` of `n` of the combined index (see [`GridSpec::shard`]).
    ///
    /// # Panics
    /// If `n == 0` or `k >= n`.
    #[must_use]
    pub fn shard(&self, k: u64, n: u64) -> Range<u64> {
        super::grid::shard_of(self.node_count(), k, n)
    }

    /// The node range of an optional shard `(k, n)`, or all nodes for
    /// `None`; a bad shard is an error, not a panic.
    pub fn shard_range(&self, shard: Option<(u64, u64)>) -> Result<Range<u64>> {
        super::grid::shard_range_of(self.node_count(), shard)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_parts_and_shards() {
        let outer = GridSpec::new(12.0, 96, 48).unwrap();
        let g = TableGrids::auto(outer);
        let inner = g.inner.unwrap();
        assert_eq!(inner, GridSpec::new(0.75, 24, 48).unwrap());
        assert!((inner.h() - outer.h() / 4.0).abs() < 1e-15);
        assert!(g.validate().is_ok());
        assert_eq!(TableGrids::auto(GridSpec::new(2.0, 8, 8).unwrap()).inner, None);
        let n = g.outer_count();
        // The combined index: inner nodes after the main grid's.
        assert_eq!(g.node_pose(n + 5), inner.node_pose(5));
        assert_eq!(g.node_pose(7), outer.node_pose(7));
        // Shards tile the combined index; a straddling range splits in two.
        let mut next = 0;
        for k in 0..7 {
            let r = g.shard(k, 7);
            assert_eq!(r.start, next);
            next = r.end;
        }
        assert_eq!(next, g.node_count());
        let p = g.parts(&(n - 3..n + 4));
        assert_eq!(p.len(), 2);
        assert_eq!((p[0].0, p[0].2, p[0].3.clone()), (Part::Outer, 0, n - 3..n));
        assert_eq!((p[1].0, p[1].2, p[1].3.clone()), (Part::Inner, n, 0..4));
        assert_eq!(g.parts(&(n..n)).len(), 0);
        assert!(g.shard_range(Some((3, 3))).is_err());
    }

    #[test]
    fn invalid_inner_grids_are_errors() {
        let outer = GridSpec::new(2.0, 16, 16).unwrap();
        for (inner, what) in [
            (GridSpec { extent: 2.0, xy_cells: 64, theta_cells: 16 }, "extent"),
            (GridSpec { extent: 1.0, xy_cells: 4, theta_cells: 16 }, "spacings"),
            (GridSpec { extent: 1.0, xy_cells: 16, theta_cells: 8 }, "spacings"),
            (GridSpec { extent: 1.0, xy_cells: 0, theta_cells: 16 }, "inner grid"),
        ] {
            let e = TableGrids::new(outer, Some(inner)).unwrap_err().to_string();
            assert!(e.contains(what), "{inner:?}: {e}");
        }
    }
}
