//! `table_solve_check [N] [SEED] [TABLE.omt]`: `Table::solve` against `solve`
//! on `N` seeded random goals (default 10^6, seed 0x7AB1_0006) uniform in the
//! disc of the table's extent and in heading, on all cores — the exactness
//! check of docs/MATH.md §10 that is too long for the test suite (which runs
//! 10^4 of them). A goal counts as equal when the times differ by at most
//! 1e-9 of `max(T, 1)` and `Table::solve`'s trajectory, integrated by the
//! testkit's independent integrator, ends within 1e-7 of the goal. Prints
//! the goals that differ, how many went to the full solver, and exits 1 if
//! any differs. The table defaults to the embedded one.
use omnisynth::table::Table;
use omnisynth::{solve_relative, Pose};
use omnisynth_testkit::{angle_diff, integrate, Rng};
use rayon::prelude::*;
use std::f64::consts::PI;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// Goals per progress line.
const REPORT_EVERY: u64 = 100_000;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: u64 = args.first().map_or(1_000_000, |s| s.parse().expect("N"));
    let seed: u64 = args.get(1).map_or(0x7AB1_0006, |s| s.parse().expect("SEED"));
    let loaded;
    let table = match args.get(2) {
        Some(p) => {
            loaded = Table::load(p).expect("table file");
            &loaded
        }
        None => Table::embedded(),
    };
    let r = table.spec().extent;
    let mut rng = Rng(seed);
    let goals: Vec<Pose> = (0..n)
        .map(|_| {
            let (rad, a) = (r * rng.unit().sqrt(), rng.range(-PI, PI));
            Pose::new(rad * a.cos(), rad * a.sin(), rng.range(-PI, PI))
        })
        .collect();
    let _ = solve_relative(&Pose::new(1.0, 1.0, 1.0));
    let (done, full) = (AtomicU64::new(0), AtomicU64::new(0));
    let t0 = Instant::now();
    let bad: Vec<String> = goals
        .par_iter()
        .filter_map(|g| {
            if table.solve_seeded(g).is_none() {
                full.fetch_add(1, Ordering::Relaxed);
            }
            let a = table.solve(&Pose::IDENTITY, g).expect("Table::solve");
            let exact = solve_relative(g).expect("solve").time();
            let (x, y, th) = integrate(a.segments().iter().map(|s| (s.controls(), s.duration())));
            let off = (x - g.x).hypot(y - g.y) + angle_diff(th, g.theta).abs();
            let d = done.fetch_add(1, Ordering::Relaxed) + 1;
            if d % REPORT_EVERY == 0 {
                eprintln!("{d} goals, {:.0} s", t0.elapsed().as_secs_f64());
            }
            ((a.time() - exact).abs() > 1e-9 * exact.max(1.0) || off > 1e-7).then(|| {
                format!(
                    "({:?}, {:?}, {:?}): Table::solve {} vs solve {exact} ({:+.3e}), off by {off:.1e}",
                    g.x,
                    g.y,
                    g.theta,
                    a.time(),
                    a.time() - exact
                )
            })
        })
        .collect();
    for b in &bad {
        println!("DIFF {b}");
    }
    let full = full.load(Ordering::Relaxed);
    println!(
        "{n} goals (seed {seed:#x}, |p| <= {r}): {} differ; full solver on {full} ({:.3}%); {:.0} s",
        bad.len(),
        100.0 * full as f64 / n as f64,
        t0.elapsed().as_secs_f64()
    );
    std::process::exit(i32::from(!bad.is_empty()));
}
