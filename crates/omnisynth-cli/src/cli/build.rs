//! `omnisynth build`: compute a synthesis table (or one shard of it) and write it.

use super::tables::{
    check_table_output, command_line, describe_grids, parse_inner, parse_shard, write_error,
};
use anyhow::{anyhow, bail, Context, Result};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use omnisynth::table::{BackendChoice, BuildReport, GridSpec, InnerGrid, Shard, TableBuilder};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Long description of `build`.
pub const LONG_ABOUT: &str = "\
Build a synthesis table: the exact optimal time (and family, and seeds for
re-solving) at every node of a grid over the canonical goals, written as an
.omt file that `lookup`, `info`, `diff` and `plot map` read.

The grid covers goal positions |p| <= R (model units) in the 60-degree wedge
that the robot's symmetries fold every goal into, with node spacing
h = R/N in x and y, and all headings with spacing 2*pi/M. It has
(N+1) * (ceil(N*sqrt(3)/2)+2) * M nodes.

Near the start the optimal time has a cone that the main grid cannot follow;
an inner grid (--inner, by default extent 6h with spacing h/4 and the same
headings, for grids of 16 cells or more) samples it finely: lookups use it
for |p| up to its extent, blending to the main grid over its outer fifth.
Its nodes follow the main grid's in the file, and shards split the combined
node range.

The file is written atomically (a temporary file renamed over FILE). The
command line is recorded in the file's provenance; CPU builds record no
build time, so rebuilding with the same command gives the same bytes.";

/// Extra help after the options of `build --help`.
pub const AFTER_LONG_HELP: &str = "\
Examples:
  omnisynth build --out tables/default.omt --extent 12 --xy-cells 96 --theta-cells 48 --inner auto --backend cpu
  omnisynth build --out small.omt --extent 2 --xy-cells 4 --theta-cells 6 --quiet";

/// Which backend computes the nodes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BackendArg {
    /// The exact f64 solver on all CPU cores
    Cpu,
    /// The GPU compute kernels (builds with feature `gpu` only)
    Gpu,
    /// A GPU adapter if one is found, the CPU otherwise
    Auto,
}

impl From<BackendArg> for BackendChoice {
    fn from(b: BackendArg) -> BackendChoice {
        match b {
            BackendArg::Cpu => BackendChoice::Cpu,
            BackendArg::Gpu => BackendChoice::Gpu,
            BackendArg::Auto => BackendChoice::Auto,
        }
    }
}

/// Arguments of `omnisynth build`.
#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct BuildArgs {
    /// The table file to write (.omt)
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,

    /// R: the largest goal distance |p| the table covers (model units)
    #[arg(long, value_name = "R", default_value_t = 12.0, allow_hyphen_values = true)]
    pub extent: f64,

    /// N: grid cells across the position extent (node spacing h = R/N)
    #[arg(long, value_name = "N", default_value_t = 96)]
    pub xy_cells: u32,

    /// M: heading cells over the full turn 2*pi
    #[arg(long, value_name = "M", default_value_t = 48)]
    pub theta_cells: u32,

    /// Inner grid near the start: auto (extent 6h, spacing h/4, the same headings; none below 16 cells), none, or R/N/M
    #[arg(long, value_name = "auto|none|R/N/M", default_value = "auto", value_parser = parse_inner)]
    pub inner: InnerGrid,

    /// Where the nodes are computed
    #[arg(long, value_enum, default_value_t = BackendArg::Auto)]
    pub backend: BackendArg,

    /// Build only shard K of N (contiguous node ranges, numbered from 0), for `merge`
    #[arg(long, value_name = "K/N", value_parser = parse_shard, allow_hyphen_values = true)]
    pub shard: Option<Shard>,

    /// No progress bar, notes or summary on stderr
    #[arg(long, short)]
    pub quiet: bool,
}

/// Run `omnisynth build`.
pub fn run(args: BuildArgs) -> Result<ExitCode> {
    let spec =
        GridSpec::new(args.extent, args.xy_cells, args.theta_cells).context("invalid grid")?;
    let command = command_line();
    let builder = TableBuilder::new(spec).inner(args.inner).shard(args.shard).command(command);
    let grids = builder.grids().context("invalid --inner grid")?;
    let range = builder.node_range()?;
    let count = range.end - range.start;
    check_table_output(&args.out)?;

    let note = |msg: &str| {
        if !args.quiet {
            eprintln!("{msg}");
        }
    };
    let resolved = omnisynth_gpu::resolve(args.backend.into()).map_err(|e| anyhow!("{e}"))?;
    if let Some(n) = &resolved.note {
        note(n);
    }

    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::with_draw_target(Some(count), ProgressDrawTarget::stderr());
        if let Ok(style) = ProgressStyle::with_template(
            "{elapsed_precise} [{wide_bar}] {human_pos}/{human_len} nodes  {per_sec}  ETA {eta}",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar
    };
    let progress = |n: u64| bar.inc(n);

    let started = Instant::now();
    let built = builder
        .progress(&progress)
        .build(resolved.backend.as_ref())
        .map_err(|e| anyhow!("building the table ({}): {e}", describe_grids(&grids)))?;
    bar.finish_and_clear();
    let secs = started.elapsed().as_secs_f64();
    if built.records.len() as u64 != count {
        bail!(
            "the builder returned {} records for {count} nodes; please report this",
            built.records.len()
        );
    }

    built.write(&args.out).map_err(|e| write_error(&args.out, "table file", e))?;
    if !args.quiet {
        let rate = if secs > 0.0 { count as f64 / secs } else { f64::INFINITY };
        eprintln!(
            "built {count} nodes in {secs:.2} s ({rate:.0} nodes/s, {}) -> {}",
            built.header.provenance.backend,
            args.out.display()
        );
        eprintln!("{}", summary(&built.report));
    }
    Ok(ExitCode::SUCCESS)
}

/// What the build did, for people: the sweep counts, and the backend's own lines.
fn summary(r: &BuildReport) -> String {
    if r.details.is_empty() {
        format!("f64 neighbour sweep: {} sweeps, {} nodes improved", r.sweeps, r.improved)
    } else {
        r.details.join("\n")
    }
}
