//! `omnisynth build`: compute a synthesis table (or one shard of it) and write it.

use super::tables::{
    check_output_path, command_line_except, describe_grids, parse_inner, parse_shard, write_error,
};
use anyhow::{anyhow, bail, Context, Result};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use omnisynth::internal::fmt_bytes;
use omnisynth::internal::table::format::output;
use omnisynth::table::{BackendChoice, BuildReport, GridSpec, InnerGrid, Shard, TableBuilder};
use omnisynth::Error;
use omnisynth_gpu::{GpuOptions, Precision};
use std::io::Write;
use std::path::{Path, PathBuf};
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

The records are streamed to a temporary file next to FILE, chunk by chunk
(--chunk-nodes), so memory does not grow with the table; the file is
renamed over FILE when the table is complete. Until then it starts with a
different magic number, and every reader refuses it as incomplete. The free
space is checked before the build starts.

A build that is interrupted (killed, a power loss, a full disk) keeps its
temporary file; run the same command again with --resume to continue it
from its last checkpoint (the finished table is the same, byte for byte,
as an uninterrupted build's). Without --resume a new build removes it.

The command line (less --resume) is recorded in the file's provenance; CPU
builds record no build time, so rebuilding with the same command gives the
same bytes.

On a GPU (--backend gpu, or auto with an adapter) the kernels run in f64
where the adapter has SHADER_F64 (NVIDIA and AMD Vulkan, lavapipe) and in
f32 otherwise (--gpu-precision picks one); the summary says which path ran.
The CPU then checks every record in f64 and re-solves exactly only the nodes
the kernels could not settle; --verify also runs the exact CPU builder's
f64 neighbour sweep over every node. --report FILE.json writes what the
build did (nodes, wall, device and CPU-stage seconds, nodes re-solved on the
CPU, precision path, adapter) as JSON, atomically.";

/// Extra help after the options of `build --help`.
pub const AFTER_LONG_HELP: &str = "\
Other wheel layouts (--layout, docs/MATH.md §11): the grid covers the wedge
of the layout's own symmetry group (45 degrees for the X drive and mecanum,
a half plane for a lone mirror, the full circle for none) with the same node
counts, spread over the wedge's bounding box; the file is format version 3
and records the layout. Only the cpu backend builds other layouts.

Examples:
  omnisynth build --out tables/default.omt --extent 12 --xy-cells 96 --theta-cells 48 --inner auto --backend cpu
  omnisynth build --out small.omt --extent 2 --xy-cells 4 --theta-cells 6 --quiet
  omnisynth build --out big.omt --extent 200 --xy-cells 400 --theta-cells 72 --backend cpu --resume
  omnisynth build --layout xdrive --out x.omt --extent 4 --xy-cells 32 --theta-cells 24 --backend cpu

  omnisynth build --out big.omt --extent 12 --xy-cells 240 --theta-cells 200 --backend gpu --report big.json";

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

/// The precision path of the GPU kernels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum GpuPrecisionArg {
    /// f64 where the adapter has it (SHADER_F64), f32 otherwise
    Auto,
    /// f32 kernels, corrected in f64 on the CPU
    F32,
    /// f64 kernels (an error on adapters without SHADER_F64)
    F64,
}

impl GpuPrecisionArg {
    /// The GPU crate's choice: `None` for the best the adapter has.
    fn precision(self) -> Option<Precision> {
        match self {
            GpuPrecisionArg::Auto => None,
            GpuPrecisionArg::F32 => Some(Precision::F32),
            GpuPrecisionArg::F64 => Some(Precision::F64),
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

    /// Continue the interrupted build of FILE with the same command, if one left its temporary file
    #[arg(long)]
    pub resume: bool,

    /// Nodes computed, written and checkpointed at a time [default: 262144; 524288 on the GPU]
    #[arg(long, value_name = "NODES", value_parser = clap::value_parser!(u64).range(1..))]
    pub chunk_nodes: Option<u64>,

    /// GPU kernels' precision: auto (f64 where the adapter has it), f32 or f64
    #[arg(long, value_enum, value_name = "auto|f32|f64", default_value_t = GpuPrecisionArg::Auto)]
    pub gpu_precision: GpuPrecisionArg,

    /// GPU builds: also run the exact CPU builder's f64 sweep over every node (slow; a check of the kernels)
    #[arg(long)]
    pub verify: bool,

    /// Write what the build did as JSON to FILE (atomically)
    #[arg(long, value_name = "FILE.json")]
    pub report: Option<PathBuf>,

    /// Wheel layout: kiwi (default), xdrive, mecanum:A,B, omni:DEG,DEG,..., rows:FILE
    #[arg(long, value_name = "SPEC")]
    pub layout: Option<String>,

    /// No progress bar, notes or summary on stderr
    #[arg(long, short)]
    pub quiet: bool,
}

/// Run `omnisynth build`.
pub fn run(args: BuildArgs) -> Result<ExitCode> {
    let spec =
        GridSpec::new(args.extent, args.xy_cells, args.theta_cells).context("invalid grid")?;
    // --resume changes how the build runs, not what it writes.
    let command = command_line_except(&["--resume"]);
    let layout = match &args.layout {
        Some(s) => super::layout::parse(s)?,
        None => omnisynth::Layout::kiwi(),
    };
    let kiwi = layout.is_kiwi();
    let mut builder = TableBuilder::new(spec)
        .inner(args.inner)
        .shard(args.shard)
        .command(command)
        .resume(args.resume)
        .layout(layout.clone());
    if let Some(c) = args.chunk_nodes {
        builder = builder.chunk_nodes(c);
    }
    let grids = builder.grids().context("invalid --inner grid")?;
    let range = builder.node_range()?;
    let count = range.end - range.start;
    check_output_path(&args.out, "table file")?;
    if let Some(r) = &args.report {
        check_output_path(r, "build report")?;
        if r == &args.out {
            bail!("--report {} is the table file; give the report its own path", r.display());
        }
    }

    let note = |msg: &str| {
        if !args.quiet {
            eprintln!("{msg}");
        }
    };
    // The GPU kernels are the kiwi's: `auto` builds other layouts on the
    // CPU, `gpu` is refused in one line.
    let choice = match args.backend {
        BackendArg::Auto if !kiwi => {
            note(&format!(
                "layout {}: building on the CPU (the GPU kernels cover the kiwi only)",
                layout.spec()
            ));
            BackendArg::Cpu
        }
        BackendArg::Gpu if !kiwi => bail!(
            "--backend gpu: the GPU kernels cover the kiwi only, not the layout {}; build it with --backend cpu",
            layout.spec()
        ),
        b => b,
    };
    let opts = GpuOptions { precision: args.gpu_precision.precision(), verify: args.verify };
    let resolved = omnisynth_gpu::resolve_with(choice.into(), opts).map_err(|e| anyhow!("{e}"))?;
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
    let built = builder.progress(&progress).write_to(&args.out, resolved.backend.as_ref());
    bar.finish_and_clear();
    let built = built.map_err(|e| match e {
        e @ (Error::NoSpace { .. } | Error::Io { .. } | Error::OutputRefused { .. }) => {
            write_error(&args.out, "table file", e)
        }
        e => anyhow!("building the table ({}): {e}", describe_grids(&grids)),
    })?;
    let secs = started.elapsed().as_secs_f64();
    if let Some(path) = &args.report {
        let json =
            report_json(&built.report, &built.header.provenance.backend, &describe_grids(&grids));
        write_report(path, &json)?;
    }
    if !args.quiet {
        for (p, solved) in &built.removed {
            let done = solved.map(|s| format!(", {s} nodes done")).unwrap_or_default();
            eprintln!(
                "removed {} (an interrupted build's temporary file{done}; --resume continues one of the same command)",
                p.display()
            );
        }
        if let Some(from) = built.resumed_from {
            eprintln!("resumed an interrupted build at node {from} of {count}");
        }
        let rate = if secs > 0.0 { count as f64 / secs } else { f64::INFINITY };
        eprintln!(
            "built {count} nodes in {secs:.2} s ({rate:.0} nodes/s, {}) -> {}",
            built.header.provenance.backend,
            args.out.display()
        );
        eprintln!("{}", summary(&built.report));
        if let Some((anon, peak)) = built.memory {
            eprintln!(
                "memory: at most {} anonymous at the checkpoints; peak resident {} (with the mapped file's pages)",
                fmt_bytes(anon),
                fmt_bytes(peak)
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// What the build did, for people: the sweep counts, and the backend's own lines.
fn summary(r: &BuildReport) -> String {
    if !r.details.is_empty() {
        r.details.join("\n")
    } else if r.precision == "f32" {
        // A GPU build of several chunks (or a resumed one): the totals.
        format!(
            "f32 neighbour sweeps and f64 gate, chunk by chunk: {} nodes re-solved exactly on the CPU; \
             neighbour sweeps: at most {} sweeps, {} nodes improved",
            r.resolved_on_cpu, r.sweeps, r.improved
        )
    } else {
        format!("f64 neighbour sweep: {} sweeps, {} nodes improved", r.sweeps, r.improved)
    }
}

/// The `--report` JSON of a build: the report's fields, the backend as
/// recorded in the table and its grids.
fn report_json(r: &BuildReport, backend: &str, grids: &str) -> serde_json::Value {
    let fraction = |n: u64| if r.nodes > 0 { n as f64 / r.nodes as f64 } else { 0.0 };
    serde_json::json!({
        "nodes": r.nodes,
        "wall_s": r.wall_s,
        "device_s": r.device_s,
        "cpu_stage_s": r.cpu_stage_s,
        "resolved_on_cpu": r.resolved_on_cpu,
        "resolved_fraction": fraction(r.resolved_on_cpu),
        "precision": r.precision,
        "adapter": r.adapter,
        "backend": backend,
        "grids": grids,
        "sweeps": r.sweeps,
        "improved": r.improved,
        "details": r.details,
    })
}

/// Write `json` to `path` atomically, under the table writers' target
/// policy (`omnisynth::internal::table::format::output`): the target must
/// be new or a writable regular file (it keeps its permission bits), dead
/// writers' temporaries are cleared, and the text goes to this process's
/// own temporary file beside it, renamed over it.
fn write_report(path: &Path, json: &serde_json::Value) -> Result<()> {
    let fail = |e: omnisynth::Error| write_error(path, "build report", e);
    let (dir, name) = output::split_target(path).map_err(fail)?;
    output::check_target(path).map_err(fail)?;
    output::remove_stale_temps(path);
    let (tmp, mut file) = output::create_temp(&dir, &name).map_err(fail)?;
    let text = serde_json::to_string_pretty(json)? + "\n";
    let written = file.write_all(text.as_bytes()).and_then(|()| file.sync_all());
    drop(file);
    let replaced = written
        .map_err(|e| omnisynth::Error::Io { path: tmp.display().to_string(), source: e })
        .and_then(|()| {
            if let Some(perms) = output::check_target(path)? {
                std::fs::set_permissions(&tmp, perms).map_err(|e| omnisynth::Error::Io {
                    path: tmp.display().to_string(),
                    source: e,
                })?;
            }
            std::fs::rename(&tmp, path)
                .map_err(|e| omnisynth::Error::Io { path: path.display().to_string(), source: e })
        });
    if let Err(e) = replaced {
        let _ = std::fs::remove_file(&tmp);
        return Err(fail(e));
    }
    Ok(())
}
