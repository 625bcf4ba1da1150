//! `omnisynth solve … --json --commands HZ`: velocity commands in base_link,
//! sampled at the rate and at every switch, that integrate back to the goal.

use super::common::run;
use omnisynth_testkit::{angle_diff, integrate_twists};
use serde_json::Value;

fn solved(args: &[&str]) -> Value {
    let out = run(args);
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

fn nums(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn commands_integrate_back_to_the_goal() {
    for (goal, from, forward) in [
        (["0.4", "0.1", "0.5"], ["0", "0", "0"], "0"),
        (["-0.3", "0.25", "-2.5"], ["0.1", "-0.2", "1.0"], "3.14159"),
        (["0.05", "0", "0"], ["0", "0", "0"], "-1.2"),
    ] {
        let mut args =
            vec!["solve", goal[0], goal[1], goal[2], "--from", from[0], from[1], from[2]];
        args.extend(["--wheel-distance", "0.15", "--rim-speed", "1", "--json", "--commands", "50"]);
        args.extend(["--forward", forward, "--wheel-radius", "0.03"]);
        let v = solved(&args);
        let c = &v["commands"];
        assert_eq!(c["rate"], 50.0);
        assert_eq!(c["dt"], 0.02);
        let forward: f64 = forward.parse().unwrap();
        assert_eq!(c["frame"]["forward"], forward);
        let samples = c["samples"].as_array().unwrap();
        let switches = nums(&c["switch_times"]);
        assert_eq!(switches.len(), v["segments"].as_array().unwrap().len() - 1);
        let times: Vec<f64> = samples.iter().map(|s| s["t"].as_f64().unwrap()).collect();
        for s in &switches {
            assert!(times.contains(s), "switch {s} not among {times:?}");
        }
        // The start in base_link: the model heading plus `forward`.
        let start = nums(&v["start"]);
        let mut pose = (start[0], start[1], start[2] + forward);
        for s in samples {
            let tw = nums(&s["twist"]);
            let speeds = nums(&s["wheel_speeds"]);
            let rates = nums(&s["wheel_rates"]);
            for i in 0..3 {
                assert!(
                    speeds[i].abs() <= 1.0 + 1e-12 && (rates[i] * 0.03 - speeds[i]).abs() < 1e-12
                );
            }
            pose =
                integrate_twists(pose, [((tw[0], tw[1], tw[2]), s["duration"].as_f64().unwrap())]);
        }
        let last = samples.last().unwrap();
        assert_eq!(last["segment"], v["segments"].as_array().unwrap().len());
        assert_eq!(nums(&last["twist"]), [0.0, 0.0, 0.0]);
        assert!((last["t"].as_f64().unwrap() - v["time"].as_f64().unwrap()).abs() < 1e-12);
        let end = nums(&v["end"]);
        assert!((pose.0 - end[0]).hypot(pose.1 - end[1]) < 1e-9, "{pose:?} vs {end:?}");
        assert!(angle_diff(pose.2, end[2] + forward).abs() < 1e-9);
    }
}

#[test]
fn commands_flags_are_checked() {
    // No wheel radius: no rates.
    let v = solved(&["solve", "1", "0", "0", "--json", "--commands", "10"]);
    assert!(v["commands"]["samples"][0].get("wheel_rates").is_none());
    assert!(v["commands"]["frame"]["wheel_radius"].is_null());
    for (args, code, want) in [
        (&["solve", "1", "0", "0", "--commands", "10"][..], 2, "--json"),
        (&["solve", "1", "0", "0", "--json", "--commands", "0"][..], 1, "control rate"),
        (&["solve", "1", "0", "0", "--json", "--commands", "nan"][..], 1, "control rate"),
        (
            &["solve", "1", "0", "0", "--json", "--commands", "10", "--wheel-radius", "-1"][..],
            1,
            "wheel radius",
        ),
        (&["solve", "1", "0", "0", "--json", "--forward", "1"][..], 2, "--commands"),
        (&["solve", "1", "0", "0", "--json", "--commands", "1e12"][..], 1, "samples"),
    ] {
        let out = run(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
        assert!(err.starts_with("error: ") && err.contains(want), "{args:?}: {err}");
    }
}
