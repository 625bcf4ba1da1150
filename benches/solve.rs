//! Criterion bench: median time per exact solve on fixed seeded goal sets,
//! 1,000 goals with |p| ≤ 8 and 1,000 with |p| in [20, 100].
use criterion::{criterion_group, criterion_main, Criterion};
use omnisynth::{solve_relative, Pose};
use std::hint::black_box;

struct Rng(u64);
impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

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

criterion_group!(benches, bench);
criterion_main!(benches);
