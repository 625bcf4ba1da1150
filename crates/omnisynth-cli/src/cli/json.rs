//! JSON output of the CLI. The field names are written out explicitly here
//! (not derived from the library's types) so that they are a stable contract:
//!
//! ```text
//! {"time": f64, "family": "spin"|"roll"|"shuffle"|"tangent", "structure": "CSC",
//!  "segments": [{"controls": [v1, v2, v3], "duration": h}, ...],
//!  "start": [x, y, theta], "goal": [x, y, theta], "end": [x, y, theta],
//!  "units": "model"|"SI", ["robot": {"wheel_distance": L, "rim_speed": V}], ["line": N]}
//! {"error": "line N: ...", "line": N}
//! ```
//!
//! A goal at the start is "no motion": a spin of duration 0 (time 0, family
//! "spin", structure "", no segments), as the library, Python and C say.

use omnisynth::{Pose, Robot, Trajectory};
use serde_json::{json, Value};
use std::io::{self, Write};

/// A solved goal, ready for printing.
pub struct Solved {
    /// The start pose (world frame; metres in SI mode).
    pub start: Pose,
    /// The goal pose as given (world frame).
    pub goal: Pose,
    /// The trajectory, in the units of the robot (seconds in SI mode).
    pub traj: Trajectory,
    /// The pose the trajectory ends at (heading wrapped to (-π, π]).
    pub end: Pose,
}

/// The units the CLI works in: the normalised model, or a physical robot.
#[derive(Clone, Copy, Debug)]
pub enum Units {
    /// L = 1, V = 1.
    Model,
    /// Metres and seconds, for this robot.
    Si(Robot),
}

impl Units {
    /// The robot that does the scaling (the unit robot in model units).
    pub fn robot(&self) -> Robot {
        match self {
            Units::Model => Robot::UNIT,
            Units::Si(r) => *r,
        }
    }
}

fn pose_array(p: &Pose) -> Value {
    json!([p.x, p.y, p.theta])
}

/// The JSON object of one solution; `line` is the input line number in batch mode.
pub fn solution(s: &Solved, units: Units, line: Option<usize>) -> Value {
    // `+ 0.0` turns a -0 wheel speed into 0.
    let segments: Vec<Value> = s
        .traj
        .segments()
        .iter()
        .map(|seg| json!({"controls": seg.controls().map(|c| c + 0.0), "duration": seg.duration()}))
        .collect();
    let mut v = json!({
        "time": s.traj.time(),
        "family": s.traj.family().name(),
        "structure": s.traj.structure(),
        "segments": segments,
        "start": pose_array(&s.start),
        "goal": pose_array(&s.goal),
        "end": pose_array(&s.end),
    });
    let obj = v.as_object_mut().expect("json! object");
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
    if let Some(n) = line {
        obj.insert("line".into(), json!(n));
    }
    v
}

/// The JSON object of a failed batch line: `{"error": "line N: MESSAGE", "line": N}`.
pub fn line_error(line: usize, msg: &str) -> Value {
    json!({"error": format!("line {line}: {}", super::one_line(msg)), "line": line})
}

/// Write `v` as one line of compact JSON.
pub fn write_line(out: &mut impl Write, v: &Value) -> io::Result<()> {
    serde_json::to_writer(&mut *out, v).map_err(io::Error::from)?;
    out.write_all(b"\n")
}
