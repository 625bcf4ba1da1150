//! `omnisynth lookup`: the cost-to-go (and an admissible lower bound) from a synthesis table.

use super::goals::{check_finite, fixed, num, start_of, tuple, units_of};
use super::json::{self, Units};
use super::output::write_answer;
use super::tables::TableRef;
use anyhow::{anyhow, bail, Context, Result};
use clap::Args;
use omnisynth::{table::Table, Pose};
use serde_json::{json, Value};
use std::ffi::OsString;
use std::io::{self, Write};
use std::path::PathBuf;
use std::process::ExitCode;

/// Long description of `lookup`.
pub const LONG_ABOUT: &str = "\
Look up the minimum time to a goal pose in a synthesis table.

Inside the table's extent (relative goal distance |p| <= R) the answer is the
trilinear interpolation of the exact times at the eight surrounding grid
nodes: nanoseconds, and exact at the nodes. Outside the extent the exact
solver answers instead (microseconds). The output says which: method
`interpolated` or `exact`.

With --bound the output also has an admissible lower bound on the exact time
(never above it; for A* heuristics). The default table is the one embedded
in the binary; --table FILE uses another (see `omnisynth build`).

With --batch FILE every line `x,y,theta` of FILE (`-`: stdin) is a goal; the
answers are printed as JSON, one object per goal, in input order, with the
same input rules as `solve --batch`.";

/// Usage lines of `lookup`.
pub const USAGE: &str = "omnisynth lookup [OPTIONS] <X> <Y> <THETA>
       omnisynth lookup [OPTIONS] --batch <FILE>";

/// Extra help after the options of `lookup --help`.
pub const AFTER_LONG_HELP: &str = "\
JSON fields: cost, method (interpolated|exact), bound (with --bound),
start and goal as [x, y, theta], units (model|SI), robot (SI only), table
(the file, or `embedded`) and, in batch mode, line. A bad batch line gives
{\"error\": \"line N: ...\", \"line\": N} and the exit status is then 2.

Examples:
  omnisynth lookup 3.49 -5.91 1.14
  omnisynth lookup 1 2 0.5 --bound --json
  omnisynth lookup 1 0 0 --from 0.5 0.5 1.57 --table my.omt
  omnisynth lookup 0.7 -1.2 1.14 --wheel-distance 0.2 --rim-speed 0.5
  printf '1,2,0.5\\n0,0,3\\n' | omnisynth lookup --batch - --bound";

/// Arguments of `omnisynth lookup`.
#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct LookupArgs {
    /// Goal x (model units, or metres with --wheel-distance/--rim-speed)
    #[arg(
        value_name = "X",
        allow_hyphen_values = true,
        required_unless_present = "batch",
        conflicts_with = "batch"
    )]
    pub x: Option<f64>,
    /// Goal y (model units, or metres)
    #[arg(value_name = "Y", allow_hyphen_values = true, required_unless_present = "batch")]
    pub y: Option<f64>,
    /// Goal heading theta in radians
    #[arg(value_name = "THETA", allow_hyphen_values = true, required_unless_present = "batch")]
    pub theta: Option<f64>,

    /// Start pose, world frame (default: the origin, heading 0); also for every batch goal
    #[arg(long, num_args = 3, value_names = ["X0", "Y0", "THETA0"], allow_hyphen_values = true)]
    pub from: Option<Vec<f64>>,

    /// The table file (default: the table embedded in the binary)
    #[arg(long, value_name = "FILE")]
    pub table: Option<PathBuf>,

    /// Also give an admissible lower bound on the exact time
    #[arg(long)]
    pub bound: bool,

    /// Look up every `x,y,theta` line of a CSV file (`-`: stdin); prints JSON lines
    #[arg(long, value_name = "FILE")]
    pub batch: Option<OsString>,

    /// Print one JSON object instead of the human-readable report
    #[arg(long)]
    pub json: bool,

    /// Physical units: distance from the robot's centre to each wheel, in metres (L)
    #[arg(long, value_name = "L", requires = "rim_speed", allow_hyphen_values = true)]
    pub wheel_distance: Option<f64>,

    /// Physical units: the wheels' rim-speed bound, in metres per second (V)
    ///
    /// With --wheel-distance and --rim-speed positions are in metres and the
    /// cost and bound in seconds.
    #[arg(long, value_name = "V", requires = "wheel_distance", allow_hyphen_values = true)]
    pub rim_speed: Option<f64>,
}

/// One answer.
pub struct Answer {
    /// Cost-to-go (seconds in SI mode).
    pub cost: f64,
    /// Lower bound, when asked for.
    pub bound: Option<f64>,
    /// `interpolated` (inside the extent) or `exact`.
    pub method: &'static str,
}

/// Look up one goal in the given units.
pub fn lookup_one(
    table: &Table,
    start: &Pose,
    goal: &Pose,
    units: Units,
    bound: bool,
) -> Result<Answer> {
    check_finite("start", start)?;
    check_finite("goal", goal)?;
    let robot = units.robot();
    let (ms, mg) = (robot.to_model(start), robot.to_model(goal));
    if !ms.is_finite() || !mg.is_finite() {
        bail!(
            "goal {} from {} is out of range for a robot with wheel distance {} m",
            tuple(goal),
            tuple(start),
            num(robot.wheel_distance)
        );
    }
    let method = if table.covers(&ms.relative(&mg)) { "interpolated" } else { "exact" };
    let ts = robot.time_scale();
    let cost = table
        .cost(&ms, &mg)
        .with_context(|| format!("goal {} from {}", tuple(goal), tuple(start)))?
        * ts;
    if !cost.is_finite() || cost < 0.0 {
        bail!(
            "the table gave no finite cost for goal {} from {} (got {}); please report this goal",
            tuple(goal),
            tuple(start),
            num(cost)
        );
    }
    let bound = if bound {
        let b = table.lower_bound(&ms, &mg).with_context(|| format!("goal {}", tuple(goal)))? * ts;
        if !b.is_finite() {
            bail!("the table gave no finite bound for goal {} from {}", tuple(goal), tuple(start));
        }
        Some(b)
    } else {
        None
    };
    Ok(Answer { cost: cost + 0.0, bound: bound.map(|b| b + 0.0), method })
}

/// The JSON object of one answer.
fn answer_json(
    a: &Answer,
    start: &Pose,
    goal: &Pose,
    units: Units,
    table: &str,
    line: Option<usize>,
) -> Value {
    let mut v = json!({
        "cost": a.cost,
        "method": a.method,
        "start": [start.x, start.y, start.theta],
        "goal": [goal.x, goal.y, goal.theta],
    });
    let obj = v.as_object_mut().expect("json! object");
    if let Some(b) = a.bound {
        obj.insert("bound".into(), json!(b));
    }
    match units {
        Units::Model => {
            obj.insert("units".into(), json!("model"));
        }
        Units::Si(r) => {
            obj.insert("units".into(), json!("SI"));
            obj.insert(
                "robot".into(),
                json!({"wheel_distance": r.wheel_distance, "rim_speed": r.rim_speed}),
            );
        }
    }
    obj.insert("table".into(), json!(table));
    if let Some(n) = line {
        obj.insert("line".into(), json!(n));
    }
    v
}

/// Run `omnisynth lookup`.
pub fn run(args: LookupArgs) -> Result<ExitCode> {
    let units = units_of(args.wheel_distance, args.rim_speed)?;
    let start = start_of(&args.from)?;
    // Check the single goal before loading a table, so that bad input fails fast.
    let goal = match (&args.batch, args.x, args.y, args.theta) {
        (Some(_), ..) => None,
        (None, Some(x), Some(y), Some(theta)) => {
            let g = Pose::new(x, y, theta);
            check_finite("goal", &g)?;
            Some(g)
        }
        _ => bail!("a goal X Y THETA (or --batch FILE) is required"),
    };
    let table = TableRef::open(args.table.as_deref())?;
    let name = table.name().to_string();
    if let Some(path) = &args.batch {
        return super::batch::run_each(path, |n, goal| {
            lookup_one(&table, &start, goal, units, args.bound)
                .map(|a| answer_json(&a, &start, goal, units, &name, Some(n)))
        });
    }
    let goal = goal.ok_or_else(|| anyhow!("a goal X Y THETA (or --batch FILE) is required"))?;
    let a = lookup_one(&table, &start, &goal, units, args.bound)?;
    write_answer(|out| {
        if args.json {
            json::write_line(out, &answer_json(&a, &start, &goal, units, &name, None))
        } else {
            write_human(out, &a, &start, &goal, units, &table)
        }
    })
}

fn write_human(
    out: &mut impl Write,
    a: &Answer,
    start: &Pose,
    goal: &Pose,
    units: Units,
    table: &TableRef,
) -> io::Result<()> {
    let (tu, lu) = match units {
        Units::Model => ("", ""),
        Units::Si(_) => (" s", " m"),
    };
    let pose = |p: &Pose| format!("({}{lu}, {}{lu}, {} rad)", num(p.x), num(p.y), num(p.theta));
    writeln!(out, "goal       {}", pose(goal))?;
    writeln!(out, "start      {}", pose(start))?;
    if let Units::Si(r) = units {
        writeln!(
            out,
            "robot      wheel distance {} m, rim speed {} m/s (time scale {} s)",
            num(r.wheel_distance),
            num(r.rim_speed),
            num(r.time_scale())
        )?;
    } else {
        writeln!(out, "units      model (wheel distance 1, rim speed 1)")?;
    }
    writeln!(out, "cost       {}{tu}", fixed(a.cost))?;
    if let Some(b) = a.bound {
        writeln!(out, "bound      {}{tu} (admissible lower bound)", fixed(b))?;
    }
    let how = match a.method {
        "interpolated" => "trilinear, from the table's nodes",
        _ => "exact solver (goal outside the table's extent)",
    };
    writeln!(out, "method     {} ({how})", a.method)?;
    let s = table.spec();
    let inner = match table.grids().inner {
        Some(g) => {
            format!("; inner grid |p| <= {}, {} x {} x {}", num(g.extent), g.nx(), g.ny(), g.nt())
        }
        None => String::new(),
    };
    writeln!(
        out,
        "table      {} (extent {}, {} x {} x {} nodes{inner})",
        table.name(),
        num(s.extent),
        s.nx(),
        s.ny(),
        s.nt()
    )?;
    Ok(())
}
