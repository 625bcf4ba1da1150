//! The `omnisynth` binary, run as a user would: arguments, stdin, exit status,
//! stdout and stderr. Trajectories printed as JSON are integrated here by an
//! independent closed-form integrator and must reach the goal.

use super::common::{run, run_stdin, stderr, stdout};
use serde_json::Value;
use std::f64::consts::{PI, TAU};
use std::process::Output;

const FAMILIES: [&str; 4] = ["spin", "roll", "shuffle", "tangent"];

/// Non-zero exit, exactly one `error: ...` line on stderr, and no panic.
fn assert_clean_failure(o: &Output, what: &str) -> String {
    let err = stderr(o);
    assert!(!o.status.success(), "{what}: exit status {:?}, stderr {err}", o.status);
    assert!(!err.contains("panicked"), "{what}: panicked: {err}");
    assert!(err.starts_with("error: "), "{what}: stderr {err:?}");
    assert_eq!(err.trim_end().lines().count(), 1, "{what}: stderr not one line: {err:?}");
    err
}

fn json_lines(o: &Output) -> Vec<Value> {
    stdout(o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("bad JSON line {l:?}: {e}")))
        .collect()
}

fn wrap(a: f64) -> f64 {
    let mut d = a.rem_euclid(TAU);
    if d > PI {
        d -= TAU;
    }
    d
}

/// Integrate wheel-speed segments from `start` with the world-frame kinematics
/// ẋ = -(2/3) Σ sin(θ+a_i) v_i, ẏ = (2/3) Σ cos(θ+a_i) v_i, θ̇ = (1/3) Σ v_i:
/// a constant control is a rotation about its instantaneous centre (or a translation).
fn integrate(start: [f64; 3], segs: &[([f64; 3], f64)]) -> [f64; 3] {
    let a = [0.0, 2.0 * PI / 3.0, 4.0 * PI / 3.0];
    let [mut x, mut y, mut th] = start;
    for &(v, h) in segs {
        let omega = (v[0] + v[1] + v[2]) / 3.0;
        let vx = -(2.0 / 3.0) * (0..3).map(|i| (th + a[i]).sin() * v[i]).sum::<f64>();
        let vy = (2.0 / 3.0) * (0..3).map(|i| (th + a[i]).cos() * v[i]).sum::<f64>();
        if omega.abs() < 1e-12 {
            x += vx * h;
            y += vy * h;
        } else {
            let (cx, cy) = (x - vy / omega, y + vx / omega);
            let (s, c) = (omega * h).sin_cos();
            let (dx, dy) = (x - cx, y - cy);
            x = cx + c * dx - s * dy;
            y = cy + s * dx + c * dy;
            th += omega * h;
        }
    }
    [x, y, th]
}

/// serde_json's default float parser may be one ulp off: compare printed numbers loosely.
fn assert_close(a: [f64; 3], b: [f64; 3]) {
    for i in 0..3 {
        assert!((a[i] - b[i]).abs() <= 1e-14 * b[i].abs().max(1.0), "{a:?} != {b:?}");
    }
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn triple(v: &Value) -> [f64; 3] {
    let a = v.as_array().unwrap_or_else(|| panic!("not an array: {v}"));
    assert_eq!(a.len(), 3, "{v}");
    [f(&a[0]), f(&a[1]), f(&a[2])]
}

/// Check one solution object: fields, controls in the cube, durations, time,
/// and that the segments reach `goal` from `start` (scaled by `len` for
/// physical units: durations in seconds are divided by `tscale`).
fn check_solution(v: &Value, start: [f64; 3], goal: [f64; 3], len: f64, tscale: f64) -> f64 {
    assert!(v.get("error").is_none(), "unexpected error object {v}");
    let time = f(&v["time"]);
    assert!(time.is_finite() && time >= 0.0, "time {time}");
    let family = v["family"].as_str().expect("family");
    assert!(FAMILIES.contains(&family), "family {family}");
    let structure = v["structure"].as_str().expect("structure");
    let segs = v["segments"].as_array().expect("segments");
    assert!(!segs.is_empty(), "{v}");
    assert_eq!(structure.len(), segs.len(), "{v}");
    let mut parsed = Vec::new();
    let mut sum = 0.0;
    for s in segs {
        let c = triple(&s["controls"]);
        for ci in c {
            assert!((-1.0 - 1e-12..=1.0 + 1e-12).contains(&ci), "control {ci} out of [-1, 1]");
        }
        let h = f(&s["duration"]);
        assert!(h >= 0.0, "duration {h}");
        sum += h;
        parsed.push((c, h / tscale));
    }
    assert!((sum - time).abs() <= 1e-9 * time.max(1.0), "durations sum {sum} != time {time}");
    let s_model = [start[0] / len, start[1] / len, start[2]];
    let end = integrate(s_model, &parsed);
    let (ex, ey) = (end[0] * len, end[1] * len);
    let pos_err = ((ex - goal[0]).powi(2) + (ey - goal[1]).powi(2)).sqrt() / len;
    let th_err = wrap(end[2] - goal[2]).abs();
    assert!(
        pos_err < 1e-7 && th_err < 1e-7,
        "end ({ex}, {ey}, {}) misses goal {goal:?}: {pos_err:e} / {th_err:e}",
        end[2]
    );
    let printed_end = triple(&v["end"]);
    assert!(
        ((printed_end[0] - goal[0]).hypot(printed_end[1] - goal[1])) / len < 1e-7,
        "printed end {printed_end:?}"
    );
    assert!(wrap(printed_end[2] - goal[2]).abs() < 1e-7, "printed end {printed_end:?}");
    time
}

#[test]
fn single_solve_json_reaches_goal() {
    for goal in [[3.49, -5.91, 1.14], [1.0, 1.732_050_807_568_877_2, 0.0], [0.0, 0.0, 0.3]] {
        let args: Vec<String> = ["solve".to_string()]
            .into_iter()
            .chain(goal.iter().map(|g| g.to_string()))
            .chain(["--json".to_string()])
            .collect();
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = run(&args);
        assert!(o.status.success(), "{goal:?}: {}", stderr(&o));
        let lines = json_lines(&o);
        assert_eq!(lines.len(), 1, "one JSON object");
        let t = check_solution(&lines[0], [0.0; 3], goal, 1.0, 1.0);
        assert!(t > 0.0);
        assert_close(triple(&lines[0]["start"]), [0.0; 3]);
    }
}

#[test]
fn spin_time_is_the_heading() {
    let o = run(&["solve", "0", "0", "0.3", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = &json_lines(&o)[0];
    assert_eq!(v["family"], "spin");
    assert!((f(&v["time"]) - 0.3).abs() < 1e-12);
    let o = run(&["solve", "0", "0", "-2", "--json"]);
    let v = &json_lines(&o)[0];
    assert!((f(&v["time"]) - 2.0).abs() < 1e-12);
    check_solution(v, [0.0; 3], [0.0, 0.0, -2.0], 1.0, 1.0);
}

#[test]
fn human_output_lists_time_family_structure_segments() {
    let o = run(&["solve", "3.49", "-5.91", "1.14"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    for key in ["time", "family", "structure", "segments"] {
        assert!(out.lines().any(|l| l.starts_with(key)), "no {key} line in\n{out}");
    }
    assert!(FAMILIES.iter().any(|fam| out.contains(fam)), "{out}");
    // The JSON run on the same goal has as many segments as the report has segment rows.
    let n = json_lines(&run(&["solve", "3.49", "-5.91", "1.14", "--json"]))[0]["segments"]
        .as_array()
        .unwrap()
        .len();
    let rows = out
        .lines()
        .filter(|l| l.split_whitespace().next().is_some_and(|w| w.parse::<usize>().is_ok()))
        .count();
    assert_eq!(rows, n, "{out}");
}

#[test]
fn negative_positionals_parse() {
    let o = run(&["solve", "-1", "-2", "-0.5", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = &json_lines(&o)[0];
    assert_close(triple(&v["goal"]), [-1.0, -2.0, -0.5]);
    check_solution(v, [0.0; 3], [-1.0, -2.0, -0.5], 1.0, 1.0);
    // --json before the positionals, and exponent notation.
    let o = run(&["solve", "--json", "-1e0", "-2", "-5e-1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_close(triple(&json_lines(&o)[0]["goal"]), [-1.0, -2.0, -0.5]);
}

/// `start ∘ g`: the world pose reached by the relative motion `g` from `start`.
fn compose(start: [f64; 3], g: [f64; 3]) -> [f64; 3] {
    let (s, c) = start[2].sin_cos();
    [start[0] + c * g[0] - s * g[1], start[1] + s * g[0] + c * g[1], start[2] + g[2]]
}

fn solve_json(args: &[String]) -> Value {
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = run(&args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    let lines = json_lines(&o);
    assert_eq!(lines.len(), 1);
    lines.into_iter().next().unwrap()
}

fn strs(parts: &[&dyn std::fmt::Display]) -> Vec<String> {
    parts.iter().map(|p| p.to_string()).collect()
}

#[test]
fn from_sets_the_start() {
    // Goals given in the world frame as `start ∘ g` for goals g with tangent optima:
    // the time equals the time from the origin to g (left invariance).
    let start = [-1.0, 2.0, -0.5];
    for g in GOOD {
        let goal = compose(start, g);
        let v = solve_json(&strs(&[
            &"solve", &goal[0], &goal[1], &goal[2], &"--from", &start[0], &start[1], &start[2],
            &"--json",
        ]));
        assert_close(triple(&v["start"]), start);
        let t = check_solution(&v, start, goal, 1.0, 1.0);
        let t0 = f(&solve_json(&strs(&[&"solve", &g[0], &g[1], &g[2], &"--json"]))["time"]);
        assert!((t - t0).abs() <= 1e-9 * t0.max(1.0), "{g:?}: {t} from start vs {t0} from origin");
    }
    // Same position: a pure spin of the heading difference.
    let v =
        solve_json(&strs(&[&"solve", &0.5, &0.5, &1.2, &"--from", &0.5, &0.5, &0.2, &"--json"]));
    assert_eq!(v["family"], "spin");
    // The relative position is only zero up to rounding here.
    assert!((f(&v["time"]) - 1.0).abs() < 1e-9);
}

const GOOD: [[f64; 3]; 3] =
    [[3.49, -5.91, 1.14], [0.0, 0.0, 0.3], [1.0, 1.732_050_807_568_877_2, 0.0]];

#[test]
fn batch_from_file_with_header() {
    let dir = std::env::temp_dir().join(format!("omnisynth-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("goals.csv");
    std::fs::write(
        &path,
        "x,y,theta\n3.49,-5.91,1.14\n\n# a comment\n0, 0, 0.3\r\n1,1.7320508075688772,0\n",
    )
    .unwrap();
    let o = run(&["solve", "--batch", path.to_str().unwrap()]);
    std::fs::remove_dir_all(&dir).ok();
    assert!(o.status.success(), "{}", stderr(&o));
    let lines = json_lines(&o);
    assert_eq!(lines.len(), 3);
    for (v, g) in lines.iter().zip(GOOD) {
        check_solution(v, [0.0; 3], g, 1.0, 1.0);
        assert_close(triple(&v["goal"]), g);
    }
    assert_eq!(lines[1]["family"], "spin");
    assert_eq!(lines.iter().map(|v| v["line"].as_u64().unwrap()).collect::<Vec<_>>(), [2, 5, 6]);
}

#[test]
fn batch_from_stdin_in_order() {
    let mut input = String::from("x,y,theta\n");
    let mut goals = Vec::new();
    // Enough lines to exercise the parallel path; spins have known times.
    for k in 0..200 {
        let th = -3.0 + 6.0 * k as f64 / 199.0;
        goals.push([0.0, 0.0, th]);
        input.push_str(&format!("0,0,{th}\n"));
        if k % 50 == 0 {
            let g = GOOD[k / 50 % 3];
            goals.push(g);
            input.push_str(&format!("{},{},{}\n", g[0], g[1], g[2]));
        }
    }
    let o = run_stdin(&["solve", "--batch", "-"], &input);
    assert!(o.status.success(), "{}", stderr(&o));
    let lines = json_lines(&o);
    assert_eq!(lines.len(), goals.len());
    for (v, g) in lines.iter().zip(&goals) {
        assert_close(triple(&v["goal"]), *g);
        let t = check_solution(v, [0.0; 3], *g, 1.0, 1.0);
        if g[0] == 0.0 && g[1] == 0.0 {
            assert!((t - g[2].abs()).abs() < 1e-12, "spin {g:?} time {t}");
        }
    }
}

#[test]
fn batch_bad_lines_give_error_objects_in_order() {
    let input = "x,y,theta\n\
                 3.49,-5.91,1.14\n\
                 garbage\n\
                 NaN,0,0\n\
                 0,inf,0\n\
                 \n\
                 ,,\n\
                 1,2\n\
                 0,0,0.3\n\
                 1,,2\n\
                 1,1.7320508075688772,0\n";
    let o = run_stdin(&["solve", "--batch", "-"], input);
    assert_eq!(o.status.code(), Some(2), "stderr {}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"));
    let lines = json_lines(&o);
    assert_eq!(lines.len(), 9, "{}", stdout(&o));
    let expect_error_at = [(1, 3), (2, 4), (3, 5), (4, 7), (5, 8), (7, 10)];
    for (i, n) in expect_error_at {
        let e = lines[i]["error"]
            .as_str()
            .unwrap_or_else(|| panic!("line {n}: expected an error, got {}", lines[i]));
        assert!(e.starts_with(&format!("line {n}: ")), "{e}");
        assert!(lines[i].get("time").is_none());
    }
    check_solution(&lines[0], [0.0; 3], GOOD[0], 1.0, 1.0);
    check_solution(&lines[6], [0.0; 3], GOOD[1], 1.0, 1.0);
    check_solution(&lines[8], [0.0; 3], GOOD[2], 1.0, 1.0);
    assert!(lines[2]["error"].as_str().unwrap().contains("finite"), "{}", lines[2]);
    assert!(lines[3]["error"].as_str().unwrap().contains("finite"), "{}", lines[3]);
}

#[test]
fn batch_applies_from() {
    let start = [0.5, -1.0, 2.0];
    let mut input = String::new();
    let mut goals = Vec::new();
    for g in GOOD.into_iter().chain([[0.0, 0.0, 0.5]]) {
        let goal = compose(start, g);
        input.push_str(&format!("{},{},{}\n", goal[0], goal[1], goal[2]));
        goals.push(goal);
    }
    let o = run_stdin(&["solve", "--from", "0.5", "-1", "2", "--batch", "-"], &input);
    assert!(o.status.success(), "{}", stderr(&o));
    let lines = json_lines(&o);
    assert_eq!(lines.len(), goals.len());
    for (v, goal) in lines.iter().zip(&goals) {
        assert_close(triple(&v["start"]), start);
        check_solution(v, start, *goal, 1.0, 1.0);
    }
    assert!((f(&lines[3]["time"]) - 0.5).abs() < 1e-9);
}

#[test]
fn missing_batch_file_fails_cleanly() {
    let o = run(&["solve", "--batch", "/nonexistent/omnisynth/goals.csv"]);
    let err = assert_clean_failure(&o, "missing batch file");
    assert!(err.contains("goals.csv"), "{err}");
    assert!(o.stdout.is_empty());
    let o = run(&["solve", "--batch", "/"]);
    assert_clean_failure(&o, "directory as batch file");
}

#[test]
fn non_finite_positionals_fail_cleanly() {
    for args in [
        ["solve", "NaN", "0", "0"],
        ["solve", "0", "nan", "0"],
        ["solve", "0", "0", "inf"],
        ["solve", "-inf", "0", "0"],
        ["solve", "1e400", "0", "0"],
    ] {
        let o = run(&args);
        let err = assert_clean_failure(&o, &format!("{args:?}"));
        assert!(err.contains("finite"), "{args:?}: {err}");
    }
    let o = run(&["solve", "0", "0", "0", "--from", "0", "nan", "0"]);
    assert_clean_failure(&o, "NaN start");
}

#[test]
fn usage_errors_fail_cleanly() {
    for args in [
        vec!["solve", "abc", "0", "0"],
        vec!["solve", "1", "2"],
        vec!["solve", "1", "2", "3", "4"],
        vec!["solve", "1", "2", "3", "--from", "1", "2"],
        vec!["solve", "1", "2", "3", "--wheel-distance", "0.2"],
        vec!["solve", "1", "2", "3", "--batch", "-"],
        vec!["frobnicate"],
    ] {
        let o = run(&args);
        assert_clean_failure(&o, &format!("{args:?}"));
    }
}

#[test]
fn bad_robot_parameters_fail_cleanly() {
    for (l, v) in [("0", "0.5"), ("-0.2", "0.5"), ("0.2", "nan"), ("inf", "1")] {
        let o = run(&["solve", "1", "0", "0", "--wheel-distance", l, "--rim-speed", v]);
        let err = assert_clean_failure(&o, &format!("L={l} V={v}"));
        assert!(err.contains("wheel distance") || err.contains("rim speed"), "{err}");
    }
}

#[test]
fn huge_goals_do_not_panic() {
    for x in ["1e300", "-1e300", "1.7976931348623157e308"] {
        let o = run(&["solve", x, "1e300", "0", "--json"]);
        let err = stderr(&o);
        assert!(!err.contains("panicked"), "{x}: {err}");
        if o.status.success() {
            let v = &json_lines(&o)[0];
            assert!(f(&v["time"]).is_finite());
        } else {
            assert_clean_failure(&o, x);
        }
    }
}

#[test]
fn physical_units_scale_time() {
    let (l, v) = (0.2, 0.5);
    for g in GOOD {
        let model =
            run(&["solve", &g[0].to_string(), &g[1].to_string(), &g[2].to_string(), "--json"]);
        assert!(model.status.success(), "{}", stderr(&model));
        let tm = f(&json_lines(&model)[0]["time"]);
        let (px, py) = (g[0] * l, g[1] * l);
        let phys = run(&[
            "solve",
            &px.to_string(),
            &py.to_string(),
            &g[2].to_string(),
            "--wheel-distance",
            "0.2",
            "--rim-speed",
            "0.5",
            "--json",
        ]);
        assert!(phys.status.success(), "{}", stderr(&phys));
        let pv = &json_lines(&phys)[0];
        let tp = check_solution(pv, [0.0; 3], [px, py, g[2]], l, l / v);
        assert!(
            (tp - 0.4 * tm).abs() <= 1e-9 * tm.max(1.0),
            "goal {g:?}: physical {tp} vs 0.4 x model {tm}"
        );
        assert_eq!(pv["units"], "SI");
    }
    // Batch and --from in metres too.
    let o = run_stdin(
        &[
            "solve",
            "--wheel-distance",
            "0.2",
            "--rim-speed",
            "0.5",
            "--from",
            "0.1",
            "0.1",
            "0",
            "--batch",
            "-",
        ],
        "0.1,0.1,1\n",
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v = &json_lines(&o)[0];
    assert!((f(&v["time"]) - 0.4).abs() < 1e-12, "{v}");
    check_solution(v, [0.1, 0.1, 0.0], [0.1, 0.1, 1.0], l, v_f(v));
}

fn v_f(v: &Value) -> f64 {
    let r = &v["robot"];
    f(&r["wheel_distance"]) / f(&r["rim_speed"])
}

#[test]
fn help_texts_explain_the_conventions() {
    let o = run(&["--help"]);
    assert!(o.status.success());
    let h = stdout(&o);
    for word in ["omniwheel", "solve", "wheel 1", "radians"] {
        assert!(h.contains(word), "--help lacks {word:?}:\n{h}");
    }
    let o = run(&["solve", "--help"]);
    assert!(o.status.success());
    let h = stdout(&o);
    for word in
        ["--from", "--batch", "--json", "--wheel-distance", "--rim-speed", "metres", "THETA"]
    {
        assert!(h.contains(word), "solve --help lacks {word:?}:\n{h}");
    }
    let o = run(&[]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("Usage"));
}

#[test]
fn identity_goal_is_no_motion() {
    let o = run(&["solve", "0", "0", "0"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("time       0\n"), "{text}");
    // No motion is a spin of duration 0, named as the library, Python and C name it.
    assert!(text.contains("family     spin (of duration 0"), "{text}");
    assert!(!text.contains("-0.0"), "{text}");
    assert!(!text.contains("structure"), "no empty structure line: {text}");
    let v = solve_json(&strs(&[&"solve", &0, &0, &0, &"--json"]));
    assert_eq!(f(&v["time"]), 0.0);
    assert_eq!(v["family"], "spin");
    assert_eq!(v["structure"], "");
    assert_eq!(v["segments"].as_array().map(Vec::len), Some(0));
}

#[test]
fn tiny_goals_solve_and_batch_keeps_order() {
    // Tiny goals (issue 13) among ordinary and bad lines: every answer in
    // input order, errors per line, each trajectory reaching its goal.
    let goals: [[f64; 3]; 5] = [
        [1e-9, 0.0, 0.0],
        [1.0, 2.0, 0.5],
        [-4.189e-4, 1.034e-4, 0.0],
        [3e-7, 1e-7, -2e-7],
        [0.0, 1e-6, 0.0],
    ];
    let mut input = String::from("x,y,theta\n");
    for (k, g) in goals.iter().enumerate() {
        input.push_str(&format!("{:e},{:e},{:e}\n", g[0], g[1], g[2]));
        if k == 1 {
            input.push_str("nan,0,0\n");
        }
    }
    let o = run_stdin(&["solve", "--batch", "-"], &input);
    let lines = json_lines(&o);
    assert_eq!(lines.len(), goals.len() + 1);
    let mut k = 0;
    for (i, v) in lines.iter().enumerate() {
        assert_eq!(v["line"].as_u64(), Some(i as u64 + 2), "{v}");
        if i == 2 {
            assert!(v["error"].as_str().unwrap().contains("not a finite"), "{v}");
            continue;
        }
        let g = goals[k];
        k += 1;
        let segs: Vec<([f64; 3], f64)> = v["segments"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| (triple(&s["controls"]), f(&s["duration"])))
            .collect();
        let end = integrate([0.0, 0.0, 0.0], &segs);
        let size = g[0].hypot(g[1]).max(g[2].abs());
        let miss = (end[0] - g[0]).hypot(end[1] - g[1]).max(wrap(end[2] - g[2]).abs());
        // This integrator turns about instantaneous centres 4 away: its
        // precision is absolute, hence the 1e-14.
        assert!(miss <= 1e-6 * size + 1e-14, "goal {g:?}: end {end:?}");
    }
    assert_eq!(o.status.code(), Some(2), "a bad line makes the exit status 2");
}

/// `solve --layout` answers the library's `solve_with` time, in model units
/// and scaled by `L/V` in physical units, with one speed per wheel; a bad
/// layout is a one-line error.
#[test]
fn solve_with_a_layout_in_model_and_physical_units() {
    let goal = [1.2, -0.7, 2.0];
    for (spec, layout) in [
        ("xdrive", omnisynth::Layout::xdrive()),
        ("mecanum:0.5,0.4", omnisynth::Layout::mecanum(0.5, 0.4).unwrap()),
    ] {
        let want = omnisynth::solve_with(
            &layout,
            &omnisynth::Pose::IDENTITY,
            &omnisynth::Pose::new(goal[0], goal[1], goal[2]),
        )
        .unwrap()
        .time();
        let o = run(&["solve", "--layout", spec, "1.2", "-0.7", "2", "--json"]);
        assert!(o.status.success(), "{spec}: {}", stderr(&o));
        let v = &json_lines(&o)[0];
        assert!((f(&v["time"]) - want).abs() <= 1e-12 * want, "{spec}: {v}");
        let wheels = v["segments"][0]["wheels"].as_array().map_or(0, Vec::len);
        assert_eq!(wheels, 4, "{spec}: {v}");
        let (l, s) = (0.25, 2.0);
        let o = run(&[
            "solve",
            "--layout",
            spec,
            "--wheel-distance",
            "0.25",
            "--rim-speed",
            "2",
            "0.3",
            "-0.175",
            "2",
            "--json",
        ]);
        assert!(o.status.success(), "{spec}: {}", stderr(&o));
        let t = f(&json_lines(&o)[0]["time"]);
        assert!((t - l / s * want).abs() <= 1e-12 * t, "{spec}: {t} vs {}", l / s * want);
    }
    let o = run(&["solve", "--layout", "mecanum:0.5", "1", "1", "1"]);
    assert!(!o.status.success());
    let err = stderr(&o);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}
