//! Synthesis tables: the optimal time at every node of a grid over the
//! canonical goals, built once ([`TableBuilder`]) and looked up in
//! nanoseconds ([`Table`]). The file format is specified in
//! `docs/format.md`; the interpolation, lower bound and seeded solve in
//! `docs/MATH.md` §8–§10.
//!
//! The parts, one file each: `grid` (the folded node grid, [`GridSpec`]),
//! `nested` (a table's main and inner grids, [`TableGrids`]), `record` (the
//! 16-byte node payload, [`NodeRecord`]), `header` (the bincode header,
//! [`Header`]), `format` (the `.omt` layout: checksums, validated reads,
//! atomic writes), `mapped` (tables used in place from a mapped file),
//! `pages` (records on huge pages), `sys` (the mapping and the other OS
//! calls), `stream` (streaming, resumable builds to a file), `build` (the per-node
//! kernel and the f64 neighbour sweep), `builder` ([`TableBuilder`] and the
//! [`Backend`] trait), `normaliser` (the interpolation's `B`), `lookup`
//! ([`Table`]), `seeded` (the table-seeded exact solve), `cells` (the side
//! section of per-cell candidate sets) and `synthesis` (the build step that
//! finds those sets); for layouts other than the kiwi (docs/MATH.md §11),
//! `wedge` (a layout's canonical wedge and node positions) and `sector`
//! (its lookups).

pub(crate) mod build;
mod builder;
pub(crate) mod cells;
mod embedded;
pub(crate) mod format;
pub(crate) mod grid;
pub(crate) mod header;
pub(crate) mod lookup;
pub(crate) mod mapped;
pub(crate) mod nested;
pub(crate) mod normaliser;
#[allow(unsafe_code)]
pub(crate) mod pages;
pub(crate) mod record;
pub(crate) mod sector;
pub(crate) mod seeded;
pub(crate) mod stream;
pub(crate) mod synthesis;
#[allow(unsafe_code)]
pub(crate) mod sys;
pub(crate) mod wedge;

pub use builder::{
    layout_refusal, Backend, BackendChoice, BuildReport, Built, Cpu, InnerGrid, Shard, TableBuilder,
};
pub use embedded::MECANUM_DEFAULT;
pub use format::{read, to_bytes, write_atomic, TableData};
pub use grid::GridSpec;
pub use header::{Header, LayoutRecord, Normalisation, Provenance};
pub use lookup::Table;
pub use nested::TableGrids;
pub use record::NodeRecord;
