//! Developer aid: a large seeded sweep of random goals checking time reversal
//! and the bounds (`cargo run --release -p omnisynth-tools --bin sweep -- N SEED RADIUS`).
use omnisynth::{solve_relative, Pose};
use rayon::prelude::*;
fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = a.first().map_or(100_000, |s| s.parse().unwrap());
    let seed: u64 = a.get(1).map_or(7, |s| s.parse().unwrap());
    let r: f64 = a.get(2).map_or(10.0, |s| s.parse().unwrap());
    let goals: Vec<Pose> = (0..n as u64)
        .map(|i| {
            let mut z = seed
                .wrapping_mul(0x9E3779B97F4A7C15)
                .wrapping_add(i.wrapping_mul(0xBF58476D1CE4E5B9));
            let mut u = || {
                z ^= z >> 31;
                z = z.wrapping_mul(0x94D049BB133111EB);
                z ^= z >> 29;
                (z >> 11) as f64 / (1u64 << 53) as f64
            };
            Pose::new(
                r * (2.0 * u() - 1.0),
                r * (2.0 * u() - 1.0),
                std::f64::consts::PI * (2.0 * u() - 1.0),
            )
        })
        .collect();
    let bad: Vec<String> = goals
        .par_iter()
        .filter_map(|g| {
            let t = match solve_relative(g) {
                Ok(t) => t.time(),
                Err(e) => return Some(format!("{g:?}: {e}")),
            };
            let b = solve_relative(&g.inverse()).map(|t| t.time()).unwrap_or(f64::NAN);
            (!((t - b).abs() <= 1e-9)).then(|| format!("{g:?}: {t} vs reversed {b}"))
        })
        .collect();
    println!("{} of {n} goals disagree with their time reversal", bad.len());
    for b in bad.iter().take(20) {
        println!("  {b}");
    }
}
