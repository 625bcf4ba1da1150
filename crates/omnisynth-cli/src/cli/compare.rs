//! `omnisynth compare`: which wheel layout is fastest on a distribution of
//! tasks (docs/compare.md): every start/goal pair solved exactly on every
//! layout (`solve_with`), the distribution of optimal times per layout and
//! how often each is fastest, under a stated normalisation.

use super::layout;
use super::output::write_answer;
use super::tables::{check_output_path, load_table};
use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use omnisynth::compare::{compare, Comparison, Disc, Entry, Headings, Scale, TIE_REL};
use omnisynth::{Layout, Pose};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

/// Long help of `compare`.
pub const LONG_ABOUT: &str = "\
Compare wheel layouts on a distribution of tasks: every start/goal pair is
solved exactly on every layout (the layout's own solver, solve_with), and for
each layout the mean, median, 95th percentile and maximum optimal time are
reported with the fraction of pairs on which it is fastest (a tie, within a
relative 1e-9, shares the pair equally).

Layouts are put on an equal footing by --normalise: by default `footprint`,
the same wheel rim-speed bound and the same footprint radius (--footprint,
the largest distance of a wheel from the centre; each layout's geometry is
scaled to it); `top-speed` gives every layout the same top translation speed
instead (rim-speed bounds scaled); `as-given` takes the rows as they are.

The goals come from --goals FILE (CSV lines x0,y0,theta0,x1,y1,theta1, or
x,y,theta from the origin; # comments and a header line are skipped) or
from the sampler: goal positions uniform in the disc of --radius, headings
uniform or --heading RAD, --samples pairs, --seed. Times are exact unless
--table asks for a table's interpolated estimate.";

/// Examples after the options of `compare --help`.
pub const AFTER_LONG_HELP: &str = "\
Examples:
  omnisynth compare
  omnisynth compare --layout kiwi --layout xdrive --radius 5 --samples 2000 --svg cmp.svg
  omnisynth compare --layout xdrive --layout mecanum:0.5,0.4 --normalise top-speed --json";

/// The layouts compared when no --layout is given.
pub const DEFAULT_LAYOUTS: [&str; 3] = ["kiwi", "xdrive", "mecanum:0.5,0.4"];

/// How layouts are normalised (docs/compare.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum NormaliseArg {
    /// The same rim-speed bound and footprint radius
    Footprint,
    /// The same footprint radius and top translation speed
    TopSpeed,
    /// The layouts' rows as given
    AsGiven,
}

/// The task distribution: a CSV of pairs or the disc sampler.
#[derive(Args, Debug, Clone)]
pub struct DistributionArgs {
    /// CSV of start/goal pairs (x0,y0,theta0,x1,y1,theta1, or x,y,theta from the origin)
    #[arg(long, value_name = "FILE.csv")]
    pub goals: Option<PathBuf>,

    /// Sampler: goal positions uniform in the disc of this radius (model units)
    #[arg(long, default_value_t = 3.0)]
    pub radius: f64,

    /// Sampler: goal heading `uniform` or a fixed heading in radians
    #[arg(long, value_name = "uniform|RAD", default_value = "uniform", allow_hyphen_values = true)]
    pub heading: String,

    /// Sampler: number of pairs (default 1000 for compare, the family's default for design)
    #[arg(long)]
    pub samples: Option<usize>,

    /// Sampler: seed of the generator
    #[arg(long, default_value_t = 1)]
    pub seed: u64,

    /// Normalisation: footprint, top-speed or as-given [default: footprint for compare, top-speed for design]
    #[arg(long, value_enum)]
    pub normalise: Option<NormaliseArg>,

    /// The common footprint radius of --normalise footprint|top-speed (model units)
    #[arg(long, default_value_t = 1.0)]
    pub footprint: f64,

    /// No progress bar on stderr
    #[arg(long, short)]
    pub quiet: bool,
}

impl DistributionArgs {
    /// The normalisation asked for, `default` when none is.
    pub fn scale(&self, default: NormaliseArg) -> Scale {
        match self.normalise.unwrap_or(default) {
            NormaliseArg::Footprint => Scale::Footprint { radius: self.footprint },
            NormaliseArg::TopSpeed => Scale::TopSpeed { radius: self.footprint },
            NormaliseArg::AsGiven => Scale::AsGiven,
        }
    }

    /// The pairs and a sentence describing them; `samples` is the default
    /// sample count of the caller.
    pub fn pairs(&self, samples: usize) -> Result<(Vec<(Pose, Pose)>, String)> {
        if let Some(path) = &self.goals {
            let pairs = read_pairs(path)?;
            let text = format!("{} start/goal pairs from {}", pairs.len(), path.display());
            return Ok((pairs, text));
        }
        let headings = if self.heading == "uniform" {
            Headings::Uniform
        } else {
            let t: f64 = self.heading.parse().with_context(|| {
                format!("--heading {}: not `uniform` or a number of radians", self.heading)
            })?;
            Headings::Fixed(t)
        };
        let disc = Disc {
            radius: self.radius,
            headings,
            samples: self.samples.unwrap_or(samples),
            seed: self.seed,
        };
        let pairs = disc.sample().context("the goal sampler")?;
        Ok((pairs, disc.to_string()))
    }

    /// A progress bar over `total` solves (hidden with --quiet).
    pub fn bar(&self, total: u64) -> ProgressBar {
        if self.quiet {
            return ProgressBar::hidden();
        }
        let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
        if let Ok(style) = ProgressStyle::with_template(
            "{elapsed_precise} [{wide_bar}] {human_pos}/{human_len} solves  {per_sec}  ETA {eta}  {msg}",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar
    }
}

/// Most pairs read from a CSV file.
const MAX_CSV_PAIRS: usize = 10_000_000;

/// Read start/goal pairs from a CSV file: six numbers a line (start, goal)
/// or three (a goal from the origin); empty lines, `#` comments and a first
/// line that is not numbers (a header) are skipped.
pub fn read_pairs(path: &Path) -> Result<Vec<(Pose, Pose)>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let v: std::result::Result<Vec<f64>, _> =
            line.split(',').map(|t| t.trim().parse::<f64>()).collect();
        let Ok(v) = v else {
            if out.is_empty() && i == 0 {
                continue;
            }
            bail!("{} line {}: not a list of numbers: `{line}`", path.display(), i + 1);
        };
        let pair = match v.len() {
            6 => (Pose::new(v[0], v[1], v[2]), Pose::new(v[3], v[4], v[5])),
            3 => (Pose::IDENTITY, Pose::new(v[0], v[1], v[2])),
            n => bail!(
                "{} line {}: a pair is 6 numbers x0,y0,theta0,x1,y1,theta1 (or 3: x,y,theta), got {n}",
                path.display(),
                i + 1
            ),
        };
        for p in [&pair.0, &pair.1] {
            p.check().with_context(|| format!("{} line {}", path.display(), i + 1))?;
        }
        if out.len() == MAX_CSV_PAIRS {
            bail!("{}: more than {MAX_CSV_PAIRS} pairs", path.display());
        }
        out.push(pair);
    }
    if out.is_empty() {
        bail!("{}: no start/goal pairs", path.display());
    }
    Ok(out)
}

/// Arguments of `omnisynth compare`.
#[derive(Args, Debug)]
pub struct CompareArgs {
    /// A layout to compare (repeat): kiwi, xdrive, mecanum:A,B, omni:DEG,..., rows:FILE [default: kiwi, xdrive, mecanum:0.5,0.4]
    #[arg(long, value_name = "SPEC")]
    pub layout: Vec<String>,

    /// The task distribution and normalisation.
    #[command(flatten)]
    pub dist: DistributionArgs,

    /// Answer from this table instead of the solver, for the layout it records (repeat; estimates, not exact)
    #[arg(long, value_name = "FILE.omt")]
    pub table: Vec<PathBuf>,

    /// Write the time distributions and the layouts' synthesis maps side by side as SVG
    #[arg(long, value_name = "FILE.svg")]
    pub svg: Option<PathBuf>,

    /// Print the result as one JSON object
    #[arg(long)]
    pub json: bool,
}

/// The layouts of `--layout` (or the defaults) with their names.
pub fn layouts_of(specs: &[String]) -> Result<Vec<(String, Layout)>> {
    let specs: Vec<String> = if specs.is_empty() {
        DEFAULT_LAYOUTS.iter().map(|s| s.to_string()).collect()
    } else {
        specs.to_vec()
    };
    specs.iter().map(|s| Ok((s.clone(), layout::parse(s)?))).collect()
}

/// Run `omnisynth compare`.
pub fn run(args: CompareArgs) -> Result<ExitCode> {
    if let Some(p) = &args.svg {
        check_output_path(p, "SVG file")?;
    }
    let scale = args.dist.scale(NormaliseArg::Footprint);
    let mut entries = Vec::new();
    for (name, l) in layouts_of(&args.layout)? {
        entries.push(Entry::new(name, l, scale)?);
    }
    for path in &args.table {
        let t = Arc::new(load_table(path)?);
        let Some(e) = entries.iter_mut().find(|e| t.check_layout(&e.layout).is_ok()) else {
            bail!(
                "--table {}: its layout {} is none of the compared layouts",
                path.display(),
                t.layout().spec()
            );
        };
        *e = e.clone().with_table(t)?;
    }
    let (pairs, described) = args.dist.pairs(omnisynth::compare::Disc::default().samples)?;
    let bar = args.dist.bar((pairs.len() * entries.len()) as u64);
    let started = Instant::now();
    let c = compare(&entries, &pairs, &|n| bar.inc(n));
    bar.finish_and_clear();
    let c = c?;
    let wall = started.elapsed().as_secs_f64();
    if let Some(path) = &args.svg {
        let svg = omnisynth_cli::plot::compare_svg(&c, &entries, args.dist.radius.max(1.0));
        std::fs::write(path, svg).with_context(|| format!("writing {}", path.display()))?;
    }
    let exact = entries.iter().all(|e| e.table.is_none());
    if args.json {
        let v = json(&c, &entries, &described, &scale, wall, exact);
        return write_answer(|out| writeln!(out, "{v}"));
    }
    write_answer(|out| write_human(out, &c, &entries, &described, &scale, wall, exact))
}

/// The human-readable report.
fn write_human(
    out: &mut impl Write,
    c: &Comparison,
    entries: &[Entry],
    described: &str,
    scale: &Scale,
    wall: f64,
    exact: bool,
) -> std::io::Result<()> {
    writeln!(out, "tasks        {described}")?;
    writeln!(out, "normalised   {scale}")?;
    let how =
        if exact { "exact optimal times (solve_with)" } else { "table estimates where --table" };
    writeln!(out, "times        {how}, model units; wall {wall:.2} s")?;
    let w = c.names.iter().map(|n| n.len()).max().unwrap_or(6).max(6);
    writeln!(
        out,
        "{:w$}  {:>9} {:>9} {:>9} {:>9} {:>8} {:>10}",
        "layout", "mean", "median", "p95", "max", "fastest", "certified"
    )?;
    for (l, e) in entries.iter().enumerate() {
        let s = &c.stats[l];
        writeln!(
            out,
            "{:w$}  {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>7.1}% {:>10}",
            e.name,
            s.mean,
            s.median,
            s.p95,
            s.max,
            100.0 * c.wins[l],
            format!("{}/{}", c.certified[l], c.times[l].len())
        )?;
    }
    writeln!(out, "fastest: share of pairs, a tie (within relative {TIE_REL:e}) shared equally")
}

/// The JSON report.
fn json(
    c: &Comparison,
    entries: &[Entry],
    described: &str,
    scale: &Scale,
    wall: f64,
    exact: bool,
) -> serde_json::Value {
    let layouts: Vec<serde_json::Value> = entries
        .iter()
        .enumerate()
        .map(|(l, e)| {
            let s = &c.stats[l];
            serde_json::json!({
                "name": e.name,
                "layout": e.layout.spec().to_string(),
                "solved_as": e.solved.spec().to_string(),
                "length_scale": e.length,
                "time_scale": e.time,
                "mean": s.mean,
                "median": s.median,
                "p95": s.p95,
                "max": s.max,
                "fastest": c.wins[l],
                "certified": c.certified[l],
                "table": e.table.is_some(),
            })
        })
        .collect();
    serde_json::json!({
        "tasks": described,
        "pairs": c.times.first().map_or(0, Vec::len),
        "normalisation": scale.to_string(),
        "exact": exact,
        "tie_rel": TIE_REL,
        "wall_s": wall,
        "layouts": layouts,
    })
}
