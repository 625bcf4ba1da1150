//! The validator of `omnisynth lattice --check FILE`: Nav2's parser rules
//! (the keys and types `nav2_smac_planner/utils.hpp` reads, which it throws
//! on), then what the planner relies on without checking (primitives sorted
//! by start heading with every heading covered, end poses on grid cells and
//! heading bins, yaws in `[0, 2π)`, poses no more than √2 cells apart, the
//! spacing of Nav2's collision checks, and one cell in ours), then
//! `trajectory_length` against the file's declared convention: the path
//! length of its poses for ordinary files, `nominal_speed × time` for ours
//! (with the poses' path bounded by the robot's top speed).

use super::schema::{
    CONVENTION_KEY, METADATA_KEYS, MOTION_MODEL, MOTION_MODELS, NOMINAL_SPEED_KEY, PRIMITIVE_KEYS,
    ROBOT_KEY, ROTATION_LENGTH, STRAIGHT_ARC, TIME_CONVENTION, TIME_KEY, YAW_STEP_KEY,
};
use serde_json::{Map, Value};
use std::f64::consts::{PI, SQRT_2, TAU};

/// The centre's top speed over the rim speed (arcs, docs/MATH.md §2).
const TOP_SPEED_PER_RIM: f64 = 4.0 / 3.0;
/// Ordinary files: `trajectory_length` may exceed the poses' path (chords of
/// arcs, 5-decimal rounding) by this fraction …
const PATH_REL: f64 = 0.02;
/// … plus this much (m).
const PATH_ABS: f64 = 0.002;
/// Ordinary files: `arc_length + straight_length` against `trajectory_length` (m).
const PARTS_ABS: f64 = 1e-4;
/// Our files: the segments' path against the poses' path (chords of arcs).
const OURS_PATH_REL: f64 = 0.01;
/// Relative slack of our files' exact equalities (`nominal_speed × time`).
const EXACT_REL: f64 = 1e-9;
/// Slack of written coordinates (Nav2's generator rounds to 5 decimals).
const ROUNDING: f64 = 2e-5;
/// End cells: the largest offset from a cell, in cells.
const CELL_TOL: f64 = 1e-3;
/// End headings: the largest gap to the heading bin (rad).
const HEADING_TOL: f64 = 1e-6;
/// Problems listed in full; the rest are counted.
pub const SHOWN_PROBLEMS: usize = 20;

/// What the validator found.
#[derive(Debug, Default)]
pub struct Report {
    /// What was checked and holds, one line each.
    pub facts: Vec<String>,
    /// Everything wrong, one line each.
    pub problems: Vec<String>,
}

impl Report {
    fn problem(&mut self, p: String) {
        self.problems.push(p);
    }
}

/// How a file defines `trajectory_length`.
#[derive(Clone, Copy, Debug)]
enum Convention {
    /// The path length (Nav2's generator).
    PathLength,
    /// `nominal_speed × time` (omnisynth), with the robot when declared.
    Time { nominal: f64, robot: Option<(f64, f64)>, yaw_step: Option<f64> },
}

/// The metadata, parsed.
struct Meta {
    res: f64,
    headings: Vec<f64>,
    count: u64,
    convention: Convention,
}

/// One primitive, parsed.
struct Prim {
    id: u64,
    start: u64,
    end: u64,
    radius: f64,
    length: f64,
    arc: f64,
    straight: f64,
    poses: Vec<[f64; 3]>,
    time: Option<f64>,
    segments: Option<Vec<([f64; 3], f64)>>,
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// `obj[key]` as a finite number, or the problem.
fn number(obj: &Map<String, Value>, key: &str, what: &str) -> Result<f64, String> {
    match obj.get(key) {
        None => Err(format!("{what}: key `{key}` is missing")),
        Some(v) => match v.as_f64() {
            Some(x) if x.is_finite() => Ok(x),
            _ => Err(format!("{what}: `{key}` must be a number, not {}", kind(v))),
        },
    }
}

/// `obj[key]` as a non-negative integer (Nav2 reads it into an unsigned int).
fn index(obj: &Map<String, Value>, key: &str, what: &str) -> Result<u64, String> {
    match obj.get(key) {
        None => Err(format!("{what}: key `{key}` is missing")),
        Some(v) => v.as_u64().ok_or_else(|| {
            format!("{what}: `{key}` must be a non-negative integer, not {}", shown(v))
        }),
    }
}

/// A short rendering of a JSON value for messages.
fn shown(v: &Value) -> String {
    match v {
        Value::Number(n) => format!("{n}"),
        other => kind(other).to_string(),
    }
}

/// Check a lattice file (its parsed JSON) and report.
#[must_use]
pub fn check(doc: &Value) -> Report {
    let mut r = Report::default();
    let Some(top) = doc.as_object() else {
        r.problem(format!("the file must be a JSON object, not {}", kind(doc)));
        return r;
    };
    if !top.get("version").is_some_and(Value::is_number) {
        r.problem("`version` (Nav2's generator writes 1.0) must be a number".into());
    }
    if !top.get("date_generated").is_some_and(Value::is_string) {
        r.problem("`date_generated` must be a string (YYYY-MM-DD)".into());
    }
    let Some(meta) = parse_meta(top, &mut r) else { return r };
    let Some(list) = top.get("primitives").and_then(Value::as_array) else {
        r.problem("`primitives` must be an array (Nav2 reads no primitives otherwise)".into());
        return r;
    };
    let prims: Vec<Prim> = list
        .iter()
        .enumerate()
        .filter_map(|(k, v)| match parse_prim(v, k) {
            Ok(p) => Some(p),
            Err(e) => {
                r.problem(e);
                None
            }
        })
        .collect();
    if prims.len() == list.len() && r.problems.is_empty() {
        r.facts.push(format!(
            "Nav2's parser (utils.hpp): every required key present with its type ({} metadata keys, {} per primitive)",
            METADATA_KEYS.len(),
            PRIMITIVE_KEYS.len()
        ));
    }
    if meta.count != list.len() as u64 {
        r.problem(format!(
            "number_of_trajectories is {} but the file has {} primitives",
            meta.count,
            list.len()
        ));
    }
    check_order(&meta, &prims, &mut r);
    let mut stats = Stats::default();
    for p in &prims {
        check_prim(&meta, p, &mut r, &mut stats);
    }
    if !prims.is_empty() {
        stats.report(&meta, prims.len(), &mut r);
    }
    r
}

/// The metadata's keys and invariants; `None` when the rest cannot be checked.
fn parse_meta(top: &Map<String, Value>, r: &mut Report) -> Option<Meta> {
    let Some(m) = top.get("lattice_metadata").and_then(Value::as_object) else {
        r.problem("`lattice_metadata` must be an object".into());
        return None;
    };
    let what = "lattice_metadata";
    let mut bad = false;
    let mut take = |x: Result<f64, String>, r: &mut Report| {
        x.map_err(|e| {
            r.problem(e);
            bad = true;
        })
        .ok()
    };
    let turning = take(number(m, "turning_radius", what), r);
    let res = take(number(m, "grid_resolution", what), r);
    let n = index(m, "num_of_headings", what).map_err(|e| r.problem(e)).ok();
    let count = index(m, "number_of_trajectories", what).map_err(|e| r.problem(e)).ok();
    let headings: Option<Vec<f64>> = match m.get("heading_angles").and_then(Value::as_array) {
        Some(a) => a.iter().map(|v| v.as_f64().filter(|x| x.is_finite())).collect(),
        None => None,
    };
    if headings.is_none() {
        r.problem("lattice_metadata: `heading_angles` must be an array of numbers".into());
    }
    let model = m.get("motion_model").and_then(Value::as_str);
    match model {
        None => r.problem("lattice_metadata: `motion_model` must be a string".into()),
        Some(s) if !MOTION_MODELS.contains(&s) => r.problem(format!(
            "lattice_metadata: motion_model \"{s}\" is none of Nav2's {MOTION_MODELS:?}"
        )),
        Some(_) => {}
    }
    let (Some(turning), Some(res), Some(n), Some(count), Some(headings)) =
        (turning, res, n, count, headings)
    else {
        return None;
    };
    if bad {
        return None;
    }
    if res <= 0.0 {
        r.problem(format!("grid_resolution must be greater than 0 (got {res})"));
        return None;
    }
    if turning < 0.0 {
        r.problem(format!("turning_radius must not be negative (got {turning})"));
    }
    if n == 0 || headings.len() as u64 != n {
        r.problem(format!(
            "num_of_headings is {n} but heading_angles lists {} angles",
            headings.len()
        ));
        return None;
    }
    if headings.iter().any(|&h| !(0.0..TAU).contains(&h))
        || headings.windows(2).any(|w| w[1] <= w[0])
    {
        r.problem("heading_angles must increase strictly within [0, 2π)".into());
    }
    let convention = match m.get(CONVENTION_KEY) {
        None => Convention::PathLength,
        Some(Value::String(s)) if s == TIME_CONVENTION => {
            let nominal = number(m, NOMINAL_SPEED_KEY, what)
                .map_err(|e| r.problem(e))
                .ok()
                .filter(|v| *v > 0.0);
            if nominal.is_none() {
                r.problem(format!("lattice_metadata: `{NOMINAL_SPEED_KEY}` must be a number greater than 0 for convention {TIME_CONVENTION}"));
                return None;
            }
            if model != Some(MOTION_MODEL) {
                r.problem(format!(
                    "convention {TIME_CONVENTION} is omnisynth's, whose motion_model is \"{MOTION_MODEL}\""
                ));
            }
            let robot = m.get(ROBOT_KEY).and_then(Value::as_object).and_then(|o| {
                let l = o.get("wheel_distance")?.as_f64()?;
                let v = o.get("rim_speed")?.as_f64()?;
                (l > 0.0 && v > 0.0 && l.is_finite() && v.is_finite()).then_some((l, v))
            });
            let yaw_step = m.get(YAW_STEP_KEY).and_then(Value::as_f64).filter(|s| *s > 0.0);
            Convention::Time { nominal: nominal.unwrap_or(1.0), robot, yaw_step }
        }
        Some(v) => {
            r.problem(format!(
                "lattice_metadata: `{CONVENTION_KEY}` {v} is not a known convention (\"{TIME_CONVENTION}\")"
            ));
            return None;
        }
    };
    Some(Meta { res, headings, count, convention })
}

/// One primitive's keys and types.
fn parse_prim(v: &Value, k: usize) -> Result<Prim, String> {
    let Some(o) = v.as_object() else {
        return Err(format!("primitive #{k}: must be an object, not {}", kind(v)));
    };
    let id = index(o, "trajectory_id", &format!("primitive #{k}"))?;
    let what = format!("primitive #{k} (trajectory_id {id})");
    let start = index(o, "start_angle_index", &what)?;
    let end = index(o, "end_angle_index", &what)?;
    let radius = number(o, "trajectory_radius", &what)?;
    let length = number(o, "trajectory_length", &what)?;
    let arc = number(o, "arc_length", &what)?;
    let straight = number(o, "straight_length", &what)?;
    match o.get("left_turn") {
        Some(Value::Bool(_)) => {}
        Some(other) => {
            return Err(format!(
                "{what}: `left_turn` must be a boolean (true/false), not {}",
                shown(other)
            ))
        }
        None => return Err(format!("{what}: key `left_turn` is missing")),
    }
    let Some(list) = o.get("poses").and_then(Value::as_array) else {
        return Err(format!("{what}: `poses` must be an array"));
    };
    let mut poses = Vec::with_capacity(list.len());
    for (i, p) in list.iter().enumerate() {
        let xyz: Option<Vec<f64>> = p
            .as_array()
            .and_then(|a| a.iter().map(|x| x.as_f64().filter(|x| x.is_finite())).collect());
        match xyz.as_deref() {
            Some(&[x, y, yaw, ..]) => poses.push([x, y, yaw]),
            _ => return Err(format!("{what}: pose {i} must be an array [x, y, yaw] of numbers")),
        }
    }
    let time = match o.get(TIME_KEY) {
        None => None,
        Some(t) => Some(
            t.as_f64()
                .filter(|t| t.is_finite())
                .ok_or_else(|| format!("{what}: `{TIME_KEY}` must be a number"))?,
        ),
    };
    let segments = match o.get("segments") {
        None => None,
        Some(s) => Some(parse_segments(s).ok_or_else(|| {
            format!(
                "{what}: `segments` must be [{{\"controls\": [v1, v2, v3], \"duration\": t}}, …]"
            )
        })?),
    };
    Ok(Prim { id, start, end, radius, length, arc, straight, poses, time, segments })
}

/// Our files' `segments`: controls and durations.
fn parse_segments(v: &Value) -> Option<Vec<([f64; 3], f64)>> {
    v.as_array()?
        .iter()
        .map(|s| {
            let c = s.get("controls")?.as_array()?;
            let c: Vec<f64> = c.iter().map(Value::as_f64).collect::<Option<_>>()?;
            let &[a, b, d] = c.as_slice() else { return None };
            Some(([a, b, d], s.get("duration")?.as_f64()?))
        })
        .collect()
}

/// Sorted by start heading, every heading covered, ids unique, indices in range.
fn check_order(meta: &Meta, prims: &[Prim], r: &mut Report) {
    let n = meta.headings.len() as u64;
    let mut ids = std::collections::HashSet::new();
    let mut per_bin = vec![0usize; meta.headings.len()];
    let mut sorted = true;
    for (k, p) in prims.iter().enumerate() {
        if !ids.insert(p.id) {
            r.problem(format!("trajectory_id {} appears more than once", p.id));
        }
        if p.start >= n || p.end >= n {
            r.problem(format!(
                "trajectory_id {}: angle indices {} -> {} out of range for {n} headings",
                p.id, p.start, p.end
            ));
            continue;
        }
        per_bin[p.start as usize] += 1;
        if k > 0 && p.start < prims[k - 1].start {
            sorted = false;
        }
    }
    if !sorted {
        r.problem("primitives are not sorted by start_angle_index (Nav2 groups consecutive primitives by start angle)".into());
    }
    let empty: Vec<usize> = (0..per_bin.len()).filter(|&b| per_bin[b] == 0).collect();
    if !empty.is_empty() {
        r.problem(format!("heading bins without primitives: {empty:?} (Nav2 indexes its groups by bin: later bins shift)"));
    }
    if sorted && empty.is_empty() && !prims.is_empty() {
        let (lo, hi) = (
            per_bin.iter().min().copied().unwrap_or(0),
            per_bin.iter().max().copied().unwrap_or(0),
        );
        r.facts.push(format!(
            "{} primitives sorted by start heading, every one of the {n} headings covered ({lo} to {hi} each)",
            prims.len()
        ));
    }
}

/// What the per-primitive checks measured.
#[derive(Default)]
struct Stats {
    max_step: f64,
    rotations: usize,
    straight: usize,
    length_gap: f64,
    /// Primitives with a problem of their poses (grid, yaws, spacing).
    bad_poses: usize,
    /// Primitives with a problem of their lengths or times.
    bad_lengths: usize,
}

impl Stats {
    fn report(&self, meta: &Meta, total: usize, r: &mut Report) {
        if self.bad_poses == 0 {
            r.facts.push(format!(
                "poses: end poses on grid cells and heading bins, yaws in [0, 2π), consecutive poses at most {:.4} m apart (grid {} m)",
                self.max_step, meta.res
            ));
        }
        if self.bad_lengths == 0 {
            r.facts.push(match meta.convention {
                Convention::PathLength => format!(
                    "trajectory_length: the poses' path length (ordinary convention) for all {total} primitives, largest gap {:.2e} m",
                    self.length_gap
                ),
                Convention::Time { nominal, .. } => format!(
                    "trajectory_length: nominal speed {nominal} m/s × time ({TIME_CONVENTION}) for all {total} primitives, largest relative gap {:.1e}; poses no faster than the robot",
                    self.length_gap
                ),
            });
        }
        r.facts.push(format!(
            "Nav2's cost classes: {} straight (arc_length < {STRAIGHT_ARC} m), {} rotations in place (trajectory_length < {ROTATION_LENGTH} m, charged rotation_penalty)",
            self.straight, self.rotations
        ));
    }
}

/// The checks of one primitive.
fn check_prim(meta: &Meta, p: &Prim, r: &mut Report, s: &mut Stats) {
    let what = format!("trajectory_id {}", p.id);
    let before = r.problems.len();
    check_poses(meta, p, &what, r, s);
    if r.problems.len() > before {
        s.bad_poses += 1;
    }
    let before = r.problems.len();
    check_lengths(meta, p, &what, r, s);
    if r.problems.len() > before {
        s.bad_lengths += 1;
    }
}

/// A primitive's lengths and radius: not negative.
fn check_signs(p: &Prim, what: &str, r: &mut Report) {
    for (name, v) in [
        ("trajectory_radius", p.radius),
        ("trajectory_length", p.length),
        ("arc_length", p.arc),
        ("straight_length", p.straight),
    ] {
        if v < 0.0 {
            r.problem(format!("{what}: {name} is negative ({v})"));
        }
    }
}

/// A primitive's poses: present, ending on its cell and heading bin, yaws
/// in range, no more than a cell apart.
fn check_poses(meta: &Meta, p: &Prim, what: &str, r: &mut Report, s: &mut Stats) {
    if p.length < ROTATION_LENGTH {
        s.rotations += 1;
    }
    if p.arc < STRAIGHT_ARC {
        s.straight += 1;
    }
    let Some(last) = p.poses.last() else {
        r.problem(format!("{what}: no poses (Nav2 takes the last pose as the neighbour)"));
        return;
    };
    let res = meta.res;
    for c in [last[0], last[1]] {
        let cells = c / res;
        if (cells - cells.round()).abs() > CELL_TOL {
            r.problem(format!(
                "{what}: end pose ({}, {}) is not on a grid cell of {res} m",
                last[0], last[1]
            ));
            break;
        }
    }
    if let Some(&h) = meta.headings.get(p.end as usize) {
        if angle_gap(last[2], h) > HEADING_TOL {
            r.problem(format!("{what}: end yaw {} is not heading bin {} ({h})", last[2], p.end));
        }
    }
    if p.poses.iter().any(|q| !(0.0..=TAU + HEADING_TOL).contains(&q[2])) {
        r.problem(format!(
            "{what}: a yaw is outside [0, 2π) (Nav2 turns yaws into collision-checker bins)"
        ));
    }
    let walk = Walk::of(meta, p);
    s.max_step = s.max_step.max(walk.step);
    let (cells, why) = match meta.convention {
        Convention::Time { .. } => (1.0, "one cell, as omnisynth samples"),
        Convention::PathLength => (SQRT_2, "√2 cells, Nav2's collision-check spacing"),
    };
    if walk.step > cells * res * (1.0 + 1e-6) + ROUNDING {
        r.problem(format!(
            "{what}: consecutive poses {:.4} m apart, more than {why} ({:.4} m; Nav2 collision-checks only the poses listed)",
            walk.step,
            cells * res
        ));
    }
}

/// The path through a primitive's poses from its start at the origin.
struct Walk {
    /// Length (m).
    path: f64,
    /// Total turn (rad).
    turn: f64,
    /// Largest step (m).
    step: f64,
    /// Largest yaw step (rad).
    yaw_step: f64,
}

impl Walk {
    fn of(meta: &Meta, p: &Prim) -> Walk {
        let start_yaw = meta.headings.get(p.start as usize).copied().unwrap_or(0.0);
        let mut w = Walk { path: 0.0, turn: 0.0, step: 0.0, yaw_step: 0.0 };
        let mut prev = [0.0, 0.0, start_yaw];
        for q in &p.poses {
            let d = (q[0] - prev[0]).hypot(q[1] - prev[1]);
            w.path += d;
            w.step = w.step.max(d);
            let a = angle_gap(q[2], prev[2]);
            w.turn += a;
            w.yaw_step = w.yaw_step.max(a);
            prev = *q;
        }
        w
    }
}

/// `trajectory_length` (and our files' time, speeds and segments) against
/// the declared convention and the poses.
fn check_lengths(meta: &Meta, p: &Prim, what: &str, r: &mut Report, s: &mut Stats) {
    check_signs(p, what, r);
    let Walk { path, turn, yaw_step, .. } = Walk::of(meta, p);
    match meta.convention {
        Convention::PathLength => {
            let gap = p.length - path;
            if gap < -ROUNDING * p.poses.len() as f64 || gap > PATH_REL * p.length + PATH_ABS {
                r.problem(format!(
                    "{what}: trajectory_length {} m but its poses span {path:.5} m (start {} -> end {})",
                    p.length, p.start, p.end
                ));
            } else {
                s.length_gap = s.length_gap.max(gap.abs());
            }
            if (p.arc + p.straight - p.length).abs() > PARTS_ABS {
                r.problem(format!(
                    "{what}: arc_length + straight_length = {} m but trajectory_length is {} m",
                    p.arc + p.straight,
                    p.length
                ));
            }
        }
        Convention::Time { nominal, robot, yaw_step: declared } => {
            let Some(t) = p.time.filter(|t| *t > 0.0) else {
                r.problem(format!("{what}: `{TIME_KEY}` (s, greater than 0) is required by convention {TIME_CONVENTION}"));
                return;
            };
            let rel = (p.length - nominal * t).abs() / (nominal * t);
            if rel > EXACT_REL {
                r.problem(format!(
                    "{what}: trajectory_length {} m is not nominal speed {nominal} m/s × time {t} s = {} m",
                    p.length,
                    nominal * t
                ));
            } else {
                s.length_gap = s.length_gap.max(rel);
            }
            let parts = p.arc + p.straight;
            if path > parts + ROUNDING * p.poses.len() as f64
                || parts - path > OURS_PATH_REL * parts + ROUNDING
            {
                r.problem(format!(
                    "{what}: arc_length + straight_length = {parts:.6} m but its poses span {path:.6} m"
                ));
            }
            if let Some((l, v)) = robot {
                let top = TOP_SPEED_PER_RIM * v;
                if parts > top * t * (1.0 + EXACT_REL) + ROUNDING {
                    r.problem(format!(
                        "{what}: a path of {parts:.6} m in {t} s is faster than the robot's top speed {top} m/s"
                    ));
                }
                if turn > v / l * t * (1.0 + 1e-6) + HEADING_TOL * p.poses.len() as f64 {
                    r.problem(format!(
                        "{what}: its poses turn {turn:.6} rad in {t} s, faster than the robot's {} rad/s",
                        v / l
                    ));
                }
            }
            if let Some(ys) = declared {
                if yaw_step > ys + HEADING_TOL {
                    r.problem(format!("{what}: consecutive yaws {yaw_step:.4} rad apart, more than max_yaw_step {ys}"));
                }
            }
            if let Some(segs) = &p.segments {
                let total: f64 = segs.iter().map(|s| s.1).sum();
                if (total - t).abs() > EXACT_REL * t
                    || segs.iter().any(|(c, d)| *d < 0.0 || c.iter().any(|v| v.abs() > 1.0))
                {
                    r.problem(format!(
                        "{what}: segments last {total} s (want time {t} s) or leave the wheel-speed bounds"
                    ));
                }
            }
        }
    }
}

/// `|a − b|` as angles, in `[0, π]`.
fn angle_gap(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(TAU);
    d.min(TAU - d).min(PI)
}

/// The report as text lines: facts, then problems (the first
/// [`SHOWN_PROBLEMS`] in full).
#[must_use]
pub fn render(r: &Report) -> Vec<String> {
    let mut out: Vec<String> = r.facts.iter().map(|f| format!("ok    {f}")).collect();
    for p in r.problems.iter().take(SHOWN_PROBLEMS) {
        out.push(format!("FAIL  {p}"));
    }
    if r.problems.len() > SHOWN_PROBLEMS {
        out.push(format!("FAIL  … and {} more problems", r.problems.len() - SHOWN_PROBLEMS));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn angle_gaps_wrap() {
        assert!((angle_gap(0.1, TAU - 0.1) - 0.2).abs() < 1e-12);
        assert!(angle_gap(1.0, 1.0) == 0.0);
    }

    #[test]
    fn not_an_object_is_a_problem() {
        let r = check(&json!([1, 2]));
        assert_eq!(r.problems.len(), 1);
        let r = check(
            &json!({"version": 1.0, "date_generated": "x", "lattice_metadata": {}, "primitives": []}),
        );
        assert!(r.problems.iter().any(|p| p.contains("turning_radius")), "{:?}", r.problems);
    }
}
