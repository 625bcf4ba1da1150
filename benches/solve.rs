//! Criterion bench: median time per exact solve on fixed seeded goal sets,
//! 1,000 goals with |p| ≤ 8 and 1,000 with |p| in [20, 100], and a scale
//! sweep of goals near the start (issue 13): per decade s = 1e-12 … 1, goals
//! of size s in random directions with heading 0, tiny (|θ| ≤ s) or random;
//! and the degenerate goals of issue 21, whose tangent walks meet a continuum
//! of roots (one-segment rolls such as `(4, 4, −π/2)`).
use criterion::{criterion_group, criterion_main, Criterion};
use omnisynth::{solve_relative, Pose};
use omnisynth_testkit::Rng;
use std::hint::black_box;

/// Goals with |p| uniform in [r0, r1], uniform bearing and heading.
pub fn goals(seed: u64, n: usize, r0: f64, r1: f64) -> Vec<Pose> {
    let mut rng = Rng(seed);
    (0..n)
        .map(|_| {
            let r = r0 + (r1 - r0) * rng.unit();
            let a = std::f64::consts::TAU * rng.unit();
            let th = std::f64::consts::PI * (2.0 * rng.unit() - 1.0);
            Pose::new(r * a.cos(), r * a.sin(), th)
        })
        .collect()
}

/// Goals of size `s`: random bearing, heading 0, tiny (≤ s) or random, in turn.
pub fn scale_goals(seed: u64, n: usize, s: f64) -> Vec<Pose> {
    let mut rng = Rng(seed);
    (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * rng.unit();
            let u = 2.0 * rng.unit() - 1.0;
            let th = match k % 3 {
                0 => 0.0,
                1 => s * u,
                _ => std::f64::consts::PI * u,
            };
            Pose::new(s * a.cos(), s * a.sin(), th)
        })
        .collect()
}

fn scale_sweep(c: &mut Criterion) {
    let _ = solve_relative(&Pose::new(1.0, 1.0, 1.0));
    println!("scale sweep (90 goals per decade): median and max per goal");
    let mut sets = Vec::new();
    for e in 0..=12 {
        let s = 10f64.powi(-e);
        let set = scale_goals(0x5CA1E + e as u64, 90, s);
        let mut us: Vec<f64> = set
            .iter()
            .map(|g| {
                let t0 = std::time::Instant::now();
                black_box(solve_relative(g).unwrap());
                t0.elapsed().as_secs_f64() * 1e6
            })
            .collect();
        us.sort_by(|a, b| a.total_cmp(b));
        println!(
            "  s = 1e-{e:<2}: median {:>7.1} µs, max {:>8.1} µs",
            us[us.len() / 2],
            us[us.len() - 1]
        );
        sets.push((e, set));
    }
    let mut g = c.benchmark_group("solve_scale");
    g.sample_size(10);
    for (e, set) in sets.iter().filter(|(e, _)| e % 3 == 0) {
        let mut k = 0;
        g.bench_function(format!("size_1e-{e}"), |b| {
            b.iter(|| {
                k = (k + 1) % set.len();
                black_box(solve_relative(black_box(&set[k])).unwrap().time())
            })
        });
    }
    g.finish();
}

fn bench(c: &mut Criterion) {
    // Build the atlas outside the measurement.
    let _ = solve_relative(&Pose::new(1.0, 1.0, 1.0));
    let near = goals(11, 1000, 0.0, 8.0);
    let far = goals(12, 1000, 20.0, 100.0);
    // Criterion reports the mean over the cycled goal set; the figure
    // is the median per goal, measured here in one pass over each set.
    for (name, set) in [("near |p| <= 8", &near), ("far |p| in [20, 100]", &far)] {
        let mut us: Vec<f64> = set
            .iter()
            .map(|g| {
                let t0 = std::time::Instant::now();
                black_box(solve_relative(g).unwrap());
                t0.elapsed().as_secs_f64() * 1e6
            })
            .collect();
        us.sort_by(|a, b| a.total_cmp(b));
        println!(
            "solve {name}: median {:.1} µs, p90 {:.1} µs, max {:.1} µs per goal",
            us[500], us[900], us[999]
        );
    }
    let mut g = c.benchmark_group("solve");
    g.sample_size(10);
    for (name, set) in [("near_p_le_8", &near), ("far_p_20_100", &far)] {
        let mut k = 0;
        g.bench_function(name, |b| {
            b.iter(|| {
                k = (k + 1) % set.len();
                black_box(solve_relative(black_box(&set[k])).unwrap().time())
            })
        });
    }
    g.finish();
}

/// The degenerate goals of issue 21 (`tests/integration/degenerate.rs`):
/// rolls of `3π/2` and `π` that tie a zero-dwell tangent walk, and two goals
/// whose flat walk is not the winner.
pub fn degenerate_goals() -> Vec<(&'static str, Pose)> {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_3, FRAC_PI_6};
    vec![
        ("roll_4_4_m90", Pose::new(4.0, 4.0, -FRAC_PI_2)),
        ("roll_4_m4_90", Pose::new(4.0, -4.0, FRAC_PI_2)),
        ("roll_m4_0_60", Pose::new(-4.0, 0.0, FRAC_PI_3)),
        ("roll_m4_0_m60", Pose::new(-4.0, 0.0, -FRAC_PI_3)),
        ("flat_4_4_30", Pose::new(4.0, 4.0, FRAC_PI_6)),
        ("flat_4_4_150", Pose::new(4.0, 4.0, 5.0 * FRAC_PI_6)),
    ]
}

/// Rounds of the degenerate goals' per-goal medians.
const DEGENERATE_ROUNDS: usize = 21;

fn degenerate(c: &mut Criterion) {
    let _ = solve_relative(&Pose::new(1.0, 1.0, 1.0));
    let set = degenerate_goals();
    println!("degenerate goals (issue 21): per-goal median of {DEGENERATE_ROUNDS} solves");
    for (name, g) in &set {
        let mut us: Vec<f64> = (0..DEGENERATE_ROUNDS)
            .map(|_| {
                let t0 = std::time::Instant::now();
                black_box(solve_relative(g).unwrap());
                t0.elapsed().as_secs_f64() * 1e6
            })
            .collect();
        us.sort_by(|a, b| a.total_cmp(b));
        println!("  {name:<14} median {:>9.1} µs", us[us.len() / 2]);
    }
    let mut g = c.benchmark_group("solve_degenerate");
    g.sample_size(10);
    for (name, goal) in &set {
        g.bench_function(*name, |b| {
            b.iter(|| black_box(solve_relative(black_box(goal)).unwrap().time()))
        });
    }
    g.finish();
}

criterion_group!(benches, bench, scale_sweep, degenerate);
criterion_main!(benches);
