//! Generating the primitives: every lattice neighbour of every start heading
//! solved exactly (`omnisynth::solve_batch`, all cores), the minimal control
//! set kept, each kept motion sampled into Nav2's poses.

use super::minimal::{minimal_set_with_slack, Bounds, Edge};
use super::schema::{
    nav2_headings, wrap_2pi, CONVENTION_KEY, MOTION_MODEL, NOMINAL_SPEED_KEY, ROBOT_KEY,
    TIME_CONVENTION, TIME_KEY, VERSION, YAW_STEP_KEY,
};
use anyhow::{bail, Context, Result};
use omnisynth::{Pose, Robot, SegmentKind, Trajectory, Twist};
use serde_json::{json, Value};

/// The largest yaw change between consecutive poses (10°, the step of the
/// in-place turns of Nav2's generator).
pub const MAX_YAW_STEP: f64 = std::f64::consts::PI / 18.0;
/// The largest lattice radius, in cells (the solves grow with its square).
pub const MAX_RADIUS_CELLS: f64 = 30.0;
/// The top speed of the robot's centre in model units (on arcs, docs/MATH.md §2).
pub const MODEL_TOP_SPEED: f64 = 4.0 / 3.0;
/// Poses are written to this resolution (metres, radians); lattice end poses exactly.
const POSE_DIGITS: f64 = 1e6;
/// End cells are written to this resolution (metres), so `0.15` is `0.15`.
const CELL_DIGITS: f64 = 1e9;
/// Slack on the radius test of lattice cells (in cells²).
const RADIUS_SLACK: f64 = 1e-9;

/// What to generate.
#[derive(Clone, Copy, Debug)]
pub struct Spec {
    /// The robot (its frame's `forward` turns Nav2's yaws into the model's headings).
    pub robot: Robot,
    /// Cell size (m).
    pub grid_resolution: f64,
    /// Number of heading bins (a multiple of 8).
    pub headings: u32,
    /// Lattice endpoints: cells whose centre is within this distance (m).
    pub radius: f64,
    /// `trajectory_length = nominal_speed × time` (m/s).
    pub nominal_speed: f64,
    /// The metadata's `turning_radius` (m).
    pub turning_radius: f64,
    /// Drop a candidate when kept primitives reach its end within `1 + slack` of its time.
    pub slack: f64,
}

/// One solved candidate.
struct Candidate {
    edge: Edge,
    /// The physical trajectory from `(0, 0, start heading)`.
    traj: Trajectory,
}

/// The generated file, and what it took.
pub struct Lattice {
    /// The JSON document.
    pub file: Value,
    /// Candidates solved.
    pub candidates: usize,
    /// Primitives kept.
    pub primitives: usize,
    /// Seconds spent solving the candidates.
    pub solve_seconds: f64,
    /// Seconds spent choosing the minimal set.
    pub minimal_seconds: f64,
}

/// Reject parameters the generator cannot honour, with the flag to change.
fn check_spec(s: &Spec) -> Result<()> {
    for (flag, v) in [
        ("--grid-resolution", s.grid_resolution),
        ("--radius", s.radius),
        ("--nominal-speed", s.nominal_speed),
        ("--turning-radius", s.turning_radius),
    ] {
        if !(v.is_finite() && v > 0.0) {
            bail!("{flag} must be a finite number greater than 0 (got {v})");
        }
    }
    if !(s.slack.is_finite() && s.slack >= 0.0) {
        bail!("--slack must be a finite number, 0 or more (got {})", s.slack);
    }
    if s.radius < s.grid_resolution {
        bail!(
            "--radius {} m is less than one cell ({} m): no lattice neighbour would be reached",
            s.radius,
            s.grid_resolution
        );
    }
    if s.radius / s.grid_resolution > MAX_RADIUS_CELLS {
        bail!(
            "--radius {} m is {} cells; at most {MAX_RADIUS_CELLS} cells are supported (the solves grow with the radius squared)",
            s.radius,
            s.radius / s.grid_resolution
        );
    }
    Ok(())
}

/// The lattice cells `(i, j)` within the radius (the origin included).
fn cells(radius_cells: f64) -> Vec<(i32, i32)> {
    let r = radius_cells.floor() as i32;
    let r2 = radius_cells * radius_cells + RADIUS_SLACK;
    let mut out = Vec::new();
    for j in -r..=r {
        for i in -r..=r {
            if f64::from(i * i + j * j) <= r2 {
                out.push((i, j));
            }
        }
    }
    out
}

/// A cell coordinate in metres, rounded so that decimal grids print exactly.
fn cell_metres(i: i32, res: f64) -> f64 {
    (f64::from(i) * res * CELL_DIGITS).round() / CELL_DIGITS
}

/// Generate the lattice file for `spec`; `date` is `date_generated`.
pub fn generate(spec: &Spec, date: &str) -> Result<Lattice> {
    check_spec(spec)?;
    let headings = nav2_headings(spec.headings).with_context(|| {
        format!(
            "--headings {}: Nav2's lattice headings are the directions to the boundary cells of a square, so their number is a positive multiple of 8 (8, 16, 24, 32, …)",
            spec.headings
        )
    })?;
    let robot = spec.robot;
    let res = spec.grid_resolution;
    let n = headings.len();
    let cells = cells(spec.radius / res);
    // Every (start bin, cell, end bin) but staying put.
    let mut edges = Vec::new();
    let mut pairs = Vec::new();
    for (s, &hs) in headings.iter().enumerate() {
        let start = robot.to_model(&robot.frame.from_base(&Pose::new(0.0, 0.0, hs)));
        for &(i, j) in &cells {
            for (e, &he) in headings.iter().enumerate() {
                if (i, j, e) == (0, 0, s) {
                    continue;
                }
                let goal = Pose::new(cell_metres(i, res), cell_metres(j, res), he);
                let goal = robot.to_model(&robot.frame.from_base(&goal));
                edges.push(Edge { start: s, dx: i, dy: j, end: e, cost: 0.0 });
                pairs.push((start, goal));
            }
        }
    }
    let clock = std::time::Instant::now();
    let solved = omnisynth::solve_batch(&pairs);
    let solve_seconds = clock.elapsed().as_secs_f64();
    let mut candidates = Vec::with_capacity(edges.len());
    for (mut edge, traj) in edges.into_iter().zip(solved) {
        let traj = traj.with_context(|| {
            format!(
                "solving the primitive from heading {} to cell ({}, {}) heading {}",
                edge.start, edge.dx, edge.dy, edge.end
            )
        })?;
        let traj = robot.trajectory_from_model(&traj);
        edge.cost = traj.time();
        if !(edge.cost.is_finite() && edge.cost > 0.0) {
            bail!(
                "the primitive from heading {} to cell ({}, {}) heading {} has time {} s",
                edge.start,
                edge.dx,
                edge.dy,
                edge.end,
                edge.cost
            );
        }
        candidates.push(Candidate { edge, traj });
    }
    let edge_list: Vec<Edge> = candidates.iter().map(|c| c.edge).collect();
    let bounds = Bounds {
        headings: headings.clone(),
        cells_per_cost: MODEL_TOP_SPEED * robot.rim_speed / res,
        turn_per_cost: robot.rim_speed / robot.wheel_distance,
    };
    let clock = std::time::Instant::now();
    let kept = minimal_set_with_slack(&edge_list, &bounds, spec.slack);
    let minimal_seconds = clock.elapsed().as_secs_f64();
    let mut chosen: Vec<&Candidate> =
        candidates.iter().zip(&kept).filter(|(_, k)| **k).map(|(c, _)| c).collect();
    chosen.sort_by(|a, b| {
        (a.edge.start, a.edge.end)
            .cmp(&(b.edge.start, b.edge.end))
            .then(a.edge.cost.total_cmp(&b.edge.cost))
            .then((a.edge.dx, a.edge.dy).cmp(&(b.edge.dx, b.edge.dy)))
    });
    let primitives: Vec<Value> =
        chosen.iter().enumerate().map(|(id, c)| primitive(spec, &headings, id, c)).collect();
    let count = primitives.len();
    let metadata = json!({
        "motion_model": MOTION_MODEL,
        "turning_radius": spec.turning_radius,
        "grid_resolution": res,
        "stopping_threshold": (spec.radius / res).floor() as u32,
        "num_of_headings": n,
        "heading_angles": headings,
        "number_of_trajectories": count,
        CONVENTION_KEY: TIME_CONVENTION,
        NOMINAL_SPEED_KEY: spec.nominal_speed,
        ROBOT_KEY: {
            "wheel_distance": robot.wheel_distance,
            "rim_speed": robot.rim_speed,
            "forward": robot.frame.forward,
        },
        "lattice_radius": spec.radius,
        "minimal_set_slack": spec.slack,
        YAW_STEP_KEY: MAX_YAW_STEP,
        "generator": format!("omnisynth lattice {}", env!("CARGO_PKG_VERSION")),
    });
    let file = json!({
        "version": VERSION,
        "date_generated": date,
        "lattice_metadata": metadata,
        "primitives": primitives,
    });
    Ok(Lattice {
        file,
        candidates: candidates.len(),
        primitives: count,
        solve_seconds,
        minimal_seconds,
    })
}

/// Round a pose coordinate for the file.
fn round_pose(v: f64) -> f64 {
    (v * POSE_DIGITS).round() / POSE_DIGITS + 0.0
}

/// The JSON object of one kept primitive.
fn primitive(spec: &Spec, headings: &[f64], id: usize, c: &Candidate) -> Value {
    let robot = spec.robot;
    let e = &c.edge;
    let mut arc = 0.0;
    let mut straight = 0.0;
    let mut radius = f64::INFINITY;
    let mut turn = 0.0;
    for seg in c.traj.segments() {
        let tw = Twist::from_controls(&seg.controls());
        let speed = tw.ux.hypot(tw.uy) * robot.rim_speed;
        let length = speed * seg.duration();
        match seg.kind() {
            SegmentKind::Arc => {
                arc += length;
                radius = radius.min(tw.ux.hypot(tw.uy) / tw.omega.abs() * robot.wheel_distance);
            }
            SegmentKind::Line => straight += length,
            SegmentKind::Spin => {}
        }
        turn += tw.omega * seg.duration();
    }
    let mut poses = sample_poses(&robot, &c.traj, spec.grid_resolution);
    // The last pose is the lattice end state itself (the motion reaches it to ~1e-10).
    let end = [
        cell_metres(e.dx, spec.grid_resolution),
        cell_metres(e.dy, spec.grid_resolution),
        headings[e.end],
    ];
    if let Some(last) = poses.last_mut() {
        *last = end;
    }
    let segments: Vec<Value> = c
        .traj
        .segments()
        .iter()
        .map(|s| json!({"controls": s.controls().map(|v| v + 0.0), "duration": s.duration()}))
        .collect();
    json!({
        "trajectory_id": id,
        "start_angle_index": e.start,
        "end_angle_index": e.end,
        "left_turn": turn >= 0.0,
        "trajectory_radius": if radius.is_finite() { radius } else { 0.0 },
        "trajectory_length": spec.nominal_speed * e.cost,
        "arc_length": arc,
        "straight_length": straight,
        TIME_KEY: e.cost,
        "family": c.traj.family().name(),
        "structure": c.traj.structure(),
        "segments": segments,
        "poses": poses,
    })
}

/// The poses of a physical trajectory after its start, `[x, y, yaw]` with
/// `base_link` yaws in `[0, 2π)`: each segment cut into equal steps no longer
/// than `res` along the path and [`MAX_YAW_STEP`] in heading, its end included.
fn sample_poses(robot: &Robot, traj: &Trajectory, res: f64) -> Vec<[f64; 3]> {
    let model = robot.trajectory_to_model(traj);
    let mut out = Vec::new();
    let mut pose = model.start();
    for (seg, phys) in model.segments().iter().zip(traj.segments()) {
        let tw = seg.twist();
        let length = tw.ux.hypot(tw.uy) * robot.rim_speed * phys.duration();
        let turn = (tw.omega * seg.duration()).abs();
        let steps = ((length / res).ceil().max((turn / MAX_YAW_STEP).ceil())).max(1.0) as u32;
        for k in 1..=steps {
            let t = seg.duration() * f64::from(k) / f64::from(steps);
            let p = robot.from_model(&pose.compose(&seg.displacement(t)));
            let base = robot.frame.to_base(&p);
            out.push([round_pose(base.x), round_pose(base.y), round_pose(wrap_2pi(base.theta))]);
        }
        pose = pose.compose(&seg.displacement(seg.duration()));
    }
    out
}
