//! The `omnisynth` command line: argument definitions, dispatch and error reporting.
//!
//! Each subcommand lives in its own file and exposes an `Args` struct (clap
//! derive) and a `run(args) -> anyhow::Result<ExitCode>` function. To add a
//! subcommand: create `src/cli/NAME.rs`, declare it below, add a variant to
//! [`Command`] and a match arm in [`main`].
//!
//! Exit status convention: 0 success; 1 an error (message on stderr as one
//! `error: ...` line); 2 a usage error, or a batch in which some lines failed.

pub mod batch;
pub mod build;
pub mod compare;
pub mod design;
pub mod diff;
pub mod explore;
pub mod goals;
pub mod info;
pub mod json;
pub mod lattice;
pub mod layout;
pub mod lookup;
pub mod merge;
pub mod output;
pub mod plot;
pub mod solve;
pub mod tables;

use clap::{error::ErrorKind, Parser, Subcommand};
use std::io::Write;
use std::process::ExitCode;

const ABOUT: &str = "Exact time-optimal trajectories for a three-omniwheel (kiwi) robot";

const LONG_ABOUT: &str = "\
Exact time-optimal trajectories for a three-omniwheel (kiwi) robot.

The robot has three omniwheels 120° apart, each at distance L from its
centre, and every wheel's rim speed is bounded by V. For a goal pose
omnisynth computes the globally minimum-time motion (Balkcom, Kavathekar &
Mason, IJRR 2006) as a short sequence of constant wheel-speed segments:
spins in place, circular arcs and straight translations.

Conventions:
  * A pose is (x, y, theta) in a right-handed world frame; theta (radians) is
    the angle of the ray from the robot's centre to wheel 1. Wheels 2 and 3
    sit at theta + 120° and theta + 240°.
  * Controls are the three signed wheel rim speeds (v1, v2, v3), each a
    fraction of the bound V, in [-1, 1]. A positive speed pushes the robot
    counter-clockwise about its centre: (1, 1, 1) spins it in place CCW.
  * Without --wheel-distance/--rim-speed everything is in model units
    (L = 1, V = 1): distances in wheel distances, times in L/V.

Exit status: 0 success; 1 an error (one `error: ...` line on stderr);
2 a usage error, or a batch in which some lines failed.

Full reference (every command, flag, JSON field and exit status, with
examples): crates/omnisynth-cli/README.md in the source repository.";

/// `omnisynth`: the command-line interface.
#[derive(Parser, Debug)]
#[command(name = "omnisynth", version, about = ABOUT, long_about = LONG_ABOUT, arg_required_else_help = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Compute the time-optimal trajectory to a goal pose (or to every goal of a CSV file)
    #[command(
        long_about = solve::LONG_ABOUT,
        after_long_help = solve::AFTER_LONG_HELP,
        override_usage = solve::USAGE
    )]
    Solve(solve::SolveArgs),
    /// Look up the minimum time to a goal in a synthesis table (or every goal of a CSV file)
    #[command(
        long_about = lookup::LONG_ABOUT,
        after_long_help = lookup::AFTER_LONG_HELP,
        override_usage = lookup::USAGE
    )]
    Lookup(lookup::LookupArgs),
    /// Build a synthesis table (or one shard of it) and write it as an .omt file
    #[command(long_about = build::LONG_ABOUT, after_long_help = build::AFTER_LONG_HELP)]
    Build(build::BuildArgs),
    /// Merge the shards of a distributed build into one table
    #[command(long_about = merge::LONG_ABOUT)]
    Merge(merge::MergeArgs),
    /// Describe a table file: grid, provenance, checksums, families, times
    #[command(long_about = info::LONG_ABOUT)]
    Info(info::InfoArgs),
    /// Compare two tables of the same grid node by node
    #[command(long_about = diff::LONG_ABOUT)]
    Diff(diff::DiffArgs),
    /// Which wheel layout is fastest on a task distribution (exact times, per-layout statistics)
    #[command(long_about = compare::LONG_ABOUT, after_long_help = compare::AFTER_LONG_HELP)]
    Compare(compare::CompareArgs),
    /// Search a family of wheel layouts for the fastest on a task distribution
    #[command(long_about = design::LONG_ABOUT, after_long_help = design::AFTER_LONG_HELP)]
    Design(design::DesignArgs),
    /// Draw an optimal path (SVG) or a synthesis map (PNG)
    Plot(plot::PlotArgs),
    /// Explore the synthesis map and optimal paths in the browser (a local web app)
    #[command(long_about = explore::LONG_ABOUT)]
    Explore(explore::ExploreArgs),
    /// Write (or --check) a Nav2 State Lattice primitive file of time-optimal motions
    #[command(long_about = lattice::LONG_ABOUT, after_long_help = lattice::AFTER_LONG_HELP)]
    Lattice(lattice::LatticeArgs),
}

/// Parse the command line, run the subcommand and turn its outcome into an exit status.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage_error(e),
    };
    let result = match cli.command {
        Command::Solve(args) => solve::run(args),
        Command::Lookup(args) => lookup::run(args),
        Command::Build(args) => build::run(args),
        Command::Merge(args) => merge::run(args),
        Command::Info(args) => info::run(args),
        Command::Diff(args) => diff::run(args),
        Command::Compare(args) => compare::run(args),
        Command::Design(args) => design::run(args),
        Command::Plot(args) => plot::run(args),
        Command::Explore(args) => explore::run(args),
        Command::Lattice(args) => lattice::run(args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            report_error(&e);
            ExitCode::FAILURE
        }
    }
}

/// Print `error: MESSAGE` (one line, the whole cause chain) on stderr.
pub fn report_error(e: &anyhow::Error) {
    let _ = writeln!(std::io::stderr().lock(), "error: {}", one_line(&format!("{e:#}")));
}

/// Collapse a possibly multi-line message into one line.
#[must_use]
pub fn one_line(msg: &str) -> String {
    msg.split(['\n', '\r']).map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join(" ")
}

/// Help and version go to stdout with status 0; real usage errors are
/// printed as a single `error: ...` line with status 2.
fn usage_error(e: clap::Error) -> ExitCode {
    match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
            let _ = e.print();
            ExitCode::SUCCESS
        }
        ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            let _ = e.print();
            ExitCode::from(2)
        }
        _ => {
            let text = e.render().to_string();
            let lines: Vec<&str> = text
                .lines()
                .map(str::trim)
                .filter(|l| !l.is_empty() && !l.starts_with("For more information"))
                .collect();
            // clap puts the usage on its own line(s) after the message: keep it, as a hint.
            let split = lines.iter().position(|l| l.starts_with("Usage:")).unwrap_or(lines.len());
            let mut msg = lines[..split].join(" ");
            if let Some(rest) = msg.strip_prefix("error:") {
                msg = rest.trim().to_string();
            }
            let mut out = format!("error: {msg}");
            if split < lines.len() {
                let usage = lines[split..].join(" | ");
                out.push_str(&format!(" ({}; see --help)", usage.replacen("Usage:", "usage:", 1)));
            }
            let _ = writeln!(std::io::stderr().lock(), "{out}");
            ExitCode::from(2)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn clap_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn one_line_joins() {
        assert_eq!(one_line("a\n  b\r\n\nc"), "a b c");
    }
}
