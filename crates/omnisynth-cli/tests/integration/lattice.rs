//! `omnisynth lattice`: the Nav2 State Lattice file of the stated robot
//! (0.15 m wheel distance, 1 m/s rim speed, 0.05 m grid, 16 headings) passes
//! the validator; every primitive's time is `solve`'s on its end pose;
//! chains of primitives never beat the optimum and come within the declared
//! slack of it; the commands of every primitive integrate back to it. The
//! validator catches a hand-written file whose lengths disagree with its
//! poses and each of Nav2's rules broken in a copy of ours.

use super::common::run;
use omnisynth::{Family, Frame, Pose, Robot, Segment, Trajectory};
use omnisynth_testkit::integrate_twists;
use serde_json::Value;
use std::collections::{BinaryHeap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The stated robot.
const L: f64 = 0.15;
const V: f64 = 1.0;
const RES: f64 = 0.05;
/// base_link's +x axis opposite wheel 1 (so yaws and the model's headings differ).
const FORWARD: f64 = 2.0;
/// A small radius (two cells) keeps the test quick; the slack is the default.
const RADIUS: &str = "0.1";
const SLACK: f64 = 0.1;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("omnisynth-lattice-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// The file generated once for the stated robot, and its JSON.
fn lattice() -> &'static (PathBuf, Value) {
    static FILE: OnceLock<(PathBuf, Value)> = OnceLock::new();
    FILE.get_or_init(|| {
        let path = scratch("kiwi.json");
        let forward = FORWARD.to_string();
        let out = run(&[
            "lattice",
            "--wheel-distance",
            "0.15",
            "--rim-speed",
            "1.0",
            "--grid-resolution",
            "0.05",
            "--headings",
            "16",
            "--radius",
            RADIUS,
            "--forward",
            &forward,
            "-o",
            path.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("lattice: ") && err.contains("primitives kept of"), "{err}");
        let doc = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        (path, doc)
    })
}

fn check(path: &Path) -> (bool, String, String) {
    let out = run(&["lattice", "--check", path.to_str().unwrap()]);
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn robot() -> Robot {
    Robot::new(L, V).unwrap().with_frame(Frame::new(FORWARD, None).unwrap()).unwrap()
}

fn f(v: &Value) -> f64 {
    v.as_f64().expect("a number")
}

fn headings(doc: &Value) -> Vec<f64> {
    doc["lattice_metadata"]["heading_angles"].as_array().unwrap().iter().map(f).collect()
}

/// A primitive's trajectory, from its segments, starting at the origin with
/// the model's heading of its start bin.
fn trajectory(p: &Value, hs: f64) -> Trajectory {
    let segs = p["segments"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            let c: Vec<f64> = s["controls"].as_array().unwrap().iter().map(f).collect();
            Segment::new([c[0], c[1], c[2]], f(&s["duration"]))
        })
        .collect();
    Trajectory::new(Pose::new(0.0, 0.0, hs - FORWARD), segs, Family::Tangent, None)
}

fn end_pose(p: &Value) -> (f64, f64, f64) {
    let last = p["poses"].as_array().unwrap().last().unwrap();
    (f(&last[0]), f(&last[1]), f(&last[2]))
}

#[test]
fn the_stated_robots_lattice_passes_the_validator() {
    let (path, doc) = lattice();
    let (ok, out, err) = check(path);
    assert!(ok, "{out}{err}");
    assert!(out.trim_end().ends_with("valid"), "{out}");
    assert!(out.contains("every one of the 16 headings covered"), "{out}");
    assert!(out.contains("nominal speed 1.3333333333333333 m/s × time"), "{out}");
    let meta = &doc["lattice_metadata"];
    assert_eq!(meta["motion_model"], "omni");
    assert_eq!(meta["num_of_headings"], 16);
    assert_eq!(meta["grid_resolution"], 0.05);
    assert_eq!(meta["robot"]["forward"], FORWARD);
    let h = headings(doc);
    assert_eq!(h[0], 0.0);
    assert!(
        (h[1] - 0.5f64.atan()).abs() < 1e-15 && (h[2] - std::f64::consts::FRAC_PI_4).abs() < 1e-15
    );
    let prims = doc["primitives"].as_array().unwrap();
    assert_eq!(meta["number_of_trajectories"], prims.len());
    for (i, p) in prims.iter().enumerate() {
        assert_eq!(p["trajectory_id"], i);
    }
}

#[test]
fn every_primitive_is_the_exact_optimum_to_its_end_pose() {
    let (_, doc) = lattice();
    let h = headings(doc);
    let r = robot();
    let nominal = f(&doc["lattice_metadata"]["nominal_speed"]);
    assert!((nominal - 4.0 / 3.0 * V).abs() < 1e-15);
    for p in doc["primitives"].as_array().unwrap() {
        let (s, e) = (
            p["start_angle_index"].as_u64().unwrap() as usize,
            p["end_angle_index"].as_u64().unwrap() as usize,
        );
        let (x, y, yaw) = end_pose(p);
        assert_eq!(yaw, h[e]);
        assert!(
            ((x / RES).round() - x / RES).abs() < 1e-9
                && ((y / RES).round() - y / RES).abs() < 1e-9
        );
        let solved = r.solve_base(&Pose::new(0.0, 0.0, h[s]), &Pose::new(x, y, h[e])).unwrap();
        let t = f(&p["time"]);
        assert!((solved.time() - t).abs() <= 1e-12 * t, "{p}: solve gives {}", solved.time());
        assert!((f(&p["trajectory_length"]) - nominal * t).abs() <= 1e-12 * t);
        // The segments are the motion: they reach the end pose.
        let traj = trajectory(p, h[s]);
        assert!((traj.time() - t).abs() <= 1e-12 * t);
        let end = r.base_sample(&traj, t);
        assert!((end.x - x).hypot(end.y - y) < 1e-9, "{p}: ends at {end:?}");
        assert!(omnisynth::internal::model::wrap_angle(end.theta - yaw).abs() < 1e-9);
    }
}

#[test]
fn commands_of_every_primitive_integrate_back_to_it() {
    let (_, doc) = lattice();
    let h = headings(doc);
    let r = robot().with_frame(Frame::new(FORWARD, Some(0.03)).unwrap()).unwrap();
    for p in doc["primitives"].as_array().unwrap() {
        let s = p["start_angle_index"].as_u64().unwrap() as usize;
        let traj = trajectory(p, h[s]);
        let cmds = r.commands(&traj, 0.01).unwrap();
        let mut pose = (0.0, 0.0, h[s]);
        for c in &cmds {
            let want = r.base_sample(&traj, c.t);
            assert!((pose.0 - want.x).hypot(pose.1 - want.y) < 1e-9, "{p} at t = {}", c.t);
            pose = integrate_twists(pose, [((c.twist.vx, c.twist.vy, c.twist.omega), c.duration)]);
        }
        let (x, y, _) = end_pose(p);
        assert!((pose.0 - x).hypot(pose.1 - y) < 1e-9, "{p}: commands end at {pose:?}");
    }
}

/// A state of the test's own Dijkstra over the file's primitives.
#[derive(PartialEq)]
struct Entry(f64, (i64, i64, usize));
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Entry {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        o.0.total_cmp(&self.0)
    }
}

#[test]
fn chains_of_primitives_never_beat_the_optimum_and_stay_within_the_slack() {
    let (_, doc) = lattice();
    let h = headings(doc);
    let r = robot();
    // The file's primitives by start bin: (dx, dy, end bin, time).
    let mut by_start: HashMap<usize, Vec<(i64, i64, usize, f64)>> = HashMap::new();
    for p in doc["primitives"].as_array().unwrap() {
        let (x, y, _) = end_pose(p);
        by_start.entry(p["start_angle_index"].as_u64().unwrap() as usize).or_default().push((
            (x / RES).round() as i64,
            (y / RES).round() as i64,
            p["end_angle_index"].as_u64().unwrap() as usize,
            f(&p["time"]),
        ));
    }
    let radius_cells = 2i64;
    for start in [0usize, 1, 2, 5] {
        // The optimum to every neighbour within the radius.
        let mut best = Vec::new();
        for i in -radius_cells..=radius_cells {
            for j in -radius_cells..=radius_cells {
                for e in 0..h.len() {
                    if i * i + j * j <= radius_cells * radius_cells && (i, j, e) != (0, 0, start) {
                        let goal = Pose::new(i as f64 * RES, j as f64 * RES, h[e]);
                        let t = r.solve_base(&Pose::new(0.0, 0.0, h[start]), &goal).unwrap().time();
                        best.push(((i, j, e), t));
                    }
                }
            }
        }
        let bound = best.iter().map(|b| b.1).fold(0.0, f64::max) * (1.0 + SLACK) * (1.0 + 1e-6);
        // Dijkstra from (0, 0, start) over the file's primitives, up to that bound.
        let mut dist: HashMap<(i64, i64, usize), f64> = HashMap::new();
        let mut heap = BinaryHeap::new();
        dist.insert((0, 0, start), 0.0);
        heap.push(Entry(0.0, (0, 0, start)));
        while let Some(Entry(d, (x, y, b))) = heap.pop() {
            if d > dist[&(x, y, b)] {
                continue;
            }
            for &(dx, dy, e, t) in &by_start[&b] {
                let k = (x + dx, y + dy, e);
                if d + t <= bound && d + t < *dist.get(&k).unwrap_or(&f64::INFINITY) {
                    dist.insert(k, d + t);
                    heap.push(Entry(d + t, k));
                }
            }
        }
        for (k, t) in best {
            let chain =
                *dist.get(&k).unwrap_or_else(|| panic!("{k:?} from {start} is not reached"));
            assert!(chain >= t * (1.0 - 1e-9), "chain {chain} beats the optimum {t} to {k:?}");
            assert!(
                chain <= t * (1.0 + SLACK) * (1.0 + 1e-9),
                "chain {chain} vs optimum {t} to {k:?}"
            );
        }
    }
}

#[test]
fn lengths_that_disagree_with_the_poses_are_caught() {
    let fixture =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/lattice_slide_lengths.json");
    let (ok, out, err) = check(&fixture);
    assert!(!ok, "{out}");
    for id in [1, 3, 5, 7] {
        assert!(
            out.contains(&format!(
                "trajectory_id {id}: trajectory_length 0.45 m but its poses span 0.15000 m"
            )),
            "{out}"
        );
    }
    assert!(err.starts_with("error: ") && err.contains("4 problem(s)"), "{err}");
    // The same file with the lengths its poses span is an ordinary valid file.
    let mut doc: Value = serde_json::from_str(&std::fs::read_to_string(&fixture).unwrap()).unwrap();
    for p in doc["primitives"].as_array_mut().unwrap() {
        p["trajectory_length"] = 0.15.into();
        p["straight_length"] = 0.15.into();
    }
    let fixed = scratch("fixed.json");
    std::fs::write(&fixed, doc.to_string()).unwrap();
    let (ok, out, _) = check(&fixed);
    assert!(
        ok && out.contains("the poses' path length (ordinary convention) for all 8 primitives"),
        "{out}"
    );
    // Ordinary files may step up to √2 cells (Nav2 checks no closer), not more.
    doc["primitives"][0]["poses"].as_array_mut().unwrap().remove(1);
    std::fs::write(&fixed, doc.to_string()).unwrap();
    let (ok, out, _) = check(&fixed);
    assert!(
        !ok && out
            .contains("trajectory_id 0: consecutive poses 0.1000 m apart, more than √2 cells"),
        "{out}"
    );
}

/// A change to a lattice file.
type Change = Box<dyn FnOnce(&mut Value)>;

/// Write a changed copy of our file and return the validator's verdict.
fn mutated(name: &str, change: impl FnOnce(&mut Value)) -> (bool, String) {
    let mut doc = lattice().1.clone();
    change(&mut doc);
    let path = scratch(name);
    std::fs::write(&path, doc.to_string()).unwrap();
    let (ok, out, err) = check(&path);
    (ok, out + &err)
}

#[test]
fn nav2s_rules_broken_in_a_copy_are_caught() {
    // A primitive ending two cells away or more.
    let long = |doc: &Value| {
        doc["primitives"]
            .as_array()
            .unwrap()
            .iter()
            .position(|p| {
                let (x, y, _) = end_pose(p);
                x.hypot(y) > 1.5 * RES
            })
            .unwrap()
    };
    let cases: Vec<(&str, Change, &str)> = vec![
        (
            "no-key",
            Box::new(|d| {
                d["primitives"][3].as_object_mut().unwrap().remove("arc_length");
            }),
            "key `arc_length` is missing",
        ),
        (
            "int-bool",
            Box::new(|d| d["primitives"][0]["left_turn"] = 1.into()),
            "`left_turn` must be a boolean",
        ),
        (
            "float-index",
            Box::new(|d| d["primitives"][0]["end_angle_index"] = 1.5.into()),
            "must be a non-negative integer",
        ),
        (
            "meta-type",
            Box::new(|d| d["lattice_metadata"]["motion_model"] = 3.into()),
            "`motion_model` must be a string",
        ),
        (
            "count",
            Box::new(|d| d["lattice_metadata"]["number_of_trajectories"] = 7.into()),
            "number_of_trajectories is 7",
        ),
        (
            "unsorted",
            Box::new(|d| {
                let p = d["primitives"].as_array_mut().unwrap();
                let first = p.remove(0);
                p.push(first);
            }),
            "not sorted by start_angle_index",
        ),
        (
            "missing-bin",
            Box::new(|d| {
                d["primitives"].as_array_mut().unwrap().retain(|p| p["start_angle_index"] != 4);
                let n = d["primitives"].as_array().unwrap().len();
                d["lattice_metadata"]["number_of_trajectories"] = n.into();
            }),
            "heading bins without primitives: [4]",
        ),
        (
            "length",
            Box::new(|d| {
                let v = d["primitives"][2]["trajectory_length"].as_f64().unwrap();
                d["primitives"][2]["trajectory_length"] = (3.0 * v).into();
            }),
            "is not nominal speed",
        ),
        (
            "off-grid",
            Box::new(|d| {
                let p = d["primitives"][1]["poses"].as_array_mut().unwrap();
                let last = p.len() - 1;
                p[last][0] = (p[last][0].as_f64().unwrap() + 0.01).into();
            }),
            "is not on a grid cell",
        ),
        (
            "negative-yaw",
            Box::new(|d| d["primitives"][0]["poses"][0][2] = (-0.1).into()),
            "outside [0, 2π)",
        ),
        (
            "sparse",
            Box::new(move |d| {
                let i = long(d);
                let p = d["primitives"][i]["poses"].as_array_mut().unwrap();
                p.drain(0..p.len() - 1);
            }),
            "more than one cell",
        ),
        (
            "fast",
            Box::new(|d| d["lattice_metadata"]["robot"]["rim_speed"] = 0.5.into()),
            "faster than the robot",
        ),
    ];
    for (name, change, want) in cases {
        let (ok, out) = mutated(name, change);
        assert!(!ok, "{name}: passed\n{out}");
        assert!(out.contains(want), "{name}: wanted {want:?} in\n{out}");
    }
}

#[test]
fn bad_lattice_arguments_are_clear_errors() {
    let base = ["lattice", "--wheel-distance", "0.15", "--rim-speed", "1", "-o", "/dev/null"];
    for (extra, want) in [
        (&["--headings", "12"][..], "multiple of 8"),
        (&["--radius", "0.01"][..], "less than one cell"),
        (&["--radius", "5"][..], "at most 30 cells"),
        (&["--grid-resolution", "0"][..], "--grid-resolution must be"),
        (&["--slack", "-1"][..], "--slack must be"),
        (&["--forward", "nan"][..], "forward"),
    ] {
        let mut args = base.to_vec();
        args.extend_from_slice(extra);
        let out = run(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{extra:?}: {err}");
        assert!(
            err.starts_with("error: ") && err.contains(want) && !err.contains("panicked"),
            "{extra:?}: {err}"
        );
    }
    let out = run(&["lattice", "--rim-speed", "1"]);
    assert_eq!(out.status.code(), Some(2));
    let out = run(&["lattice", "--check", "/nonexistent/lattice.json"]);
    assert_eq!(out.status.code(), Some(1));
    let not_json = scratch("not.json");
    std::fs::write(&not_json, "{\"version\": ").unwrap();
    let out = run(&["lattice", "--check", not_json.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("is not JSON"));
}
