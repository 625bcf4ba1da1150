//! `omnisynth design`: the layout of a parameterised family that minimises
//! the mean (or a percentile) of the exact optimal time over a task
//! distribution (docs/compare.md), searched by Nelder–Mead with every
//! candidate solved exactly on all cores.

use super::compare::{DistributionArgs, NormaliseArg};
use super::output::write_answer;
use anyhow::{bail, Context, Result};
use clap::Args;
use omnisynth::compare::{design, Design, DesignOptions, Family, Objective, Step, OMNI_EVALS};
use std::io::Write;
use std::process::ExitCode;
use std::time::Instant;

/// Long help of `design`.
pub const LONG_ABOUT: &str = "\
Search a family of wheel layouts for the one with the smallest mean (or
--percentile P) exact optimal time over a task distribution (the same pairs
and normalisation options as `compare`). The search is Nelder-Mead over the
family's parameters, every candidate solved exactly on all cores on the same
pairs; it reports the best layout, its gain over the presets (kiwi, X drive,
mecanum 0.5,0.4) and the best value after each candidate. Seeded: the same
command gives the same search.

The default normalisation is top-speed (every candidate's rim-speed bound
scaled to the same top translation speed): under the same rim-speed bound
alone (--normalise footprint) a base whose wheels all drive nearly along one
axis is arbitrarily fast across it (its rollers leave that direction free),
and the search runs to that degenerate edge (docs/compare.md).

Families (--family):
  rect      four omniwheels at +-a and 180+-a degrees (a rectangular base; a = 45
            is the X drive), one parameter; octahedral, solved in closed form:
            1000 pairs by default, a few seconds on two cores.
  omni:N    N omniwheels, wheel 1 at 0 degrees, the other angles free; mostly
            general polytopes (about 1 ms a solve): 100 pairs and 24 candidates
            by default.
Mecanum bases are no family: their rows depend on a + b only.";

/// Examples after the options of `design --help`.
pub const AFTER_LONG_HELP: &str = "\
Examples:
  omnisynth design
  omnisynth design --percentile 95 --radius 5
  omnisynth design --family omni:4 --samples 100 --evals 24 --json";

/// Arguments of `omnisynth design`.
#[derive(Args, Debug)]
pub struct DesignArgs {
    /// The family searched: rect (default) or omni:N
    #[arg(long, default_value = "rect")]
    pub family: String,

    /// Minimise this percentile (0 to 100) of the optimal time instead of the mean
    #[arg(long, value_name = "P")]
    pub percentile: Option<f64>,

    /// Most candidates evaluated (default 40 for rect, 24 for omni:N)
    #[arg(long, value_name = "N")]
    pub evals: Option<usize>,

    /// The task distribution and normalisation.
    #[command(flatten)]
    pub dist: DistributionArgs,

    /// Print the result as one JSON object
    #[arg(long)]
    pub json: bool,
}

/// Parse `--family`.
fn family_of(s: &str) -> Result<Family> {
    if s == "rect" {
        return Ok(Family::Rect);
    }
    if let Some(n) = s.strip_prefix("omni:") {
        let wheels: usize =
            n.parse().with_context(|| format!("--family {s}: `{n}` is not a wheel count"))?;
        return Ok(Family::Omni { wheels });
    }
    bail!("unknown family `{s}` (rect, omni:N)")
}

/// Run `omnisynth design`.
pub fn run(args: DesignArgs) -> Result<ExitCode> {
    let family = family_of(&args.family)?;
    let objective = match args.percentile {
        None => Objective::Mean,
        Some(p) if (0.0..=100.0).contains(&p) => Objective::Percentile(p),
        Some(p) => bail!("--percentile {p}: a percentile is between 0 and 100"),
    };
    let defaults = DesignOptions::default();
    let max_evals = args.evals.unwrap_or(match family {
        Family::Omni { .. } => OMNI_EVALS,
        Family::Rect => defaults.max_evals,
    });
    let opts = DesignOptions {
        family,
        objective,
        scale: args.dist.scale(NormaliseArg::TopSpeed),
        max_evals,
        ..defaults
    };
    let (pairs, described) = args.dist.pairs(family.default_samples())?;
    // The candidates and the three presets, each on every pair.
    let bar = args.dist.bar(((max_evals + 3) * pairs.len()) as u64);
    let started = Instant::now();
    let d = design(&opts, &pairs, &|n| bar.inc(n), &mut |s: &Step| {
        bar.set_message(format!("candidate {}, best {:.5}", s.eval, s.best));
    });
    bar.finish_and_clear();
    let d = d?;
    let wall = started.elapsed().as_secs_f64();
    if args.json {
        let v = json(&d, &opts, &described, pairs.len(), wall);
        return write_answer(|out| writeln!(out, "{v}"));
    }
    write_answer(|out| write_human(out, &d, &opts, &described, pairs.len(), wall))
}

/// The gain of `best` over `preset`, in percent of the preset.
fn gain(best: f64, preset: f64) -> f64 {
    100.0 * (preset - best) / preset
}

/// The human-readable report.
fn write_human(
    out: &mut impl Write,
    d: &Design,
    opts: &DesignOptions,
    described: &str,
    pairs: usize,
    wall: f64,
) -> std::io::Result<()> {
    writeln!(out, "tasks        {described}")?;
    writeln!(out, "normalised   {}", opts.scale)?;
    writeln!(
        out,
        "search       {:?}, minimising the {} of the exact optimal time; {} candidates, wall {wall:.1} s",
        opts.family,
        opts.objective,
        d.history.len()
    )?;
    writeln!(
        out,
        "best         {}  {} {:.5}  ({}/{pairs} answers certified)",
        opts.family.describe(&d.params),
        opts.objective,
        d.value,
        d.certified
    )?;
    for (name, v) in &d.presets {
        writeln!(out, "  vs {name:18} {v:.5}  gain {:+.2}%", gain(d.value, *v))?;
    }
    writeln!(out, "convergence  (candidate: parameters -> value, best so far)")?;
    for s in &d.history {
        let p: Vec<String> = s.params.iter().map(|v| format!("{v:.3}")).collect();
        writeln!(out, "  {:3}: [{}] -> {:.5}, best {:.5}", s.eval, p.join(", "), s.value, s.best)?;
    }
    Ok(())
}

/// The JSON report.
fn json(
    d: &Design,
    opts: &DesignOptions,
    described: &str,
    pairs: usize,
    wall: f64,
) -> serde_json::Value {
    let finite =
        |v: f64| if v.is_finite() { serde_json::json!(v) } else { serde_json::Value::Null };
    let presets: Vec<serde_json::Value> = d
        .presets
        .iter()
        .map(|(n, v)| serde_json::json!({"layout": n, "value": v, "gain_percent": gain(d.value, *v)}))
        .collect();
    let history: Vec<serde_json::Value> = d
        .history
        .iter()
        .map(|s| serde_json::json!({"eval": s.eval, "params": s.params, "value": finite(s.value), "best": finite(s.best)}))
        .collect();
    serde_json::json!({
        "tasks": described,
        "pairs": pairs,
        "normalisation": opts.scale.to_string(),
        "family": format!("{:?}", opts.family),
        "objective": opts.objective.to_string(),
        "best": {
            "layout": opts.family.describe(&d.params),
            "params": d.params,
            "value": d.value,
            "certified": d.certified,
        },
        "presets": presets,
        "history": history,
        "wall_s": wall,
    })
}
