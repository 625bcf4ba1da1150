//! `omnisynth plot path` (SVG of an optimal trajectory) and `omnisynth plot map`
//! (PNG of the synthesis map at one heading).

use super::goals::{check_finite, solve_one};
use super::json::Units;
use super::tables::{check_output_path, write_error, TableRef};
use anyhow::{bail, Result};
use clap::{Args, Subcommand};
use omnisynth::Pose;
use omnisynth_cli::plot::{self, MapOptions, PathPlotOptions};
use std::path::PathBuf;
use std::process::ExitCode;

/// Largest map side in pixels.
const MAX_SIZE: u32 = 8192;

/// Arguments of `omnisynth plot`.
#[derive(Args, Debug)]
pub struct PlotArgs {
    /// What to draw.
    #[command(subcommand)]
    pub what: PlotCommand,
}

/// The pictures.
#[derive(Subcommand, Debug)]
pub enum PlotCommand {
    /// Draw the optimal trajectory to a goal as SVG (path, robot outlines, legend)
    #[command(long_about = PATH_LONG_ABOUT)]
    Path(PathArgs),
    /// Draw the synthesis map at one heading as PNG (optimal family and iso-time contours)
    #[command(long_about = MAP_LONG_ABOUT)]
    Map(MapArgs),
}

const PATH_LONG_ABOUT: &str = "\
Solve for the time-optimal trajectory to the goal X Y THETA (from the origin,
or from --from) and draw it as an SVG: the centre's path coloured by segment
kind (spin, arc, line), the robot's outline at regular times, start, goal,
legend and a grid, in model units.";

const MAP_LONG_ABOUT: &str = "\
Draw the synthesis map at goal heading THETA as a PNG: every pixel (x, y) is
the relative goal (x, y, THETA), coloured by the optimal family stored at the
nearest table node, with iso-time contours of the interpolated cost. Goals
outside the table's extent are grey. Default table: the embedded one.";

/// Arguments of `omnisynth plot path`.
#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct PathArgs {
    /// Goal x (model units)
    #[arg(value_name = "X", allow_hyphen_values = true)]
    pub x: f64,
    /// Goal y (model units)
    #[arg(value_name = "Y", allow_hyphen_values = true)]
    pub y: f64,
    /// Goal heading theta in radians
    #[arg(value_name = "THETA", allow_hyphen_values = true)]
    pub theta: f64,

    /// Start pose, world frame (default: the origin, heading 0)
    #[arg(long, num_args = 3, value_names = ["X0", "Y0", "THETA0"], allow_hyphen_values = true)]
    pub from: Option<Vec<f64>>,

    /// The SVG file to write
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,

    /// Width of the drawing in pixels
    #[arg(long, value_name = "PX", default_value_t = 800.0)]
    pub width: f64,

    /// Replace the automatic title
    #[arg(long, value_name = "TEXT")]
    pub title: Option<String>,
}

/// Arguments of `omnisynth plot map`.
#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct MapArgs {
    /// The goal heading of the map, in radians
    #[arg(long, value_name = "THETA", allow_hyphen_values = true)]
    pub theta: f64,

    /// The PNG file to write
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,

    /// The table file (default: the table embedded in the binary)
    #[arg(long, value_name = "FILE")]
    pub table: Option<PathBuf>,

    /// Half-width of the plotted square, x, y in [-E, E] (default: the table's extent)
    #[arg(long, value_name = "E", allow_hyphen_values = true)]
    pub extent: Option<f64>,

    /// Side of the plot area in pixels
    #[arg(long, value_name = "PX", default_value_t = 400)]
    pub size: u32,

    /// Time between iso-time contours (0: none)
    #[arg(long, value_name = "T", default_value_t = 1.0, allow_hyphen_values = true)]
    pub contour_step: f64,
}

/// Run `omnisynth plot`.
pub fn run(args: PlotArgs) -> Result<ExitCode> {
    match args.what {
        PlotCommand::Path(a) => run_path(a),
        PlotCommand::Map(a) => run_map(a),
    }
}

fn run_path(args: PathArgs) -> Result<ExitCode> {
    let start = match &args.from {
        None => Pose::IDENTITY,
        Some(v) => {
            let &[x, y, theta] = v.as_slice() else {
                bail!("--from takes three numbers: X0 Y0 THETA0");
            };
            Pose::new(x, y, theta)
        }
    };
    let goal = Pose::new(args.x, args.y, args.theta);
    check_finite("start", &start)?;
    check_finite("goal", &goal)?;
    if !(args.width.is_finite() && args.width > 0.0) {
        bail!("--width must be a positive number of pixels (got {})", args.width);
    }
    check_output_path(&args.out, "SVG file")?;
    let solved = solve_one(&start, &goal, Units::Model)?;
    let opts = PathPlotOptions {
        width: args.width,
        title: args.title.clone(),
        ..PathPlotOptions::default()
    };
    plot::write_path_svg(&args.out, &solved.traj, &opts)
        .map_err(|e| write_error(&args.out, "SVG file", e))?;
    Ok(ExitCode::SUCCESS)
}

fn run_map(args: MapArgs) -> Result<ExitCode> {
    if !args.theta.is_finite() {
        bail!("--theta is not a finite number ({})", args.theta);
    }
    if let Some(e) = args.extent {
        if !(e.is_finite() && e > 0.0) {
            bail!("--extent must be a positive finite number (got {e})");
        }
    }
    if !(1..=MAX_SIZE).contains(&args.size) {
        bail!("--size must be in 1..={MAX_SIZE} pixels (got {})", args.size);
    }
    if !args.contour_step.is_finite() || args.contour_step < 0.0 {
        bail!("--contour-step must be a non-negative number (got {})", args.contour_step);
    }
    check_output_path(&args.out, "PNG file")?;
    let table = TableRef::open(args.table.as_deref())?;
    let opts = MapOptions {
        extent: args.extent.unwrap_or(table.spec().extent),
        size: args.size,
        theta: args.theta,
        contour_step: args.contour_step,
        ..MapOptions::default()
    };
    let theta = args.theta;
    let t: &omnisynth::table::Table = &table;
    let eval = move |x: f64, y: f64| plot::table_eval(t, &Pose::new(x, y, theta));
    plot::write_map_png(&args.out, &opts, eval)
        .map_err(|e| write_error(&args.out, "PNG file", e))?;
    Ok(ExitCode::SUCCESS)
}
