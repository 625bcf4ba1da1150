//! Constant-time cost-to-go queries on a synthesis table.
//!
//! A query `(start, goal)` is made relative (`start⁻¹ ∘ goal`), folded into the
//! canonical wedge by the D3 symmetry (the lookups by three mirrors, the seeded
//! re-solve by [`fold`], which also returns the group element), and located
//! among the stored cells.
//!
//! * [`Table::cost`] interpolates `T / B` trilinearly at the eight corners
//!   (periodic in the heading) and multiplies by `B` at the query, `B` the
//!   closed-form normaliser that carries the cone of `T` at the start (the
//!   time of the single constant-control segment to the goal, faded to
//!   [`CONE_SCALE`] far from it); near the start it reads the inner grid,
//!   blended to the main grid at the inner grid's edge. Outside the extent it
//!   answers with the exact solver, never by clamping ([`Table::covers`]).
//! * [`Table::lower_bound`] takes, over the cell's eight nodes, the node's
//!   stored time less the time of the single segment from the query to the
//!   node, and the global bounds `|θ|` and `(3/4)|p|`; the triangle
//!   inequality makes it admissible for any nodes.
//! * [`Table::solve`] re-solves exactly from the cell's stored parameters
//!   ([`seeded`](mod@super::seeded)).
//!
//! The derivations (why the ratio, the fade, the blend, the bound's argument,
//! its evaluation without trigonometry per corner and its rounding slack) are
//! in docs/MATH.md §8 and §9. The two per-node arrays the lookups read (`T / B`
//! and the bound's times, f32) hold only the nodes of cells that canonical
//! goals can reach (64% of the grid), so that more of them stays in the caches.

use super::cells::CellSets;
#[cfg(feature = "embedded-table")]
use super::format::Aligned;
use super::format::{read, Records, TableData};
use super::grid::{fold, fold_goal, Cell, Corners, GridSpec, Locator, WedgeLayout};
use super::nested::{TableGrids, BLEND_WIDTH};
use super::normaliser::{fmax, node_ratio, normaliser, SQRT3_2};
use super::pages::PagedRecords;
use super::record::NodeRecord;
use super::sector::LayoutLookup;
use super::seeded;
use crate::error::{Error, Result};
use crate::layout::Layout;
use crate::model::{wrap_angle, Pose};
use crate::solver::limits::MAX_DISTANCE;
use crate::solver::solve;
use crate::trajectory::{Family, Trajectory};
use rayon::prelude::*;
use std::f64::consts::PI;
use std::path::Path;
#[cfg(feature = "embedded-table")]
use std::sync::OnceLock;

/// [`Table::load`] maps table files larger than this (64 MiB) instead of
/// reading them: above it, reading and preparing the lookup arrays costs
/// more time and memory than the in-place lookups lose (benches/README.md,
/// "Large tables").
pub const MAP_ABOVE_BYTES: u64 = 64 << 20;

/// Relative rounding of an f32 time (half an ulp, doubled for safety).
const F32_REL: f64 = 1.2e-7;

/// Slack of the lower bound per unit of extent (it subtracts
/// `LB_SLACK·(1 + R)`): covers the f64 rounding of the offsets to the corners
/// (`~2^-52·R`) and of the single-segment times (a few ulps of values below
/// `2h + Δθ`), with a wide margin.
const LB_SLACK: f64 = 1e-13;

/// Heading spacings up to this use short series for `e^{iε/2}` and
/// `s(φ) = (φ/2)/sin(φ/2)` in the lower bound (`|φ/2| ≤ 0.125`: truncation
/// below 1e-16); coarser grids call the library functions.
const SERIES_MAX_ANGLE: f64 = 0.25;

/// The default table shipped in `tables/default.omt`, embedded in the binary.
#[cfg(feature = "embedded-table")]
static EMBEDDED: &Aligned<[u8]> = &Aligned(*include_bytes!("../../tables/default.omt"));

/// A loaded synthesis table: validated records plus the arrays the lookups
/// read (node times divided by the normaliser, and the lower bound's node
/// values), in a compact layout of the canonical wedge's cells, for the main
/// grid and the inner grid near the start ([`TableGrids`]).
pub struct Table {
    data: TableData,
    spec: GridSpec,
    loc: Locator,
    extent2: f64,
    /// The main grid's lookup arrays.
    outer: Level,
    /// The inner grid's, if the table has one.
    inner: Option<Level>,
    /// `R_in²` (−1 without an inner grid): canonical goals with `|p|² ≤` this
    /// are looked up in the inner grid.
    inner_r2: f64,
    /// `(1 − BLEND_WIDTH)·R_in` and `R_in`: between them the cost blends
    /// from the inner grid's to the main grid's.
    blend: (f64, f64),
    /// `((1 − BLEND_WIDTH)·R_in)²` (−1 without an inner grid).
    blend_r2: f64,
    /// The lower bound's rounding slack, `LB_SLACK·(1 + R)`.
    slack: f64,
    /// The wheel layout the table is for (the kiwi for format versions 1 and 2).
    layout: Layout,
    /// The lookups of a table of another layout (format version 3), which
    /// answer every query in place of the kiwi's (whose arrays are then empty).
    general: Option<Box<LayoutLookup>>,
}

/// The lookup arrays of one grid.
struct Level {
    wedge: WedgeLayout,
    h: f64,
    dtheta: f64,
    /// The lower bound may use the short series (see [`SERIES_MAX_ANGLE`]).
    series: bool,
    /// The per-node values in the compact layout, or `None` when they are
    /// computed from the records in place at each query (mapped tables,
    /// [`InPlace`]).
    compact: Option<Compact>,
    /// The grid and where its records start, for in-place lookups.
    in_place: InPlace,
    /// `e^{iθ_k}` of every heading slice, as `(cos, sin)`.
    turn: Vec<(f64, f64)>,
}

/// A grid's per-node lookup values in its [`WedgeLayout`].
struct Compact {
    /// `T / B` at every stored node (`B` the normaliser), for the interpolation.
    ratio: Vec<f32>,
    /// The lower bound's node times: the stored time, or where that is not
    /// finite the global bound of the node's pose (docs/MATH.md §9).
    bound: Vec<f32>,
}

/// How a grid's lookups read the records themselves (a mapped table: no
/// per-node arrays, so that loading takes no memory per node): the same
/// values [`Compact`] would hold, computed at the cell's eight corners per
/// query, bit for bit.
#[derive(Clone, Copy)]
struct InPlace {
    spec: GridSpec,
    /// Index of the grid's first record in the table's records.
    base: usize,
}

impl InPlace {
    /// The record indices of the located cell's corners in the table's
    /// records (the [`Corners`] of the grid's own index order).
    #[inline(always)]
    fn corners(&self, c: &Cell) -> Corners {
        let s = &self.spec;
        Corners {
            b0: self.base + s.index(c.i, c.j, c.k) as usize,
            b1: self.base + s.index(c.i, c.j, c.k1) as usize,
            up: s.nx() as usize,
        }
    }

    /// The four corner values `[(i, j), (i+1, j), (i, j+1), (i+1, j+1)]` of
    /// heading slice `k` whose low corner is record `b`, by `value(time, node)`.
    #[inline(always)]
    fn slice(
        &self,
        recs: &[NodeRecord],
        b: usize,
        up: usize,
        c: &Cell,
        k: u32,
        value: impl Fn(f32, &Pose) -> f32,
    ) -> [f32; 4] {
        let t = &recs[b..][..up + 2];
        let p = |di: u32, dj: u32| self.spec.node_pose_ijk(c.i + di, c.j + dj, k);
        [
            value(t[0].time, &p(0, 0)),
            value(t[1].time, &p(1, 0)),
            value(t[up].time, &p(0, 1)),
            value(t[up + 1].time, &p(1, 1)),
        ]
    }
}

/// The interpolated value of a node: `T / B` in f32, as [`Compact::ratio`] holds it.
#[inline(always)]
fn ratio_value(t: f32, p: &Pose) -> f32 {
    node_ratio(t as f64, p) as f32
}

/// The lower bound's value of a node, as [`Compact::bound`] holds it: its
/// time, or where none is stored the global bound of its own pose.
#[inline(always)]
fn bound_value(t: f32, p: &Pose) -> f32 {
    if t.is_finite() {
        t
    } else {
        f32_down(wrap_angle(p.theta).abs().max(0.75 * p.x.hypot(p.y)))
    }
}

impl Level {
    /// The placeholder a layout table's kiwi levels hold (never read: its
    /// queries go to [`LayoutLookup`]): a one-cell grid with no arrays.
    fn unused() -> Level {
        Level::new(GridSpec { extent: 1.0, xy_cells: 1, theta_cells: 1 }, &[], 0, true)
    }

    /// The lookup arrays of grid `spec` from its records (in its index
    /// order), which start at record `base` of the table; with `in_place`,
    /// none: the lookups read the records themselves.
    fn new(spec: GridSpec, recs: &[NodeRecord], base: usize, in_place: bool) -> Level {
        let wedge = WedgeLayout::new(&spec);
        let compact = (!in_place).then(|| {
            let nodes: Vec<(u32, u32, u32)> = wedge.nodes(&spec);
            let (ratio, bound): (Vec<f32>, Vec<f32>) = nodes
                .par_iter()
                .map(|&(i, j, k)| {
                    let t = recs[spec.index(i, j, k) as usize].time;
                    let p = spec.node_pose_ijk(i, j, k);
                    (ratio_value(t, &p), bound_value(t, &p))
                })
                .unzip();
            Compact { ratio, bound }
        });
        let dtheta = spec.dtheta();
        Level {
            h: spec.h(),
            dtheta,
            series: dtheta <= SERIES_MAX_ANGLE,
            turn: (0..spec.theta_cells)
                .map(|k| {
                    let (s, c) = spec.node_pose_ijk(0, 0, k).theta.sin_cos();
                    (c, s)
                })
                .collect(),
            wedge,
            compact,
            in_place: InPlace { spec, base },
        }
    }
}

impl std::fmt::Debug for Table {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let p = &self.data.header.provenance;
        f.debug_struct("Table")
            .field("layout", self.layout.spec())
            .field("spec", &self.spec)
            .field("nodes", &self.spec.node_count())
            .field("backend", &p.backend)
            .field("crate_version", &p.crate_version)
            .field("command", &p.command)
            .finish_non_exhaustive()
    }
}

/// `(φ/2)·cot(φ/2)` (1 at 0) by its series to `φ^10`, for `|φ| ≤ 0.25`
/// (truncation below 1e-16 there), in both lanes, by Estrin's scheme.
#[inline(always)]
fn half_cot_series(phi: Lanes) -> Lanes {
    let c = Lanes::splat;
    let z = phi * phi;
    let z2 = z * z;
    let q = (c(1.0 / 12.0) + z * c(1.0 / 720.0))
        + z2 * ((c(1.0 / 30_240.0) + z * c(1.0 / 1_209_600.0)) + z2 * c(1.0 / 47_900_160.0));
    c(1.0) - z * q
}

/// `(φ/2)·cot(φ/2)` (1 at 0), for `|φ| ≤ π`.
fn half_cot(phi: f64) -> f64 {
    if phi.abs() <= SERIES_MAX_ANGLE {
        half_cot_series(Lanes::splat(phi)).0[0]
    } else {
        0.5 * phi / (0.5 * phi).tan()
    }
}

/// Two f64 lanes, one per heading slice of a cell (SSE2 `*pd` operations).
#[derive(Clone, Copy)]
struct Lanes([f64; 2]);

impl Lanes {
    #[inline(always)]
    fn splat(v: f64) -> Lanes {
        Lanes([v, v])
    }
    #[inline(always)]
    fn abs(self) -> Lanes {
        Lanes([self.0[0].abs(), self.0[1].abs()])
    }
    #[inline(always)]
    fn max(self, o: Lanes) -> Lanes {
        Lanes([fmax(self.0[0], o.0[0]), fmax(self.0[1], o.0[1])])
    }
}

impl std::ops::Add for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn add(self, o: Lanes) -> Lanes {
        Lanes([self.0[0] + o.0[0], self.0[1] + o.0[1]])
    }
}

impl std::ops::Sub for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn sub(self, o: Lanes) -> Lanes {
        Lanes([self.0[0] - o.0[0], self.0[1] - o.0[1]])
    }
}

impl std::ops::Mul for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn mul(self, o: Lanes) -> Lanes {
        Lanes([self.0[0] * o.0[0], self.0[1] * o.0[1]])
    }
}

/// The single-segment times `F(log(q⁻¹∘n))` to the four `(i, j)` corners
/// of both heading slices of a cell, `[(i, j), (i+1, j), (i, j+1), (i+1, j+1)]`,
/// one slice per lane: `(x0, y0)` is `p_n − p_q` of the low corner, `h` the
/// node spacing, `phi` the slices' heading offsets and `a + ib` their factors
/// `s(φ)·e^{i(θ_q + φ/2)}` (docs/MATH.md §9). With `U = a·Δx + b·Δy` and
/// `V = b·Δx − a·Δy` the wheel speeds are `φ − V` and `φ + V/2 ∓ (√3/2)·U`,
/// so the time is `max(|φ − V|, |φ + V/2| + (√3/2)·|U|)`; `U` and `V` step
/// by `(a·h, b·h)` and `(b·h, −a·h)` from corner to corner.
#[inline(always)]
fn corner_segment_times(x0: f64, y0: f64, h: f64, phi: Lanes, a: Lanes, b: Lanes) -> [Lanes; 4] {
    let (x0, y0, hh) = (Lanes::splat(x0), Lanes::splat(y0), Lanes::splat(h));
    let (half, s3) = (Lanes::splat(0.5), Lanes::splat(SQRT3_2));
    let (ah, bh) = (a * hh, b * hh);
    let u = a * x0 + b * y0;
    let v = b * x0 - a * y0;
    let (u1, v1) = (u + ah, v + bh);
    let us = [u, u1, u + bh, u1 + bh];
    let vs = [v, v1, v - ah, v1 - ah];
    let mut out = [Lanes::splat(0.0); 4];
    for n in 0..4 {
        let w0 = (phi - vs[n]).abs();
        let w12 = (phi + half * vs[n]).abs() + s3 * us[n].abs();
        out[n] = w0.max(w12);
    }
    out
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

    /// Wrap validated table data. Records of
    /// [`MIN_PAGED_BYTES`](super::pages::MIN_PAGED_BYTES) to
    /// [`MAX_PAGED_BYTES`](super::pages::MAX_PAGED_BYTES) are moved into
    /// huge-page-advised memory ([`PagedRecords`]). Mapped records
    /// ([`Table::load_mapped`]) stay where they are, and the lookups read
    /// them in place (no per-node arrays: loading costs no memory per node).
    pub fn from_data(mut data: TableData) -> Result<Table> {
        let spec = *data.spec();
        spec.validate()?;
        if !data.header.is_whole() {
            return Err(Error::IsShard {
                first_node: data.header.first_node,
                node_count: data.header.node_count,
                total: data.grids().node_count(),
            });
        }
        let grids = data.grids();
        grids.validate()?;
        if data.records().len() as u64 != grids.node_count() {
            return Err(Error::table(format!(
                "{} records for grids of {} nodes",
                data.records().len(),
                grids.node_count()
            )));
        }
        let in_place = data.records.is_mapped();
        let layout = data.header.layout()?;
        // Random reads of the records miss the TLB less on huge pages.
        if !in_place {
            if let Some(paged) = PagedRecords::copy_of(data.records()) {
                data.records = Records::Paged(paged);
            }
        }
        let n_outer = spec.node_count() as usize;
        let (outer, inner, general) = if data.header.layout.is_some() {
            let general = LayoutLookup::new(layout.clone(), grids, data.records());
            (Level::unused(), None, Some(Box::new(general)))
        } else {
            let (outer_recs, inner_recs) = data.records().split_at(n_outer);
            let outer = Level::new(spec, outer_recs, 0, in_place);
            let inner = grids.inner.map(|g| Level::new(g, inner_recs, n_outer, in_place));
            (outer, inner, None)
        };
        let r_in = grids.inner.map_or(-1.0, |g| g.extent);
        Ok(Table {
            loc: Locator::new(&spec),
            extent2: spec.extent * spec.extent,
            slack: LB_SLACK * (1.0 + spec.extent),
            inner_r2: if r_in > 0.0 { r_in * r_in } else { -1.0 },
            blend: ((1.0 - BLEND_WIDTH) * r_in, r_in),
            blend_r2: if r_in > 0.0 { ((1.0 - BLEND_WIDTH) * r_in).powi(2) } else { -1.0 },
            outer,
            inner,
            data,
            spec,
            layout,
            general,
        })
    }

    /// Load and validate a `.omt` file.
    ///
    /// # Examples
    /// ```
    /// use omnisynth::table::{Cpu, GridSpec, InnerGrid, Table, TableBuilder};
    /// # fn main() -> Result<(), Box<dyn std::error::Error>> {
    /// // A small table, written to a temporary directory and read back.
    /// let spec = GridSpec::new(2.0, 4, 8)?;
    /// let built = TableBuilder::new(spec).inner(InnerGrid::None).command("doctest").build(&Cpu)?;
    /// let path = std::env::temp_dir().join(format!("omnisynth-doc-{}.omt", std::process::id()));
    /// built.write(&path)?;
    /// let table = Table::load(&path)?;
    /// assert_eq!(table.spec(), &spec);
    /// std::fs::remove_file(&path)?;
    /// # Ok(())
    /// # }
    /// ```
    ///
    /// Tables whose file is larger than [`MAP_ABOVE_BYTES`] are loaded as
    /// [`Table::load_mapped`] does; smaller ones are read into memory (and,
    /// from [`MIN_PAGED_BYTES`](super::pages::MIN_PAGED_BYTES), copied onto
    /// huge pages), where their lookups are fastest.
    pub fn load(path: impl AsRef<Path>) -> Result<Table> {
        let path = path.as_ref();
        let big = std::fs::metadata(path).is_ok_and(|m| m.len() > MAP_ABOVE_BYTES);
        if big {
            return Table::load_mapped(path);
        }
        Table::from_data(read(path)?)
    }

    /// Load and validate a `.omt` file, using its records in place from a
    /// read-only mapping of the file instead of reading them into memory
    /// ([`read_mapped`](super::mapped::read_mapped)): the checksums and every
    /// record are verified by streaming through the file, the lookups then
    /// read the records where they lie (the page cache's, loaded as queries
    /// touch them), so loading costs no memory per node and a table larger
    /// than the machine's memory opens and answers queries. Answers are the
    /// same, bit for bit, as those of a table read into memory.
    ///
    /// If the file is replaced by renaming another over it, the table keeps
    /// the old file's records; if it is changed or truncated *in place*, the
    /// answers change with it and a truncation raises `SIGBUS` (docs/format.md,
    /// "Memory-mapped tables"). Replace mapped tables by renaming only.
    pub fn load_mapped(path: impl AsRef<Path>) -> Result<Table> {
        Table::from_data(super::mapped::read_mapped(path)?)
    }

    /// True when the lookups read the records in place from a mapped file.
    #[must_use]
    pub fn is_mapped(&self) -> bool {
        self.data.records.is_mapped()
    }

    /// The main grid.
    #[must_use]
    pub fn spec(&self) -> &GridSpec {
        &self.spec
    }

    /// The goal of node `index` of the table's combined node index (main
    /// grid, then inner grid): [`TableGrids::node_pose`] for the kiwi, the
    /// layout's own node positions for format version 3 (docs/format.md).
    #[must_use]
    pub fn node_pose(&self, index: u64) -> Pose {
        match &self.general {
            Some(l) => l.node_pose(&self.data.grids(), index),
            None => self.data.grids().node_pose(index),
        }
    }

    /// The wheel layout the table is for: the kiwi for format versions 1
    /// and 2, the recorded layout for version 3. Every lookup answers for
    /// this layout; [`Table::check_layout`] and the `*_for` methods check a
    /// caller's layout against it.
    #[must_use]
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// `Ok` when `layout` is the table's layout (the same polytope: both
    /// solved as the kiwi, or the same signed rows in any order within
    /// 1e-12 of the larger row), [`Error::LayoutMismatch`] naming both
    /// otherwise.
    ///
    /// ```
    /// use omnisynth::table::Table;
    /// use omnisynth::Layout;
    /// let t = Table::embedded();
    /// assert!(t.check_layout(&Layout::kiwi()).is_ok());
    /// let e = t.check_layout(&Layout::xdrive()).unwrap_err().to_string();
    /// assert!(e.contains("kiwi") && e.contains("xdrive"), "{e}");
    /// ```
    pub fn check_layout(&self, layout: &Layout) -> Result<()> {
        if same_polytope(&self.layout, layout) {
            return Ok(());
        }
        Err(Error::LayoutMismatch {
            table: self.layout.spec().to_string(),
            given: layout.spec().to_string(),
        })
    }

    /// [`Table::cost`] for a caller's layout: an error naming both when it is
    /// not the table's ([`Table::check_layout`]).
    pub fn cost_for(&self, layout: &Layout, start: &Pose, goal: &Pose) -> Result<f64> {
        self.check_layout(layout)?;
        self.cost(start, goal)
    }

    /// [`Table::lower_bound`] for a caller's layout ([`Table::check_layout`]).
    pub fn lower_bound_for(&self, layout: &Layout, start: &Pose, goal: &Pose) -> Result<f64> {
        self.check_layout(layout)?;
        self.lower_bound(start, goal)
    }

    /// [`Table::solve`] for a caller's layout ([`Table::check_layout`]).
    pub fn solve_for(&self, layout: &Layout, start: &Pose, goal: &Pose) -> Result<Trajectory> {
        self.check_layout(layout)?;
        self.solve(start, goal)
    }

    /// The table's grids: the main grid and the inner grid near the start, if any.
    #[must_use]
    pub fn grids(&self) -> TableGrids {
        self.data.grids()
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

    /// The four corner values `[(i, j), (i+1, j), (i, j+1), (i+1, j+1)]` of
    /// the heading slice whose low corner is at index `b` of a compact array
    /// (one bounds check: `up` and the offsets are below 2^32).
    #[inline(always)]
    fn slice_corners(v: &[f32], b: usize, up: usize) -> [f32; 4] {
        let t = &v[b..][..up + 2];
        [t[0], t[1], t[up], t[up + 1]]
    }

    /// The eight corner values of a placed cell, as `[x-pairs]`: rows `j`
    /// and `j + 1` of slice `k`, then of slice `k1`, each `[(i), (i+1)]`.
    #[inline(always)]
    fn pairs(v: &[f32], at: &Corners) -> [Lanes; 4] {
        Self::pairs_of(Self::slice_corners(v, at.b0, at.up), Self::slice_corners(v, at.b1, at.up))
    }

    /// Trilinear interpolation of the compact node values `v` in a placed
    /// cell, as the weighted sum of the eight corners (the weights are ready
    /// before the loads return).
    #[inline(always)]
    fn trilinear(v: &[f32], at: &Corners, c: &Cell) -> f64 {
        Self::weighted(Self::pairs(v, at), c)
    }

    /// The weighted sum of a cell's corner values as [`Table::pairs`] gives them.
    #[inline(always)]
    fn weighted(r: [Lanes; 4], c: &Cell) -> f64 {
        let gx = Lanes([1.0 - c.fx, c.fx]);
        let (gy0, gy1, gt0, gt1) = (1.0 - c.fy, c.fy, 1.0 - c.ft, c.ft);
        let w = |g: f64| gx * Lanes::splat(g);
        let w = [w(gy0 * gt0), w(gy1 * gt0), w(gy0 * gt1), w(gy1 * gt1)];
        let s = (r[0] * w[0] + r[1] * w[1]) + (r[2] * w[2] + r[3] * w[3]);
        s.0[0] + s.0[1]
    }

    /// The corner pairs of [`Table::pairs`] from two slices' corner values.
    #[inline(always)]
    fn pairs_of(a: [f32; 4], b: [f32; 4]) -> [Lanes; 4] {
        let l = |p: f32, q: f32| Lanes([p as f64, q as f64]);
        [l(a[0], a[1]), l(a[2], a[3]), l(b[0], b[1]), l(b[2], b[3])]
    }

    /// The interpolated `T / B` at a canonical goal `(x, y, θ)` with
    /// `|p|² = r2`: from the inner grid near the start (blended to the main
    /// grid's over the outer [`BLEND_WIDTH`] of its disc), the main grid beyond.
    #[inline(always)]
    fn ratio_at(&self, r2: f64, x: f64, y: f64, th: f64) -> f64 {
        if r2 <= self.inner_r2 {
            if let Some(inner) = &self.inner {
                if r2 <= self.blend_r2 {
                    return inner.ratio_at(&self.data, x, y, th);
                }
                return self.blended_ratio(inner, r2, x, y, th);
            }
        }
        self.outer.ratio_at(&self.data, x, y, th)
    }

    /// [`Table::ratio_at`] in the blend shell of the inner disc: the inner
    /// grid's value, blended linearly in `|p|` to the main grid's (the
    /// ratio's `B` is the same in both, so this blends the costs).
    #[cold]
    #[inline(never)]
    fn blended_ratio(&self, inner: &Level, r2: f64, x: f64, y: f64, th: f64) -> f64 {
        let v = inner.ratio_at(&self.data, x, y, th);
        let (r0, r1) = self.blend;
        let w = (r2.sqrt() - r0) / (r1 - r0);
        v + w * (self.outer.ratio_at(&self.data, x, y, th) - v)
    }

    /// Interpolated cost-to-go of a relative goal (no validation; NaN in gives NaN out).
    #[inline]
    #[must_use]
    pub fn cost_relative(&self, g: &Pose) -> f64 {
        if let Some(l) = &self.general {
            return Self::layout_cost(l, g);
        }
        let r2 = g.x * g.x + g.y * g.y;
        if r2 <= self.extent2 {
            let th = if (-std::f64::consts::PI..=std::f64::consts::PI).contains(&g.theta) {
                g.theta
            } else {
                wrap_angle(g.theta)
            };
            if !th.is_finite() {
                return f64::NAN;
            }
            // B is invariant under the fold (D3 permutes the wheels of F and
            // commutes with the SE(2) logarithm), so it is computed from the
            // goal itself, in parallel with the fold and the cell's loads.
            let b = normaliser(g.x, g.y, th);
            let (x, y, th) = fold_goal(g.x, g.y, th);
            return b * self.ratio_at(r2, x, y, th);
        }
        Self::exact_cost(g)
    }

    /// The exact cost of a goal outside the extent (NaN where the solver
    /// fails), out of line so that the interpolation's path stays lean.
    #[cold]
    #[inline(never)]
    fn exact_cost(g: &Pose) -> f64 {
        solve::solve_relative(g).map_or(f64::NAN, |t| t.time())
    }

    /// [`Table::cost_relative`] of a layout table, out of line.
    #[inline(never)]
    fn layout_cost(l: &LayoutLookup, g: &Pose) -> f64 {
        l.cost_relative(g)
    }

    /// [`Table::lower_bound_relative`] of a layout table, out of line.
    #[inline(never)]
    fn layout_bound(l: &LayoutLookup, g: &Pose) -> f64 {
        l.lower_bound_relative(g)
    }

    /// The exact optimal time of a relative goal for the table's layout.
    fn exact_time(&self, g: &Pose) -> Result<f64> {
        match &self.general {
            Some(l) => Ok(crate::solver::layouts::solve_relative_with(l.layout(), g)?.time()),
            None => Ok(solve::solve_relative(g)?.time()),
        }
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
        let g = checked_relative(start, goal)?;
        if !self.covers(&g) {
            return self.exact_time(&g);
        }
        Ok(self.cost_relative(&g))
    }

    /// A lower bound on the exact time from `start` to `goal` (admissible for
    /// A*; the argument is in docs/MATH.md §9). Outside the extent
    /// it is the global bound `max(|θ|, (3/4)|p|)`. Refuses what
    /// [`Table::cost`] refuses, with the same error: non-finite poses
    /// ([`Error::NonFinite`]) and goals beyond
    /// [`MAX_DISTANCE`](crate::MAX_DISTANCE) ([`Error::TooFar`]).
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
        Ok(self.lower_bound_relative(&checked_relative(start, goal)?))
    }

    /// [`Table::lower_bound`] for a relative goal (no validation; NaN for
    /// goals beyond [`MAX_DISTANCE`](crate::MAX_DISTANCE), which
    /// [`Table::lower_bound`] refuses, as [`Table::cost_relative`] is NaN
    /// there).
    #[inline]
    #[must_use]
    pub fn lower_bound_relative(&self, g: &Pose) -> f64 {
        if let Some(l) = &self.general {
            return Self::layout_bound(l, g);
        }
        let th = if (-PI..=PI).contains(&g.theta) { g.theta } else { wrap_angle(g.theta) };
        let r2 = g.x * g.x + g.y * g.y;
        let global = fmax(th.abs(), 0.75 * r2.sqrt());
        if !(r2 <= self.extent2) || !th.is_finite() {
            return if refuse_too_far(g).is_err() { f64::NAN } else { global };
        }
        let q = fold_goal(g.x, g.y, th);
        let q = Pose::new(q.0, q.1, q.2);
        let level = match &self.inner {
            Some(inner) if r2 <= self.inner_r2 => inner,
            _ => &self.outer,
        };
        fmax(level.bound_at(&self.data, &q) - self.slack, global)
    }

    /// The exact optimal trajectory from `start` to `goal`, re-solved from the
    /// table (docs/MATH.md §10). Where the table's cell candidate sets (the
    /// embedded one has them) give the goal's cell a complete set, it solves
    /// its candidates (walks certified, roll and shuffle basins by seeded
    /// refines) and takes the best; elsewhere it re-solves the candidate the
    /// cell's eight corners agree on (one tangent walk, one roll switching
    /// line or one shuffle basin). The full solver ([`solve`](crate::solve()))
    /// answers the rest: outside the extent, at the start's position, where
    /// neither applies, where a basin that could win does not converge, and
    /// when no candidate reaches the goal or the best is slower than the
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
        if let Some(l) = &self.general {
            checked_relative(start, goal)?;
            return crate::solver::layouts::solve_with(l.layout(), start, goal);
        }
        let g = checked_relative(start, goal)?;
        let mut t = match self.solve_seeded(&g) {
            Some(t) => t,
            None => solve::solve_relative(&g)?,
        };
        t.start = *start;
        Ok(t)
    }

    /// The seeded path of [`Table::solve`] alone, for a relative goal: the
    /// exact optimum re-solved from the cell's stored parameters, or `None`
    /// where [`Table::solve`] calls the full solver (docs/MATH.md §10).
    #[must_use]
    pub fn solve_seeded(&self, g: &Pose) -> Option<Trajectory> {
        if self.general.is_some() || !g.is_finite() || !self.covers(g) {
            return None;
        }
        seeded::solve_seeded(&self.loc, &self.spec, self.records(), self.cells(), g)
    }

    /// The table's cell candidate sets (docs/MATH.md §10), if its file has
    /// them (format version 4).
    #[must_use]
    pub fn cells(&self) -> Option<&CellSets> {
        self.data.cells.as_ref()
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
        if let Some(l) = &self.general {
            return l.family_at(self.records(), g);
        }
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

/// Rows of two layouts within this (relative to the larger row) are the same row.
const SAME_ROW_REL: f64 = 1e-12;

/// True when two layouts bound the same polytope: both are solved as the
/// kiwi, or each one's rows are, up to sign, rows of the other within
/// [`SAME_ROW_REL`].
pub(crate) fn same_polytope(a: &Layout, b: &Layout) -> bool {
    if a.is_kiwi() || b.is_kiwi() {
        return a.is_kiwi() && b.is_kiwi();
    }
    let tol = SAME_ROW_REL * a.row_scale().max(b.row_scale());
    let within = |p: &Layout, q: &Layout| {
        p.rows_of_m().iter().all(|r| {
            q.rows_of_m().iter().any(|s| {
                [1.0, -1.0].iter().any(|&sg| (0..3).all(|c| (r[c] - sg * s[c]).abs() <= tol))
            })
        })
    };
    within(a, b) && within(b, a)
}

/// `MAX_DISTANCE²` less a margin: relative goals with `|p|²` up to this are
/// within the limit whatever the rounding of `|p|`.
const WITHIN_LIMIT2: f64 = MAX_DISTANCE * MAX_DISTANCE * (1.0 - 1e-9);

/// [`Error::TooFar`] for a relative goal the solver refuses as too far, by
/// the solver's own test (`hypot(x, y) > MAX_DISTANCE`, computed only near
/// and beyond the limit).
#[inline]
fn refuse_too_far(g: &Pose) -> Result<()> {
    if g.x * g.x + g.y * g.y <= WITHIN_LIMIT2 {
        return Ok(());
    }
    let distance = g.x.hypot(g.y);
    if distance > MAX_DISTANCE {
        return Err(Error::TooFar { distance, limit: MAX_DISTANCE });
    }
    Ok(())
}

/// The relative goal of a checked table query, refused exactly as the
/// solver refuses it (`solve_relative`: a non-finite coordinate, then a goal
/// beyond [`MAX_DISTANCE`]), inside the extent as outside: every checked
/// entry point ([`Table::cost`], [`Table::lower_bound`], [`Table::solve`])
/// refuses the same inputs with the same error.
#[inline]
fn checked_relative(start: &Pose, goal: &Pose) -> Result<Pose> {
    start.check()?;
    goal.check()?;
    let g = start.relative(goal);
    g.check()?;
    refuse_too_far(&g)?;
    Ok(g)
}

impl Level {
    /// Trilinear interpolation of this grid's `T / B` at a canonical goal
    /// (`data`: the table's records, read when the lookups are in place).
    #[inline(always)]
    fn ratio_at(&self, data: &TableData, x: f64, y: f64, th: f64) -> f64 {
        let (cell, at) = self.wedge.locate(x, y, th);
        match &self.compact {
            Some(c) => Table::trilinear(&c.ratio, &at, &cell),
            None => self.ratio_in_place(data.records(), &cell),
        }
    }

    /// [`Level::ratio_at`] from the records in place.
    #[inline(never)]
    fn ratio_in_place(&self, recs: &[NodeRecord], cell: &Cell) -> f64 {
        let p = &self.in_place;
        let at = p.corners(cell);
        let a = p.slice(recs, at.b0, at.up, cell, cell.k, ratio_value);
        let b = p.slice(recs, at.b1, at.up, cell, cell.k1, ratio_value);
        Table::weighted(Table::pairs_of(a, b), cell)
    }

    /// The lower bound's eight corner values of a located cell, `(slice k, slice k1)`.
    #[inline(always)]
    fn bound_corners(&self, data: &TableData, cell: &Cell, at: &Corners) -> ([f32; 4], [f32; 4]) {
        match &self.compact {
            Some(c) => (
                Table::slice_corners(&c.bound, at.b0, at.up),
                Table::slice_corners(&c.bound, at.b1, at.up),
            ),
            None => self.bound_in_place(data.records(), cell),
        }
    }

    /// [`Level::bound_corners`] from the records in place.
    #[inline(never)]
    fn bound_in_place(&self, recs: &[NodeRecord], cell: &Cell) -> ([f32; 4], [f32; 4]) {
        let p = &self.in_place;
        let at = p.corners(cell);
        (
            p.slice(recs, at.b0, at.up, cell, cell.k, bound_value),
            p.slice(recs, at.b1, at.up, cell, cell.k1, bound_value),
        )
    }

    /// The largest corner bound `T̃(n)·(1 − ε32) − F(log(q⁻¹∘n))` over the
    /// eight nodes of the canonical goal `q`'s cell (docs/MATH.md §9), before
    /// the slack and the global bound.
    #[inline(always)]
    fn bound_at(&self, data: &TableData, q: &Pose) -> f64 {
        let (cell, at) = self.wedge.locate(q.x, q.y, q.theta);
        let h = self.h;
        // p_n − p_q of the low corner (of the cell as placed: any nodes would do).
        let x0 = cell.i as f64 * h - q.x;
        let y0 = (cell.j as f64 - 1.0) * h - q.y;
        // The slices' heading offsets φ = θ_n − θ_q and factors
        // s(φ)·e^{i(θ_q + φ/2)} = e^{iθ_q}·(hc(φ) + iφ/2), hc(φ) = (φ/2)·cot(φ/2);
        // with θ_q = θ_k + ε they are e^{iθ_k}·(hc(ε) + iε/2) and
        // e^{iθ_k1}·(hc(φ1) − iφ1/2), φ1 = Δθ − ε.
        let eps = cell.ft * self.dtheta;
        let (phi, a, b) = if self.series {
            let p1 = self.dtheta - eps;
            let ((c0, s0), (c1, s1)) = (self.turn[cell.k as usize], self.turn[cell.k1 as usize]);
            let hc = half_cot_series(Lanes([eps, p1]));
            let (h0, e0) = (hc.0[0], 0.5 * eps);
            let (h1, e1) = (hc.0[1], -0.5 * p1);
            (
                Lanes([-eps, p1]),
                Lanes([c0 * h0 - s0 * e0, c1 * h1 - s1 * e1]),
                Lanes([s0 * h0 + c0 * e0, s1 * h1 + c1 * e1]),
            )
        } else {
            let (p0, p1) = (wrap_angle(-eps), wrap_angle(self.dtheta - eps));
            let (s, c) = q.theta.sin_cos();
            let (h0, h1) = (half_cot(p0), half_cot(p1));
            let (e0, e1) = (0.5 * p0, 0.5 * p1);
            (
                Lanes([p0, p1]),
                Lanes([c * h0 - s * e0, c * h1 - s * e1]),
                Lanes([s * h0 + c * e0, s * h1 + c * e1]),
            )
        };
        let seg = corner_segment_times(x0, y0, h, phi, a, b);
        let (l0, l1) = self.bound_corners(data, &cell, &at);
        let keep = Lanes::splat(1.0 - F32_REL);
        let d = |n: usize| Lanes([l0[n] as f64, l1[n] as f64]) * keep - seg[n];
        let m = d(0).max(d(1)).max(d(2).max(d(3)));
        fmax(m.0[0], m.0[1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::first_order_time;
    use crate::table::format::to_bytes;
    use crate::table::{Built, Cpu, InnerGrid, TableBuilder};

    /// The exact table of the grid `spec` alone (no inner grid).
    fn build_cpu(spec: &GridSpec) -> Built {
        TableBuilder::new(*spec)
            .inner(InnerGrid::None)
            .command("lookup unit test")
            .build(&Cpu)
            .unwrap()
    }
    use omnisynth_testkit::unit;
    use std::f64::consts::TAU;

    fn small_table(spec: GridSpec) -> Table {
        let Built { header, records, .. } = build_cpu(&spec);
        Table::from_data(TableData::from_bytes(&to_bytes(&header, &records).unwrap()).unwrap())
            .unwrap()
    }

    /// The bound by its definition, with library trigonometry: for each
    /// corner node `n` of the query's cell, `δ = q⁻¹ ∘ n` by the group
    /// operations, its logarithm with `(φ/2)·cot(φ/2)` from `tan`, and
    /// `first_order_time` of it.
    fn reference_bound(t: &Table, g: &Pose) -> f64 {
        let th = wrap_angle(g.theta);
        let global = th.abs().max(0.75 * g.x.hypot(g.y));
        let (_, q) = fold(&Pose::new(g.x, g.y, th));
        let (c, _) = t.outer.wedge.locate(q.x, q.y, q.theta);
        let mut lb = global;
        for (di, dj, k) in [(0, 0, c.k), (1, 0, c.k), (0, 1, c.k), (1, 1, c.k)].into_iter().chain([
            (0, 0, c.k1),
            (1, 0, c.k1),
            (0, 1, c.k1),
            (1, 1, c.k1),
        ]) {
            let (i, j) = (c.i + di, c.j + dj);
            let n = t.spec.node_pose_ijk(i, j, k);
            let d = q.inverse().compose(&n);
            let phi = wrap_angle(d.theta);
            let hc = if phi == 0.0 { 1.0 } else { 0.5 * phi / (0.5 * phi).tan() };
            let b = 0.5 * phi;
            let seg = first_order_time(&Pose::new(hc * d.x + b * d.y, -b * d.x + hc * d.y, phi));
            let tn = t.records()[t.spec.index(i, j, k) as usize].time as f64;
            lb = lb.max(tn * (1.0 - F32_REL) - seg);
        }
        lb
    }

    /// The closed form of the lower bound (both slices in lanes, no
    /// trigonometry per corner) equals the bound by its definition, on a grid
    /// that takes the series path (Δθ ≤ 0.25) and on one that calls the
    /// library functions, and never exceeds the exact time.
    #[test]
    fn lower_bound_is_its_definition_and_admissible() {
        let mut rng = 0x100C_0B01;
        for spec in [GridSpec::new(2.0, 8, 32).unwrap(), GridSpec::new(2.0, 4, 8).unwrap()] {
            let t = small_table(spec);
            assert_eq!(t.outer.series, spec.dtheta() <= SERIES_MAX_ANGLE);
            for _ in 0..1500 {
                let (r, a) = (2.0 * unit(&mut rng).sqrt(), TAU * unit(&mut rng));
                let g = Pose::new(r * a.cos(), r * a.sin(), PI * (2.0 * unit(&mut rng) - 1.0));
                let (_, q) = fold(&g);
                let ang = q.y.atan2(q.x);
                if q.y < 1e-9 || (ang - PI / 3.0).abs() < 1e-9 {
                    continue; // on the wedge's edges the two folds may pick mirror goals
                }
                let (fast, slow) = (t.lower_bound_relative(&g), reference_bound(&t, &g));
                assert!((fast - slow).abs() <= 1e-11, "{spec:?} {g:?}: {fast} vs {slow}");
                let exact = crate::solver::solve::solve_relative(&g).unwrap().time();
                assert!(fast <= exact + 1e-12, "{spec:?} {g:?}: bound {fast} > exact {exact}");
            }
        }
    }

    /// A node without a finite time bounds nothing beyond its own global
    /// bound: the lower bound stays below the exact time around it.
    #[test]
    fn infinite_node_times_keep_the_bound_admissible() {
        let spec = GridSpec::new(2.0, 4, 8).unwrap();
        let Built { header, mut records, .. } = build_cpu(&spec);
        for r in records.iter_mut() {
            r.time = f32::INFINITY;
        }
        let t =
            Table::from_data(TableData::from_bytes(&to_bytes(&header, &records).unwrap()).unwrap())
                .unwrap();
        let mut rng = 0x100C_0B02;
        for _ in 0..500 {
            let (r, a) = (2.0 * unit(&mut rng).sqrt(), TAU * unit(&mut rng));
            let g = Pose::new(r * a.cos(), r * a.sin(), PI * (2.0 * unit(&mut rng) - 1.0));
            let lb = t.lower_bound_relative(&g);
            let exact = crate::solver::solve::solve_relative(&g).unwrap().time();
            assert!(lb.is_finite() && lb <= exact + 1e-12, "{g:?}: {lb} vs {exact}");
        }
    }

    /// Every checked entry point refuses the same inputs with the same
    /// error as the solver (non-finite poses, relative goals beyond the 1e6
    /// limit, inside the extent or not), and answers just inside the limit.
    #[test]
    fn entry_points_refuse_alike() {
        use std::mem::discriminant;
        let t = small_table(GridSpec::new(2.0, 4, 8).unwrap());
        let o = Pose::IDENTITY;
        let cases = [
            (o, Pose::new(f64::NAN, 0.0, 0.0)),
            (o, Pose::new(0.0, f64::INFINITY, 0.0)),
            (o, Pose::new(0.0, 0.0, f64::NEG_INFINITY)),
            (Pose::new(0.0, f64::NAN, 0.0), Pose::new(1.0, 0.0, 0.0)),
            (o, Pose::new(2e6, 0.0, 0.0)),
            (o, Pose::new(MAX_DISTANCE.next_up(), 0.0, 0.0)),
            (o, Pose::new(8e5, -8e5, 0.3)),
            (Pose::new(1e6, 0.0, 0.0), Pose::new(-1e6, 0.0, 0.0)),
            (o, Pose::new(1e300, 1e300, 0.0)),
            (Pose::new(1.7e308, 0.0, 0.0), Pose::new(-1.7e308, 0.0, 0.0)),
            (Pose::new(0.0, 0.0, -1.7e308), Pose::new(0.0, 0.0, 1.7e308)),
        ];
        for (s, g) in cases {
            let want = match crate::solver::solve::solve(&s, &g) {
                Err(e) => e,
                Ok(tr) => panic!("{s:?} -> {g:?}: the solver answered {}", tr.time()),
            };
            let got = [
                ("cost", t.cost(&s, &g).map(|_| ())),
                ("lower_bound", t.lower_bound(&s, &g).map(|_| ())),
                ("solve", t.solve(&s, &g).map(|_| ())),
                ("cost_batch", t.cost_batch(&[(s, g)]).pop().unwrap().map(|_| ())),
            ];
            for (name, r) in got {
                let e = r.expect_err(&format!("{name} answered {s:?} -> {g:?}"));
                assert_eq!(discriminant(&e), discriminant(&want), "{name} {s:?} -> {g:?}: {e}");
                assert_eq!(e.to_string(), want.to_string(), "{name} {s:?} -> {g:?}");
            }
            if s == o && g.is_finite() {
                assert!(t.lower_bound_relative(&g).is_nan(), "{g:?}");
                assert!(t.cost_relative(&g).is_nan(), "{g:?}");
            }
        }
        // Just inside the limit every entry point answers.
        let g = Pose::new(MAX_DISTANCE, 0.0, 0.0);
        let exact = crate::solver::solve::solve(&o, &g).unwrap().time();
        assert!(t.lower_bound(&o, &g).unwrap() <= exact);
        assert_eq!(t.cost(&o, &g).unwrap(), exact);
        assert_eq!(t.solve(&o, &g).unwrap().time(), exact);
        assert_eq!(t.lower_bound_relative(&g), t.lower_bound(&o, &g).unwrap());
    }
}
