//! `omnisynth lattice`: a Nav2 State Lattice primitive file of exact
//! time-optimal motions (`generate`, `minimal`), and its validator
//! (`--check FILE`, `check`); the format's names in `schema`.

pub mod check;
pub mod generate;
pub mod minimal;
pub mod schema;

use anyhow::{anyhow, bail, Context, Result};
use clap::Args;
use omnisynth::{Frame, Robot};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Instant, SystemTime, UNIX_EPOCH};

/// Long description of `lattice`.
pub const LONG_ABOUT: &str = "\
Write a Nav2 State Lattice primitive file (nav2_smac_planner's
lattice_filepath) of exact time-optimal motions, or check one.

For every start heading bin, omnisynth solves the time-optimal motion to
every lattice neighbour: each grid cell whose centre lies within --radius
of the start, at each of the --headings heading bins (Nav2's generator's
headings: the directions to the boundary cells of a square, 0°, 26.57°, 45°,
… for 16). It keeps the minimal control set: a motion is dropped when a
sequence of two or more others reaches its end state no slower. Poses are
sampled at most one grid cell (and 10° of yaw) apart, end poses exactly on
their cell and heading bin.

Nav2 charges a primitive by its trajectory_length, so the file writes
trajectory_length = nominal speed × optimal time (default nominal speed: the
centre's top speed, 4/3 of the rim speed, which keeps every length at least
the distance travelled): Nav2 then ranks motions by time. The metadata
declares it (trajectory_length_convention, nominal_speed) and each primitive
carries its time, family, structure and wheel-speed segments.

Yaws are base_link yaws: with --forward the robot's +x axis is that angle
(radians, CCW) from the ray to wheel 1.

With --check FILE the file is validated instead: Nav2's parser rules, the
ordering and grid invariants its planner relies on, and trajectory_length
against the file's declared convention (the poses' path length for ordinary
files). Exit status 1 when it fails.";

/// Extra help after the options of `lattice --help`.
pub const AFTER_LONG_HELP: &str = "\
Examples:
  omnisynth lattice --wheel-distance 0.15 --rim-speed 1 --grid-resolution 0.05 --headings 16 -o omni_kiwi.json
  omnisynth lattice --check omni_kiwi.json";

/// Default lattice radius (m).
pub const DEFAULT_RADIUS: f64 = 0.2;
/// Default slack of the minimal set.
pub const DEFAULT_SLACK: f64 = 0.1;

/// Arguments of `omnisynth lattice`.
#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct LatticeArgs {
    /// Check FILE (a lattice file, ours or Nav2's) instead of generating one
    #[arg(long, value_name = "FILE", conflicts_with_all = ["output", "wheel_distance", "rim_speed"])]
    pub check: Option<PathBuf>,

    /// Distance from the robot's centre to each wheel, in metres (L)
    #[arg(long, value_name = "L", required_unless_present = "check", allow_hyphen_values = true)]
    pub wheel_distance: Option<f64>,

    /// The wheels' rim-speed bound, in metres per second (V)
    #[arg(long, value_name = "V", required_unless_present = "check", allow_hyphen_values = true)]
    pub rim_speed: Option<f64>,

    /// Angle (radians, CCW) from wheel 1's ray to base_link's +x axis
    #[arg(long, value_name = "RAD", default_value_t = 0.0, allow_hyphen_values = true)]
    pub forward: f64,

    /// Grid cell size in metres (the costmap's resolution)
    #[arg(long, value_name = "M", default_value_t = 0.05, allow_hyphen_values = true)]
    pub grid_resolution: f64,

    /// Number of heading bins (a multiple of 8)
    #[arg(long, value_name = "N", default_value_t = 16)]
    pub headings: u32,

    /// Lattice endpoints: every cell whose centre is within this distance (m)
    #[arg(long, value_name = "M", default_value_t = DEFAULT_RADIUS, allow_hyphen_values = true)]
    pub radius: f64,

    /// trajectory_length = nominal speed × time, in m/s (default 4/3 × rim speed)
    #[arg(long, value_name = "M_PER_S", allow_hyphen_values = true)]
    pub nominal_speed: Option<f64>,

    /// The metadata's turning_radius in metres (default: the grid resolution)
    ///
    /// Nav2 reads it for its Dubins/Reeds-Shepp heuristic, analytic expansions
    /// and smoother; an omni robot has no minimum turning radius.
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub turning_radius: Option<f64>,

    /// Minimal set: drop a motion when others reach its end within (1 + SLACK) of its time
    #[arg(long, value_name = "SLACK", default_value_t = DEFAULT_SLACK, allow_hyphen_values = true)]
    pub slack: f64,

    /// Write the file here (default: standard output)
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,

    /// No summary on standard error
    #[arg(long)]
    pub quiet: bool,
}

/// Run `omnisynth lattice`.
pub fn run(args: LatticeArgs) -> Result<ExitCode> {
    if let Some(path) = &args.check {
        return run_check(path);
    }
    let (Some(l), Some(v)) = (args.wheel_distance, args.rim_speed) else {
        bail!("--wheel-distance and --rim-speed are required (or --check FILE)");
    };
    let robot = Robot::new(l, v)?.with_frame(Frame::new(args.forward, None)?)?;
    let spec = generate::Spec {
        robot,
        grid_resolution: args.grid_resolution,
        headings: args.headings,
        radius: args.radius,
        nominal_speed: args.nominal_speed.unwrap_or(generate::MODEL_TOP_SPEED * v),
        turning_radius: args.turning_radius.unwrap_or(args.grid_resolution),
        slack: args.slack,
    };
    let clock = Instant::now();
    let lattice = generate::generate(&spec, &today())?;
    let seconds = clock.elapsed().as_secs_f64();
    let text = to_text(&lattice.file)?;
    match &args.output {
        Some(path) => write_file(path, &text)?,
        None => {
            let mut out = io::stdout().lock();
            match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
                Ok(()) => {}
                Err(e) if e.kind() == io::ErrorKind::BrokenPipe => return Ok(ExitCode::FAILURE),
                Err(e) => return Err(anyhow!(e).context("writing to stdout")),
            }
        }
    }
    if !args.quiet {
        let _ = writeln!(
            io::stderr().lock(),
            "lattice: {} primitives kept of {} solved ({} headings, radius {} m, grid {} m, slack {}), {} bytes, {seconds:.1} s (solving {:.1} s, minimal set {:.1} s)",
            lattice.primitives,
            lattice.candidates,
            args.headings,
            args.radius,
            args.grid_resolution,
            args.slack,
            text.len(),
            lattice.solve_seconds,
            lattice.minimal_seconds
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// `--check FILE`: print the report; an error (status 1) when it fails.
fn run_check(path: &Path) -> Result<ExitCode> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let doc: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{} is not JSON (Nav2's parser would throw)", path.display()))?;
    let report = check::check(&doc);
    let mut out = io::stdout().lock();
    writeln!(out, "{}", path.display())?;
    for line in check::render(&report) {
        writeln!(out, "  {line}")?;
    }
    if report.problems.is_empty() {
        writeln!(out, "  valid")?;
        out.flush()?;
        Ok(ExitCode::SUCCESS)
    } else {
        out.flush()?;
        bail!(
            "{} fails the lattice check: {} problem(s), the first: {}",
            path.display(),
            report.problems.len(),
            report.problems[0]
        )
    }
}

/// The file's text: the metadata indented, one primitive per line.
fn to_text(file: &serde_json::Value) -> Result<String> {
    let mut s = String::from("{\n");
    let obj = file.as_object().context("the lattice is a JSON object")?;
    for key in ["version", "date_generated", "lattice_metadata"] {
        let v = serde_json::to_string_pretty(&obj[key])?.replace('\n', "\n  ");
        s.push_str(&format!("  \"{key}\": {v},\n"));
    }
    s.push_str("  \"primitives\": [\n");
    let prims = obj["primitives"].as_array().context("primitives are an array")?;
    for (i, p) in prims.iter().enumerate() {
        let sep = if i + 1 < prims.len() { "," } else { "" };
        s.push_str(&format!("    {}{sep}\n", serde_json::to_string(p)?));
    }
    s.push_str("  ]\n}\n");
    Ok(s)
}

/// Write `text` to `path` atomically (a temporary file renamed over it).
fn write_file(path: &Path, text: &str) -> Result<()> {
    let name =
        path.file_name().with_context(|| format!("{} is not a file name", path.display()))?;
    let mut tmp = path.to_path_buf();
    tmp.set_file_name(format!(".{}.tmp", name.to_string_lossy()));
    std::fs::write(&tmp, text).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path)
        .with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))
}

/// Today's date (UTC) as `YYYY-MM-DD`, or that of `SOURCE_DATE_EPOCH` (seconds)
/// for reproducible files.
fn today() -> String {
    let secs = std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.trim().parse::<i64>().ok())
        .unwrap_or_else(|| {
            SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs() as i64)
        });
    let (y, m, d) = civil_from_days(secs.div_euclid(86_400));
    format!("{y:04}-{m:02}-{d:02}")
}

/// The proleptic Gregorian date of a day count from 1970-01-01 (H. Hinnant's algorithm).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let y = yoe + era * 400 + i64::from(m <= 2);
    (y, m, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates() {
        assert_eq!(civil_from_days(0), (1970, 1, 1));
        assert_eq!(civil_from_days(19_068), (2022, 3, 17));
        assert_eq!(civil_from_days(-1), (1969, 12, 31));
        assert_eq!(civil_from_days(11_016), (2000, 2, 29));
    }
}
