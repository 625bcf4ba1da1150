//! What every subcommand does with the goals it is given: the units of
//! `--wheel-distance --rim-speed`, the start of `--from`, finite-number
//! checks, and solving with the guard that the answer reaches the goal (one
//! goal, or many on all cores); numbers in messages.

use super::json::{Solved, Units};
use anyhow::{bail, Context, Result};
use omnisynth::internal::{fmt_num, model::wrap_angle};
use omnisynth::{Pose, Robot};

/// The units of `--wheel-distance L --rim-speed V` (model units without them).
pub fn units_of(wheel_distance: Option<f64>, rim_speed: Option<f64>) -> Result<Units> {
    match (wheel_distance, rim_speed) {
        (Some(l), Some(v)) => Ok(Units::Si(Robot::new(l, v)?)),
        (None, None) => Ok(Units::Model),
        // clap's `requires` makes this unreachable; keep a clear message anyway.
        _ => bail!("--wheel-distance and --rim-speed must be given together"),
    }
}

/// The start pose of `--from X0 Y0 THETA0` (the origin, heading 0, without it).
pub fn start_of(from: &Option<Vec<f64>>) -> Result<Pose> {
    let Some(v) = from else { return Ok(Pose::IDENTITY) };
    let &[x, y, theta] = v.as_slice() else {
        bail!("--from takes three numbers: X0 Y0 THETA0");
    };
    let p = Pose::new(x, y, theta);
    check_finite("start", &p)?;
    Ok(p)
}

/// Reject NaN and infinite coordinates with a message naming them.
pub fn check_finite(what: &str, p: &Pose) -> Result<()> {
    for (name, v) in [("x", p.x), ("y", p.y), ("theta", p.theta)] {
        if !v.is_finite() {
            bail!("{what} {name} is not a finite number ({v})");
        }
    }
    Ok(())
}

/// Solve one goal in the given units and check that the answer reaches it.
pub fn solve_one(start: &Pose, goal: &Pose, units: Units) -> Result<Solved> {
    check_finite("start", start)?;
    check_finite("goal", goal)?;
    let traj = units.robot().solve(start, goal);
    finish_one(start, goal, units, traj)
}

/// [`solve_one`] for a wheel layout other than the kiwi ([`omnisynth::solve_with`],
/// scaled to the robot's units as for the kiwi, docs/MATH.md §1).
pub fn solve_one_with(
    layout: &omnisynth::Layout,
    start: &Pose,
    goal: &Pose,
    units: Units,
) -> Result<Solved> {
    check_finite("start", start)?;
    check_finite("goal", goal)?;
    let traj = units.robot().solve_with(layout, start, goal);
    finish_one(start, goal, units, traj)
}

/// Solve many goals from one start with the library's batch entry point
/// ([`omnisynth::solve_batch`], all cores), each checked as by
/// [`solve_one`]; one result per goal, in order.
pub fn solve_many(start: &Pose, goals: &[Pose], units: Units) -> Vec<Result<Solved>> {
    let robot = units.robot();
    let ms = robot.to_model(start);
    let pairs: Vec<(Pose, Pose)> = goals.iter().map(|g| (ms, robot.to_model(g))).collect();
    let solved = omnisynth::solve_batch(&pairs);
    goals
        .iter()
        .zip(pairs.iter().zip(solved))
        .map(|(goal, ((ms, mg), traj))| {
            if !(ms.is_finite() && mg.is_finite()) {
                // Out of range in model units: the robot's own message.
                return solve_one(start, goal, units);
            }
            let traj = traj.map(|t| robot.trajectory_from_model(&t));
            finish_one(start, goal, units, traj)
        })
        .collect()
}

/// Check a solver answer for `goal` from `start`: the error in context, or
/// the trajectory checked to reach the goal.
fn finish_one(
    start: &Pose,
    goal: &Pose,
    units: Units,
    traj: omnisynth::Result<omnisynth::Trajectory>,
) -> Result<Solved> {
    let robot = units.robot();
    let traj = traj.with_context(|| format!("goal {} from {}", tuple(goal), tuple(start)))?;
    let end = robot.end_pose(&traj);
    // Guard against a solver bug: never hand a robot a trajectory that misses.
    // Positions are compared relative to the distance travelled (model units),
    // headings absolutely. hypot, not DVec2::length: squares of huge coordinates overflow.
    let (ms, mg, me) = (robot.to_model(start), robot.to_model(goal), robot.to_model(&end));
    let scale = 1.0 + (mg.x - ms.x).hypot(mg.y - ms.y);
    let pos_miss = (me.x - mg.x).hypot(me.y - mg.y);
    // Both headings wrapped first: a huge goal heading minus the end's would
    // lose the difference to rounding.
    let th_miss = wrap_angle(wrap_angle(me.theta) - wrap_angle(mg.theta)).abs();
    let reached = pos_miss <= 1e-6 * scale && th_miss <= 1e-6; // false for NaN
    if !traj.time().is_finite() || !reached {
        bail!(
            "the solver's trajectory to goal {} from {} ends at {} (off by {} in position, model units, and {} rad in heading); please report this goal",
            tuple(goal),
            tuple(start),
            tuple(&end),
            num(pos_miss),
            num(th_miss)
        );
    }
    Ok(Solved {
        start: *start,
        goal: *goal,
        traj,
        end: Pose::new(end.x, end.y, wrap_angle(end.theta)),
    })
}

/// `(x, y, theta)` with [`num`].
pub fn tuple(p: &Pose) -> String {
    format!("({}, {}, {})", num(p.x), num(p.y), num(p.theta))
}

/// A number in its shortest exact form, in exponent form when very large or
/// small (the library's [`fmt_num`]: never hundreds of digits).
pub fn num(v: f64) -> String {
    fmt_num(v)
}

/// A time with nine decimals, in exponent form (ten significant digits) when
/// huge or tiny: the times of the human-readable reports.
pub fn fixed(v: f64) -> String {
    if v != 0.0 && v.abs() < 1e-3 {
        format!("{v:.9e}")
    } else if v.abs() < 1e9 {
        format!("{v:.9}")
    } else {
        format!("{v:.9e}")
    }
}
