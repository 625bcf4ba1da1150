//! One table builder for every caller: [`TableBuilder`] takes the grid, the
//! inner grid, the shard, the provenance and a progress callback, and runs
//! any [`Backend`] — the exact CPU solver ([`Cpu`]) here, the GPU kernels in
//! the crate `omnisynth-gpu` — over each grid's part of the node range.

use super::build::{build_layout_range, build_range, reserve_records, sweep_f64};
use super::grid::GridSpec;
use super::header::{Header, Provenance};
use super::lookup::Table;
use super::nested::TableGrids;
use super::record::NodeRecord;
use crate::error::{Error, Result};
use crate::layout::Layout;
use std::ops::Range;
use std::path::Path;
use std::str::FromStr;
use std::time::Instant;

/// What computes the records of a table's nodes.
///
/// A backend is given one grid's nodes at a time (the main grid's, then the
/// inner grid's part of the requested range) and returns their records in
/// index order, with a report of what it did.
///
/// **Streaming builds** ([`TableBuilder::write_to`]) ask for one chunk of
/// nodes at a time instead ([`Backend::build_chunk`], at most the builder's
/// chunk size, never across grids), write each chunk to the file, and then
/// run the f64 neighbour sweep ([`sweep_f64`]'s steps) themselves over each
/// grid's part on the mapped file, so that a backend never holds more than
/// one chunk. The chunks of a build are the same whatever the interruptions
/// (`first + c·chunk ..`), so a backend whose chunk records depend only on
/// the chunk resumes to the same table as an uninterrupted build.
pub trait Backend: Send + Sync {
    /// The backend's name as recorded in a table's provenance (`"cpu"`,
    /// `"gpu: <adapter>"`).
    fn name(&self) -> String;

    /// The records of the nodes `range` of `spec`, in index order; call
    /// `progress` with the number of nodes finished since its last call.
    fn build_grid(
        &self,
        spec: &GridSpec,
        range: Range<u64>,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<(Vec<NodeRecord>, BuildReport)>;

    /// The records of one chunk `range` of `spec` for a streaming build,
    /// in index order, before the builder's sweep across chunks (see the
    /// trait docs); call `progress` as in [`Backend::build_grid`]. By
    /// default the whole of [`Backend::build_grid`] on the chunk (its own
    /// consistency passes within the chunk included); the exact [`Cpu`]
    /// backend solves the nodes only, leaving the sweep to the builder.
    fn build_chunk(
        &self,
        spec: &GridSpec,
        range: Range<u64>,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<(Vec<NodeRecord>, BuildReport)> {
        self.build_grid(spec, range, progress)
    }

    /// Whether [`Backend::build_chunk`]'s records are already swept within
    /// their chunk (the GPU kernels run their own neighbour sweeps), so that
    /// a streaming build's f64 sweep need only start from the nodes with a
    /// face neighbour in another chunk. `false` by default: the sweep
    /// starts from every node (the exact [`Cpu`] backend's consistency
    /// pass, and the GPU's `--verify`).
    fn sweeps_within_chunks(&self) -> bool {
        false
    }

    /// The chunk size this backend builds best with, for streaming builds
    /// not given one ([`TableBuilder::chunk_nodes`]); `None` (the default)
    /// takes the builder's own (`stream::CHUNK_NODES`). The GPU backends
    /// ask for larger chunks: fewer kernel launches, and fewer seams to
    /// sweep on the CPU.
    fn chunk_nodes(&self) -> Option<u64> {
        None
    }

    /// The provenance's backend text for a finished build (by default
    /// [`Backend::name`]; the GPU backend adds what the CPU redid).
    fn provenance(&self, report: &BuildReport) -> String {
        let _ = report;
        self.name()
    }

    /// Whether this backend builds tables of `layout` (by default the kiwi
    /// only: [`Backend::build_layout_grid`] is the kiwi's kernels'
    /// refusal). Builders check it before any work.
    fn builds_layout(&self, layout: &Layout) -> bool {
        layout.is_kiwi()
    }

    /// [`Backend::build_grid`] for a table of `layout`, a layout other than
    /// the kiwi (docs/MATH.md §11): the nodes of the layout's own wedge and
    /// geometry (docs/format.md, version 3). By default
    /// [`layout_refusal`]: only the [`Cpu`] backend builds other layouts
    /// (the GPU kernels cover the kiwi).
    fn build_layout_grid(
        &self,
        layout: &Layout,
        spec: &GridSpec,
        range: Range<u64>,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<(Vec<NodeRecord>, BuildReport)> {
        let _ = (spec, range, progress);
        Err(layout_refusal(self, layout))
    }
}

/// The [`Error::Backend`] of a backend that does not build tables of
/// `layout`: it names the backend and the layout, and says to use the cpu
/// backend.
pub fn layout_refusal(backend: &(impl Backend + ?Sized), layout: &Layout) -> Error {
    Error::Backend {
        backend: backend.name(),
        message: format!(
            "the {} backend's kernels cover the kiwi only, not the layout {}; build it with the cpu backend",
            backend.name(),
            layout.spec()
        ),
    }
}

/// The report of records solved exactly on the CPU since `t0`, with no sweep.
fn solved_only(
    records: Vec<NodeRecord>,
    t0: Instant,
    details: Vec<String>,
) -> (Vec<NodeRecord>, BuildReport) {
    let secs = t0.elapsed().as_secs_f64();
    let report = BuildReport {
        nodes: records.len() as u64,
        wall_s: secs,
        cpu_stage_s: secs,
        precision: "f64".to_string(),
        details,
        ..BuildReport::default()
    };
    (records, report)
}

/// The exact backend: every node solved by the exact solver on all CPU
/// cores, then the f64 neighbour sweep as a consistency pass. Its tables are
/// byte-reproducible.
#[derive(Clone, Copy, Debug, Default)]
pub struct Cpu;

impl Backend for Cpu {
    fn name(&self) -> String {
        "cpu".to_string()
    }

    fn build_grid(
        &self,
        spec: &GridSpec,
        range: Range<u64>,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<(Vec<NodeRecord>, BuildReport)> {
        let first = range.start;
        let t0 = Instant::now();
        let mut records = build_range(spec, range, progress)?;
        let sweep = sweep_f64(spec, first, &mut records, None);
        let secs = t0.elapsed().as_secs_f64();
        let report = BuildReport {
            nodes: records.len() as u64,
            wall_s: secs,
            cpu_stage_s: secs,
            sweeps: sweep.sweeps,
            improved: sweep.improved,
            precision: "f64".to_string(),
            ..BuildReport::default()
        };
        Ok((records, report))
    }

    fn build_chunk(
        &self,
        spec: &GridSpec,
        range: Range<u64>,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<(Vec<NodeRecord>, BuildReport)> {
        let t0 = Instant::now();
        let records = build_range(spec, range, progress)?;
        Ok(solved_only(records, t0, Vec::new()))
    }

    fn builds_layout(&self, _layout: &Layout) -> bool {
        true
    }

    fn build_layout_grid(
        &self,
        layout: &Layout,
        spec: &GridSpec,
        range: Range<u64>,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<(Vec<NodeRecord>, BuildReport)> {
        let t0 = Instant::now();
        let records = build_layout_range(layout, spec, range, progress)?;
        let details =
            vec![format!("layout {}: every node solved exactly, no sweep", layout.spec())];
        Ok(solved_only(records, t0, details))
    }
}

/// Which backend a caller asks for, by name: `cpu`, `gpu` or `auto`
/// (resolved to a [`Backend`] by `omnisynth_gpu::resolve`, which knows
/// whether an adapter exists).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BackendChoice {
    /// The exact f64 solver on all CPU cores ([`Cpu`]).
    Cpu,
    /// The GPU compute kernels.
    Gpu,
    /// A GPU adapter if one is found, the CPU otherwise.
    Auto,
}

impl FromStr for BackendChoice {
    type Err = Error;
    fn from_str(s: &str) -> Result<BackendChoice> {
        match s {
            "cpu" => Ok(BackendChoice::Cpu),
            "gpu" => Ok(BackendChoice::Gpu),
            "auto" => Ok(BackendChoice::Auto),
            other => Err(Error::invalid(
                "backend",
                format!("unknown backend `{other}` (expected cpu, gpu or auto)"),
            )),
        }
    }
}

/// What a build did and where its time went, summed over the grids.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BuildReport {
    /// Nodes built.
    pub nodes: u64,
    /// Wall-clock seconds of the whole build.
    pub wall_s: f64,
    /// Seconds spent in device kernels and transfers (0 on the CPU).
    pub device_s: f64,
    /// Seconds of CPU work (the whole build on the CPU backend; the checks,
    /// polish and re-solves after the kernels on the GPU backend).
    pub cpu_stage_s: f64,
    /// Nodes the exact solver re-solved on the CPU after a GPU pass.
    pub resolved_on_cpu: u64,
    /// Neighbour sweeps run (the largest count of any grid).
    pub sweeps: u32,
    /// Nodes some sweep improved.
    pub improved: u64,
    /// The arithmetic of the node kernels: `"f64"` or `"f32"`.
    pub precision: String,
    /// The GPU adapter, when one ran.
    pub adapter: Option<String>,
    /// Backend-specific lines for people (pass timings, gate counts).
    pub details: Vec<String>,
}

impl BuildReport {
    /// Add another grid's report: counts and times add, the sweep count is
    /// the larger of the two (the grids sweep independently).
    pub fn add(&mut self, o: &BuildReport) {
        self.nodes += o.nodes;
        self.wall_s += o.wall_s;
        self.device_s += o.device_s;
        self.cpu_stage_s += o.cpu_stage_s;
        self.resolved_on_cpu += o.resolved_on_cpu;
        self.sweeps = self.sweeps.max(o.sweeps);
        self.improved += o.improved;
        if self.precision.is_empty() {
            self.precision.clone_from(&o.precision);
        }
        if self.adapter.is_none() {
            self.adapter.clone_from(&o.adapter);
        }
        self.details.extend(o.details.iter().cloned());
    }
}

/// How a shard is written, for error messages.
const SHARD_USAGE: &str = "expected K/N, shard K of N with 0 <= K < N (e.g. 0/4)";

/// How an inner grid is written, for error messages.
const INNER_USAGE: &str =
    "expected auto, none, or R/N/M (inner extent, xy cells, heading cells; e.g. 0.75/24/48)";

/// One shard of a table: the `index`-th of `count` contiguous parts of the
/// combined node range (numbered from 0), for builds spread over machines
/// and joined by a merge. Parsed from `"K/N"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// This shard's number, `0..count`.
    pub index: u64,
    /// How many shards the table is split into (at least 1).
    pub count: u64,
}

impl Shard {
    /// Shard `index` of `count`, or an error naming the problem.
    pub fn new(index: u64, count: u64) -> Result<Shard> {
        if count == 0 {
            return Err(Error::invalid("shard", format!("{SHARD_USAGE}; N must be at least 1")));
        }
        if index >= count {
            return Err(Error::invalid(
                "shard",
                format!(
                    "{SHARD_USAGE}; K = {index} is not below N = {count} (shards are numbered 0 to N-1)"
                ),
            ));
        }
        Ok(Shard { index, count })
    }
}

impl FromStr for Shard {
    type Err = Error;
    fn from_str(s: &str) -> Result<Shard> {
        let Some((k, n)) = s.split_once('/') else {
            return Err(Error::invalid("shard", format!("{SHARD_USAGE}; got '{s}'")));
        };
        let num = |v: &str, name: &str| {
            v.trim().parse::<u64>().map_err(|_| {
                Error::invalid(
                    "shard",
                    format!("{SHARD_USAGE}; {name} '{v}' is not a non-negative integer"),
                )
            })
        };
        Shard::new(num(k, "K")?, num(n, "N")?)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// The finer grid near the start that a table carries beside its main grid
/// (docs/MATH.md §8). Parsed from `"auto"`, `"none"` or `"R,N,M"` (also
/// `"R/N/M"`): extent, xy cells and heading cells.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum InnerGrid {
    /// The default: extent `6h` with spacing `h/4` and the main grid's
    /// headings, for main grids of 16 cells or more; none below
    /// ([`TableGrids::auto`]).
    Auto,
    /// No inner grid.
    None,
    /// This grid.
    Grid(GridSpec),
}

impl InnerGrid {
    /// The table's grids: `outer` with this inner grid (validated).
    pub fn grids(&self, outer: GridSpec) -> Result<TableGrids> {
        let grids = match self {
            InnerGrid::Auto => TableGrids::auto(outer),
            InnerGrid::None => TableGrids::from(outer),
            InnerGrid::Grid(g) => TableGrids::new(outer, Some(*g))?,
        };
        grids.validate()?;
        Ok(grids)
    }
}

impl FromStr for InnerGrid {
    type Err = Error;
    fn from_str(s: &str) -> Result<InnerGrid> {
        match s.trim() {
            "auto" => return Ok(InnerGrid::Auto),
            "none" => return Ok(InnerGrid::None),
            _ => {}
        }
        let bad = |why: String| Error::invalid("inner", format!("{INNER_USAGE}; {why}"));
        let parts: Vec<&str> = s.split(['/', ',']).map(str::trim).collect();
        let [r, n, m] = parts[..] else {
            return Err(bad(format!("got '{s}'")));
        };
        let r: f64 = r.parse().map_err(|_| bad(format!("R '{r}' is not a number")))?;
        let cells = |v: &str, name: &str| {
            v.parse::<u32>().map_err(|_| bad(format!("{name} '{v}' is not a non-negative integer")))
        };
        // The grid is checked against the main grid by `InnerGrid::grids`.
        Ok(InnerGrid::Grid(GridSpec {
            extent: r,
            xy_cells: cells(n, "N")?,
            theta_cells: cells(m, "M")?,
        }))
    }
}

/// A built table: its header, its records and the build's report.
#[derive(Clone, Debug)]
pub struct Built {
    /// The header (grids, provenance, node range of a shard).
    pub header: Header,
    /// One record per node of the range, in index order.
    pub records: Vec<NodeRecord>,
    /// What the build did.
    pub report: BuildReport,
}

impl Built {
    /// Write the table atomically to `path` (a temporary file renamed into place).
    pub fn write(&self, path: &Path) -> Result<()> {
        super::format::write_atomic(path, &self.header, &self.records)
    }

    /// The built table, ready for lookups (a whole table, not a shard).
    pub fn into_table(self) -> Result<Table> {
        let bytes = super::format::to_bytes(&self.header, &self.records)?;
        Table::from_data(super::format::TableData::from_bytes(&bytes)?)
    }
}

/// Builds a table: a main grid, an inner grid, optionally one shard of them,
/// on a [`Backend`].
///
/// ```
/// use omnisynth::table::{Cpu, GridSpec, InnerGrid, TableBuilder};
/// # fn main() -> Result<(), omnisynth::Error> {
/// let built = TableBuilder::new(GridSpec::new(2.0, 2, 4)?)
///     .inner("0.5,2,4".parse::<InnerGrid>()?)
///     .command("doctest")
///     .build(&Cpu)?;
/// assert_eq!(built.records.len() as u64, built.header.grids().node_count());
/// let table = built.into_table()?;
/// assert!(table.cost_relative(&omnisynth::Pose::new(1.0, 0.5, 0.2)) > 0.0);
/// # Ok(())
/// # }
/// ```
#[must_use]
pub struct TableBuilder<'a> {
    spec: GridSpec,
    inner: InnerGrid,
    shard: Option<Shard>,
    command: String,
    progress: Option<&'a (dyn Fn(u64) + Sync)>,
    resume: bool,
    chunk_nodes: Option<u64>,
    layout: Layout,
}

impl<'a> TableBuilder<'a> {
    /// A builder for the main grid `spec`, with the default inner grid
    /// ([`InnerGrid::Auto`]), the whole node range and no progress reports.
    pub fn new(spec: GridSpec) -> TableBuilder<'a> {
        TableBuilder {
            spec,
            inner: InnerGrid::Auto,
            shard: None,
            command: String::new(),
            progress: None,
            resume: false,
            chunk_nodes: None,
            layout: Layout::kiwi(),
        }
    }

    /// For [`TableBuilder::write_to`]: continue the partial file of the
    /// same build (same grids, shard, backend, command and chunk size) that
    /// an interrupted build of the same target left, instead of removing it
    /// and starting afresh. The finished table is the same, byte for byte.
    pub fn resume(mut self, resume: bool) -> Self {
        self.resume = resume;
        self
    }

    /// For [`TableBuilder::write_to`]: nodes per chunk, the unit of work
    /// written and checkpointed at a time (by default
    /// `stream::CHUNK_NODES`); at least 1.
    pub fn chunk_nodes(mut self, nodes: u64) -> Self {
        self.chunk_nodes = Some(nodes);
        self
    }

    /// The command recorded in the provenance.
    pub(crate) fn command_text(&self) -> &str {
        &self.command
    }

    /// The progress callback, if any.
    pub(crate) fn progress_fn(&self) -> Option<&'a (dyn Fn(u64) + Sync)> {
        self.progress
    }

    /// Whether [`TableBuilder::resume`] was asked for.
    pub(crate) fn resumes(&self) -> bool {
        self.resume
    }

    /// The chunk size asked for with [`TableBuilder::chunk_nodes`].
    pub(crate) fn chunk_size(&self) -> Option<u64> {
        self.chunk_nodes
    }

    /// The wheel layout (default: the kiwi). A layout solved as the kiwi
    /// (the same polytope) builds the kiwi's table (format version 1 or 2);
    /// any other builds a format version 3 table over the layout's own
    /// wedge ([`Backend::build_layout_grid`]: the CPU backend only).
    pub fn layout(mut self, layout: Layout) -> Self {
        self.layout = layout;
        self
    }

    /// The wheel layout asked for with [`TableBuilder::layout`].
    pub(crate) fn layout_of(&self) -> &Layout {
        &self.layout
    }

    /// `Ok` when `backend` builds this builder's layout, its
    /// [`layout_refusal`] otherwise.
    pub(crate) fn check_backend(&self, backend: &dyn Backend) -> Result<()> {
        if backend.builds_layout(&self.layout) {
            Ok(())
        } else {
            Err(layout_refusal(backend, &self.layout))
        }
    }

    /// The records of `range` of `spec` by `backend`: the kiwi's
    /// ([`Backend::build_grid`], or per chunk [`Backend::build_chunk`]) or
    /// another layout's ([`Backend::build_layout_grid`]).
    pub(crate) fn build_part(
        &self,
        backend: &dyn Backend,
        spec: &GridSpec,
        range: Range<u64>,
        chunk: bool,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<(Vec<NodeRecord>, BuildReport)> {
        if !self.layout.is_kiwi() {
            backend.build_layout_grid(&self.layout, spec, range, progress)
        } else if chunk {
            backend.build_chunk(spec, range, progress)
        } else {
            backend.build_grid(spec, range, progress)
        }
    }

    /// The inner grid near the start.
    pub fn inner(mut self, inner: InnerGrid) -> Self {
        self.inner = inner;
        self
    }

    /// Build only this shard of the combined node range.
    pub fn shard(mut self, shard: Option<Shard>) -> Self {
        self.shard = shard;
        self
    }

    /// The command recorded in the table's provenance.
    pub fn command(mut self, command: impl Into<String>) -> Self {
        self.command = command.into();
        self
    }

    /// Call `progress` with the number of nodes finished since its last call.
    pub fn progress(mut self, progress: &'a (dyn Fn(u64) + Sync)) -> Self {
        self.progress = Some(progress);
        self
    }

    /// The table's grids (validated).
    pub fn grids(&self) -> Result<TableGrids> {
        self.inner.grids(self.spec)
    }

    /// The node range this build covers (the shard's, or all nodes).
    pub fn node_range(&self) -> Result<Range<u64>> {
        self.grids()?.shard_range(self.shard.map(|s| (s.index, s.count)))
    }

    /// Build the records on `backend`: each grid's part of the range in
    /// turn. The header records the backend ([`Backend::provenance`]) and the
    /// command, never the build time, so that builds are reproducible.
    pub fn build(&self, backend: &dyn Backend) -> Result<Built> {
        let started = Instant::now();
        self.check_backend(backend)?;
        let grids = self.grids()?;
        let range = self.node_range()?;
        let silent = |_: u64| {};
        let progress: &(dyn Fn(u64) + Sync) = self.progress.unwrap_or(&silent);
        let mut records = reserve_records(range.end - range.start)?;
        let mut report = BuildReport::default();
        for (_, spec, _, local) in grids.parts(&range) {
            let (mut part, r) = self.build_part(backend, &spec, local.clone(), false, progress)?;
            if part.len() as u64 != local.end - local.start {
                return Err(Error::invalid(
                    "backend",
                    format!(
                        "backend {} returned {} records for {} nodes; please report this",
                        backend.name(),
                        part.len(),
                        local.end - local.start
                    ),
                ));
            }
            report.add(&r);
            records.append(&mut part);
        }
        report.wall_s = started.elapsed().as_secs_f64();
        let prov = Provenance::new(backend.provenance(&report), &self.command);
        let mut header = Header::for_layout(grids, prov, &self.layout);
        header.provenance.created_unix = 0;
        header.first_node = range.start;
        header.node_count = records.len() as u64;
        Ok(Built { header, records, report })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The textual forms parse as documented and bad ones name the problem.
    #[test]
    fn shards_and_inner_grids_parse() {
        assert_eq!("3/8".parse::<Shard>().unwrap(), Shard { index: 3, count: 8 });
        for bad in ["8/8", "1/0", "x/2", "3", "-1/4", ""] {
            let e = bad.parse::<Shard>().unwrap_err().to_string();
            assert!(e.contains("shard"), "{bad}: {e}");
        }
        assert_eq!("auto".parse::<InnerGrid>().unwrap(), InnerGrid::Auto);
        assert_eq!("none".parse::<InnerGrid>().unwrap(), InnerGrid::None);
        let g = GridSpec::new(0.75, 24, 48).unwrap();
        assert_eq!("0.75,24,48".parse::<InnerGrid>().unwrap(), InnerGrid::Grid(g));
        assert_eq!("0.75/24/48".parse::<InnerGrid>().unwrap(), InnerGrid::Grid(g));
        for bad in ["0.75,24", "a,1,2", "1,x,2", "1,2,-3", "tiny"] {
            let e = bad.parse::<InnerGrid>().unwrap_err().to_string();
            assert!(e.contains("expected auto"), "{bad}: {e}");
        }
        assert!("1,x,2".parse::<InnerGrid>().unwrap_err().to_string().contains("N 'x'"));
        let outer = GridSpec::new(2.0, 4, 6).unwrap();
        assert!(InnerGrid::Grid(GridSpec { extent: 1.0, xy_cells: 0, theta_cells: 6 })
            .grids(outer)
            .is_err());
        assert_eq!("gpu".parse::<BackendChoice>().unwrap(), BackendChoice::Gpu);
        assert!("tpu".parse::<BackendChoice>().unwrap_err().to_string().contains("`tpu`"));
    }

    /// Shards of a build concatenate to the whole build, record for record.
    #[test]
    fn shards_concatenate_to_the_whole() {
        let spec = GridSpec::new(2.0, 2, 4).unwrap();
        let b = TableBuilder::new(spec).inner(InnerGrid::Grid(GridSpec::new(0.5, 2, 4).unwrap()));
        let whole = b.build(&Cpu).unwrap();
        let mut parts = Vec::new();
        for k in 0..3 {
            let shard = TableBuilder::new(spec)
                .inner(InnerGrid::Grid(GridSpec::new(0.5, 2, 4).unwrap()))
                .shard(Some(Shard::new(k, 3).unwrap()))
                .build(&Cpu)
                .unwrap();
            parts.extend(shard.records);
        }
        assert_eq!(parts.len(), whole.records.len());
        assert!(parts
            .iter()
            .zip(&whole.records)
            .all(|(a, b)| a.time.to_bits() == b.time.to_bits()));
        assert_eq!(whole.header.provenance.backend, "cpu");
        assert_eq!(whole.report.nodes, whole.records.len() as u64);
    }
}
