//! Lookups in the table of a wheel layout other than the kiwi (format
//! version 3): the kiwi's interpolation, inner grid and admissible lower
//! bound (docs/MATH.md §8, §9) for any layout (§11), on the layout's own
//! wedge ([`Wedge`]) and node positions ([`Geometry`]).
//!
//! * The cost interpolates `T / B` trilinearly and multiplies by `B`, with
//!   `B` the layout's normaliser ([`layout_normaliser`]: the faded time of
//!   the single constant-control segment, the layout's first-order time of
//!   the goal's logarithm); near the start it reads the inner grid, blended
//!   to the main grid over the outer [`BLEND_WIDTH`] of its disc.
//! * The lower bound is `max` over the cell's eight nodes `n` of
//!   `T(n) − F(log(q⁻¹∘n))`, `F` the layout's first-order time, and the
//!   global bounds `|θ|/max|ω|` and `|p|/max|u|` (§11.6): admissible for any
//!   nodes by the triangle inequality, given exact node times.
//!
//! The kiwi's tables keep their own fast paths (src/table/lookup.rs: the
//! trigonometry-free fold, the kiwi's closed-form normaliser and bound).

use super::grid::{Cell, CompactRows, Corners, GridSpec, WedgeRow};
use super::nested::{TableGrids, BLEND_WIDTH};
use super::normaliser::{fmax, layout_node_ratio, layout_normaliser};
use super::record::NodeRecord;
use super::wedge::{Geometry, Wedge};
use crate::layout::Layout;
use crate::model::{wrap_angle, Pose};
use crate::solver::layouts::solve_relative_with;
use crate::solver::limits::MAX_DISTANCE;
use crate::trajectory::Family;
use rayon::prelude::*;
use std::f64::consts::PI;

/// Cells of margin kept around the wedge's sector in each row (as the
/// kiwi's [`WedgeLayout`](super::grid::WedgeLayout)): goals the fold leaves
/// outside the sector by rounding still find their cell stored.
const MARGIN_CELLS: f64 = 1.0;

/// Relative rounding of an f32 time (half an ulp, doubled for safety).
const F32_REL: f64 = 1.2e-7;

/// Slack of the lower bound per unit of extent and of row size: covers the
/// f64 rounding of the offsets to the corners, of their logarithms (library
/// trigonometry, within an ulp or two) and of the first-order times.
const LB_SLACK: f64 = 1e-13;

/// The global bounds are computed a hair low (`|θ|/max|ω|` is exact for a
/// pure spin, and its division rounds).
const GLOBAL_KEEP: f64 = 1.0 - 1e-15;

/// `(φ/2)·cot(φ/2)` (1 at 0) for `|φ| ≤ π`: the library's `tan`, its series
/// below 1e-3 (truncation below 1e-20 there).
#[inline]
fn half_cot(phi: f64) -> f64 {
    if phi.abs() < 1e-3 {
        let z = phi * phi;
        1.0 - z * (1.0 / 12.0 + z * (1.0 / 720.0))
    } else {
        0.5 * phi / (0.5 * phi).tan()
    }
}

/// The compact layout of a layout table's per-node lookup arrays: in each
/// heading slice only the nodes of cells within [`MARGIN_CELLS`] of the
/// wedge's sector, row after row from `j = 1` (as the kiwi's
/// [`WedgeLayout`](super::grid::WedgeLayout), for any wedge and spacings).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct SectorCells {
    rows: Vec<WedgeRow>,
    slice: u32,
    node_rows: Vec<(u32, u32, u32)>,
    x0: f64,
    y0: f64,
    inv_hx: f64,
    inv_hy: f64,
    inv_dtheta: f64,
    cells_y: u32,
    cells_t: u32,
}

impl SectorCells {
    /// The layout of grid `spec` with node positions `g` over `wedge`.
    pub(crate) fn new(spec: &GridSpec, g: &Geometry, wedge: &Wedge) -> SectorCells {
        let (n, cj) = (spec.xy_cells, spec.j_max());
        // A cell is kept when the disc around its centre that holds the cell
        // grown by the margin meets the sector.
        let reach = 0.5 * (1.0 + 2.0 * MARGIN_CELLS) * g.hx.hypot(g.hy);
        let cells = |j: u32| -> (u32, u32) {
            let y = g.y0 + (j as f64 - 0.5) * g.hy;
            let kept = (0..n).filter(|&i| {
                let x = g.x0 + (i as f64 + 0.5) * g.hx;
                wedge.distance(x, y, spec.extent) <= reach
            });
            let (mut lo, mut hi) = (u32::MAX, 0);
            for i in kept {
                (lo, hi) = (lo.min(i), hi.max(i));
            }
            if lo > hi {
                (0, 0)
            } else {
                (lo, hi)
            }
        };
        let CompactRows { rows, node_rows, slice } = CompactRows::new(n, cj, cells);
        SectorCells {
            rows,
            slice,
            node_rows,
            x0: g.x0,
            y0: g.y0,
            inv_hx: 1.0 / g.hx,
            inv_hy: 1.0 / g.hy,
            inv_dtheta: 1.0 / g.dtheta,
            cells_y: cj,
            cells_t: spec.theta_cells,
        }
    }

    /// The grid node `(i, j, k)` of every stored index, in storage order.
    pub(crate) fn nodes(&self, spec: &GridSpec) -> Vec<(u32, u32, u32)> {
        CompactRows::nodes(&self.node_rows, spec.theta_cells)
    }

    /// The cell of a canonical goal (heading in `[−π, π]`) among the stored
    /// cells and its corners' indices; indices are clamped into the stored
    /// cells and the fractions taken from the clamped indices.
    #[inline]
    pub(crate) fn locate(&self, x: f64, y: f64, theta: f64) -> (Cell, Corners) {
        let v = (y - self.y0) * self.inv_hy + 1.0;
        let j = (v.max(0.0) as u32).max(1).min(self.cells_y - 1);
        let row = self.rows[j as usize];
        let u = (x - self.x0) * self.inv_hx;
        let i = (u.max(0.0) as u32).max(row.lo).min(row.hi);
        let base = row.start as u64 + (i - row.lo) as u64;
        let w = ((theta + PI) * self.inv_dtheta).max(0.0);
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

/// The lookup arrays of one grid of a layout table.
struct Level {
    cells: SectorCells,
    geom: Geometry,
    /// `T / B` at every stored node.
    ratio: Vec<f32>,
    /// The lower bound's node times (the stored time, or where that is not
    /// finite the global bound of the node's pose).
    bound: Vec<f32>,
}

/// The four corner values `[(i, j), (i+1, j), (i, j+1), (i+1, j+1)]` of the
/// slice whose low corner is at index `b`.
#[inline(always)]
fn corners4(v: &[f32], b: usize, up: usize) -> [f64; 4] {
    let t = &v[b..][..up + 2];
    [t[0] as f64, t[1] as f64, t[up] as f64, t[up + 1] as f64]
}

impl Level {
    fn new(
        spec: GridSpec,
        wedge: &Wedge,
        recs: &[NodeRecord],
        rows: &[[f64; 3]],
        global: &(impl Fn(&Pose) -> f64 + Sync),
    ) -> Level {
        let geom = Geometry::new(&spec, wedge);
        let cells = SectorCells::new(&spec, &geom, wedge);
        let (ratio, bound): (Vec<f32>, Vec<f32>) = cells
            .nodes(&spec)
            .par_iter()
            .map(|&(i, j, k)| {
                let t = recs[spec.index(i, j, k) as usize].time;
                let p = geom.node_pose_ijk(i, j, k);
                let ratio = layout_node_ratio(rows, t as f64, &p) as f32;
                let bound = if t.is_finite() { t } else { f32_down(global(&p)) };
                (ratio, bound)
            })
            .unzip();
        Level { cells, geom, ratio, bound }
    }

    /// Trilinear interpolation of `T / B` at a canonical goal.
    #[inline]
    fn ratio_at(&self, x: f64, y: f64, th: f64) -> f64 {
        let (c, at) = self.cells.locate(x, y, th);
        let (a, b) = (corners4(&self.ratio, at.b0, at.up), corners4(&self.ratio, at.b1, at.up));
        let lerp = |v: [f64; 4]| {
            let lo = v[0] + c.fx * (v[1] - v[0]);
            let hi = v[2] + c.fx * (v[3] - v[2]);
            lo + c.fy * (hi - lo)
        };
        let (s0, s1) = (lerp(a), lerp(b));
        s0 + c.ft * (s1 - s0)
    }

    /// The largest corner bound `T̃(n)·(1 − ε32) − F(log(q⁻¹∘n))` over the
    /// eight nodes of the canonical goal `q`'s cell (docs/MATH.md §9), before
    /// the slack and the global bound. Per heading slice `φ = θ_n − θ_q` is
    /// one number, and `log(q⁻¹∘n) = (G·Δ, φ)` with `Δ = p_n − p_q` and
    /// `G = A(φ)·R(−θ_q)`, `A(φ) = [[hc, φ/2], [−φ/2, hc]]`,
    /// `hc = (φ/2)·cot(φ/2)`.
    fn bound_at(&self, q: &Pose, rows: &[[f64; 3]]) -> f64 {
        let (c, at) = self.cells.locate(q.x, q.y, q.theta);
        let g = &self.geom;
        let eps = c.ft * g.dtheta;
        let (sq, cq) = q.theta.sin_cos();
        let dx = [0.0, g.hx, 0.0, g.hx];
        let dy = [0.0, 0.0, g.hy, g.hy];
        let x0 = g.x0 + c.i as f64 * g.hx - q.x;
        let y0 = g.y0 + (c.j as f64 - 1.0) * g.hy - q.y;
        let keep = 1.0 - F32_REL;
        let mut best = f64::NEG_INFINITY;
        for (phi, base) in [(-eps, at.b0), (g.dtheta - eps, at.b1)] {
            let phi = wrap_angle(phi);
            let (hc, b) = (half_cot(phi), 0.5 * phi);
            let m = [hc * cq - b * sq, hc * sq + b * cq, -b * cq - hc * sq, hc * cq - b * sq];
            let t = corners4(&self.bound, base, at.up);
            for n in 0..4 {
                let (ex, ey) = (x0 + dx[n], y0 + dy[n]);
                let (ux, uy) = (m[0] * ex + m[1] * ey, m[2] * ex + m[3] * ey);
                let f = rows
                    .iter()
                    .fold(0.0, |a, r| fmax(a, (r[0] * ux + r[1] * uy + r[2] * phi).abs()));
                best = fmax(best, t[n] * keep - f);
            }
        }
        best
    }

    /// The record index of the node nearest a canonical goal.
    fn nearest(&self, spec: &GridSpec, x: f64, y: f64, th: f64) -> usize {
        let (c, _) = self.cells.locate(x, y, th);
        let ii = c.i + u32::from(c.fx > 0.5);
        let jj = c.j + u32::from(c.fy > 0.5);
        let kk = if c.ft > 0.5 { c.k1 } else { c.k };
        spec.index(ii, jj, kk) as usize
    }
}

/// The largest f32 not above `v` (`v` finite).
fn f32_down(v: f64) -> f32 {
    let f = v as f32;
    if f as f64 > v {
        f.next_down()
    } else {
        f
    }
}

/// The lookups of a layout table (everything [`Table`](super::Table) does
/// for a layout other than the kiwi).
pub(crate) struct LayoutLookup {
    layout: Layout,
    wedge: Wedge,
    rows: Vec<[f64; 3]>,
    spec: GridSpec,
    outer: Level,
    inner: Option<Level>,
    extent2: f64,
    inner_r2: f64,
    blend: (f64, f64),
    blend_r2: f64,
    slack: f64,
    inv_spin: f64,
    inv_speed: f64,
}

impl LayoutLookup {
    /// The lookup arrays of a whole table of `layout` over `grids`, from its
    /// records (the main grid's, then the inner grid's).
    pub(crate) fn new(layout: Layout, grids: TableGrids, records: &[NodeRecord]) -> LayoutLookup {
        let wedge = Wedge::of(&layout);
        let rows = layout.rows_of_m().to_vec();
        let (inv_spin, inv_speed) = (1.0 / layout.max_spin(), 1.0 / layout.max_speed());
        let global = |p: &Pose| global_bound(inv_spin, inv_speed, p.x.hypot(p.y), p.theta);
        let spec = grids.outer;
        let (outer_recs, inner_recs) = records.split_at(spec.node_count() as usize);
        let outer = Level::new(spec, &wedge, outer_recs, &rows, &global);
        let inner = grids.inner.map(|g| Level::new(g, &wedge, inner_recs, &rows, &global));
        let r_in = grids.inner.map_or(-1.0, |g| g.extent);
        let row_size =
            rows.iter().map(|r| r[0].abs() + r[1].abs() + r[2].abs()).fold(0.0, f64::max);
        LayoutLookup {
            extent2: spec.extent * spec.extent,
            inner_r2: if r_in > 0.0 { r_in * r_in } else { -1.0 },
            blend: ((1.0 - BLEND_WIDTH) * r_in, r_in),
            blend_r2: if r_in > 0.0 { ((1.0 - BLEND_WIDTH) * r_in).powi(2) } else { -1.0 },
            slack: LB_SLACK * (1.0 + spec.extent) * (1.0 + row_size),
            layout,
            wedge,
            rows,
            spec,
            outer,
            inner,
            inv_spin,
            inv_speed,
        }
    }

    /// The layout.
    pub(crate) fn layout(&self) -> &Layout {
        &self.layout
    }

    /// The interpolated `T / B` at a canonical goal with `|p|² = r2`.
    fn ratio_at(&self, r2: f64, x: f64, y: f64, th: f64) -> f64 {
        if r2 <= self.inner_r2 {
            if let Some(inner) = &self.inner {
                let v = inner.ratio_at(x, y, th);
                if r2 <= self.blend_r2 {
                    return v;
                }
                let (r0, r1) = self.blend;
                let w = (r2.sqrt() - r0) / (r1 - r0);
                return v + w * (self.outer.ratio_at(x, y, th) - v);
            }
        }
        self.outer.ratio_at(x, y, th)
    }

    /// The interpolated cost of a relative goal inside the extent, the
    /// exact one (by [`solve_relative_with`]) outside; NaN where the solver
    /// fails or refuses, and for NaN in.
    pub(crate) fn cost_relative(&self, g: &Pose) -> f64 {
        let r2 = g.x * g.x + g.y * g.y;
        if r2 <= self.extent2 {
            let th = wrap_angle(g.theta);
            if !th.is_finite() {
                return f64::NAN;
            }
            let (x, y, th) = self.wedge.fold(g.x, g.y, th);
            let b = layout_normaliser(&self.rows, x, y, th);
            return b * self.ratio_at(r2, x, y, th);
        }
        self.exact_time(g)
    }

    /// The exact optimal time of a relative goal (NaN where the solver fails).
    pub(crate) fn exact_time(&self, g: &Pose) -> f64 {
        solve_relative_with(&self.layout, g).map_or(f64::NAN, |t| t.time())
    }

    /// The admissible lower bound of a relative goal: the corners' bound
    /// inside the extent, the global bound outside; NaN for a goal beyond
    /// [`MAX_DISTANCE`] or NaN in.
    pub(crate) fn lower_bound_relative(&self, g: &Pose) -> f64 {
        let th = wrap_angle(g.theta);
        let r2 = g.x * g.x + g.y * g.y;
        let global = global_bound(self.inv_spin, self.inv_speed, r2.sqrt(), th);
        if !(r2 <= self.extent2) || !th.is_finite() {
            let far = !g.is_finite() || g.x.hypot(g.y) > MAX_DISTANCE;
            return if far { f64::NAN } else { global };
        }
        let (x, y, th) = self.wedge.fold(g.x, g.y, th);
        let q = Pose::new(x, y, th);
        let level = match &self.inner {
            Some(inner) if r2 <= self.inner_r2 => inner,
            _ => &self.outer,
        };
        fmax(level.bound_at(&q, &self.rows) - self.slack, global)
    }

    /// The goal of node `index` of the combined index of `grids` (this table's).
    pub(crate) fn node_pose(&self, grids: &TableGrids, index: u64) -> Pose {
        let (spec, local) = match grids.inner {
            Some(inner) if index >= grids.outer.node_count() => {
                (inner, index - grids.outer.node_count())
            }
            _ => (grids.outer, index),
        };
        Geometry::new(&spec, &self.wedge).node_pose(&spec, local)
    }

    /// The family stored at the main-grid node nearest a relative goal inside the extent.
    pub(crate) fn family_at(&self, records: &[NodeRecord], g: &Pose) -> Option<Family> {
        if !g.is_finite() || g.x * g.x + g.y * g.y > self.extent2 {
            return None;
        }
        let (x, y, th) = self.wedge.fold(g.x, g.y, wrap_angle(g.theta));
        records[self.outer.nearest(&self.spec, x, y, th)].family()
    }
}

/// `max(|θ|/max|ω|, |p|/max|u|)` (docs/MATH.md §11.6), a hair low.
fn global_bound(inv_spin: f64, inv_speed: f64, dist: f64, theta: f64) -> f64 {
    fmax(wrap_angle(theta).abs() * inv_spin, dist * inv_speed) * GLOBAL_KEEP
}

#[cfg(test)]
mod tests {
    use super::*;
    use omnisynth_testkit::unit;
    use std::f64::consts::TAU;

    /// The compact layout stores every cell a folded goal falls in, and its
    /// corner indices address that cell's grid nodes, for several wedges
    /// and grid shapes.
    #[test]
    fn sector_cells_hold_every_folded_goal() {
        let mut rng = 0x5EC7_0001;
        for l in [
            Layout::xdrive(),
            Layout::omni(&[60.0, 135.0, 225.0, 300.0]).unwrap(),
            Layout::omni(&[10.0, 130.0, 250.0]).unwrap(),
            Layout::omni(&[0.0, 100.0, 250.0]).unwrap(),
        ] {
            let w = Wedge::of(&l);
            for (extent, n, m) in [(12.0, 40, 24), (2.0, 4, 8), (1.0, 1, 3), (5.0, 7, 13)] {
                let s = GridSpec::new(extent, n, m).unwrap();
                let g = Geometry::new(&s, &w);
                let cells = SectorCells::new(&s, &g, &w);
                let nodes = cells.nodes(&s);
                for _ in 0..4000 {
                    let (r, a) = (extent * unit(&mut rng).sqrt(), TAU * unit(&mut rng));
                    let th = PI * (2.0 * unit(&mut rng) - 1.0);
                    let (x, y, th) = w.fold(r * a.cos(), r * a.sin(), th);
                    let (c, at) = cells.locate(x, y, th);
                    for f in [c.fx, c.fy, c.ft] {
                        assert!((-1e-9..=1.0 + 1e-9).contains(&f), "{:?} {c:?}", l.spec());
                    }
                    let p = g.node_pose_ijk(c.i, c.j, c.k);
                    assert!(
                        (p.x + c.fx * g.hx - x).abs() < 1e-9
                            && (p.y + c.fy * g.hy - y).abs() < 1e-9
                    );
                    assert_eq!(nodes[at.b0], (c.i, c.j, c.k));
                    assert_eq!(nodes[at.b0 + at.up + 1], (c.i + 1, c.j + 1, c.k));
                    assert_eq!(nodes[at.b1 + 1], (c.i + 1, c.j, c.k1));
                    assert_eq!(nodes[at.b1 + at.up], (c.i, c.j + 1, c.k1));
                }
            }
        }
    }
}
