//! The sampling grid of a synthesis table.
//!
//! A table stores the time-optimal cost (and a little more, see
//! [`NodeRecord`](super::record::NodeRecord)) at the nodes of a regular grid over
//! the *canonical* goals of docs/MATH.md §3: positions in the 60° wedge (polar
//! angle in `[0, π/3]`, `|p| ≤ R`) times all headings. Any goal is brought into
//! the wedge with [`fold`] (or [`Sym::canonicalize`](crate::symmetry::Sym::canonicalize)).
//! The wedge is embedded in a rectangle of nodes, `(i·h, (j − 1)·h, −π + k·2π/M)`
//! with `h = R/N`, stored heading-major:
//!
//! ```text
//! index(i, j, k) = (k·(J+1) + j)·(N+1) + i,    J = ⌈N·√3/2⌉ + 1
//! ```
//!
//! The node layout is specified, with the rest of the file format, in
//! docs/format.md.

use crate::error::{fmt_num, Error, Result};
use crate::model::{wrap_angle, Pose};
use crate::symmetry::Sym;
use std::f64::consts::{PI, TAU};
use std::ops::Range;

/// Largest `xy_cells` / `theta_cells` a grid may have.
pub const MAX_CELLS: u32 = 65_535;

/// Largest number of nodes a grid may have (`2^34`; 256 GiB of records).
pub const MAX_NODES: u64 = 1 << 34;

/// Cells are clamped into the rectangle when a goal lies outside it by less
/// than this fraction of a cell (absorbs rounding in canonicalisation).
const EDGE_SLACK: f64 = 1e-9;

/// The shape of a table's grid: extent, position resolution and heading
/// resolution. The node layout is in docs/format.md.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GridSpec {
    /// `R`: the largest `|p|` covered (model units).
    pub extent: f64,
    /// `N`: cells across `[0, R]` (in x; the same spacing `h = R/N` is used in y).
    pub xy_cells: u32,
    /// `M`: heading cells over the full turn `2π`.
    pub theta_cells: u32,
}

impl GridSpec {
    /// A validated grid spec (see [`GridSpec::validate`]).
    pub fn new(extent: f64, xy_cells: u32, theta_cells: u32) -> Result<GridSpec> {
        let s = GridSpec { extent, xy_cells, theta_cells };
        s.validate()?;
        Ok(s)
    }

    /// Check that the spec describes a usable grid: `extent` finite and
    /// positive, `xy_cells` and `theta_cells` in `1..=65535`, and at most
    /// `2^34` nodes. Returns [`Error::InvalidArgument`] naming the problem.
    pub fn validate(&self) -> Result<()> {
        if !(self.extent.is_finite() && self.extent > 0.0) {
            return Err(Error::invalid(
                "extent",
                format!("grid extent must be finite and > 0 (got {})", fmt_num(self.extent)),
            ));
        }
        if !(1..=MAX_CELLS).contains(&self.xy_cells) {
            return Err(Error::invalid(
                "xy_cells",
                format!("grid xy_cells must be in 1..={MAX_CELLS} (got {})", self.xy_cells),
            ));
        }
        if !(1..=MAX_CELLS).contains(&self.theta_cells) {
            return Err(Error::invalid(
                "theta_cells",
                format!("grid theta_cells must be in 1..={MAX_CELLS} (got {})", self.theta_cells),
            ));
        }
        let n = self.node_count();
        if n > MAX_NODES {
            return Err(Error::invalid(
                "node_count",
                format!(
                    "grid has {n} nodes ({} x {} x {}), more than the limit 2^34 = {MAX_NODES}",
                    self.nx(),
                    self.ny(),
                    self.nt()
                ),
            ));
        }
        Ok(())
    }

    /// Node spacing in x and y, `h = R / N`.
    #[inline]
    pub fn h(&self) -> f64 {
        self.extent / self.xy_cells as f64
    }

    /// Heading spacing, `2π / M`.
    #[inline]
    pub fn dtheta(&self) -> f64 {
        TAU / self.theta_cells as f64
    }

    /// `J`: the largest row index, `⌈N·√3/2⌉ + 1` (computed exactly in integers).
    pub fn j_max(&self) -> u32 {
        let n = self.xy_cells as u128;
        // smallest c with c ≥ N·√3/2, i.e. 4c² ≥ 3N²
        let target = 3 * n * n;
        let mut c = (self.xy_cells as f64 * 3f64.sqrt() / 2.0).ceil() as u128;
        while c > 0 && 4 * (c - 1) * (c - 1) >= target {
            c -= 1;
        }
        while 4 * c * c < target {
            c += 1;
        }
        u32::try_from(c + 1).unwrap_or(u32::MAX)
    }

    /// Nodes along x: `N + 1`.
    #[inline]
    pub fn nx(&self) -> u32 {
        self.xy_cells.saturating_add(1)
    }

    /// Nodes along y: `J + 1`.
    #[inline]
    pub fn ny(&self) -> u32 {
        self.j_max().saturating_add(1)
    }

    /// Nodes along the heading: `M` (periodic).
    #[inline]
    pub fn nt(&self) -> u32 {
        self.theta_cells
    }

    /// Nodes in one heading slice, `(N+1)·(J+1)`: the stride of `k` in the linear index.
    #[inline]
    pub fn slice_len(&self) -> u64 {
        self.nx() as u64 * self.ny() as u64
    }

    /// Total number of nodes, `(N+1)·(J+1)·M` (saturating, for unvalidated specs).
    pub fn node_count(&self) -> u64 {
        let n = self.nx() as u128 * self.ny() as u128 * self.nt() as u128;
        u64::try_from(n).unwrap_or(u64::MAX)
    }

    /// Linear index of node `(i, j, k)`: `(k·(J+1) + j)·(N+1) + i`.
    /// Indices must be in range (checked in debug builds).
    #[inline]
    pub fn index(&self, i: u32, j: u32, k: u32) -> u64 {
        debug_assert!(
            i < self.nx() && j < self.ny() && k < self.nt(),
            "node ({i},{j},{k}) outside {self:?}"
        );
        (k as u64 * self.ny() as u64 + j as u64) * self.nx() as u64 + i as u64
    }

    /// Inverse of [`GridSpec::index`]: the `(i, j, k)` of a linear index
    /// (which must be below [`GridSpec::node_count`]; checked in debug builds).
    #[inline]
    pub fn ijk(&self, index: u64) -> (u32, u32, u32) {
        debug_assert!(index < self.node_count(), "node index {index} outside {self:?}");
        let nx = self.nx() as u64;
        let ny = self.ny() as u64;
        let i = index % nx;
        let rest = index / nx;
        let j = rest % ny;
        let k = rest / ny;
        (i as u32, j as u32, k as u32)
    }

    /// The goal at node `(i, j, k)`: `(i·h, (j − 1)·h, −π + k·2π/M)`.
    #[inline]
    pub fn node_pose_ijk(&self, i: u32, j: u32, k: u32) -> Pose {
        let h = self.h();
        Pose::new(i as f64 * h, (j as f64 - 1.0) * h, -PI + k as f64 * self.dtheta())
    }

    /// The goal at a linear node index (see [`GridSpec::node_pose_ijk`]).
    #[inline]
    pub fn node_pose(&self, index: u64) -> Pose {
        let (i, j, k) = self.ijk(index);
        self.node_pose_ijk(i, j, k)
    }

    /// The heading index after `k`, wrapping `M − 1 → 0`.
    #[inline]
    pub fn next_k(&self, k: u32) -> u32 {
        if k + 1 >= self.theta_cells {
            0
        } else {
            k + 1
        }
    }

    /// The interpolation cell of a canonical goal: `(i0, j0, k0, fx, fy, ft)`
    /// such that the goal lies in the cell spanned by nodes `i0..=i0+1`,
    /// `j0..=j0+1` and headings `k0` and [`next_k(k0)`](GridSpec::next_k), at
    /// fractional position `(fx, fy, ft) ∈ [0, 1]³` — the trilinear weights.
    ///
    /// The heading is wrapped, so any finite heading is accepted. Returns `None`
    /// for non-finite goals and for positions outside the node rectangle
    /// `[0, R] × [−h, (J−1)·h]` (positions outside by less than 1e-9 of a cell are
    /// clamped onto its edge). On the far edges the last cell is used with a
    /// fraction of 1. The arithmetic is [`Locator::locate`]'s, the one cell
    /// locator of the crate.
    #[must_use]
    pub fn cell_of(&self, goal: &Pose) -> Option<(u32, u32, u32, f64, f64, f64)> {
        if !goal.is_finite() {
            return None;
        }
        let loc = Locator::new(self);
        let inside = |u: f64, cells: u32| (-EDGE_SLACK..=cells as f64 + EDGE_SLACK).contains(&u);
        if !inside(goal.x * loc.inv_h, self.xy_cells)
            || !inside(goal.y * loc.inv_h + 1.0, self.j_max())
        {
            return None;
        }
        let c = loc.locate(goal.x, goal.y, goal.theta);
        Some((c.i, c.j, c.k, c.fx, c.fy, c.ft))
    }

    /// True when a canonical goal is covered by the table: finite, with `|p| ≤ R`.
    /// (The goal must already be in the wedge; see
    /// [`Sym::canonicalize`](crate::symmetry::Sym::canonicalize).)
    pub fn contains(&self, goal: &Pose) -> bool {
        goal.is_finite() && goal.x.hypot(goal.y) <= self.extent
    }

    /// The node range of an optional shard `(k, n)` ([`GridSpec::shard`]), or
    /// the whole grid for `None`; a bad shard is an error, not a panic.
    pub fn shard_range(&self, shard: Option<(u64, u64)>) -> Result<Range<u64>> {
        shard_range_of(self.node_count(), shard)
    }

    /// Check that a node range lies inside the grid.
    pub fn check_range(&self, range: &Range<u64>) -> Result<()> {
        if range.end > self.node_count() || range.start > range.end {
            return Err(Error::invalid(
                "range",
                format!(
                    "node range {}..{} is outside the grid's {} nodes",
                    range.start,
                    range.end,
                    self.node_count()
                ),
            ));
        }
        Ok(())
    }

    /// Shard `k` of `n`: the `k`-th of `n` contiguous, nearly equal ranges of
    /// node indices (sizes differ by at most one) that together cover
    /// `0..node_count()` in order, for distributed builds.
    ///
    /// # Panics
    /// If `n == 0` or `k >= n`.
    pub fn shard(&self, k: u64, n: u64) -> Range<u64> {
        shard_of(self.node_count(), k, n)
    }
}

/// Shard `k` of `n` of `0..total`: the `k`-th of `n` contiguous, nearly
/// equal ranges (sizes differ by at most one), in order.
///
/// # Panics
/// If `n == 0` or `k >= n`.
pub(crate) fn shard_of(total: u64, k: u64, n: u64) -> Range<u64> {
    assert!(n > 0 && k < n, "shard {k} of {n}: need n > 0 and k < n");
    let at = |s: u64| (total as u128 * s as u128 / n as u128) as u64;
    at(k)..at(k + 1)
}

/// The range of an optional shard `(k, n)` of `0..total` ([`shard_of`]), or
/// all of it for `None`; a bad shard is an error, not a panic.
pub(crate) fn shard_range_of(total: u64, shard: Option<(u64, u64)>) -> Result<Range<u64>> {
    match shard {
        Some((k, n)) if n == 0 || k >= n => {
            Err(Error::invalid("shard", format!("shard {k}/{n}: need 0 ≤ K < N")))
        }
        Some((k, n)) => Ok(shard_of(total, k, n)),
        None => Ok(0..total),
    }
}

/// `sin 120°`.
const SIN_120: f64 = 0.866_025_403_784_438_6;

/// Fold a relative goal into the canonical wedge (docs/MATH.md §3) without
/// trigonometry: of the three 120° rotations of the position, the one with the
/// largest x puts the polar angle in `[−60°, 60°]`; a reflection then makes
/// `y ≥ 0` (the heading flips with it). Returns the element `s` of D3 used and
/// the canonical goal `s.apply_goal(g)`, with the heading as given (not wrapped).
///
/// This is the crate's one fold for table lookups; it agrees with
/// [`Sym::canonicalize`] (the solver's, via `atan2`) up to rounding, except on
/// the wedge's edges, where both answers are canonical goals with the same
/// optimal time (tested on random goals in `tests/table_lookup.rs`).
///
/// # Examples
/// ```
/// use omnisynth::internal::table::grid::fold;
/// use omnisynth::Pose;
/// let (sym, c) = fold(&Pose::new(-1.0, -0.5, 0.3));
/// let ang = c.y.atan2(c.x);
/// assert!((0.0..=std::f64::consts::FRAC_PI_3 + 1e-12).contains(&ang));
/// assert!(sym.apply_goal(&Pose::new(-1.0, -0.5, 0.3)).distance(&c) < 1e-12);
/// ```
#[inline]
#[must_use]
pub fn fold(g: &Pose) -> (Sym, Pose) {
    let (x, y) = (g.x, g.y);
    let (x1, y1) = (-0.5 * x - SIN_120 * y, SIN_120 * x - 0.5 * y); // +120°
    let (x2, y2) = (-0.5 * x + SIN_120 * y, -SIN_120 * x - 0.5 * y); // −120°
                                                                     // Written as selects so random queries cost no branch mispredictions.
    let a = x1 > x;
    let (cx, cy, rot) = if a { (x1, y1, 1) } else { (x, y, 0) };
    let b = x2 > cx;
    let (cx, cy, rot) = if b { (x2, y2, 2) } else { (cx, cy, rot) };
    // Reflect into y ≥ 0 (on y = 0 either heading sign is the same goal by symmetry).
    let reflect = cy < 0.0;
    let theta = if reflect { -g.theta } else { g.theta };
    (Sym { rot, reflect }, Pose::new(cx, cy.abs(), theta))
}

/// The sign bit of an f64.
const SIGN_BIT: u64 = 1 << 63;

/// The canonical goal of [`fold`] without the group element, by three
/// mirrors instead of choosing among rotations (every mirror in D3 negates
/// the heading): into `y ≥ 0`, across the line at 60° when above it (polar
/// angle `α → 120° − α`), and into `y ≥ 0` again. No selects: the second
/// mirror moves the point by `−2·min(d, 0)·n` (`d = n·p`, `n` the line's
/// unit normal) and each heading flip is the sign bit of a quantity already
/// computed. The lookups' fold; it agrees with [`fold`] up to rounding
/// except on the wedge's edges, where both are canonical goals with the same
/// optimal time (tested below).
#[inline(always)]
#[must_use]
pub(crate) fn fold_goal(x: f64, y: f64, theta: f64) -> (f64, f64, f64) {
    let flip1 = y.to_bits() & SIGN_BIT;
    let y = y.abs();
    // n = (sin 60°, −cos 60°): d < 0 above the line.
    let d = SIN_120 * x - 0.5 * y;
    let d = if d < 0.0 { d } else { 0.0 };
    let (x, y) = (x - 2.0 * SIN_120 * d, y + d);
    let flip = flip1 ^ (d.to_bits() & SIGN_BIT) ^ (y.to_bits() & SIGN_BIT);
    (x, y.abs(), f64::from_bits(theta.to_bits() ^ flip))
}

/// A grid cell located by [`Locator::locate`]: the low corner `(i, j, k)`,
/// the next heading index `k1` (periodic) and the trilinear weights.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cell {
    /// Low corner's x index (`0..N`).
    pub i: u32,
    /// Low corner's y index (`0..J`).
    pub j: u32,
    /// Low corner's heading index (`0..M`).
    pub k: u32,
    /// The heading index after `k` (`k + 1`, or 0 after `M − 1`).
    pub k1: u32,
    /// Fraction along x in `[0, 1]`.
    pub fx: f64,
    /// Fraction along y in `[0, 1]`.
    pub fy: f64,
    /// Fraction along the heading in `[0, 1]`.
    pub ft: f64,
}

/// The constants of a grid that locating a goal needs, precomputed (no
/// division on the lookup path). The crate's one cell locator: the table
/// lookup, the seeded re-solve and [`GridSpec::cell_of`] all use it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Locator {
    inv_h: f64,
    inv_dtheta: f64,
    cells_x: u32,
    cells_y: u32,
    cells_t: u32,
    stride_y: usize,
    stride_t: usize,
}

impl Locator {
    /// The locator of a grid.
    #[must_use]
    pub fn new(s: &GridSpec) -> Locator {
        Locator {
            inv_h: 1.0 / s.h(),
            inv_dtheta: 1.0 / s.dtheta(),
            cells_x: s.xy_cells,
            cells_y: s.j_max(),
            cells_t: s.theta_cells,
            stride_y: s.nx() as usize,
            stride_t: s.slice_len() as usize,
        }
    }

    /// The cell of a canonical goal `(x, y, θ)`: positions are clamped into
    /// the node rectangle, any finite heading is wrapped (a NaN lands in cell 0;
    /// callers check finiteness first).
    #[inline]
    #[must_use]
    pub fn locate(&self, x: f64, y: f64, theta: f64) -> Cell {
        let (i, fx) = axis(x * self.inv_h, self.cells_x);
        let (j, fy) = axis(y * self.inv_h + 1.0, self.cells_y);
        let th = if (-PI..=PI).contains(&theta) { theta } else { wrap_angle(theta) };
        let m = self.cells_t as f64;
        let mut w = (th + PI) * self.inv_dtheta;
        if w >= m {
            w -= m;
        }
        let w = w.max(0.0);
        let k = (w as u32).min(self.cells_t - 1);
        let k1 = if k + 1 == self.cells_t { 0 } else { k + 1 };
        Cell { i, j, k, k1, fx, fy, ft: (w - k as f64).min(1.0) }
    }

    /// Record indices of the cell's low `(i, j)` corner in its two heading
    /// slices `k` and `k1`; the other corners are `+1` (x) and `+ stride_y()` (y).
    #[inline]
    #[must_use]
    pub fn bases(&self, c: &Cell) -> (usize, usize) {
        let base = c.j as usize * self.stride_y + c.i as usize;
        (c.k as usize * self.stride_t + base, c.k1 as usize * self.stride_t + base)
    }

    /// The index stride of `j` (nodes per row, `N + 1`).
    #[inline]
    #[must_use]
    pub fn stride_y(&self) -> usize {
        self.stride_y
    }
}

/// Cells of margin the [`WedgeLayout`] keeps around the canonical wedge on
/// each side of a row, so that goals the fold leaves outside the wedge by
/// rounding still find their cell stored.
const WEDGE_MARGIN_CELLS: f64 = 1.0;

/// One cell row `j` of a [`WedgeLayout`] (u32 indices: a slice of a valid
/// grid has fewer than 2^32 nodes, and index sums of u32s cannot overflow).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct WedgeRow {
    /// Index in a slice of node `(lo, j)`, the row's first stored cell's low corner.
    pub(crate) start: u32,
    /// Index distance from node `(i, j)` to node `(i, j + 1)`.
    pub(crate) up: u32,
    /// First stored cell of the row.
    pub(crate) lo: u32,
    /// Last stored cell of the row.
    pub(crate) hi: u32,
}

/// The stored rows of a compact per-node array (the kiwi's wedge, a
/// layout's sector), from the stored cells `(first i, last i)` of each
/// cell row `j ≥ 1`.
pub(crate) struct CompactRows {
    /// The cell rows `0..J` (cell row 0, never reached by a canonical goal,
    /// maps onto row 1).
    pub(crate) rows: Vec<WedgeRow>,
    /// The stored node rows `(j, first i, last i)`, `j = 1..=J`.
    pub(crate) node_rows: Vec<(u32, u32, u32)>,
    /// Stored nodes per heading slice.
    pub(crate) slice: u32,
}

impl CompactRows {
    /// The rows of `cj` cell rows of `n` cells whose stored cells are
    /// `cells(j)` (called once per row `j = 1..J`).
    pub(crate) fn new(n: u32, cj: u32, cells: impl Fn(u32) -> (u32, u32)) -> CompactRows {
        let spans: Vec<(u32, u32)> =
            (0..cj).map(|j| if j == 0 { (0, 0) } else { cells(j) }).collect();
        // Node row j (1..=J) holds the nodes of cell rows j − 1 (as their
        // top) and j, those of the two in 1..J (J ≥ 2, so one at least).
        let mut node_rows = Vec::with_capacity(cj as usize);
        let mut first = Vec::with_capacity(cj as usize);
        let mut len = 0u64;
        for j in 1..=cj {
            let (mut lo, mut hi) = (n, 0);
            for c in [j - 1, j].into_iter().filter(|c| (1..cj).contains(c)) {
                let (l, h) = spans[c as usize];
                (lo, hi) = (lo.min(l), hi.max(h + 1));
            }
            // (index of the row's first node, its i)
            first.push((len, lo));
            node_rows.push((j, lo, hi));
            len += (hi - lo + 1) as u64;
        }
        // Index in a slice of node (i, j), i stored in row j.
        let at = |i: u32, j: u32| -> u32 {
            let (f, lo) = first[j as usize - 1];
            u32::try_from(f + (i - lo) as u64).expect("a slice of a valid grid has < 2^32 nodes")
        };
        let rows = (0..cj)
            .map(|j| {
                let j = j.max(1);
                let (lo, hi) = spans[j as usize];
                WedgeRow { start: at(lo, j), up: at(lo, j + 1) - at(lo, j), lo, hi }
            })
            .collect();
        let slice = u32::try_from(len).expect("a slice of a valid grid has < 2^32 nodes");
        CompactRows { rows, node_rows, slice }
    }

    /// The grid node `(i, j, k)` of every stored index of `theta_cells`
    /// heading slices of `node_rows`, in storage order.
    ///
    /// Plain loops rather than nested `flat_map`s: the optimised `FlatMap`
    /// branches on its not-yet-written inner iterator in a way valgrind's
    /// memcheck reports as a use of uninitialised memory (a false positive
    /// in safe code, but it would hide real reports in the C ABI's valgrind
    /// run).
    pub(crate) fn nodes(node_rows: &[(u32, u32, u32)], theta_cells: u32) -> Vec<(u32, u32, u32)> {
        let per_slice: usize = node_rows.iter().map(|&(_, lo, hi)| (hi - lo + 1) as usize).sum();
        let mut out = Vec::with_capacity(per_slice * theta_cells as usize);
        for k in 0..theta_cells {
            for &(j, lo, hi) in node_rows {
                for i in lo..=hi {
                    out.push((i, j, k));
                }
            }
        }
        out
    }
}

/// The record indices of a located cell's corners in a [`WedgeLayout`]
/// array: the low `(i, j)` corner of heading slices `k` (`b0`) and `k1`
/// (`b1`); the other corners are `+1` (x), `+ up` (y) and `+ up + 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Corners {
    /// The low corner in slice `k`.
    pub b0: usize,
    /// The low corner in slice `k1`.
    pub b1: usize,
    /// Index distance from a node to the node above it (`j + 1`).
    pub up: usize,
}

/// A compact layout for per-node lookup arrays: in each heading slice, only
/// the nodes of the cells that canonical goals (polar angle in `[0, π/3]`,
/// `|p| ≤ R`, `y ≥ 0`) can fall in, plus [`WEDGE_MARGIN_CELLS`] on each side
/// of a row, row after row from `j = 1`: 64% of the grid's nodes (the wedge
/// fills about 60% of the node rectangle), so an array is that much smaller
/// in the cache. The records themselves stay in grid order.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct WedgeLayout {
    /// Cell rows `0..J`; row 0 (below `y = 0`) is never stored and maps to row 1.
    rows: Vec<WedgeRow>,
    /// Stored nodes per heading slice.
    slice: u32,
    /// The stored node rows: `(j, first i, last i)`.
    node_rows: Vec<(u32, u32, u32)>,
    /// `1 / h`.
    inv_h: f64,
    /// `1 / Δθ`.
    inv_dtheta: f64,
    /// `J`, the number of cell rows (at least 2).
    cells_y: u32,
    /// `M`, the number of heading cells.
    cells_t: u32,
}

impl WedgeLayout {
    /// The layout of a (validated) grid.
    pub(crate) fn new(s: &GridSpec) -> WedgeLayout {
        let (n, cj) = (s.xy_cells, s.j_max());
        // Stored cells of cell row j ≥ 1 (y in [(j−1)h, jh], in cell units):
        // x ≥ y/√3 on the wedge and x ≤ √(N² − y²) in the disc.
        let cells = |j: u32| -> (u32, u32) {
            let y = (j - 1) as f64;
            let lo = (y / 3f64.sqrt() - WEDGE_MARGIN_CELLS).floor().max(0.0);
            let hi = ((n as f64).powi(2) - y * y).max(0.0).sqrt() + WEDGE_MARGIN_CELLS;
            let hi = (hi.floor() as u32).min(n - 1);
            ((lo as u32).min(hi), hi)
        };
        let CompactRows { rows, node_rows, slice } = CompactRows::new(n, cj, cells);
        WedgeLayout {
            rows,
            slice,
            node_rows,
            inv_h: 1.0 / s.h(),
            inv_dtheta: 1.0 / s.dtheta(),
            cells_y: cj,
            cells_t: s.theta_cells,
        }
    }

    /// The grid node `(i, j, k)` of every stored index, in storage order.
    pub(crate) fn nodes(&self, s: &GridSpec) -> Vec<(u32, u32, u32)> {
        CompactRows::nodes(&self.node_rows, s.theta_cells)
    }

    /// The cell of a canonical goal (heading in `[−π, π]`, position in the
    /// wedge up to rounding) among the stored cells, and its corners'
    /// indices: [`Locator::locate`] fused with the row lookup, without its
    /// clamps. Cell indices are clamped into the stored cells (a no-op for
    /// every goal the fold produces: the margin absorbs its rounding) and the
    /// fractions are taken from the clamped indices, so that they always
    /// locate the goal itself (a little outside `[0, 1]` where it lies a
    /// little outside the cells).
    #[inline(always)]
    pub(crate) fn locate(&self, x: f64, y: f64, theta: f64) -> (Cell, Corners) {
        let v = y * self.inv_h + 1.0;
        let j = (v as u32).max(1).min(self.cells_y - 1);
        let row = self.rows[j as usize];
        let u = x * self.inv_h;
        let i = (u as u32).max(row.lo).min(row.hi);
        let base = row.start as u64 + (i - row.lo) as u64;
        let w = (theta + PI) * self.inv_dtheta;
        let k = (w as u32).min(self.cells_t - 1);
        let k1 = if k + 1 == self.cells_t { 0 } else { k + 1 };
        let cell = Cell { i, j, k, k1, fx: u - i as f64, fy: v - j as f64, ft: w - k as f64 };
        let at = Corners {
            b0: (k as u64 * self.slice as u64 + base) as usize,
            b1: (k1 as u64 * self.slice as u64 + base) as usize,
            up: row.up as usize,
        };
        (cell, at)
    }
}

/// Cell index and fraction along an axis with nodes `0..=cells`, `u` in cell
/// units, clamped into `[0, cells]`.
#[inline]
fn axis(u: f64, cells: u32) -> (u32, f64) {
    let u = u.clamp(0.0, cells as f64);
    let i = (u as u32).min(cells - 1);
    (i, u - i as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use omnisynth_testkit::unit;

    #[test]
    fn j_max_matches_formula() {
        for n in 1..=2000u32 {
            let s = GridSpec { extent: 1.0, xy_cells: n, theta_cells: 1 };
            let want = (n as f64 * 3f64.sqrt() / 2.0).ceil() as u32 + 1;
            assert_eq!(s.j_max(), want, "N={n}");
            // the top row reaches R·sin 60°
            assert!((s.j_max() - 1) as f64 * s.h() >= s.extent * 3f64.sqrt() / 2.0);
        }
        let s = GridSpec { extent: 1.0, xy_cells: 4, theta_cells: 6 };
        assert_eq!((s.nx(), s.ny(), s.nt(), s.node_count()), (5, 6, 6, 180));
    }

    #[test]
    fn validate_rejects() {
        let ok = GridSpec { extent: 2.0, xy_cells: 10, theta_cells: 12 };
        assert!(ok.validate().is_ok());
        for (s, word) in [
            (GridSpec { extent: 0.0, ..ok }, "extent"),
            (GridSpec { extent: -1.0, ..ok }, "extent"),
            (GridSpec { extent: f64::NAN, ..ok }, "extent"),
            (GridSpec { extent: f64::INFINITY, ..ok }, "extent"),
            (GridSpec { xy_cells: 0, ..ok }, "xy_cells"),
            (GridSpec { xy_cells: 65_536, ..ok }, "xy_cells"),
            (GridSpec { xy_cells: u32::MAX, ..ok }, "xy_cells"),
            (GridSpec { theta_cells: 0, ..ok }, "theta_cells"),
            (GridSpec { theta_cells: u32::MAX, ..ok }, "theta_cells"),
            (GridSpec { extent: 1.0, xy_cells: 65_535, theta_cells: 65_535 }, "2^34"),
        ] {
            match s.validate() {
                Err(Error::InvalidArgument { message: m, .. }) => assert!(m.contains(word), "{m}"),
                other => panic!("{s:?}: {other:?}"),
            }
        }
        // the largest N with M = 1 fits
        assert!(GridSpec { extent: 1.0, xy_cells: 65_535, theta_cells: 1 }.validate().is_ok());
    }

    /// The compact layout stores every cell a folded goal can fall in: its
    /// cell is the grid's own (no clamping), and its eight corner indices
    /// address the grid nodes of that cell, on grids from one cell to the
    /// default table's shape, for random goals and the wedge's edges.
    #[test]
    fn wedge_layout_holds_every_folded_goal() {
        let mut rng = 0x3ED6_E001;
        for (extent, n, m) in
            [(12.0, 96, 48), (2.0, 4, 8), (1.0, 1, 1), (3.0, 2, 3), (5.0, 7, 13), (40.0, 33, 24)]
        {
            let s = GridSpec::new(extent, n, m).unwrap();
            let w = WedgeLayout::new(&s);
            let nodes: Vec<(u32, u32, u32)> = w.nodes(&s);
            assert_eq!(nodes.len(), w.slice as usize * m as usize);
            let loc = Locator::new(&s);
            let mut goals: Vec<Pose> = (0..20_000)
                .map(|_| {
                    let (r, a) = (extent * unit(&mut rng).sqrt(), TAU * unit(&mut rng));
                    Pose::new(r * a.cos(), r * a.sin(), PI * (2.0 * unit(&mut rng) - 1.0))
                })
                .collect();
            // The wedge's corners and edges, the disc's rim and the heading's ends.
            for (r, a) in [(0.0, 0.0), (extent, 0.0), (extent, PI / 3.0), (extent, 1e-17)] {
                for th in [-PI, PI, 0.0] {
                    goals.push(Pose::new(r * f64::cos(a), r * f64::sin(a), th));
                    goals.push(Pose::new(0.5 * r * f64::cos(a), 0.5 * r * f64::sin(a), th));
                }
            }
            for g in goals {
                let (_, c) = fold(&g);
                let th = if c.theta.abs() <= PI { c.theta } else { wrap_angle(c.theta) };
                let want = loc.locate(c.x, c.y, th);
                let (got, at) = w.locate(c.x, c.y, th);
                assert_eq!((got.i, got.j), (want.i, want.j), "{g:?}");
                for (a, b) in [(got.fx, want.fx), (got.fy, want.fy)] {
                    assert!((a - b).abs() < 1e-9, "{g:?}: fractions {got:?} vs {want:?}");
                }
                // The same heading; at θ = π the last cell's far end (ft = 1)
                // rather than the first cell's near end.
                let turn = |k: u32, ft: f64| (k as f64 + ft).rem_euclid(m as f64);
                let d = (turn(got.k, got.ft) - turn(want.k, want.ft)).abs();
                assert!(d.min(m as f64 - d) < 1e-9, "{g:?}: heading {got:?} vs {want:?}");
                assert!((-1e-12..=1.0 + 1e-12).contains(&got.ft), "{g:?}: {got:?}");
                assert_eq!(got.k1, (got.k + 1) % m);
                let (i, j, k, k1) = (got.i, got.j, got.k, got.k1);
                assert_eq!(nodes[at.b0], (i, j, k));
                assert_eq!(nodes[at.b0 + 1], (i + 1, j, k));
                assert_eq!(nodes[at.b0 + at.up], (i, j + 1, k));
                assert_eq!(nodes[at.b0 + at.up + 1], (i + 1, j + 1, k));
                assert_eq!(nodes[at.b1], (i, j, k1));
                assert_eq!(nodes[at.b1 + at.up + 1], (i + 1, j + 1, k1));
            }
        }
        // The default table's shape keeps 64% of the grid's nodes.
        let s = GridSpec::new(12.0, 96, 48).unwrap();
        let kept = WedgeLayout::new(&s).nodes(&s).len() as f64 / s.node_count() as f64;
        assert!((0.6..0.66).contains(&kept), "{kept}");
    }

    /// The lookups' fold gives `fold`'s canonical goal up to rounding off the
    /// wedge's edges, and a goal in the wedge with the heading negated or not
    /// everywhere.
    #[test]
    fn fold_goal_matches_fold() {
        let mut rng = 0x3ED6_E002;
        let mut goals: Vec<Pose> = (0..200_000)
            .map(|_| {
                let r = 30.0 * unit(&mut rng) - 15.0;
                Pose::new(r, 30.0 * unit(&mut rng) - 15.0, PI * (2.0 * unit(&mut rng) - 1.0))
            })
            .collect();
        for a in (0..12).map(|k| k as f64 * PI / 6.0) {
            goals.push(Pose::new(2.0 * a.cos(), 2.0 * a.sin(), 0.7));
        }
        goals.extend([
            Pose::new(0.0, 0.0, 0.3),
            Pose::new(0.0, -0.0, -0.3),
            Pose::new(-1.0, 0.0, 1.0),
        ]);
        for g in goals {
            let (_, c) = fold(&g);
            let (x, y, th) = fold_goal(g.x, g.y, g.theta);
            let ang = y.atan2(x);
            assert!(y >= 0.0 && ang <= PI / 3.0 + 1e-12, "{g:?} folds to ({x}, {y}, {th})");
            assert!((x.hypot(y) - g.x.hypot(g.y)).abs() < 1e-12, "{g:?}");
            assert!(th == g.theta || th == -g.theta, "{g:?}: {th}");
            let edge = c.y.abs() < 1e-9 || (c.y.atan2(c.x) - PI / 3.0).abs() < 1e-9;
            if !edge {
                let d = (x - c.x).hypot(y - c.y);
                assert!(d < 1e-12 && th == c.theta, "{g:?}: ({x}, {y}, {th}) vs {c:?}");
            }
        }
    }

    #[test]
    fn cell_edges() {
        let s = GridSpec { extent: 2.0, xy_cells: 4, theta_cells: 6 };
        let (i0, j0, k0, fx, fy, ft) = s.cell_of(&Pose::new(2.0, 0.0, PI)).unwrap();
        assert_eq!((i0, j0, k0), (3, 1, 0));
        assert!((fx - 1.0).abs() < 1e-12 && fy.abs() < 1e-12 && ft.abs() < 1e-12);
        assert!(s.cell_of(&Pose::new(-1e-18, 0.0, 0.0)).is_some());
        assert!(s.cell_of(&Pose::new(-0.01, 0.0, 0.0)).is_none());
        assert!(s.cell_of(&Pose::new(2.01, 0.0, 0.0)).is_none());
        assert!(s.cell_of(&Pose::new(1.0, -0.5, 0.0)).is_some());
        assert!(s.cell_of(&Pose::new(1.0, -0.51, 0.0)).is_none());
        assert!(s.cell_of(&Pose::new(1.0, 0.0, f64::NAN)).is_none());
        // heading just below π lands in the last heading cell, wrapping to k = 0
        let (_, _, k0, _, _, ft) = s.cell_of(&Pose::new(1.0, 0.0, PI - 1e-9)).unwrap();
        assert_eq!(k0, 5);
        assert!(ft > 0.99);
        assert_eq!(s.next_k(5), 0);
    }
}
