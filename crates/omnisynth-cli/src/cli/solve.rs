//! `omnisynth solve`: one goal from the command line, or a CSV batch of goals.

use super::goals::{fixed, num, solve_one, start_of, units_of};
use super::json::{self, Solved, Units};
use super::output::write_answer;
use anyhow::{bail, Result};
use clap::Args;
use omnisynth::{Frame, Pose, Robot, Trajectory};
use serde_json::{json, Value};
use std::ffi::OsString;
use std::io::{self, Write};
use std::process::ExitCode;

/// Long description of `solve` (shown by `omnisynth solve --help`).
pub const LONG_ABOUT: &str = "\
Compute the time-optimal trajectory to a goal pose.

The goal X Y THETA is given in the world frame (THETA in radians, any value;
it is wrapped to (-pi, pi]). The robot starts at the origin with heading 0,
or at the pose given by --from. The answer is globally optimal: the fastest
of all spin, roll, shuffle and tangent trajectories (the four families of
Balkcom, Kavathekar & Mason).

Output: the minimum time, the family, the segment structure (P = spin in
place, C = circular arc, S = straight translation) and, per segment, the
three wheel speeds (fractions of the rim-speed bound, in [-1, 1]) and how long
to hold them. Playing the segments one after another, open loop, drives the
robot exactly from the start to the goal.

With --batch FILE every line `x,y,theta` of FILE is a goal; the answers are
printed as JSON, one object per goal, in input order.";

/// Usage lines of `solve` (clap's generated one hides that X Y THETA are required without --batch).
pub const USAGE: &str = "omnisynth solve [OPTIONS] <X> <Y> <THETA>
       omnisynth solve [OPTIONS] --batch <FILE>";

/// Extra help after the options of `solve --help`.
pub const AFTER_LONG_HELP: &str = "\
Batch input: CSV lines `x,y,theta`. A header line (e.g. `x,y,theta`) at the
top, blank lines and lines starting with `#` are skipped. A bad line (not
three finite numbers, or no solution) gives {\"error\": \"line N: ...\"} in
its place and the batch goes on; the exit status is then 2.

JSON fields: time, family (spin|roll|shuffle|tangent), structure,
segments [{controls: [v1, v2, v3], duration}], start, goal and end as
[x, y, theta], units (model|SI), robot (SI only) and, in batch mode, line.
With --commands HZ also commands {rate, dt, frame {forward, wheel_radius},
switch_times, samples [{t, duration, segment, twist: [vx, vy, omega],
wheel_speeds, [wheel_rates]}]}.

Exit status: 0 success; 1 error (one `error: ...` line on stderr);
2 usage error, or some batch lines failed.

Examples:
  omnisynth solve 3.49 -5.91 1.14
  omnisynth solve -1 -2 -0.5 --json
  omnisynth solve 1 0 0 --from 0.5 0.5 1.57
  omnisynth solve 0.7 -1.2 1.14 --wheel-distance 0.2 --rim-speed 0.5
  omnisynth solve 0.4 0.1 0.5 --wheel-distance 0.15 --rim-speed 1 --json --commands 50
  printf 'x,y,theta\\n1,2,0.5\\n0,0,3\\n' | omnisynth solve --batch -";

/// Arguments of `omnisynth solve`.
#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct SolveArgs {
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
    /// Goal heading theta in radians: angle of the ray from the centre to wheel 1
    #[arg(value_name = "THETA", allow_hyphen_values = true, required_unless_present = "batch")]
    pub theta: Option<f64>,

    /// Start pose, world frame (default: the origin, heading 0); also for every batch goal
    #[arg(long, num_args = 3, value_names = ["X0", "Y0", "THETA0"], allow_hyphen_values = true)]
    pub from: Option<Vec<f64>>,

    /// Solve every `x,y,theta` line of a CSV file (`-`: stdin); prints JSON lines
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
    /// With --wheel-distance and --rim-speed all positions (goal, --from,
    /// output) are in metres and all times in seconds; one model time unit is
    /// L/V seconds. Wheel speeds stay fractions of V.
    #[arg(long, value_name = "V", requires = "wheel_distance", allow_hyphen_values = true)]
    pub rim_speed: Option<f64>,

    /// With --json: add the velocity commands sampled at HZ (and at every switch)
    ///
    /// The JSON gains a `commands` object: per sample its time, how long to
    /// hold it, the segment in force, the base_link twist [vx, vy, omega]
    /// (REP 103), the wheels' rim speeds and, with --wheel-radius, their
    /// rates in rad/s. The last sample, at the end time, stops the robot.
    #[arg(
        long,
        value_name = "HZ",
        requires = "json",
        conflicts_with = "batch",
        allow_hyphen_values = true
    )]
    pub commands: Option<f64>,

    /// With --commands: angle (radians, CCW) from wheel 1's ray to base_link's
    /// +x axis (default 0: base_link x points at wheel 1)
    #[arg(long, value_name = "RAD", requires = "commands", allow_hyphen_values = true)]
    pub forward: Option<f64>,

    /// With --commands: the wheel radius in metres, for wheel rates in rad/s
    #[arg(long, value_name = "M", requires = "commands", allow_hyphen_values = true)]
    pub wheel_radius: Option<f64>,

    /// Wheel layout: kiwi (default), xdrive, mecanum:A,B, omni:DEG,DEG,..., rows:FILE
    ///
    /// Rows are in model units (each wheel bounds |m·(ux, uy, ω)| ≤ 1,
    /// docs/MATH.md §11); with --wheel-distance/--rim-speed, L and V scale
    /// them as for the kiwi. Each segment then lists one speed per wheel.
    #[arg(long, value_name = "SPEC")]
    pub layout: Option<String>,
}

/// Run `omnisynth solve`.
pub fn run(args: SolveArgs) -> Result<ExitCode> {
    let units = units_of(args.wheel_distance, args.rim_speed)?;
    let start = start_of(&args.from)?;
    let layout = match &args.layout {
        Some(spec) => super::layout::parse(spec)?,
        None => omnisynth::Layout::kiwi(),
    };
    if let Some(path) = &args.batch {
        if !layout.is_kiwi() {
            bail!("--batch solves the kiwi only for now; solve other layouts one goal at a time");
        }
        return super::batch::run(path, start, units);
    }
    let (Some(x), Some(y), Some(theta)) = (args.x, args.y, args.theta) else {
        bail!("a goal X Y THETA (or --batch FILE) is required");
    };
    let goal = Pose::new(x, y, theta);
    let solved = if layout.is_kiwi() {
        solve_one(&start, &goal, units)?
    } else {
        super::goals::solve_one_with(&layout, &start, &goal, units)?
    };
    if args.commands.is_some() && !layout.is_kiwi() {
        bail!("--commands covers the kiwi only for now (its wheel speeds are the kiwi's three)");
    }
    let commands = match args.commands {
        Some(hz) if args.json => {
            let frame = Frame::new(args.forward.unwrap_or(0.0), args.wheel_radius)?;
            let robot = units.robot().with_frame(frame)?;
            Some(commands_json(&robot, &solved.traj, hz)?)
        }
        _ => None,
    };
    write_answer(|out| {
        if args.json {
            let mut v = json::solution(&solved, units, None);
            if !layout.is_kiwi() {
                add_wheels(&mut v, &layout, &solved);
            }
            if let (Some(value), Some(obj)) = (commands, v.as_object_mut()) {
                obj.insert("commands".into(), value);
            }
            json::write_line(out, &v)
        } else if layout.is_kiwi() {
            write_human(out, &solved, units)
        } else {
            write_human_layout(out, &solved, units, &layout)
        }
    })
}

/// The `commands` object of `--commands HZ`: the trajectory's velocity
/// commands every `1/HZ` seconds and at every switch (`Robot::commands`).
fn commands_json(robot: &Robot, traj: &Trajectory, hz: f64) -> Result<Value> {
    if !(hz.is_finite() && hz > 0.0) {
        bail!("--commands takes a control rate in Hz, a finite number greater than 0 (got {hz})");
    }
    let dt = 1.0 / hz;
    let samples: Vec<Value> = robot
        .commands(traj, dt)?
        .iter()
        .map(|c| {
            let mut s = json!({
                "t": c.t,
                "duration": c.duration,
                "segment": c.segment,
                "twist": [c.twist.vx + 0.0, c.twist.vy + 0.0, c.twist.omega + 0.0],
                "wheel_speeds": c.wheel_speeds,
            });
            if let Some(w) = c.wheel_rates {
                s.as_object_mut().expect("json! object").insert("wheel_rates".into(), json!(w));
            }
            s
        })
        .collect();
    Ok(json!({
        "rate": hz,
        "dt": dt,
        "frame": {"forward": robot.frame.forward, "wheel_radius": robot.frame.wheel_radius},
        "switch_times": robot.switch_times(traj),
        "samples": samples,
    }))
}

/// The human-readable report of one solution.
fn write_human(out: &mut impl Write, s: &Solved, units: Units) -> io::Result<()> {
    let (tu, lu) = match units {
        Units::Model => ("", ""),
        Units::Si(_) => (" s", " m"),
    };
    let pose = |p: &Pose| format!("({}{lu}, {}{lu}, {} rad)", num(p.x), num(p.y), num(p.theta));
    writeln!(out, "goal       {}", pose(&s.goal))?;
    writeln!(out, "start      {}", pose(&s.start))?;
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
    if s.traj.segments().is_empty() {
        // The goal is the start (or closer to it than the solver resolves):
        // a spin of duration 0.
        writeln!(out, "time       0{tu}")?;
        writeln!(
            out,
            "family     {} (of duration 0: the goal is the start, no segments)",
            s.traj.family().name()
        )?;
        writeln!(out, "end        {}", pose(&s.end))?;
        return Ok(());
    }
    writeln!(out, "time       {}{tu}", fixed(s.traj.time()))?;
    writeln!(out, "family     {}", s.traj.family().name())?;
    writeln!(
        out,
        "structure  {} ({} segments, {} switches)",
        s.traj.structure(),
        s.traj.segments().len(),
        s.traj.switches()
    )?;
    writeln!(out, "end        {}", pose(&s.end))?;
    writeln!(out, "segments   (wheel speeds as fractions of the rim-speed bound)")?;
    writeln!(out, "  #  kind      v1         v2         v3      duration")?;
    for (i, seg) in s.traj.segments().iter().enumerate() {
        let kind = match seg.kind() {
            omnisynth::SegmentKind::Spin => "P spin",
            omnisynth::SegmentKind::Arc => "C arc",
            omnisynth::SegmentKind::Line => "S line",
        };
        // `+ 0.0` prints -0 as +0.
        let [v1, v2, v3] = seg.controls().map(|c| c + 0.0);
        writeln!(
            out,
            "{:>3}  {kind:<6} {v1:>+10.6} {v2:>+10.6} {v3:>+10.6}  {}{tu}",
            i + 1,
            fixed(seg.duration())
        )?;
    }
    Ok(())
}

/// The layout and each segment's speed per wheel, in a JSON solution.
fn add_wheels(v: &mut serde_json::Value, layout: &omnisynth::Layout, s: &Solved) {
    let obj = v.as_object_mut().expect("json! object");
    obj.insert("layout".into(), serde_json::json!(layout.spec().to_string()));
    if let Some(serde_json::Value::Array(segs)) = obj.get_mut("segments") {
        for (j, seg) in segs.iter_mut().zip(s.traj.segments()) {
            let w: Vec<f64> = layout.wheel_speeds(seg).iter().map(|c| c + 0.0).collect();
            j["wheels"] = serde_json::json!(w);
        }
    }
}

/// The human-readable report of a solution for a non-kiwi layout: one
/// speed per wheel.
fn write_human_layout(
    out: &mut impl Write,
    s: &Solved,
    units: Units,
    layout: &omnisynth::Layout,
) -> io::Result<()> {
    let tu = if matches!(units, Units::Si(_)) { " s" } else { "" };
    writeln!(out, "layout     {} ({} wheels)", layout.spec(), layout.wheels())?;
    writeln!(out, "goal       ({}, {}, {} rad)", num(s.goal.x), num(s.goal.y), num(s.goal.theta))?;
    writeln!(
        out,
        "start      ({}, {}, {} rad)",
        num(s.start.x),
        num(s.start.y),
        num(s.start.theta)
    )?;
    writeln!(out, "time       {}{tu}", fixed(s.traj.time()))?;
    writeln!(out, "structure  {} ({} segments)", s.traj.structure(), s.traj.segments().len())?;
    writeln!(out, "end        ({}, {}, {} rad)", num(s.end.x), num(s.end.y), num(s.end.theta))?;
    writeln!(out, "segments   (wheel speeds as fractions of the rim-speed bound)")?;
    for (i, seg) in s.traj.segments().iter().enumerate() {
        let w: Vec<String> =
            layout.wheel_speeds(seg).iter().map(|c| format!("{:>+10.6}", c + 0.0)).collect();
        writeln!(
            out,
            "{:>3}  {} {}  {}{tu}",
            i + 1,
            seg.kind().symbol(),
            w.join(" "),
            fixed(seg.duration())
        )?;
    }
    Ok(())
}
