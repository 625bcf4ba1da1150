//! Constant-time cost-to-go queries on a synthesis table.
//!
//! A query `(start, goal)` is made relative (`start⁻¹ ∘ goal`), folded into the
//! canonical wedge by the D3 symmetry ([`fold`]; MATH.md §3: `T` is invariant),
//! and located in the grid ([`Locator`]).
//!
//! **Interpolation.** `T` has a cone at the start (`T(s·q)/s → F(q)` as
//! `s → 0`, with `F` = [`first_order_time`]), which trilinear interpolation of
//! `T` itself cannot follow on a grid of `h = 0.125`. The lookup therefore
//! interpolates the *ratio* `T / B` at the eight surrounding nodes (periodic
//! in the heading) and multiplies by `B` at the query, where `B` is a cheap
//! closed-form normaliser: the time of the single constant-control segment
//! that reaches the goal (`F` of the goal's SE(2) logarithm, which carries the
//! cone), faded to a constant far from the start
//! (`B = Fseg / √(1 + (Fseg/c)²)`, `c` = [`CONE_SCALE`]) so that its own kinks
//! (planes through the origin) do not spoil the smooth far field. The ratios
//! are computed when a table is loaded, from the stored times and the node
//! poses: no build-time cost and no format change.
//!
//! **Outside the extent** (`|p| > R`) the lookup does not clamp: it answers
//! with the exact solver, which beyond the roll/shuffle region is the
//! tangent-walk search alone (MATH.md §4), tens of microseconds instead of
//! nanoseconds. [`Table::covers`] tells which regime a query is in.
//!
//! **Admissible bound.** For any node `n` and canonical query `q`, with
//! `δ = q⁻¹ ∘ n` (so `n = q ∘ δ`: reach `q`, then make the motion `δ` in
//! its frame), the triangle inequality gives `T(n) ≤ T(q) + T(δ)`, so
//! `T(q) ≥ T(n) − T(δ)`. Any trajectory that reaches
//! `δ` bounds `T(δ)` from above; the single constant-control segment along
//! the SE(2) logarithm of `δ` (twist `u = log δ`, wheel speeds `v(u)/t`, time
//! `t = max_i |v_i(u)|` = `F(log δ)`) is one, and for the small offsets to a
//! cell's corners it is far tighter than translating and then spinning.
//! [`Table::lower_bound`] takes the largest such bound over the cell's eight
//! nodes, less the f32 rounding of the stored times and a rounding slack, and
//! the global bounds `|θ|` and `(3/4)|p|` of MATH.md §2. It never exceeds the
//! exact time, provided each node holds the exact optimum, which the builder
//! guarantees and the tests check.

use super::format::{read, Aligned, TableData};
use super::grid::{fold, Cell, GridSpec, Locator};
use super::record::NodeRecord;
use crate::error::{Error, Result};
use crate::model::{first_order_time, wrap_angle, Pose};
use crate::search;
use crate::solve::{self, check_pose};
use crate::tangent;
use crate::trajectory::{Family, Trajectory};
use rayon::prelude::*;
use std::path::Path;
#[cfg(feature = "embedded-table")]
use std::sync::OnceLock;

/// The time scale `c` (model seconds) beyond which the interpolation's
/// normaliser fades to a constant: `B = Fseg / √(1 + (Fseg/c)²)`. Chosen on
/// the default table by a scan of `c ∈ [0.25, 2]` against `solve` (smaller
/// values lose the cone near the start, larger ones let the normaliser's
/// kinks into the far field).
pub const CONE_SCALE: f64 = 1.0;

/// Relative rounding of an f32 time (half an ulp, doubled for safety).
const F32_REL: f64 = 1.2e-7;

/// Absolute slack of the lower bound for the f64 rounding of the offsets to
/// the corners and of the series below (each far below 1e-13 on tables of
/// extent up to 10^3).
const LB_SLACK: f64 = 1e-12;

/// Heading spacings up to this use the short series for `sin`, `cos` and
/// `(φ/2)·cot(φ/2)` in the lower bound (truncation below 1e-14 there);
/// coarser grids call the library functions.
const SERIES_MAX_ANGLE: f64 = 0.25;

/// Goals nearer the start than this are left to the full solver by
/// [`Table::solve`] (its spin and short-word cases).
const SEEDED_MIN_RADIUS: f64 = 1e-9;

/// Newton iterations for a roll/shuffle seed taken from a corner node.
const SEEDED_MAX_ITER: usize = 20;

/// Roll/shuffle corners agree (share one basin) when their stored `θ0`, `y0`
/// and `T` are all within this of the nearest corner's.
const SEEDED_AGREE: f64 = 0.1;

/// A seeded answer slower than the interpolated cost by more than this
/// fraction is taken to be in the wrong basin (the full solver is used).
const SEEDED_ACCEPT_REL: f64 = 0.05;

/// The default table shipped in `tables/default.omt`, embedded in the binary.
#[cfg(feature = "embedded-table")]
static EMBEDDED: &Aligned<[u8]> = &Aligned(*include_bytes!("../../tables/default.omt"));

/// A loaded synthesis table: validated records plus the arrays the lookups
/// read (node times, and node times divided by the normaliser).
pub struct Table {
    data: TableData,
    spec: GridSpec,
    loc: Locator,
    extent2: f64,
    h: f64,
    dtheta: f64,
    /// The lower bound may use the short series (see [`SERIES_MAX_ANGLE`]).
    series: bool,
    /// The node times alone, contiguous (a quarter of the records' bytes, so
    /// four times as many cells per cache line), for the lower bound.
    times: Vec<f32>,
    /// `T / B` at every node (`B` the normaliser), for the interpolation.
    ratio: Vec<f32>,
    /// `(sin θ_k, cos θ_k)` of every heading slice.
    trig: Vec<(f64, f64)>,
}

impl std::fmt::Debug for Table {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let p = &self.data.header.provenance;
        f.debug_struct("Table")
            .field("spec", &self.spec)
            .field("nodes", &self.spec.node_count())
            .field("backend", &p.backend)
            .field("crate_version", &p.crate_version)
            .field("command", &p.command)
            .finish_non_exhaustive()
    }
}

/// `(φ/2)·cot(φ/2)` (1 at 0), the diagonal of the inverse of the SE(2)
/// exponential's translation part.
#[inline]
fn half_cot(phi: f64, series: bool) -> f64 {
    if series {
        let p2 = phi * phi;
        1.0 - p2 * (1.0 / 12.0 + p2 * (1.0 / 720.0 + p2 * (1.0 / 30_240.0 + p2 / 1_209_600.0)))
    } else if phi == 0.0 {
        1.0
    } else {
        0.5 * phi / (0.5 * phi).tan()
    }
}

/// `(sin φ, cos φ)`, by series for small angles.
#[inline]
fn sin_cos(phi: f64, series: bool) -> (f64, f64) {
    if series {
        let p2 = phi * phi;
        let s = phi * (1.0 - p2 / 6.0 * (1.0 - p2 / 20.0 * (1.0 - p2 / 42.0 * (1.0 - p2 / 72.0))));
        let c = 1.0 - p2 / 2.0 * (1.0 - p2 / 12.0 * (1.0 - p2 / 30.0 * (1.0 - p2 / 56.0)));
        (s, c)
    } else {
        phi.sin_cos()
    }
}

/// The time of the single constant-control segment that reaches `(x, y, φ)`:
/// [`first_order_time`] of the twist `u = log(x, y, φ)` (`ω = φ`,
/// `(u_x, u_y) = V(φ)⁻¹·(x, y)`), an upper bound on the optimal time.
#[inline]
fn segment_time(x: f64, y: f64, phi: f64, series: bool) -> f64 {
    let a = half_cot(phi, series);
    let b = 0.5 * phi;
    first_order_time(&Pose::new(a * x + b * y, -b * x + a * y, phi))
}

/// The interpolation's normaliser at a canonical goal with heading in
/// `[−π, π]`: [`segment_time`] faded to the constant [`CONE_SCALE`] far from
/// the start. Positive except at the identity, where it is 0.
#[inline]
#[must_use]
fn normaliser(x: f64, y: f64, theta: f64) -> f64 {
    // The series is accurate enough for any heading here: B is a fixed
    // function used identically at nodes and queries, not a bound.
    let f = segment_time(x, y, theta, true);
    f / (1.0 + f * f * (1.0 / (CONE_SCALE * CONE_SCALE))).sqrt()
}

impl Table {
    /// The default table embedded in the library (no file access; feature
    /// `embedded-table`, on by default).
    #[cfg(feature = "embedded-table")]
    #[must_use]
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
        let times: Vec<f32> = data.records().iter().map(|r| r.time).collect();
        let ratio = times
            .par_iter()
            .enumerate()
            .map(|(n, &t)| {
                let p = spec.node_pose(n as u64);
                let b = normaliser(p.x, p.y, p.theta);
                // At the identity T = B = 0; the ratio's limit there is 1.
                if b > 0.0 {
                    (t as f64 / b) as f32
                } else {
                    1.0
                }
            })
            .collect();
        Ok(Table {
            loc: Locator::new(&spec),
            extent2: spec.extent * spec.extent,
            h: spec.h(),
            dtheta: spec.dtheta(),
            series: spec.dtheta() <= SERIES_MAX_ANGLE,
            trig: (0..spec.theta_cells)
                .map(|k| spec.node_pose_ijk(0, 0, k).theta.sin_cos())
                .collect(),
            data,
            spec,
            times,
            ratio,
        })
    }

    /// Load and validate a `.omt` file.
    ///
    /// # Examples
    /// ```
    /// use omnisynth::table::{build_cpu, to_bytes, GridSpec, Table};
    /// # fn main() -> Result<(), Box<dyn std::error::Error>> {
    /// // A small table, written to a temporary directory and read back.
    /// let spec = GridSpec::new(2.0, 4, 8)?;
    /// let (header, records) = build_cpu(&spec, None, "doctest", &|_| {})?;
    /// let path = std::env::temp_dir().join(format!("omnisynth-doc-{}.omt", std::process::id()));
    /// std::fs::write(&path, to_bytes(&header, &records)?)?;
    /// let table = Table::load(&path)?;
    /// assert_eq!(table.spec(), &spec);
    /// std::fs::remove_file(&path)?;
    /// # Ok(())
    /// # }
    /// ```
    pub fn load(path: impl AsRef<Path>) -> Result<Table> {
        Table::from_data(read(path)?)
    }

    /// The grid.
    #[must_use]
    pub fn spec(&self) -> &GridSpec {
        &self.spec
    }

    /// The underlying file data (header and records).
    #[must_use]
    pub fn data(&self) -> &TableData {
        &self.data
    }

    /// The records, in grid order.
    #[must_use]
    pub fn records(&self) -> &[NodeRecord] {
        self.data.records()
    }

    /// True when the relative goal `g` is inside the table's extent (answered by interpolation).
    #[must_use]
    pub fn covers(&self, g: &Pose) -> bool {
        g.x.hypot(g.y) <= self.spec.extent
    }

    /// The four `(i, j)` corner values of a heading slice starting at index `b`.
    #[inline]
    fn corners(&self, v: &[f32], b: usize) -> [f64; 4] {
        let sy = self.loc.stride_y();
        let t = &v[b..b + sy + 2];
        [t[0] as f64, t[1] as f64, t[sy] as f64, t[sy + 1] as f64]
    }

    /// Trilinear interpolation of the node values `v` in a located cell.
    #[inline]
    fn trilinear(&self, v: &[f32], c: &Cell) -> f64 {
        let (b0, b1) = self.loc.bases(c);
        let bilinear = |t: [f64; 4]| {
            let a = t[0] + (t[1] - t[0]) * c.fx;
            let d = t[2] + (t[3] - t[2]) * c.fx;
            a + (d - a) * c.fy
        };
        let (a, b) = (bilinear(self.corners(v, b0)), bilinear(self.corners(v, b1)));
        a + (b - a) * c.ft
    }

    /// Interpolated cost-to-go of a relative goal (no validation; NaN in gives NaN out).
    #[inline]
    #[must_use]
    pub fn cost_relative(&self, g: &Pose) -> f64 {
        if g.x * g.x + g.y * g.y <= self.extent2 {
            let th = if (-std::f64::consts::PI..=std::f64::consts::PI).contains(&g.theta) {
                g.theta
            } else {
                wrap_angle(g.theta)
            };
            if !th.is_finite() {
                return f64::NAN;
            }
            let (_, c) = fold(&Pose::new(g.x, g.y, th));
            let cell = self.loc.locate(c.x, c.y, c.theta);
            return normaliser(c.x, c.y, c.theta) * self.trilinear(&self.ratio, &cell);
        }
        solve::solve_relative(g).map_or(f64::NAN, |t| t.time())
    }

    /// Cost-to-go from `start` to `goal`: interpolated inside the extent, exact outside.
    ///
    /// # Examples
    /// ```
    /// use omnisynth::table::Table;
    /// use omnisynth::{solve, Pose};
    /// # fn main() -> Result<(), omnisynth::Error> {
    /// let table = Table::embedded();
    /// let (a, b) = (Pose::new(1.0, 2.0, 0.3), Pose::new(2.5, 1.0, -0.4));
    /// let cost = table.cost(&a, &b)?;
    /// let exact = solve(&a, &b)?.time();
    /// assert!((cost - exact).abs() <= 0.02 * exact);
    /// // Symmetric by time reversal, up to the interpolation error.
    /// assert!((table.cost(&b, &a)? - cost).abs() <= 0.02 * exact);
    /// # Ok(())
    /// # }
    /// ```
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
    ///
    /// # Examples
    /// ```
    /// use omnisynth::table::Table;
    /// use omnisynth::{solve, Pose};
    /// # fn main() -> Result<(), omnisynth::Error> {
    /// let table = Table::embedded();
    /// let (a, b) = (Pose::new(0.0, 0.0, 0.0), Pose::new(3.0, -1.0, 2.0));
    /// let bound = table.lower_bound(&a, &b)?;
    /// let exact = solve(&a, &b)?.time();
    /// assert!(bound <= exact && bound >= 0.98 * exact);
    /// # Ok(())
    /// # }
    /// ```
    pub fn lower_bound(&self, start: &Pose, goal: &Pose) -> Result<f64> {
        check_pose(start)?;
        check_pose(goal)?;
        Ok(self.lower_bound_relative(&start.relative(goal)))
    }

    /// [`Table::lower_bound`] for a relative goal.
    #[must_use]
    pub fn lower_bound_relative(&self, g: &Pose) -> f64 {
        let th = wrap_angle(g.theta);
        let r2 = g.x * g.x + g.y * g.y;
        let global = th.abs().max(0.75 * r2.sqrt());
        if !(r2 <= self.extent2) || !th.is_finite() {
            return global;
        }
        let (_, q) = fold(&Pose::new(g.x, g.y, th));
        let cell = self.loc.locate(q.x, q.y, q.theta);
        let (b0, b1) = self.loc.bases(&cell);
        let h = self.h;
        let x0 = cell.i as f64 * h - q.x;
        let y0 = (cell.j as f64 - 1.0) * h - q.y;
        // (sin θ_q, cos θ_q): the slice's stored values turned by ft·dθ.
        let (sk, ck) = self.trig[cell.k as usize];
        let (se, ce) = sin_cos(cell.ft * self.dtheta, self.series);
        let (sq, cq) = (sk * ce + ck * se, ck * ce - sk * se);
        // Corner offsets p_n − p_q in the query's frame: R(−θ_q)·(dx, dy).
        let turn = |dx: f64, dy: f64| (cq * dx + sq * dy, cq * dy - sq * dx);
        let offsets = [turn(x0, y0), turn(x0 + h, y0), turn(x0, y0 + h), turn(x0 + h, y0 + h)];
        let mut lb = global;
        // Heading offsets φ = θ_n − θ_q of the two slices.
        for (b, phi) in [(b0, -cell.ft * self.dtheta), (b1, (1.0 - cell.ft) * self.dtheta)] {
            let phi = if self.series { phi } else { wrap_angle(phi) };
            let t = self.corners(&self.times, b);
            for (tn, &(dx, dy)) in t.iter().zip(&offsets) {
                // δ = q⁻¹ ∘ n = (R(−θ_q)·(p_n − p_q), φ)
                let v = tn * (1.0 - F32_REL) - segment_time(dx, dy, phi, self.series) - LB_SLACK;
                // An infinite node time (allowed by the format) bounds nothing.
                if tn.is_finite() {
                    lb = lb.max(v);
                }
            }
        }
        lb
    }

    /// The exact optimal trajectory from `start` to `goal`, re-solved from the
    /// parameters stored at the surrounding nodes when the cell's eight
    /// corners agree on one candidate (one tangent walk, or one roll/shuffle
    /// basin), with the full solver ([`solve`](crate::solve())) otherwise:
    /// outside the extent, at the start's position, where the corners
    /// disagree, and when the seeded candidate fails or is slower than the
    /// table predicts.
    ///
    /// # Examples
    /// ```
    /// use omnisynth::table::Table;
    /// use omnisynth::{solve, Pose};
    /// # fn main() -> Result<(), omnisynth::Error> {
    /// let table = Table::embedded();
    /// let (a, b) = (Pose::new(0.5, 0.0, 1.0), Pose::new(4.0, 2.0, -0.5));
    /// let seeded = table.solve(&a, &b)?;
    /// assert!((seeded.time() - solve(&a, &b)?.time()).abs() <= 1e-9);
    /// assert!(seeded.end_pose().distance(&b) < 1e-7);
    /// # Ok(())
    /// # }
    /// ```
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

    /// Seeded re-solve of a relative goal from the cell's stored parameters;
    /// `None` sends the goal to the full solver.
    ///
    /// Only cells whose eight corners agree are re-solved from the table: all
    /// tangent with one walk id, or all roll (or all shuffle) with switching
    /// lines and times within [`SEEDED_AGREE`] of the nearest corner's. Where
    /// the corners disagree, the optimum's family can change inside the cell,
    /// and trying each corner's candidate is not enough: a third walk can be
    /// optimal on a sliver thinner than a cell between two others (seen on
    /// random goals: walk 6 between the regions of walks 70 and 5 at
    /// |p| ≈ 9.5), and two shuffle basins can differ by 1e-4 in time. Those
    /// cells go to the full solver, which is exact by definition.
    fn solve_seeded(&self, g: &Pose) -> Option<Trajectory> {
        let g = g.wrapped();
        if !self.covers(&g) || g.x.hypot(g.y) <= SEEDED_MIN_RADIUS {
            return None;
        }
        let (sym, c) = fold(&g);
        let cell = self.loc.locate(c.x, c.y, c.theta);
        let (b0, b1) = self.loc.bases(&cell);
        let sy = self.loc.stride_y();
        // The eight corners and the nearest one (L1 distance in cell units).
        let mut corners = [0usize; 8];
        let (mut nearest, mut near_d) = (0, f64::INFINITY);
        let mut n = 0;
        for (base, dk) in [(b0, cell.ft), (b1, 1.0 - cell.ft)] {
            for (di, dx) in [(0, cell.fx), (1, 1.0 - cell.fx)] {
                for (dj, dy) in [(0, cell.fy), (sy, 1.0 - cell.fy)] {
                    corners[n] = base + di + dj;
                    if dx + dy + dk < near_d {
                        (nearest, near_d) = (corners[n], dx + dy + dk);
                    }
                    n += 1;
                }
            }
        }
        let recs = self.records();
        let r = recs[nearest];
        let family = r.family()?;
        let agree = |o: &NodeRecord| {
            o.family() == Some(family)
                && match family {
                    Family::Tangent => o.aux() == r.aux(),
                    _ => {
                        wrap_angle((o.theta0 - r.theta0) as f64).abs() < SEEDED_AGREE
                            && ((o.y0 - r.y0) as f64).abs() < SEEDED_AGREE
                            && ((o.time - r.time) as f64).abs() < SEEDED_AGREE
                    }
                }
        };
        if !corners.iter().all(|&i| agree(&recs[i])) {
            return None;
        }
        let b = match family {
            Family::Tangent => tangent::solve_walk_id(&c, r.aux())?.trajectory(),
            // Nodes solved through their reversal store the forward
            // trajectory's own switching line, so both refine the same way.
            Family::Roll | Family::Shuffle => search::refine(
                (r.theta0 as f64, r.y0 as f64, r.time as f64),
                &c,
                SEEDED_MAX_ITER,
                f64::INFINITY,
            )?
            .trajectory(),
            _ => return None,
        };
        // A seeded answer much slower than the interpolation is a different basin.
        let expected = normaliser(c.x, c.y, c.theta) * self.trilinear(&self.ratio, &cell);
        if b.time() > expected * (1.0 + SEEDED_ACCEPT_REL) {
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
    #[must_use]
    pub fn family_at(&self, g: &Pose) -> Option<Family> {
        if !g.is_finite() || !self.covers(g) {
            return None;
        }
        let (_, c) = fold(&g.wrapped());
        let cell = self.loc.locate(c.x, c.y, c.theta);
        let ii = cell.i + u32::from(cell.fx > 0.5);
        let jj = cell.j + u32::from(cell.fy > 0.5);
        let kk = if cell.ft > 0.5 { cell.k1 } else { cell.k };
        self.records()[self.spec.index(ii, jj, kk) as usize].family()
    }
}
