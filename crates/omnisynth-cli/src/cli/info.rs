//! `omnisynth info`: what a table file holds.

use super::goals::num;
use super::output::write_answer;
use super::tables::TableRef;
use anyhow::Result;
use clap::Args;
use omnisynth::internal::table::header::FORMAT_VERSION;
use omnisynth::Family;
use serde_json::{json, Value};
use std::io::{self, Write};
use std::path::PathBuf;
use std::process::ExitCode;

/// Long description of `info`.
pub const LONG_ABOUT: &str = "\
Describe a table file: format version, grid (extent R, cells N and M, node
count, spacing h = R/N and dtheta = 2*pi/M), units, provenance (backend,
crate version, command line, build time), checksum status, how many nodes
each optimal family holds, and the smallest and largest node times.

The file is fully validated first (magic, version, both checksums, every
record); a file that does not load is an error. Without FILE, the table
embedded in the binary is described.";

/// Arguments of `omnisynth info`.
#[derive(Args, Debug)]
pub struct InfoArgs {
    /// The table file (default: the table embedded in the binary)
    #[arg(value_name = "FILE")]
    pub file: Option<PathBuf>,

    /// Print one JSON object instead of the human-readable report
    #[arg(long)]
    pub json: bool,
}

/// Statistics over a table's records.
struct Stats {
    families: [u64; 4],
    reversed: u64,
    min: f64,
    max: f64,
    infinite: u64,
}

fn stats(t: &omnisynth::table::Table) -> Stats {
    let mut s = Stats {
        families: [0; 4],
        reversed: 0,
        min: f64::INFINITY,
        max: f64::NEG_INFINITY,
        infinite: 0,
    };
    for r in t.records() {
        if let Some(f) = r.family() {
            s.families[f.label() as usize] += 1;
        }
        s.reversed += r.reversed() as u64;
        let time = r.time as f64 + 0.0; // no -0
        if time.is_finite() {
            s.min = s.min.min(time);
            s.max = s.max.max(time);
        } else {
            s.infinite += 1;
        }
    }
    s
}

/// Run `omnisynth info`.
pub fn run(args: InfoArgs) -> Result<ExitCode> {
    let table = TableRef::open(args.file.as_deref())?;
    let file_bytes = match &args.file {
        Some(p) => std::fs::metadata(p).ok().map(|m| m.len()),
        None => None,
    };
    let st = stats(&table);
    let h = &table.data().header;
    let s = table.spec();
    write_answer(|out| {
        if args.json {
            let families: serde_json::Map<String, Value> = Family::ALL
                .iter()
                .map(|f| (f.name().to_string(), json!(st.families[f.label() as usize])))
                .collect();
            let v = json!({
                "file": table.name(),
                "file_bytes": file_bytes,
                "format_version": h.format_version,
                "spec": {"extent": s.extent, "xy_cells": s.xy_cells, "theta_cells": s.theta_cells},
                "nodes": table.grids().node_count(),
                "inner": table.grids().inner.map(|g| json!({
                    "extent": g.extent, "xy_cells": g.xy_cells, "theta_cells": g.theta_cells,
                    "nodes": g.node_count(), "h": g.h(), "dtheta": g.dtheta(),
                })),
                "dims": [s.nx(), s.ny(), s.nt()],
                "extent": s.extent,
                "h": s.h(),
                "dtheta": s.dtheta(),
                "normalisation": {"wheel_distance": h.normalisation.wheel_distance, "wheel_speed": h.normalisation.wheel_speed},
                "provenance": {
                    "backend": h.provenance.backend,
                    "crate_version": h.provenance.crate_version,
                    "command": h.provenance.command,
                    "created_unix": h.provenance.created_unix,
                },
                "checksum": {"payload": format!("0x{:016x}", h.payload_checksum), "status": "valid"},
                "families": families,
                "reversed": st.reversed,
                "time": {"min": finite_or_null(st.min), "max": finite_or_null(st.max)},
                "infinite_times": st.infinite,
            });
            super::json::write_line(out, &v)
        } else {
            write_human(out, &table, file_bytes, &st)
        }
    })
}

fn finite_or_null(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else {
        Value::Null
    }
}

fn write_human(
    out: &mut impl Write,
    table: &TableRef,
    file_bytes: Option<u64>,
    st: &Stats,
) -> io::Result<()> {
    let h = &table.data().header;
    let s = table.spec();
    let grids = table.grids();
    let n = grids.node_count();
    match file_bytes {
        Some(b) => writeln!(out, "file          {} ({b} bytes)", table.name())?,
        None => writeln!(out, "file          {} (the table embedded in the binary)", table.name())?,
    }
    writeln!(
        out,
        "format        version {} (this build reads 1 to {FORMAT_VERSION})",
        h.format_version
    )?;
    writeln!(
        out,
        "grid          extent R = {}, xy cells N = {}, heading cells M = {}",
        num(s.extent),
        s.xy_cells,
        s.theta_cells
    )?;
    match &grids.inner {
        None => writeln!(
            out,
            "nodes         {n} ({} x {} x {}: x, y, heading)",
            s.nx(),
            s.ny(),
            s.nt()
        )?,
        Some(g) => {
            writeln!(
                out,
                "nodes         {n} (main grid {} x {} x {}, inner grid {} x {} x {}: x, y, heading)",
                s.nx(),
                s.ny(),
                s.nt(),
                g.nx(),
                g.ny(),
                g.nt()
            )?;
            writeln!(
                out,
                "inner grid    |p| <= {}, h = {}, dtheta = {} rad (lookups blend to the main grid from |p| = {})",
                num(g.extent),
                num(g.h()),
                num(g.dtheta()),
                num((1.0 - omnisynth::internal::table::nested::BLEND_WIDTH) * g.extent)
            )?;
        }
    }
    writeln!(out, "extent        |p| <= {} (model units)", num(s.extent))?;
    writeln!(
        out,
        "resolution    h = {} (position), dtheta = {} rad = {} deg (heading)",
        num(s.h()),
        num(s.dtheta()),
        num(s.dtheta().to_degrees())
    )?;
    writeln!(
        out,
        "units         wheel distance {}, wheel speed {}",
        num(h.normalisation.wheel_distance),
        num(h.normalisation.wheel_speed)
    )?;
    writeln!(out, "backend       {}", h.provenance.backend)?;
    writeln!(out, "built by      omnisynth {}", h.provenance.crate_version)?;
    writeln!(out, "command       {}", h.provenance.command)?;
    if h.provenance.created_unix == 0 {
        writeln!(out, "created       not recorded")?;
    } else {
        writeln!(out, "created       {} (Unix time)", h.provenance.created_unix)?;
    }
    writeln!(
        out,
        "checksums     valid (payload 0x{:016x}; header and every record verified)",
        h.payload_checksum
    )?;
    writeln!(out, "families      (nodes by optimal family)")?;
    for f in Family::ALL {
        let c = st.families[f.label() as usize];
        let pct = if n > 0 { 100.0 * c as f64 / n as f64 } else { 0.0 };
        writeln!(out, "  {:<9} {c:>12}  {pct:6.2}%", f.name())?;
    }
    writeln!(out, "reversed      {} nodes solved through their time reversal", st.reversed)?;
    if st.min.is_finite() {
        writeln!(out, "time          min {:.9}, max {:.9}", st.min, st.max)?;
    } else {
        writeln!(out, "time          no finite node times")?;
    }
    if st.infinite > 0 {
        writeln!(out, "infinite      {} nodes have an infinite time", st.infinite)?;
    }
    Ok(())
}
