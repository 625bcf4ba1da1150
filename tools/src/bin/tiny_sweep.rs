//! Developer aid: per-scale figures for goals near the start (issue 13):
//! solved, worst relative endpoint error, median and max time per goal.
//!
//! `cargo run --release -p omnisynth-tools --bin tiny_sweep -- [PER_KIND] [TIMEOUT_S] [EXPONENT]`
//!
//! Goals per scale s in 1e-12 … 1: random directions with heading 0, heading
//! tiny (|θ| ≤ s) and heading random; pure rotations; positions on the
//! symmetry axes (polar angle k·30°) with heading 0 and ±s. A goal that runs
//! past TIMEOUT_S seconds ends the scale (reported as a timeout).
use omnisynth::{solve_relative, Pose};
use omnisynth_testkit::Rng;
use std::sync::mpsc;
use std::time::{Duration, Instant};

fn goals(s: f64, per_kind: usize, seed: u64) -> Vec<Pose> {
    let mut rng = Rng(seed);
    let mut out = Vec::new();
    let pi = std::f64::consts::PI;
    for _ in 0..per_kind {
        let a = std::f64::consts::TAU * rng.unit();
        let (c, sn) = (s * a.cos(), s * a.sin());
        out.push(Pose::new(c, sn, 0.0));
        out.push(Pose::new(c, sn, s * (2.0 * rng.unit() - 1.0)));
        out.push(Pose::new(c, sn, pi * (2.0 * rng.unit() - 1.0)));
    }
    out.push(Pose::new(0.0, 0.0, s));
    out.push(Pose::new(0.0, 0.0, -s));
    for k in 0..12 {
        let a = k as f64 * pi / 6.0;
        let (c, sn) = (s * a.cos(), s * a.sin());
        out.push(Pose::new(c, sn, 0.0));
        out.push(Pose::new(c, sn, s));
        out.push(Pose::new(c, sn, -s));
    }
    out
}

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let per_kind: usize = a.first().map_or(8, |s| s.parse().unwrap());
    let timeout: f64 = a.get(1).map_or(5.0, |s| s.parse().unwrap());
    // Optional: one decade exponent only (e.g. `9` for 1e-9).
    let only: Option<i32> = a.get(2).map(|s| s.parse().unwrap());
    // Build the atlas outside the timings.
    let _ = solve_relative(&Pose::new(1.0, 1.0, 1.0));
    println!("scale    goals  solved  worst_rel_end   median_ms  max_ms");
    for e in (0..=12).rev().filter(|e| only.is_none_or(|o| o == *e)) {
        let s = 10f64.powi(-e);
        let set = goals(s, per_kind, 0x71E7 + e as u64);
        let n = set.len();
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            for g in set {
                let t0 = Instant::now();
                let r = solve_relative(&g);
                let ms = t0.elapsed().as_secs_f64() * 1e3;
                let err = r.as_ref().ok().map(|t| {
                    let e = t.end_pose_from_identity();
                    let size = g.x.hypot(g.y).max(g.theta.abs());
                    e.distance(&g) / size
                });
                if std::env::var_os("VERBOSE").is_some() && !err.is_some_and(|e| e <= 1e-9) {
                    let what = match &r {
                        Ok(t) => format!("{} {} err {err:?}", t.time(), t.structure()),
                        Err(e) => e.to_string(),
                    };
                    eprintln!("  Pose::new({:e}, {:e}, {:e}): {what}", g.x, g.y, g.theta);
                }
                if tx.send((err, ms)).is_err() {
                    return;
                }
            }
        });
        let mut solved = 0;
        let mut worst: f64 = 0.0;
        let mut times = Vec::new();
        let mut timed_out = false;
        for _ in 0..n {
            match rx.recv_timeout(Duration::from_secs_f64(timeout)) {
                Ok((err, ms)) => {
                    times.push(ms);
                    if let Some(err) = err {
                        solved += 1;
                        worst = worst.max(err);
                    }
                }
                Err(_) => {
                    timed_out = true;
                    break;
                }
            }
        }
        times.sort_by(|a, b| a.total_cmp(b));
        let med = times.get(times.len() / 2).copied().unwrap_or(f64::NAN);
        let max = times.last().copied().unwrap_or(f64::NAN);
        println!(
            "1e-{e:<4}  {n:>5}  {solved:>6}  {worst:>13.2e}  {med:>10.3}  {max:>7.1}{}",
            if timed_out {
                format!("  (stopped: a goal ran past {timeout} s after {} goals)", times.len())
            } else {
                String::new()
            }
        );
        if timed_out {
            // The stalled solve keeps a core busy: later scales would be timed unfairly.
            println!("(remaining scales skipped)");
            std::process::exit(0);
        }
    }
}
