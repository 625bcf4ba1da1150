//! `omnisynth diff`: compare two tables of the same grid node by node.

use super::output::write_answer;
use super::tables::{describe_grids, load_table};
use anyhow::{bail, Result};
use clap::Args;
use omnisynth::table::Table;
use serde_json::json;
use std::io::{self, Write};
use std::path::PathBuf;
use std::process::ExitCode;

/// Long description of `diff`.
pub const LONG_ABOUT: &str = "\
Compare two tables of the same grid node by node: the largest and the 99th
percentile of |T_A - T_B| over all nodes, and how many nodes' optimal
family labels differ (e.g. a GPU build against a CPU build). Tables of
different grids are an error.

--json prints exactly one line:
  {\"nodes\": n, \"max_abs_dt\": f64, \"p99_abs_dt\": f64, \"label_mismatches\": n}";

/// Arguments of `omnisynth diff`.
#[derive(Args, Debug)]
pub struct DiffArgs {
    /// The first table file
    #[arg(value_name = "A")]
    pub a: PathBuf,
    /// The second table file
    #[arg(value_name = "B")]
    pub b: PathBuf,
    /// Print one JSON line instead of the human-readable report
    #[arg(long)]
    pub json: bool,
}

/// The comparison.
#[derive(Debug, PartialEq)]
pub struct Diff {
    /// Nodes compared.
    pub nodes: u64,
    /// Largest |ΔT| (`+∞` when one time is infinite and the other not).
    pub max_abs_dt: f64,
    /// The 99th percentile of |ΔT| (nearest rank).
    pub p99_abs_dt: f64,
    /// Nodes whose family labels differ.
    pub label_mismatches: u64,
    /// Nodes whose records differ in any bit.
    pub record_mismatches: u64,
    /// The node index of the largest |ΔT| (with the largest |ΔT| > 0).
    pub worst: Option<u64>,
    /// Nodes whose time is finite in one table and not in the other.
    pub nonfinite: u64,
}

/// |a − b| with equal infinities counting as equal.
fn abs_dt(a: f32, b: f32) -> f64 {
    if a == b {
        0.0
    } else {
        (a as f64 - b as f64).abs()
    }
}

/// Compare two tables of the same grid.
pub fn compare(a: &Table, b: &Table) -> Diff {
    let (ra, rb) = (a.records(), b.records());
    let mut dts: Vec<f64> = ra.iter().zip(rb).map(|(x, y)| abs_dt(x.time, y.time)).collect();
    let label_mismatches =
        ra.iter().zip(rb).filter(|(x, y)| x.family_label() != y.family_label()).count() as u64;
    let record_mismatches = ra.iter().zip(rb).filter(|(x, y)| records_differ(x, y)).count() as u64;
    let (worst, max_abs_dt) = dts.iter().enumerate().fold((None, 0.0f64), |(wi, wv), (i, &v)| {
        if v > wv {
            (Some(i as u64), v)
        } else {
            (wi, wv)
        }
    });
    let n = dts.len();
    let p99_abs_dt = if n == 0 {
        0.0
    } else {
        let rank = ((0.99 * n as f64).ceil() as usize).clamp(1, n) - 1;
        *dts.select_nth_unstable_by(rank, f64::total_cmp).1
    };
    let nonfinite =
        ra.iter().zip(rb).filter(|(x, y)| x.time.is_finite() != y.time.is_finite()).count() as u64;
    Diff {
        nodes: n as u64,
        max_abs_dt,
        p99_abs_dt,
        label_mismatches,
        record_mismatches,
        worst,
        nonfinite,
    }
}

/// True when two records differ in any bit.
fn records_differ(x: &omnisynth::table::NodeRecord, y: &omnisynth::table::NodeRecord) -> bool {
    x.to_le_bytes() != y.to_le_bytes()
}

/// Run `omnisynth diff`.
pub fn run(args: DiffArgs) -> Result<ExitCode> {
    let a = load_table(&args.a)?;
    let b = load_table(&args.b)?;
    if a.grids() != b.grids() {
        bail!(
            "the tables have different grids: {} has {}; {} has {}",
            args.a.display(),
            describe_grids(&a.grids()),
            args.b.display(),
            describe_grids(&b.grids())
        );
    }
    let d = compare(&a, &b);
    write_answer(|out| {
        if args.json {
            super::json::write_line(
                out,
                &json!({
                    "nodes": d.nodes,
                    // JSON has no infinity: a node finite in one table and not in
                    // the other makes this null (the text report counts them).
                    "max_abs_dt": d.max_abs_dt,
                    "p99_abs_dt": d.p99_abs_dt,
                    "label_mismatches": d.label_mismatches,
                }),
            )
        } else {
            write_human(out, &d, &a, &args)
        }
    })
}

fn write_human(out: &mut impl Write, d: &Diff, a: &Table, args: &DiffArgs) -> io::Result<()> {
    writeln!(out, "tables            {} vs {}", args.a.display(), args.b.display())?;
    writeln!(out, "grid              {}", describe_grids(&a.grids()))?;
    writeln!(out, "nodes             {}", d.nodes)?;
    writeln!(out, "max |dT|          {:e}", d.max_abs_dt)?;
    writeln!(out, "non-finite nodes  {} (finite in one table only)", d.nonfinite)?;
    writeln!(out, "p99 |dT|          {:e}", d.p99_abs_dt)?;
    writeln!(out, "label mismatches  {}", d.label_mismatches)?;
    writeln!(out, "records differing {}", d.record_mismatches)?;
    if let Some(i) = d.worst {
        let grids = a.grids();
        let (part, spec, local) = grids.locate_node(i);
        let p = spec.node_pose(local);
        let (ii, jj, kk) = spec.ijk(local);
        let which = match part {
            omnisynth::internal::table::nested::Part::Outer => "",
            omnisynth::internal::table::nested::Part::Inner => "inner grid ",
        };
        writeln!(
            out,
            "worst node        {i} ({which}i {ii}, j {jj}, k {kk}; goal {}, {}, {})",
            super::goals::num(p.x),
            super::goals::num(p.y),
            super::goals::num(p.theta)
        )?;
    }
    Ok(())
}
