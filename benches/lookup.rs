//! Criterion bench of the table: `cost` and `lower_bound` per random query on
//! one core (uniform in the extent, and near the start), batch throughput on
//! all cores, `Table::solve` (with the table's cell candidate sets and
//! without them) beside `solve` on the same goals, and CPU build throughput
//! on a scaled-down grid.
//!
//! To compare two revisions, save a criterion baseline on one and compare
//! the other against it (`cargo bench --bench lookup -- --save-baseline
//! main`, then `-- --baseline main`; benches/README.md). On a shared, noisy
//! machine criterion's groups drift with the load;
//! `OMNISYNTH_LOOKUP_ROUNDS=ROUNDS cargo bench --bench lookup` instead runs
//! repeated short passes: in each round every lookup answers the same 4096
//! queries once (tens of microseconds, rarely preempted), and the median and
//! minimum per-query time over the rounds are printed.
use criterion::{Criterion, Throughput};
use omnisynth::internal::table::build::build_range;
use omnisynth::table::{GridSpec, Header, Table};
use omnisynth::Pose;
use omnisynth_testkit::Rng;
use std::hint::black_box;
use std::time::Instant;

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

/// Seconds per query of a pass of `f` over `qs`, timed after an untimed
/// pass (so that each variant is timed with its own data in the caches, as
/// in a steady stream of queries).
fn pass(qs: &[Pose], f: &impl Fn(&Pose) -> f64) -> f64 {
    let mut acc = 0.0;
    for q in qs {
        acc += f(black_box(q));
    }
    let t0 = Instant::now();
    for q in qs {
        acc += f(black_box(q));
    }
    black_box(acc);
    t0.elapsed().as_secs_f64() / qs.len() as f64
}

/// Medians of repeated passes (see the module documentation).
fn repeated_passes(table: &Table, rounds: usize) {
    let uniform = queries(4096, table.spec().extent);
    let near = queries(4096, 0.5);
    type Variant<'a> = (&'a str, Box<dyn Fn() -> f64 + 'a>);
    let variants: Vec<Variant> = vec![
        ("cost_relative       ", Box::new(|| pass(&uniform, &|q| table.cost_relative(q)))),
        ("lower_bound_relative", Box::new(|| pass(&uniform, &|q| table.lower_bound_relative(q)))),
        ("cost_relative near  ", Box::new(|| pass(&near, &|q| table.cost_relative(q)))),
    ];
    let mut secs = vec![Vec::with_capacity(rounds); variants.len()];
    for _ in 0..rounds.max(1) {
        for (v, s) in variants.iter().zip(&mut secs) {
            s.push((v.1)());
        }
    }
    println!("{rounds} rounds of 4096 queries (after a warm-up pass), ns per query:");
    for (v, s) in variants.iter().zip(&mut secs) {
        s.sort_by(f64::total_cmp);
        let (med, min) = (1e9 * s[s.len() / 2], 1e9 * s[0]);
        println!("  {}: median {med:7.2}, min {min:7.2}", v.0);
    }
}

/// Rounds of [`per_goal_distribution`] over the 4096 goals.
const PER_GOAL_ROUNDS: usize = 3;

/// The embedded table without its cell candidate sets: `Table::solve` as
/// before them (cells whose corners agree re-solved, the rest by the full
/// solver), on the same records.
fn without_cells(table: &Table) -> Table {
    let mut d = table.data().clone();
    d.cells = None;
    d.header.format_version = Header::version_for(&d.grids());
    Table::from_data(d).unwrap()
}

/// Mean, p50, p90, p99 and max of per-goal times (seconds), in µs.
fn summary(v: &mut [f64]) -> String {
    v.sort_by(f64::total_cmp);
    let q = |f: f64| 1e6 * v[((v.len() as f64 * f) as usize).min(v.len() - 1)];
    let mean = 1e6 * v.iter().sum::<f64>() / v.len() as f64;
    format!(
        "mean {mean:7.2}  p50 {:6.2}  p90 {:6.2}  p99 {:7.2}  max {:8.1} us",
        q(0.5),
        q(0.9),
        q(0.99),
        q(1.0)
    )
}

/// The per-goal distribution (mean, p50, p90, p99, max) of `Table::solve`
/// with the embedded table's cell candidate sets, without them (as before
/// the sets), and of `solve`, on the bench's goals, printed with the
/// fraction of goals each `Table::solve` sends to the full solver
/// (criterion's per-iteration figure is a mean only): every goal timed on
/// its own, the three in alternate rounds, [`PER_GOAL_ROUNDS`] rounds.
fn per_goal_distribution(table: &Table, qs: &[Pose]) {
    let plain = without_cells(table);
    let full = |t: &Table| qs.iter().filter(|q| t.solve_seeded(q).is_none()).count();
    let (full_cells, full_plain) = (full(table), full(&plain));
    let mut times = vec![Vec::new(); 3];
    for _ in 0..PER_GOAL_ROUNDS {
        for (n, t) in [Some(table), Some(&plain), None].into_iter().enumerate() {
            for q in qs {
                let t0 = Instant::now();
                let traj = match t {
                    Some(t) => t.solve(&Pose::IDENTITY, black_box(q)),
                    None => omnisynth::solve(&Pose::IDENTITY, black_box(q)),
                };
                black_box(traj.unwrap().time());
                times[n].push(t0.elapsed().as_secs_f64());
            }
        }
    }
    let pct = |n: usize| 100.0 * n as f64 / qs.len() as f64;
    println!("table_solve per-goal over {} goals x {PER_GOAL_ROUNDS} (alternating):", qs.len());
    println!(
        "  Table::solve, cell sets    {}  full solver on {:.2}% of goals",
        summary(&mut times[0]),
        pct(full_cells)
    );
    println!(
        "  Table::solve, no cell sets {}  full solver on {:.2}% of goals",
        summary(&mut times[1]),
        pct(full_plain)
    );
    println!("  solve                      {}", summary(&mut times[2]));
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

    let _ = omnisynth::solve_relative(&Pose::new(1.0, 1.0, 1.0)); // build the atlas outside the timing
    per_goal_distribution(table, &qs);
    let mut g = c.benchmark_group("table_solve");
    g.sample_size(10);
    g.bench_function("table_solve", |b| {
        b.iter(|| {
            k = (k + 1) & 4095;
            black_box(table.solve(&Pose::IDENTITY, black_box(&qs[k])).unwrap().time())
        })
    });
    let plain = without_cells(table);
    g.bench_function("table_solve_without_cells", |b| {
        b.iter(|| {
            k = (k + 1) & 4095;
            black_box(plain.solve(&Pose::IDENTITY, black_box(&qs[k])).unwrap().time())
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

fn main() {
    if let Ok(rounds) = std::env::var("OMNISYNTH_LOOKUP_ROUNDS") {
        repeated_passes(Table::embedded(), rounds.parse().unwrap_or(200));
        return;
    }
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c);
    c.final_summary();
}
