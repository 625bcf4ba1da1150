//! `omnisynth merge`: join the shards of a distributed build into one table.

use super::tables::{
    check_table_output, command_line, describe_grids, read_data, shard_in_command, write_error,
};
use anyhow::{bail, Result};
use clap::Args;
use omnisynth::table::{self, Header, NodeRecord, Provenance, TableData};
use std::path::PathBuf;
use std::process::ExitCode;

/// Long description of `merge`.
pub const LONG_ABOUT: &str = "\
Merge the shards of a distributed build into one table.

Every part must be a table file built with `omnisynth build --shard K/N` on
the same grid (same --extent, --xy-cells and --theta-cells). The parts are
put in order by the K recorded in their provenance (or, when none records a
shard, in the order given), and must together hold every node of the grid
exactly once. The merged file has the same records, byte for byte, as a
single build of the whole grid, and the same header but for the provenance
(which records the merge command).";

/// Arguments of `omnisynth merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The shard files (any order)
    #[arg(value_name = "PARTS", required = true, num_args = 1..)]
    pub parts: Vec<PathBuf>,

    /// The table file to write (.omt)
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,

    /// No summary on stderr
    #[arg(long, short)]
    pub quiet: bool,
}

struct Part {
    name: String,
    data: TableData,
    shard: Option<(u64, u64)>,
}

/// Run `omnisynth merge`.
pub fn run(args: MergeArgs) -> Result<ExitCode> {
    check_table_output(&args.out)?;
    let mut parts = Vec::with_capacity(args.parts.len());
    for p in &args.parts {
        let data = read_data(p, "table part")?;
        let shard = shard_in_command(&data.header.provenance.command);
        parts.push(Part { name: p.display().to_string(), data, shard });
    }
    let Some(first) = parts.first() else {
        bail!("merge needs at least one table part");
    };
    let grids = first.data.grids();
    for p in &parts[1..] {
        if p.data.grids() != grids {
            bail!(
                "table parts have different grids: {} has {}, {} has {}",
                first.name,
                describe_grids(&grids),
                p.name,
                describe_grids(&p.data.grids())
            );
        }
        if p.data.header.normalisation != first.data.header.normalisation {
            bail!("table parts {} and {} have different units (normalisation)", first.name, p.name);
        }
    }
    order_parts(&mut parts, &grids)?;
    let want = grids.node_count();
    let total: u64 = parts.iter().map(|p| p.data.records().len() as u64).sum();
    if total != want {
        let how = if total < want {
            format!("{} missing; are parts missing?", want - total)
        } else {
            format!("{} too many; is a part given twice?", total - want)
        };
        bail!(
            "the {} part(s) hold {total} nodes but the grid ({}) has {want} ({how})",
            parts.len(),
            describe_grids(&grids)
        );
    }

    let mut records: Vec<NodeRecord> = Vec::with_capacity(want as usize);
    for p in &parts {
        records.extend_from_slice(p.data.records());
    }
    let header = merged_header(&parts, &grids);
    table::write_atomic(&args.out, &header, &records)
        .map_err(|e| write_error(&args.out, "table file", e))?;
    if !args.quiet {
        eprintln!("merged {} part(s), {want} nodes -> {}", parts.len(), args.out.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// Sort the parts by the node range their headers record and check that the
/// ranges tile the grid: the first starts at node 0, each starts where the
/// previous ended, and (checked by the caller) the last ends at the grid's end.
fn order_parts(parts: &mut [Part], grids: &table::TableGrids) -> Result<()> {
    parts.sort_by_key(|p| p.data.header.first_node);
    let mut next = 0u64;
    for p in parts.iter() {
        let r = p.data.header.node_range();
        if r.start != next {
            let which = p.shard.map(|(k, n)| format!(" (shard {k}/{n})")).unwrap_or_default();
            if r.start < next {
                bail!("table part {}{which} overlaps another part: it starts at node {} but nodes up to {next} are already covered", p.name, r.start);
            }
            bail!(
                "nodes {next}..{} of the grid ({}) are in no part: a shard is missing",
                r.start,
                describe_grids(grids)
            );
        }
        next = r.end;
    }
    Ok(())
}

/// The header of the merged table: what a single build writes, with the
/// merge command as provenance.
fn merged_header(parts: &[Part], grids: &table::TableGrids) -> Header {
    let same = |f: fn(&Provenance) -> &str| -> Option<String> {
        let v = f(&parts[0].data.header.provenance);
        parts.iter().all(|p| f(&p.data.header.provenance) == v).then(|| v.to_string())
    };
    let backend = same(|p| &p.backend).unwrap_or_else(|| {
        let mut all: Vec<&str> =
            parts.iter().map(|p| p.data.header.provenance.backend.as_str()).collect();
        all.dedup();
        all.join(" + ")
    });
    let mut prov = Provenance::new(backend, command_line());
    if let Some(v) = same(|p| &p.crate_version) {
        prov.crate_version = v;
    }
    prov.created_unix =
        parts.iter().map(|p| p.data.header.provenance.created_unix).max().unwrap_or(0);
    let mut header = Header::nested(*grids, prov);
    header.normalisation = parts[0].data.header.normalisation;
    header
}
