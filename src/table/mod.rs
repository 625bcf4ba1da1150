//! Synthesis tables: grid, file format, builder and lookup.
//!
//! * [`grid`]: the node grid over the canonical wedge of goals ([`GridSpec`]);
//! * [`nested`]: a table's grids, the main one and a finer one near the start
//!   ([`TableGrids`]);
//! * [`record`]: the 16-byte per-node payload ([`NodeRecord`]), also the GPU output;
//! * [`header`]: the bincode-encoded file header ([`Header`]);
//! * [`format`](mod@format): the `.omt` file layout, checksums, validated reading
//!   ([`read`], [`TableData::from_bytes`], [`TableData::from_static`]) and atomic
//!   writing ([`write_atomic`]);
//! * [`pages`]: the records copied into huge-page-advised memory for fast
//!   random reads ([`PagedRecords`]);
//! * [`lookup`]: interpolated cost, lower bound and the table-seeded solve
//!   ([`Table`], with [`seeded`]).

pub mod build;
pub mod format;
pub mod grid;
pub mod header;
pub mod lookup;
pub mod nested;
#[allow(unsafe_code)]
pub mod pages;
pub mod record;
pub mod seeded;

pub use build::{build_cpu, build_range, node_kernel, Backend};
pub use format::{
    checksum, read, to_bytes, write_atomic, Aligned, Checksum, Records, TableData,
    FLAT_FORMAT_VERSION, FORMAT_VERSION, MAGIC,
};
pub use grid::{fold, Cell, GridSpec, Locator};
pub use header::{Header, Normalisation, Provenance};
pub use lookup::Table;
pub use nested::{Part, TableGrids};
pub use pages::PagedRecords;
pub use record::NodeRecord;
