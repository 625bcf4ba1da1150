//! Criterion bench: the exact solver for other wheel layouts
//! (`solve_with`, docs/MATH.md §11) on fixed seeded goal sets — near the
//! start (`|p|` log-uniform in `[1e-3, 1]`) and far (`|p|` uniform in
//! `[2, 10]`), uniform bearing and heading — for the X drive, mecanum
//! (0.5, 0.4) and omniwheels at 60°/135°/225°/300° (the general solver).
use criterion::{criterion_group, criterion_main, Criterion};
use omnisynth::{solve_relative_with, Layout, Pose};
use omnisynth_testkit::Rng;
use std::hint::black_box;

/// `n` goals with `|p|` from `radius`, uniform bearing and heading.
fn goals(seed: u64, n: usize, radius: impl Fn(&mut Rng) -> f64) -> Vec<Pose> {
    let mut rng = Rng::new(seed);
    (0..n)
        .map(|_| {
            let r = radius(&mut rng);
            let b = rng.heading();
            Pose::new(r * b.cos(), r * b.sin(), rng.heading())
        })
        .collect()
}

/// Goals per set: the general solver's are fewer (about 1 ms a solve).
const OCTAHEDRAL_GOALS: usize = 1000;
const GENERAL_GOALS: usize = 200;

fn bench(c: &mut Criterion) {
    let layouts = [
        ("xdrive", Layout::xdrive(), OCTAHEDRAL_GOALS),
        ("mecanum_0.5_0.4", Layout::mecanum(0.5, 0.4).unwrap(), OCTAHEDRAL_GOALS),
        ("omni_60_135_225_300", Layout::omni(&[60.0, 135.0, 225.0, 300.0]).unwrap(), GENERAL_GOALS),
    ];
    let mut g = c.benchmark_group("solve_with");
    g.sample_size(10);
    for (name, layout, n) in &layouts {
        let near = goals(21, *n, |r| r.log_uniform(1e-3, 1.0));
        let far = goals(22, *n, |r| r.range(2.0, 10.0));
        // Warm the layout's cached solver data outside the measurement.
        let _ = solve_relative_with(layout, &Pose::new(1.0, 1.0, 1.0));
        for (set_name, set) in [("near", &near), ("far", &far)] {
            // The per-goal median, p99 and max of one pass (the figure
            // quoted in benches/README.md); criterion's mean follows.
            let mut us: Vec<f64> = set
                .iter()
                .map(|q| {
                    let t0 = std::time::Instant::now();
                    black_box(solve_relative_with(layout, q).unwrap());
                    t0.elapsed().as_secs_f64() * 1e6
                })
                .collect();
            us.sort_by(f64::total_cmp);
            println!(
                "solve_with {name} {set_name}: median {:.1} µs, p99 {:.1} µs, max {:.1} µs per goal",
                us[us.len() / 2],
                us[us.len() * 99 / 100],
                us[us.len() - 1]
            );
            let mut k = 0;
            g.bench_function(format!("{name}_{set_name}"), |b| {
                b.iter(|| {
                    k = (k + 1) % set.len();
                    black_box(solve_relative_with(layout, black_box(&set[k])).unwrap().time())
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
