//! Developer aid: seeded goals for one wheel layout (docs/MATH.md §11), each
//! solved with its certificate gap, time and segments; prints the
//! uncertified answers and a summary.
//!
//! `cargo run --release -p omnisynth-tools --bin layout_sweep -- SPEC [N] [KIND] [SEED]`
//!
//! `SPEC`: `xdrive`, `mecanum:A,B`, `omni:DEG,...`; `KIND`: `random`
//! (scales 1e-4 … 8, as the integration test), `spin` (`|p|` log-uniform in
//! `[1e-12, 1]`, `|p| < |θ|/2`), `plane` (`log10|p| ∈ [−12, 6]`, any heading),
//! `near` (`|p|` log-uniform in `[1e-3, 1]`, any heading) and `far` (`|p|`
//! uniform in `[2, 10]`, any heading): the solve-time figures. With
//! `OMNISYNTH_SWEEP_DUMP=FILE` every goal's time (`x y θ T`, full
//! precision) goes to `FILE`, to compare two builds' answers. With
//! `OMNISYNTH_SWEEP_REPEAT=K` each goal is solved `K` times and its least
//! time kept (timings on a loaded machine).
use omnisynth::{solve_with, Layout, Pose};
use omnisynth_testkit::Rng;
use std::time::Instant;

fn layout(spec: &str) -> Layout {
    if spec == "xdrive" {
        return Layout::xdrive();
    }
    let (kind, args) = spec.split_once(':').expect("SPEC like omni:60,135,225,300");
    let v: Vec<f64> = args.split(',').map(|s| s.parse().expect("number")).collect();
    match kind {
        "mecanum" => Layout::mecanum(v[0], v[1]).unwrap(),
        "omni" => Layout::omni(&v).unwrap(),
        other => panic!("unknown layout kind {other}"),
    }
}

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let l = layout(a.first().map_or("omni:60,135,225,300", String::as_str));
    let n: usize = a.get(1).map_or(200, |s| s.parse().unwrap());
    let kind = a.get(2).map_or("random", String::as_str);
    let seed: u64 = a.get(3).and_then(|s| s.parse().ok()).unwrap_or(1);
    if kind == "info" {
        for (i, v) in l.vertices().iter().enumerate() {
            let nb: Vec<usize> = l
                .edges()
                .iter()
                .filter_map(|e| {
                    if e[0] == i {
                        Some(e[1])
                    } else if e[1] == i {
                        Some(e[0])
                    } else {
                        None
                    }
                })
                .collect();
            println!("v{i} {v:?} speed {:.4} nbrs {nb:?}", v[0].hypot(v[1]));
        }
        for t in l.translations() {
            println!("translation {:?} |u| {:.4} ends {:?}", t.u, t.u[0].hypot(t.u[1]), t.ends);
        }
        return;
    }
    if kind == "goal" {
        let v: Vec<f64> = a[3].split(',').map(|s| s.parse().unwrap()).collect();
        let g = Pose::new(v[0], v[1], v[2]);
        let t = solve_with(&l, &Pose::IDENTITY, &g).unwrap();
        let c = l.certificate(&t);
        println!("T = {:.15} {:?} line {:?}", t.time(), c, t.line());
        for s in t.segments() {
            let w = s.twist();
            println!("  ({:.6},{:.6},{:.6}) x {:.15e}", w.ux, w.uy, w.omega, s.duration());
        }
        return;
    }
    if kind == "words" {
        use omnisynth::internal::solver::layouts::{certificate, near_spin, segment, word};
        let v: Vec<f64> = a[3].split(',').map(|s| s.parse().unwrap()).collect();
        let g = Pose::new(v[0], v[1], v[2]);
        for (tw, t0) in near_spin::words(&l, &g) {
            let fmt = |t: &[f64]| {
                tw.iter()
                    .zip(t)
                    .map(|(w, d)| format!("({:.3},{:.3},{:.3})x{d:.4e}", w.ux, w.uy, w.omega))
                    .collect::<Vec<_>>()
                    .join(" ")
            };
            println!("word {}", fmt(&t0));
            match word::solve_extremal(&tw, &t0, &g) {
                Some(t) => {
                    let segs: Vec<_> =
                        tw.iter().zip(&t).map(|(w, &d)| segment(&l, *w, d)).collect();
                    let c = certificate(&l, &segs);
                    println!("   T = {:.15} gap {:.2e} {}", t.iter().sum::<f64>(), c.gap, fmt(&t));
                }
                None => println!("   no solution"),
            }
        }
        return;
    }
    if kind == "brute" {
        use omnisynth::internal::solver::layouts::{certificate, segment, word};
        use omnisynth::Twist;
        let v: Vec<f64> = a[3].split(',').map(|s| s.parse().unwrap()).collect();
        let maxlen: usize = a.get(4).map_or(4, |s| s.parse().unwrap());
        let g = Pose::new(v[0], v[1], v[2]);
        let mut ctl: Vec<Twist> =
            l.vertices().iter().map(|q| Twist { ux: q[0], uy: q[1], omega: q[2] }).collect();
        ctl.extend(l.translations().iter().map(|t| Twist { ux: t.u[0], uy: t.u[1], omega: 0.0 }));
        let on = |t: &Twist, m: &[f64; 3]| m[0] * t.ux + m[1] * t.uy + m[2] * t.omega;
        let adj = |a: &Twist, b: &Twist| {
            l.rows_of_m().iter().any(|m| {
                let (x, y) = (on(a, m), on(b, m));
                ((x - 1.0).abs() < 1e-9 && (y - 1.0).abs() < 1e-9)
                    || ((x + 1.0).abs() < 1e-9 && (y + 1.0).abs() < 1e-9)
            })
        };
        let mut words: Vec<Vec<usize>> = (0..ctl.len()).map(|i| vec![i]).collect();
        let mut all = words.clone();
        for _ in 1..maxlen {
            let mut next = Vec::new();
            for w in &words {
                let last = *w.last().unwrap();
                for j in 0..ctl.len() {
                    if j != last && adj(&ctl[last], &ctl[j]) {
                        let mut n = w.clone();
                        n.push(j);
                        next.push(n);
                    }
                }
            }
            all.extend(next.iter().cloned());
            words = next;
        }
        println!("{} words", all.len());
        let size = g.x.hypot(g.y) + g.theta.abs();
        let mut best: Vec<(f64, f64, String)> = Vec::new();
        let mut rng = Rng::new(99);
        for w in &all {
            let tw: Vec<Twist> = w.iter().map(|&i| ctl[i]).collect();
            for _ in 0..6 {
                let t0: Vec<f64> = tw.iter().map(|_| size * rng.unit() / tw.len() as f64).collect();
                if let Some(t) = word::solve_extremal(&tw, &t0, &g) {
                    let segs: Vec<_> = tw
                        .iter()
                        .zip(&t)
                        .filter(|q| *q.1 > 0.0)
                        .map(|(w, &d)| segment(&l, *w, d))
                        .collect();
                    let mut e = Pose::IDENTITY;
                    for s in &segs {
                        e = e.compose(&s.twist().exp(s.duration()));
                    }
                    if e.distance(&g) > 1e-9 {
                        continue;
                    }
                    let c = certificate(&l, &segs);
                    let desc: Vec<String> = segs
                        .iter()
                        .map(|s| {
                            let q = s.twist();
                            format!("({:.3},{:.3},{:.3})x{:.4e}", q.ux, q.uy, q.omega, s.duration())
                        })
                        .collect();
                    best.push((t.iter().sum(), c.gap, desc.join(" ")));
                }
            }
        }
        best.sort_by(|a, b| a.0.total_cmp(&b.0));
        best.dedup_by(|a, b| (a.0 - b.0).abs() < 1e-12);
        for b in best.iter().take(12) {
            println!("T = {:.12} gap {:.1e} {}", b.0, b.1, b.2);
        }
        return;
    }
    let mut rng = Rng::new(seed);
    let repeat: usize = std::env::var("OMNISYNTH_SWEEP_REPEAT")
        .ok()
        .map_or(1, |s| s.parse().expect("OMNISYNTH_SWEEP_REPEAT: a count"))
        .max(1);
    let _ = solve_with(&l, &Pose::IDENTITY, &Pose::new(1.0, 1.0, 1.0));
    let (mut bad, mut times) = (0, Vec::new());
    let mut dump = std::env::var_os("OMNISYNTH_SWEEP_DUMP").map(|path| (String::new(), path));
    for _ in 0..n {
        let g = match kind {
            "spin" => {
                let th = rng.heading();
                let r = rng.log_uniform(1e-12, 1.0).min(0.5 * th.abs());
                let b = rng.heading();
                Pose::new(r * b.cos(), r * b.sin(), th)
            }
            "near" => {
                let r = rng.log_uniform(1e-3, 1.0);
                let b = rng.heading();
                Pose::new(r * b.cos(), r * b.sin(), rng.heading())
            }
            "far" => {
                let r = rng.range(2.0, 10.0);
                let b = rng.heading();
                Pose::new(r * b.cos(), r * b.sin(), rng.heading())
            }
            "plane" => {
                let r = 10f64.powf(rng.range(-12.0, 6.0));
                let b = rng.heading();
                Pose::new(r * b.cos(), r * b.sin(), rng.heading())
            }
            _ => {
                let r = rng.log_uniform(1e-4, 8.0);
                let b = rng.range(0.0, std::f64::consts::TAU);
                let th = rng.heading() * r.min(1.0).max(rng.unit());
                Pose::new(r * b.cos(), r * b.sin(), th)
            }
        };
        let t0 = Instant::now();
        let t = solve_with(&l, &Pose::IDENTITY, &g);
        let mut us = t0.elapsed().as_secs_f64() * 1e6;
        for _ in 1..repeat {
            let t0 = Instant::now();
            let _ = solve_with(&l, &Pose::IDENTITY, &g);
            us = us.min(t0.elapsed().as_secs_f64() * 1e6);
        }
        times.push(us);
        let t = match t {
            Ok(t) => t,
            Err(e) => {
                bad += 1;
                println!("FAIL Pose::new({:e}, {:e}, {:e}): {e}", g.x, g.y, g.theta);
                continue;
            }
        };
        if let Some((d, _)) = dump.as_mut() {
            d.push_str(&format!("{:e} {:e} {:e} {:e}\n", g.x, g.y, g.theta, t.time()));
        }
        let gap = l.certificate(&t).gap;
        if !(gap < 1e-6) {
            bad += 1;
            let segs: Vec<String> = t
                .segments()
                .iter()
                .map(|s| {
                    let w = s.twist();
                    format!("({:.4},{:.4},{:.4})x{:.3e}", w.ux, w.uy, w.omega, s.duration())
                })
                .collect();
            println!(
                "UNCERT Pose::new({:e}, {:e}, {:e}) |p|={:.2e} T={:.12} gap={gap:.1e} {}",
                g.x,
                g.y,
                g.theta,
                g.x.hypot(g.y),
                t.time(),
                segs.join(" ")
            );
        }
    }
    if let Some((d, path)) = dump {
        std::fs::write(path, d).expect("write the dump");
    }
    times.sort_by(f64::total_cmp);
    println!(
        "{n} goals ({kind}): {bad} uncertified or failed; solve median {:.1} µs, p99 {:.1} µs, max {:.1} µs",
        times[n / 2],
        times[n * 99 / 100],
        times[n - 1]
    );
}
