//! Criterion bench of the table: `cost` and `lower_bound` per random query on
//! one core (uniform in the extent, and near the start), batch throughput on
//! all cores, `Table::solve` beside `solve` on the same goals, and CPU build
//! throughput on a scaled-down grid.
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use omnisynth::table::{build_range, GridSpec, Table};
use omnisynth::Pose;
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

fn queries(n: usize, r: f64) -> Vec<Pose> {
    let mut rng = Rng(21);
    (0..n)
        .map(|_| {
            let rad = r * rng.unit().sqrt();
            let a = std::f64::consts::TAU * rng.unit();
            Pose::new(rad * a.cos(), rad * a.sin(), std::f64::consts::PI * (2.0 * rng.unit() - 1.0))
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let table = Table::embedded();
    let qs = queries(4096, table.spec().extent);
    let mut g = c.benchmark_group("lookup");
    let mut k = 0;
    g.bench_function("cost_relative_one_core", |b| {
        b.iter(|| {
            k = (k + 1) & 4095;
            black_box(table.cost_relative(black_box(&qs[k])))
        })
    });
    g.bench_function("lower_bound_relative_one_core", |b| {
        b.iter(|| {
            k = (k + 1) & 4095;
            black_box(table.lower_bound_relative(black_box(&qs[k])))
        })
    });
    // Short edges, as a planner's near sets ask: |p| ≤ 0.5.
    let near = queries(4096, 0.5);
    g.bench_function("cost_relative_near_start_one_core", |b| {
        b.iter(|| {
            k = (k + 1) & 4095;
            black_box(table.cost_relative(black_box(&near[k])))
        })
    });
    let big = queries(1 << 20, table.spec().extent);
    let mut out = vec![0.0; big.len()];
    g.throughput(Throughput::Elements(big.len() as u64));
    g.sample_size(10);
    g.bench_function("cost_slice_all_cores_1M", |b| {
        b.iter(|| table.cost_slice(black_box(&big), &mut out))
    });
    g.finish();

    let mut g = c.benchmark_group("table_solve");
    g.sample_size(10);
    let _ = omnisynth::solve_relative(&Pose::new(1.0, 1.0, 1.0)); // build the atlas outside the timing
    g.bench_function("table_solve", |b| {
        b.iter(|| {
            k = (k + 1) & 4095;
            black_box(table.solve(&Pose::IDENTITY, black_box(&qs[k])).unwrap().time())
        })
    });
    g.bench_function("solve_same_goals", |b| {
        b.iter(|| {
            k = (k + 1) & 4095;
            black_box(omnisynth::solve(&Pose::IDENTITY, black_box(&qs[k])).unwrap().time())
        })
    });
    g.finish();

    let mut g = c.benchmark_group("build");
    g.sample_size(10);
    let spec = GridSpec::new(12.0, 24, 12).unwrap();
    g.throughput(Throughput::Elements(spec.node_count()));
    g.bench_function("cpu_build_12_24_12_all_cores", |b| {
        b.iter(|| build_range(&spec, 0..spec.node_count(), &|_| {}).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
