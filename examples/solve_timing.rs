//! Developer aid: per-solve timing distribution on the bench's goal sets.
use omnisynth::{solve_relative, Pose};
#[path = "../benches/solve.rs"]
#[allow(dead_code)]
mod bench;
fn main() {
    let _ = solve_relative(&Pose::new(1.0, 1.0, 1.0));
    for (name, set) in [("near", bench::goals(11, 1000, 0.0, 8.0)), ("far", bench::goals(12, 1000, 20.0, 100.0))] {
        let mut ts: Vec<f64> = set.iter().map(|g| { let s = std::time::Instant::now(); let _ = solve_relative(g).unwrap(); s.elapsed().as_secs_f64() * 1e6 }).collect();
        ts.sort_by(|a, b| a.total_cmp(b));
        println!("{name}: median {:.1} µs, p90 {:.1}, max {:.1}, mean {:.1}", ts[500], ts[900], ts[999], ts.iter().sum::<f64>() / 1000.0);
    }
}
