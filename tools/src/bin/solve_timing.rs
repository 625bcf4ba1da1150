//! Developer aid: wall time of the exact solver per goal, and answer dumps
//! for before/after comparisons of solver changes.
//!
//! * `solve_timing goal X Y THETA [REPS]` — the median time of one solve;
//! * `solve_timing worst SET [WORST]` — every goal of SET solved once, the
//!   slowest listed;
//! * `solve_timing dump SET` — one line per goal of SET: the goal, the time
//!   (its exact bits), the family and the segment count.
//!
//! A SET is `grid EXTENT XY_CELLS THETA_CELLS` (a table grid's node goals),
//! `lattice` (x, y multiples of ½ in [−6, 6], θ multiples of π/4 and π/6,
//! where degenerate goals cluster) or `random N SEED` (|p| log-uniform in
//! [1e-6, 11], uniform heading, every tenth heading a multiple of π/12).
use omnisynth::internal::table::grid::GridSpec;
use omnisynth::{solve_relative, Pose};
use omnisynth_testkit::Rng;
use std::f64::consts::PI;
use std::time::Instant;

/// Wall seconds of one solve of `g`, with its time (NaN on error).
fn timed(g: &Pose) -> (f64, f64) {
    let t0 = Instant::now();
    let t = solve_relative(g).map_or(f64::NAN, |t| t.time());
    (t0.elapsed().as_secs_f64(), t)
}

fn arg<T: std::str::FromStr>(a: &[String], k: usize, default: T) -> T {
    a.get(k).and_then(|s| s.parse().ok()).unwrap_or(default)
}

/// The goals of the SET named at `a[0]`, and the number of arguments it took.
fn goals_of(a: &[String]) -> (Vec<(String, Pose)>, usize) {
    match a.first().map(String::as_str) {
        Some("grid") => {
            let spec = GridSpec::new(arg(a, 1, 12.0), arg(a, 2, 24), arg(a, 3, 48)).unwrap();
            let goals =
                (0..spec.node_count()).map(|i| (format!("node {i}"), spec.node_pose(i))).collect();
            (goals, 4)
        }
        Some("lattice") => {
            let mut goals = Vec::new();
            for i in -12..=12 {
                for j in -12..=12 {
                    for (den, n) in [(4.0, 8), (6.0, 12)] {
                        for k in -n / 2..n / 2 {
                            let (x, y, th) = (0.5 * i as f64, 0.5 * j as f64, PI * k as f64 / den);
                            goals.push((format!("lattice π/{den}"), Pose::new(x, y, th)));
                        }
                    }
                }
            }
            (goals, 1)
        }
        Some("random") => {
            let n: usize = arg(a, 1, 20_000);
            let mut rng = Rng::new(arg(a, 2, 21));
            let goals = (0..n)
                .map(|i| {
                    let r = rng.log_uniform(1e-6, 11.0);
                    let b = 2.0 * PI * rng.unit();
                    let th = if i % 10 == 0 {
                        PI / 12.0 * (24.0 * rng.unit() - 12.0).round()
                    } else {
                        PI * (2.0 * rng.unit() - 1.0)
                    };
                    (format!("random {i}"), Pose::new(r * b.cos(), r * b.sin(), th))
                })
                .collect();
            (goals, 3)
        }
        _ => panic!("a goal set is grid E X T, lattice or random N SEED"),
    }
}

/// Solve every goal once and print the `worst` slowest.
fn worst_of(goals: &[(String, Pose)], worst: usize) {
    let t0 = Instant::now();
    let mut rows: Vec<(f64, f64, &str, &Pose)> = goals
        .iter()
        .map(|(name, g)| {
            let (w, t) = timed(g);
            (w, t, name.as_str(), g)
        })
        .collect();
    let total = t0.elapsed().as_secs_f64();
    rows.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut walls: Vec<f64> = rows.iter().map(|r| r.0).collect();
    walls.sort_by(f64::total_cmp);
    println!(
        "{} goals, {total:.3} s in all, median {:.3} ms",
        goals.len(),
        1e3 * walls[walls.len() / 2]
    );
    for (w, t, name, g) in rows.iter().take(worst) {
        println!("{:9.3} ms  T={t:.12}  {name}  ({}, {}, {})", 1e3 * w, g.x, g.y, g.theta);
    }
}

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    match a.first().map(String::as_str) {
        Some("goal") => {
            let g = Pose::new(arg(&a, 1, 4.0), arg(&a, 2, 4.0), arg(&a, 3, -PI / 2.0));
            let reps: usize = arg(&a, 4, 5);
            let mut walls: Vec<f64> = (0..reps).map(|_| timed(&g).0).collect();
            walls.sort_by(f64::total_cmp);
            let tr = solve_relative(&g).unwrap();
            println!(
                "({}, {}, {}): T = {:.15} ({:?}, {} segments), median {:.3} ms of {reps}",
                g.x,
                g.y,
                g.theta,
                tr.time(),
                tr.family(),
                tr.segments().len(),
                1e3 * walls[reps / 2]
            );
        }
        Some("worst") => {
            let (goals, used) = goals_of(&a[1..]);
            worst_of(&goals, arg(&a, 1 + used, 20));
        }
        Some("dump") => {
            for (name, g) in goals_of(&a[1..]).0 {
                match solve_relative(&g) {
                    Ok(t) => println!(
                        "{:e} {:e} {:e} {:016x} {:?} {} {name}",
                        g.x,
                        g.y,
                        g.theta,
                        t.time().to_bits(),
                        t.family(),
                        t.segments().len()
                    ),
                    Err(e) => println!("{:e} {:e} {:e} error {e}", g.x, g.y, g.theta),
                }
            }
        }
        _ => eprintln!("usage: solve_timing goal X Y THETA [REPS] | worst SET [N] | dump SET"),
    }
}
