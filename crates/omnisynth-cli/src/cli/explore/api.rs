//! The JSON API of `omnisynth explore`: `/api/info`, `/api/solve` and
//! `/api/map` (reference: the crate's README, section `omnisynth explore`).
//!
//! Every handler validates its parameters first (a bad one is an
//! [`ApiError`] with status 400 naming it), then takes a permit for the
//! computation (503 when all are in use), then computes. Positions and times
//! are in the request's units: model units, or metres and seconds for the
//! robot given to the server (`--wheel-distance`, `--rim-speed`).

use super::params::Params;
use super::reply::{status, ApiError, Reply};
use super::State;
use crate::cli::goals::solve_one;
use crate::cli::json::{self, Units};
use omnisynth::internal::model::WHEEL_ANGLES;
use omnisynth::table::Table;
use omnisynth::{Family, Pose, SegmentKind, Trajectory};
use omnisynth_cli::plot::{evaluate_grid, family_colour, kind_colour, table_eval, MapOptions};
use serde::Serialize;
use serde_json::{json, Value};

/// The robot layouts the explorer knows (a picker appears in the page when
/// there is more than one).
pub const LAYOUTS: [&str; 1] = ["kiwi"];

/// The map's side in pixels when the request does not say.
pub const DEFAULT_MAP_SIZE: u32 = 200;

/// Map times are rounded to `1 / MAP_TIME_STEPS` (in the response's time
/// unit, 4 decimals), lower bounds rounded down, so they stay lower bounds.
/// Dividing the rounded count by a power of ten gives the double nearest the
/// decimal, which JSON writes in its short form.
pub const MAP_TIME_STEPS: f64 = 1e4;

/// The largest heading change between consecutive sampled poses of an arc (1°).
pub const ARC_SAMPLE_STEP: f64 = std::f64::consts::PI / 180.0;

/// Parameters of `/api/solve`.
const SOLVE_PARAMS: &[&str] = &["x", "y", "theta", "x0", "y0", "theta0", "units"];

/// Parameters of `/api/map`.
const MAP_PARAMS: &[&str] = &["theta", "size", "extent", "x0", "y0", "theta0", "units"];

/// The units of a request: `units=model` or `units=si` (also `physical`),
/// the server's default without it.
fn units_of(state: &State, p: &Params) -> Result<Units, ApiError> {
    match p.text("units").map(str::trim) {
        None => Ok(state.default_units),
        Some("model") => Ok(Units::Model),
        Some("si" | "SI" | "physical") => match state.robot {
            Some(r) => Ok(Units::Si(r)),
            None => Err(ApiError::bad(
                "units=si needs a robot: start the server with --wheel-distance L --rim-speed V",
            )),
        },
        Some(other) => Err(ApiError::bad(format!(
            "parameter 'units' must be model or si (got '{}')",
            other.chars().take(20).collect::<String>()
        ))),
    }
}

/// The name of units in responses, as `omnisynth solve --json` writes it.
fn units_name(u: Units) -> &'static str {
    match u {
        Units::Model => "model",
        Units::Si(_) => "SI",
    }
}

/// A pose from parameters `names` (x, y, heading), each defaulting to
/// `default` when absent (required when `default` is `None`); positions at
/// most `max_coordinate` model units from the origin, headings at most that
/// many radians.
fn pose_of(
    state: &State,
    p: &Params,
    names: [&str; 3],
    default: Option<Pose>,
    units: Units,
) -> Result<Pose, ApiError> {
    let fallback = default.map(|d| [d.x, d.y, d.theta]);
    let mut v = [0.0; 3];
    for (k, name) in names.iter().enumerate() {
        v[k] = match (p.number(name)?, fallback) {
            (Some(x), _) => x,
            (None, Some(d)) => d[k],
            (None, None) => return Err(ApiError::bad(format!("parameter '{name}' is missing"))),
        };
    }
    let pose = Pose::new(v[0], v[1], v[2]);
    let m = units.robot().to_model(&pose);
    let max = state.limits.max_coordinate;
    for (k, value) in [m.x, m.y, m.theta].into_iter().enumerate() {
        if !(value.abs() <= max) {
            return Err(ApiError::bad(format!(
                "parameter '{}' is {} (at most {max} model units or radians in size)",
                names[k], v[k]
            )));
        }
    }
    Ok(pose)
}

/// `GET /api/info`: the server's table, units, layouts, colours and limits.
#[must_use]
pub fn info(state: &State) -> Reply {
    let spec = state.table.spec();
    let l = &state.limits;
    let robot =
        state.robot.map(|r| json!({"wheel_distance": r.wheel_distance, "rim_speed": r.rim_speed}));
    let mut choices = vec!["model"];
    if state.robot.is_some() {
        choices.push("SI");
    }
    let families: Vec<Value> = Family::ALL
        .iter()
        .map(|&f| json!({"name": f.name(), "colour": hex(family_colour(f))}))
        .collect();
    let kinds: Vec<Value> = [SegmentKind::Spin, SegmentKind::Arc, SegmentKind::Line]
        .iter()
        .map(|&k| json!({"name": kind_name(k), "symbol": k.symbol().to_string(), "colour": kind_colour(k)}))
        .collect();
    Reply::json(
        status::OK,
        &json!({
            "name": "omnisynth explore",
            "version": env!("CARGO_PKG_VERSION"),
            "layout": LAYOUTS[0],
            "layouts": LAYOUTS,
            "wheel_angles": WHEEL_ANGLES,
            "table": {
                "name": state.table.name(),
                "extent": spec.extent,
                "xy_cells": spec.xy_cells,
                "theta_cells": spec.theta_cells,
                "nodes": state.table.grids().node_count(),
            },
            "units": units_name(state.default_units),
            "unit_choices": choices,
            "robot": robot,
            "families": families,
            "kinds": kinds,
            "map_defaults": {
                "size": DEFAULT_MAP_SIZE,
                "extent": spec.extent * state.default_units.robot().wheel_distance,
            },
            "limits": {
                "max_map_size": l.max_map_size,
                "max_goal_distance": l.max_goal_distance,
                "max_coordinate": l.max_coordinate,
                "max_body_bytes": l.max_body_bytes,
                "max_target_bytes": l.max_target_bytes,
                "max_concurrent_solves": state.solves.max(),
                "max_concurrent_maps": state.maps.max(),
                "max_connections": l.max_connections,
            },
        }),
    )
}

/// `#rrggbb` of an RGB colour.
fn hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// The kind's name in the API: `spin`, `arc` or `line`.
fn kind_name(k: SegmentKind) -> &'static str {
    match k {
        SegmentKind::Spin => "spin",
        SegmentKind::Arc => "arc",
        SegmentKind::Line => "line",
    }
}

/// `/api/solve`: the exact optimal trajectory from the start to the goal.
pub fn solve(state: &State, p: &Params) -> Result<Reply, ApiError> {
    p.check_known(SOLVE_PARAMS)?;
    let units = units_of(state, p)?;
    let start = pose_of(state, p, ["x0", "y0", "theta0"], Some(Pose::IDENTITY), units)?;
    let goal = pose_of(state, p, ["x", "y", "theta"], None, units)?;
    let robot = units.robot();
    let (ms, mg) = (robot.to_model(&start), robot.to_model(&goal));
    let distance = (mg.x - ms.x).hypot(mg.y - ms.y);
    let max = state.limits.max_goal_distance;
    if !(distance <= max) {
        return Err(ApiError::bad(format!(
            "the goal is {distance} model units from the start; the explorer solves goals up to {max}"
        )));
    }
    let _permit =
        state.solves.try_acquire().ok_or_else(|| ApiError::busy("solves", state.solves.max()))?;
    let solved = solve_one(&start, &goal, units).map_err(|e| ApiError {
        status: status::UNPROCESSABLE,
        message: crate::cli::one_line(&format!("no trajectory: {e:#}")),
    })?;
    let mut v = json::solution(&solved, units, None);
    let table: &Table = &state.table;
    let rel = ms.relative(&mg);
    let scale = robot.time_scale();
    let bound = table.lower_bound_relative(&rel) * scale;
    let covered = table.covers(&rel);
    let cost = table.cost_relative(&rel) * scale;
    let obj = v.as_object_mut().expect("json::solution is an object");
    obj.insert("bound".into(), finite(bound));
    obj.insert("covered".into(), json!(covered));
    obj.insert("table_cost".into(), if covered { finite(cost) } else { Value::Null });
    obj.insert("segments".into(), Value::Array(segments_json(&solved.traj, units)));
    Ok(Reply::json(status::OK, &v))
}

/// A number, or `null` when it is not finite.
fn finite(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else {
        Value::Null
    }
}

/// The segments of a trajectory (in `units`) for the page: controls,
/// duration, kind, start time `t0` and the centre's poses sampled evenly in
/// time over the segment (`path`, both ends included; two for spins and
/// lines, whose poses are linear in time, one per [`ARC_SAMPLE_STEP`] of
/// turn for arcs). The last pose of the last segment is the trajectory's end.
fn segments_json(traj: &Trajectory, units: Units) -> Vec<Value> {
    let robot = units.robot();
    let m = robot.trajectory_to_model(traj);
    let end = robot.from_model(&m.end_pose());
    let segs = traj.segments();
    let mut out = Vec::with_capacity(segs.len());
    let (mut t0, mut t0m) = (0.0, 0.0);
    for (k, (seg, mseg)) in segs.iter().zip(m.segments()).enumerate() {
        let kind = seg.kind();
        let turn = (mseg.twist().omega * mseg.duration()).abs();
        let n = match kind {
            SegmentKind::Arc => 1 + ((turn / ARC_SAMPLE_STEP).ceil() as usize).clamp(1, 720),
            SegmentKind::Spin | SegmentKind::Line => 2,
        };
        let mut path = Vec::with_capacity(n);
        for i in 0..n {
            let last = i + 1 == n;
            let p = if last && k + 1 == segs.len() {
                end
            } else {
                let frac = if last { 1.0 } else { i as f64 / (n - 1) as f64 };
                robot.from_model(&m.sample(t0m + mseg.duration() * frac))
            };
            path.push([p.x, p.y, p.theta]);
        }
        out.push(json!({
            "controls": seg.controls().map(|c| c + 0.0),
            "duration": seg.duration(),
            "kind": kind_name(kind),
            "t0": t0,
            "path": path,
        }));
        t0 += seg.duration();
        t0m += mseg.duration();
    }
    out
}

/// The body of `/api/map`: one row-major grid per quantity, top row first.
#[derive(Serialize)]
struct MapReply {
    theta: f64,
    size: u32,
    extent: f64,
    start: [f64; 3],
    x: [f64; 2],
    y: [f64; 2],
    units: &'static str,
    families: Vec<&'static str>,
    family: Vec<i8>,
    time: Vec<Option<f64>>,
    bound: Vec<Option<f64>>,
    time_range: Option<[f64; 2]>,
}

/// `/api/map`: the synthesis map at goal heading `theta` around the start,
/// as grids of family index, interpolated optimal time and lower bound.
pub fn map(state: &State, p: &Params) -> Result<Reply, ApiError> {
    p.check_known(MAP_PARAMS)?;
    let units = units_of(state, p)?;
    let robot = units.robot();
    let theta = p.number("theta")?.ok_or_else(|| ApiError::bad("parameter 'theta' is missing"))?;
    let max = state.limits.max_coordinate;
    if !(theta.abs() <= max) {
        return Err(ApiError::bad(format!("parameter 'theta' is {theta} (at most {max} radians)")));
    }
    let size = p.integer("size")?.unwrap_or(DEFAULT_MAP_SIZE);
    let max_size = state.limits.max_map_size;
    if !(1..=max_size).contains(&size) {
        return Err(ApiError::bad(format!(
            "parameter 'size' must be in 1..={max_size} (got {size})"
        )));
    }
    let table: &Table = &state.table;
    let extent = p.number("extent")?.unwrap_or(table.spec().extent * robot.wheel_distance);
    let extent_m = extent / robot.wheel_distance;
    let max_extent = state.limits.max_goal_distance;
    if !(extent > 0.0 && extent_m <= max_extent) {
        return Err(ApiError::bad(format!(
            "parameter 'extent' must be positive and at most {max_extent} model units (got {extent})"
        )));
    }
    let start = pose_of(state, p, ["x0", "y0", "theta0"], Some(Pose::IDENTITY), units)?;
    let _permit =
        state.maps.try_acquire().ok_or_else(|| ApiError::busy("maps", state.maps.max()))?;
    let ms = robot.to_model(&start);
    let opts = MapOptions { extent: extent_m, size, theta, ..MapOptions::default() };
    let values = evaluate_grid(&opts, |dx, dy| {
        let rel = ms.relative(&Pose::new(ms.x + dx, ms.y + dy, theta));
        table_eval(table, &rel).map(|(t, f)| (t, f, table.lower_bound_relative(&rel)))
    });
    let scale = robot.time_scale();
    let q = MAP_TIME_STEPS;
    let mut reply = MapReply {
        theta,
        size,
        extent,
        start: [start.x, start.y, start.theta],
        x: [start.x - extent, start.x + extent],
        y: [start.y - extent, start.y + extent],
        units: units_name(units),
        families: Family::ALL.iter().map(|f| f.name()).collect(),
        family: Vec::with_capacity(values.len()),
        time: Vec::with_capacity(values.len()),
        bound: Vec::with_capacity(values.len()),
        time_range: None,
    };
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values {
        match v {
            Some((t, f, b)) => {
                let t = (t * scale * q).round() / q;
                lo = lo.min(t);
                hi = hi.max(t);
                reply.family.push(f.label() as i8);
                reply.time.push(Some(t));
                reply.bound.push((b * scale).is_finite().then(|| (b * scale * q).floor() / q));
            }
            None => {
                reply.family.push(-1);
                reply.time.push(None);
                reply.bound.push(None);
            }
        }
    }
    reply.time_range = (lo <= hi).then_some([lo, hi]);
    Ok(Reply::json(status::OK, &reply))
}
