//! Constant-time cost-to-go queries on a synthesis table.
//!
//! A query `(start, goal)` is made relative (`start⁻¹ ∘ goal`), folded into the
//! canonical wedge by the D3 symmetry (MATH.md §3: `T` is invariant), and
//! located in the grid; the answer is the trilinear interpolation of the
//! eight surrounding node times, periodic in the heading.
//!
//! **Outside the extent** (`|p| > R`) the lookup does not clamp: it answers
//! with the exact solver, which beyond the roll/shuffle region is the
//! tangent-walk search alone (MATH.md §4), tens of microseconds instead of
//! nanoseconds. [`Table::covers`] tells which regime a query is in.
//!
//! **Admissible bound.** For any node `n` and query `q`, the triangle
//! inequality gives `T(n) ≤ T(q) + T(q⁻¹∘n)`, so `T(q) ≥ T(n) − T(q⁻¹∘n)`.
//! The robot translates at speed at least 1 in every direction without turning
//! (each wheel's speed is `|cos|` of an angle times the speed, and the largest
//! of three such cosines is at most 1) and turns at rate 1 in place, so
//! `T(q⁻¹∘n) ≤ |p_n − p_q| + |wrap(θ_n − θ_q)|` (translate, then spin; the
//! translation length is frame-independent). [`Table::lower_bound`] takes the
//! largest such bound over the cell's eight nodes, less the f32 rounding of
//! the stored times, and the global bounds `|θ|` and `(3/4)|p|` of MATH.md §2.
//! It never exceeds the exact time, provided each node holds the exact
//! optimum, which the builder guarantees and the tests check.

use super::format::{read, Aligned, TableData};
use super::grid::GridSpec;
use super::record::NodeRecord;
use crate::error::{Error, Result};
use crate::model::{wrap_angle, Pose};
use crate::search;
use crate::solve::{self, check_pose};
use crate::symmetry::Sym;
use crate::tangent;
use crate::trajectory::{Family, Trajectory};
use rayon::prelude::*;
use std::f64::consts::PI;
use std::path::Path;
use std::sync::OnceLock;

/// A loaded synthesis table.
pub struct Table {
    data: TableData,
    spec: GridSpec,
    geo: Geometry,
    /// The node times alone, contiguous (a quarter of the records' bytes, so
    /// four times as many cells per cache line on the interpolation path).
    times: Vec<f32>,
}

/// Grid constants precomputed for the interpolation hot path.
#[derive(Clone, Copy, Debug)]
struct Geometry {
    inv_h: f64,
    inv_dtheta: f64,
    extent2: f64,
    /// Cells along x (N), along y (J) and in heading (M).
    cells_x: usize,
    cells_y: usize,
    cells_t: usize,
    /// Index strides of y and heading.
    stride_y: usize,
    stride_t: usize,
}

impl Geometry {
    fn new(s: &GridSpec) -> Geometry {
        Geometry {
            inv_h: 1.0 / s.h(),
            inv_dtheta: 1.0 / s.dtheta(),
            extent2: s.extent * s.extent,
            cells_x: s.xy_cells as usize,
            cells_y: s.j_max() as usize,
            cells_t: s.theta_cells as usize,
            stride_y: s.nx() as usize,
            stride_t: s.slice_len() as usize,
        }
    }
}

/// `sin 120°`.
const S120: f64 = 0.866_025_403_784_438_6;

/// Fold a relative goal into the canonical wedge without trigonometry: of the
/// three 120° rotations, the one with the largest x puts the polar angle in
/// `[−60°, 60°]`; a reflection then makes `y ≥ 0` (the heading flips with it).
#[inline]
fn fold(x: f64, y: f64, theta: f64) -> (f64, f64, f64) {
    let (x1, y1) = (-0.5 * x - S120 * y, S120 * x - 0.5 * y); // +120°
    let (x2, y2) = (-0.5 * x + S120 * y, -S120 * x - 0.5 * y); // −120°
                                                               // Written as selects so random queries cost no branch mispredictions.
    let a = x1 > x;
    let (cx, cy) = (if a { x1 } else { x }, if a { y1 } else { y });
    let b = x2 > cx;
    let (cx, cy) = (if b { x2 } else { cx }, if b { y2 } else { cy });
    // Reflect into y ≥ 0 (on y = 0 either heading sign is the same goal by symmetry).
    (cx, cy.abs(), theta.copysign(theta * cy))
}

/// Cell index and fraction along an axis with `cells` cells, `u` in cell units.
#[inline]
fn axis(u: f64, cells: usize) -> (usize, f64) {
    let u = u.clamp(0.0, cells as f64);
    let i = (u as usize).min(cells - 1);
    (i, u - i as f64)
}

/// The default table shipped in `tables/default.omt`, embedded in the binary.
#[cfg(feature = "embedded-table")]
static EMBEDDED: &Aligned<[u8]> = &Aligned(*include_bytes!("../../tables/default.omt"));

/// Relative rounding of an f32 time (half an ulp, doubled for safety).
const F32_REL: f64 = 1.2e-7;

impl Table {
    /// The default table embedded in the library (no file access; feature
    /// `embedded-table`, on by default).
    #[cfg(feature = "embedded-table")]
    pub fn embedded() -> &'static Table {
        static T: OnceLock<Table> = OnceLock::new();
        T.get_or_init(|| {
            Table::from_data(
                TableData::from_static(&EMBEDDED.0).expect("the embedded default table is valid"),
            )
            .expect("the embedded default table is valid")
        })
    }

    /// Wrap validated table data.
    pub fn from_data(data: TableData) -> Result<Table> {
        let spec = *data.spec();
        spec.validate()?;
        if !data.header.is_whole() {
            return Err(Error::IsShard {
                first_node: data.header.first_node,
                node_count: data.header.node_count,
                total: spec.node_count(),
            });
        }
        if data.records().len() as u64 != spec.node_count() {
            return Err(Error::table(format!(
                "{} records for a grid of {} nodes",
                data.records().len(),
                spec.node_count()
            )));
        }
        let geo = Geometry::new(&spec);
        let times = data.records().iter().map(|r| r.time).collect();
        Ok(Table { data, spec, geo, times })
    }

    /// Load and validate a `.omt` file.
    pub fn load(path: impl AsRef<Path>) -> Result<Table> {
        Table::from_data(read(path)?)
    }

    /// The grid.
    pub fn spec(&self) -> &GridSpec {
        &self.spec
    }

    /// The underlying file data (header and records).
    pub fn data(&self) -> &TableData {
        &self.data
    }

    /// The records, in grid order.
    pub fn records(&self) -> &[NodeRecord] {
        self.data.records()
    }

    /// True when the relative goal `g` is inside the table's extent (answered by interpolation).
    pub fn covers(&self, g: &Pose) -> bool {
        g.x.hypot(g.y) <= self.spec.extent
    }

    /// Interpolated cost of a canonical goal inside the extent.
    #[inline]
    fn interpolate(&self, c: &Pose) -> Option<f64> {
        if !c.is_finite() {
            return None;
        }
        Some(self.trilinear(c.x, c.y, c.theta))
    }

    /// The cell of a canonical goal: the record indices of its two heading
    /// slices' `(i, j)` corners and the fractions `(fx, fy, ft)`.
    #[inline]
    fn cell(&self, x: f64, y: f64, theta: f64) -> (usize, usize, f64, f64, f64) {
        let g = &self.geo;
        let (i, fx) = axis(x * g.inv_h, g.cells_x);
        let (j, fy) = axis(y * g.inv_h + 1.0, g.cells_y);
        let th = if (-PI..=PI).contains(&theta) { theta } else { wrap_angle(theta) };
        let mut w = (th + PI) * g.inv_dtheta;
        if w >= g.cells_t as f64 {
            w -= g.cells_t as f64;
        }
        let w = w.max(0.0);
        let k = (w as usize).min(g.cells_t - 1);
        let k1 = if k + 1 == g.cells_t { 0 } else { k + 1 };
        let base = j * g.stride_y + i;
        (k * g.stride_t + base, k1 * g.stride_t + base, fx, fy, w - k as f64)
    }

    /// The four `(i, j)` corner times of a heading slice starting at record `b`.
    #[inline]
    fn corners(&self, b: usize) -> [f64; 4] {
        let sy = self.geo.stride_y;
        let t = &self.times[b..b + sy + 2];
        [t[0] as f64, t[1] as f64, t[sy] as f64, t[sy + 1] as f64]
    }

    /// Trilinear interpolation of a canonical goal (any finite heading).
    #[inline]
    fn trilinear(&self, x: f64, y: f64, theta: f64) -> f64 {
        let (b0, b1, fx, fy, ft) = self.cell(x, y, theta);
        let bilinear = |t: [f64; 4]| {
            let a = t[0] + (t[1] - t[0]) * fx;
            let c = t[2] + (t[3] - t[2]) * fx;
            a + (c - a) * fy
        };
        let (a, b) = (bilinear(self.corners(b0)), bilinear(self.corners(b1)));
        a + (b - a) * ft
    }

    /// Interpolated cost-to-go of a relative goal (no validation; NaN in gives NaN out).
    #[inline]
    pub fn cost_relative(&self, g: &Pose) -> f64 {
        if g.x * g.x + g.y * g.y <= self.geo.extent2 {
            let (x, y, th) = fold(g.x, g.y, g.theta);
            if th.is_finite() {
                return self.trilinear(x, y, th);
            }
            return f64::NAN;
        }
        solve::solve_relative(g).map_or(f64::NAN, |t| t.time())
    }

    /// Cost-to-go from `start` to `goal`: interpolated inside the extent, exact outside.
    pub fn cost(&self, start: &Pose, goal: &Pose) -> Result<f64> {
        check_pose(start)?;
        check_pose(goal)?;
        let g = start.relative(goal);
        if !self.covers(&g) {
            return Ok(solve::solve_relative(&g)?.time());
        }
        Ok(self.cost_relative(&g))
    }

    /// A lower bound on the exact time from `start` to `goal` (admissible for
    /// A*; see the module documentation for the argument). Outside the extent
    /// it is the global bound `max(|θ|, (3/4)|p|)`.
    pub fn lower_bound(&self, start: &Pose, goal: &Pose) -> Result<f64> {
        check_pose(start)?;
        check_pose(goal)?;
        Ok(self.lower_bound_relative(&start.relative(goal)))
    }

    /// [`Table::lower_bound`] for a relative goal.
    pub fn lower_bound_relative(&self, g: &Pose) -> f64 {
        let th = wrap_angle(g.theta);
        let r2 = g.x * g.x + g.y * g.y;
        let global = th.abs().max(0.75 * r2.sqrt());
        if !(r2 <= self.geo.extent2) || !th.is_finite() {
            return global;
        }
        let (x, y, th) = fold(g.x, g.y, th);
        let (b0, b1, fx, fy, ft) = self.cell(x, y, th);
        let h = 1.0 / self.geo.inv_h;
        let dt = 1.0 / self.geo.inv_dtheta;
        // Offsets from the query to the corners: the query sits at fraction f
        // of its cell, so the low corner is f·h away and the high one (1 − f)·h.
        let (dx0, dx1, dy0, dy1) = (fx * h, (1.0 - fx) * h, fy * h, (1.0 - fy) * h);
        let dp = [
            (dx0 * dx0 + dy0 * dy0).sqrt(),
            (dx1 * dx1 + dy0 * dy0).sqrt(),
            (dx0 * dx0 + dy1 * dy1).sqrt(),
            (dx1 * dx1 + dy1 * dy1).sqrt(),
        ];
        let mut lb = global;
        for (b, dth) in [(b0, ft * dt), (b1, (1.0 - ft) * dt)] {
            let t = self.corners(b);
            for c in 0..4 {
                lb = lb.max(t[c] * (1.0 - F32_REL) - dp[c] - dth);
            }
        }
        lb
    }

    /// The exact optimal trajectory from `start` to `goal`, seeded from the
    /// parameters stored at the surrounding nodes; falls back to the full
    /// solver when no seed converges or outside the extent.
    pub fn solve(&self, start: &Pose, goal: &Pose) -> Result<Trajectory> {
        check_pose(start)?;
        check_pose(goal)?;
        let g = start.relative(goal);
        let mut t = match self.solve_seeded(&g) {
            Some(t) => t,
            None => solve::solve_relative(&g)?,
        };
        t.start = *start;
        Ok(t)
    }

    /// Seeded re-solve of a relative goal from the cell's stored parameters.
    fn solve_seeded(&self, g: &Pose) -> Option<Trajectory> {
        let g = g.wrapped();
        if !self.covers(&g) || g.x.hypot(g.y) <= 1e-12 {
            return None;
        }
        let (sym, c) = Sym::canonicalize(&g);
        let (i, j, k, fx, fy, ft) = self.spec.cell_of(&c)?;
        // Nearest corner first.
        let mut corners = Vec::with_capacity(8);
        for (kk, dk) in [(k, ft), (self.spec.next_k(k), 1.0 - ft)] {
            for (ii, di) in [(i, fx), (i + 1, 1.0 - fx)] {
                for (jj, dj) in [(j, fy), (j + 1, 1.0 - fy)] {
                    corners.push((di + dj + dk, ii, jj, kk));
                }
            }
        }
        corners.sort_by(|a, b| a.0.total_cmp(&b.0));
        let expected = self.interpolate(&c)?;
        let mut best: Option<Trajectory> = None;
        for &(_, ii, jj, kk) in corners.iter().take(4) {
            let r = self.records()[self.spec.index(ii, jj, kk) as usize];
            let cand = match r.family() {
                Some(Family::Tangent) => {
                    tangent::solve_walk_id(&c, r.aux()).map(|root| root.trajectory())
                }
                // Nodes solved through their reversal store the forward
                // trajectory's own switching line, so both refine the same way.
                Some(Family::Roll) | Some(Family::Shuffle) => search::refine(
                    (r.theta0 as f64, r.y0 as f64, r.time as f64),
                    &c,
                    20,
                    f64::INFINITY,
                )
                .map(|s| s.trajectory()),
                _ => None,
            };
            if let Some(t) = cand {
                if best.as_ref().is_none_or(|b| t.time() < b.time()) {
                    best = Some(t);
                }
            }
            // Accept as soon as the seeded answer is as good as the table predicts.
            if let Some(b) = &best {
                if b.time() <= expected + 1e-3 * (1.0 + expected) {
                    break;
                }
            }
        }
        let b = best?;
        // A seeded answer much slower than the interpolation is a different basin.
        if b.time() > expected + 0.05 * (1.0 + expected) {
            return None;
        }
        Some(solve::unfold(&b, sym))
    }

    /// [`Table::cost`] for many pairs, on all cores.
    pub fn cost_batch(&self, pairs: &[(Pose, Pose)]) -> Vec<Result<f64>> {
        pairs.par_iter().map(|(s, g)| self.cost(s, g)).collect()
    }

    /// [`Table::cost_relative`] for many relative goals, on all cores, into `out`.
    pub fn cost_slice(&self, goals: &[Pose], out: &mut [f64]) {
        goals.par_iter().zip(out.par_iter_mut()).for_each(|(g, o)| *o = self.cost_relative(g));
    }

    /// The optimal family stored at the node nearest a relative goal (inside the extent).
    pub fn family_at(&self, g: &Pose) -> Option<Family> {
        if !g.is_finite() || !self.covers(g) {
            return None;
        }
        let (_, c) = Sym::canonicalize(&g.wrapped());
        let (i, j, k, fx, fy, ft) = self.spec.cell_of(&c)?;
        let ii = if fx > 0.5 { i + 1 } else { i };
        let jj = if fy > 0.5 { j + 1 } else { j };
        let kk = if ft > 0.5 { self.spec.next_k(k) } else { k };
        self.records()[self.spec.index(ii, jj, kk) as usize].family()
    }
}
