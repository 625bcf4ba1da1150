//! `omnisynth merge`: join the shards of a distributed build into one table.

use super::tables::{check_output_path, command_line, describe_spec, read_data, shard_in_command, write_error};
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
    check_output_path(&args.out, "table file")?;
    let mut parts = Vec::with_capacity(args.parts.len());
    for p in &args.parts {
        let data = read_data(p, "table part")?;
        let shard = shard_in_command(&data.header.provenance.command);
        parts.push(Part { name: p.display().to_string(), data, shard });
    }
    let first = &parts[0];
    let spec = *first.data.spec();
    for p in &parts[1..] {
        if *p.data.spec() != spec {
            bail!(
                "table parts have different grids: {} has {}, {} has {}",
                first.name,
                describe_spec(&spec),
                p.name,
                describe_spec(p.data.spec())
            );
        }
        if p.data.header.normalisation != first.data.header.normalisation {
            bail!("table parts {} and {} have different units (normalisation)", first.name, p.name);
        }
    }
    order_parts(&mut parts, &spec)?;
    let want = spec.node_count();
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
            describe_spec(&spec)
        );
    }

    let mut records: Vec<NodeRecord> = Vec::with_capacity(want as usize);
    for p in &parts {
        records.extend_from_slice(p.data.records());
    }
    let header = merged_header(&parts, &spec);
    table::write_atomic(&args.out, &header, &records).map_err(|e| write_error(&args.out, "table file", e))?;
    if !args.quiet {
        eprintln!("merged {} part(s), {want} nodes -> {}", parts.len(), args.out.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// Sort the parts by their recorded shard index and check that they are the
/// shards 0..N of one sharding, each of the right size. Parts that record no
/// shard at all keep the order given.
fn order_parts(parts: &mut [Part], spec: &table::GridSpec) -> Result<()> {
    if parts.iter().all(|p| p.shard.is_none()) {
        return Ok(());
    }
    if let Some(p) = parts.iter().find(|p| p.shard.is_none()) {
        bail!("table part {} records no --shard K/N in its provenance, but other parts do", p.name);
    }
    let n = parts[0].shard.map_or(0, |s| s.1);
    if let Some(p) = parts.iter().find(|p| p.shard.is_some_and(|s| s.1 != n)) {
        let (k1, _) = parts[0].shard.unwrap_or_default();
        let (k2, n2) = p.shard.unwrap_or_default();
        bail!(
            "table parts come from different shardings: {} is shard {k1}/{n}, {} is shard {k2}/{n2}",
            parts[0].name,
            p.name
        );
    }
    parts.sort_by_key(|p| p.shard.map_or(0, |s| s.0));
    for w in parts.windows(2) {
        if w[0].shard == w[1].shard {
            let (k, n) = w[0].shard.unwrap_or_default();
            bail!("shard {k}/{n} given twice: {} and {}", w[0].name, w[1].name);
        }
    }
    let missing: Vec<String> = (0..n)
        .filter(|k| !parts.iter().any(|p| p.shard.is_some_and(|s| s.0 == *k)))
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        bail!("missing shard(s) {} of the grid ({})", missing.join(", "), describe_spec(spec));
    }
    for p in parts.iter() {
        let (k, n) = p.shard.unwrap_or_default();
        let r = spec.shard(k, n);
        let have = p.data.records().len() as u64;
        if have != r.end - r.start {
            bail!(
                "table part {} (shard {k}/{n}) holds {have} nodes, but shard {k}/{n} of the grid has {} (nodes {}..{})",
                p.name,
                r.end - r.start,
                r.start,
                r.end
            );
        }
    }
    Ok(())
}

/// The header of the merged table: what a single build writes, with the
/// merge command as provenance.
fn merged_header(parts: &[Part], spec: &table::GridSpec) -> Header {
    let same = |f: fn(&Provenance) -> &str| -> Option<String> {
        let v = f(&parts[0].data.header.provenance);
        parts.iter().all(|p| f(&p.data.header.provenance) == v).then(|| v.to_string())
    };
    let backend = same(|p| &p.backend).unwrap_or_else(|| {
        let mut all: Vec<&str> = parts.iter().map(|p| p.data.header.provenance.backend.as_str()).collect();
        all.dedup();
        all.join(" + ")
    });
    let mut prov = Provenance::new(backend, command_line());
    if let Some(v) = same(|p| &p.crate_version) {
        prov.crate_version = v;
    }
    prov.created_unix = parts.iter().map(|p| p.data.header.provenance.created_unix).max().unwrap_or(0);
    let mut header = Header::new(*spec, prov);
    header.normalisation = parts[0].data.header.normalisation;
    header
}
