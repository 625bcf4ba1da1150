//! Criterion bench of the table: `cost` and `lower_bound` per random query on
//! one core (uniform in the extent, and near the start), batch throughput on
//! all cores, `Table::solve` beside `solve` on the same goals, and CPU build
//! throughput on a scaled-down grid.
//!
//! Beside the library's lookups it times [`baseline`], a copy of the lookups
//! as they were before they were made fast (same maths, same answers, rebuilt
//! from the table's public data), so that one run on one machine state gives
//! the A/B ratio. On a shared, noisy machine criterion's back-to-back groups
//! drift with the load; `OMNISYNTH_LOOKUP_AB=ROUNDS cargo bench -p omnisynth
//! --bench lookup` instead runs an interleaved A/B: in each round every
//! variant answers the same 4096 queries once (tens of microseconds, rarely
//! preempted), and the median and minimum per-query time over the rounds are
//! printed per variant.
use criterion::{Criterion, Throughput};
use omnisynth::table::{build_range, GridSpec, Table};
use omnisynth::Pose;
use std::hint::black_box;
use std::time::Instant;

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

/// The lookups before they were made fast (the library's `cost_relative` and
/// `lower_bound_relative` of commit e59cace), kept for A/B timing: the same
/// normalised interpolation and the same corner bound, with a per-corner
/// series for the heading terms and the node arrays in grid order.
mod baseline {
    use omnisynth::model::{first_order_time, wrap_angle};
    use omnisynth::table::{fold, Cell, Locator, Table};
    use omnisynth::Pose;
    use std::f64::consts::PI;

    const F32_REL: f64 = 1.2e-7;
    const LB_SLACK: f64 = 1e-12;
    const CONE_SCALE: f64 = 1.0;

    fn half_cot(phi: f64) -> f64 {
        let p2 = phi * phi;
        1.0 - p2 * (1.0 / 12.0 + p2 * (1.0 / 720.0 + p2 * (1.0 / 30_240.0 + p2 / 1_209_600.0)))
    }

    fn sin_cos(phi: f64) -> (f64, f64) {
        let p2 = phi * phi;
        let s = phi * (1.0 - p2 / 6.0 * (1.0 - p2 / 20.0 * (1.0 - p2 / 42.0 * (1.0 - p2 / 72.0))));
        let c = 1.0 - p2 / 2.0 * (1.0 - p2 / 12.0 * (1.0 - p2 / 30.0 * (1.0 - p2 / 56.0)));
        (s, c)
    }

    fn segment_time(x: f64, y: f64, phi: f64) -> f64 {
        let a = half_cot(phi);
        let b = 0.5 * phi;
        first_order_time(&Pose::new(a * x + b * y, -b * x + a * y, phi))
    }

    fn normaliser(x: f64, y: f64, theta: f64) -> f64 {
        let f = segment_time(x, y, theta);
        f / (1.0 + f * f * (1.0 / (CONE_SCALE * CONE_SCALE))).sqrt()
    }

    /// The baseline's arrays (grid order, as the library used to hold them).
    pub struct Lookup {
        loc: Locator,
        extent2: f64,
        h: f64,
        dtheta: f64,
        times: Vec<f32>,
        ratio: Vec<f32>,
        trig: Vec<(f64, f64)>,
    }

    impl Lookup {
        /// The baseline of a table (series grids only, as the default table is).
        pub fn new(t: &Table) -> Lookup {
            let spec = *t.spec();
            assert!(spec.dtheta() <= 0.25, "the baseline copy keeps only the series path");
            let times: Vec<f32> = t.records().iter().map(|r| r.time).collect();
            let ratio = times
                .iter()
                .enumerate()
                .map(|(n, &tn)| {
                    let p = spec.node_pose(n as u64);
                    let b = normaliser(p.x, p.y, p.theta);
                    if b > 0.0 {
                        (tn as f64 / b) as f32
                    } else {
                        1.0
                    }
                })
                .collect();
            Lookup {
                loc: Locator::new(&spec),
                extent2: spec.extent * spec.extent,
                h: spec.h(),
                dtheta: spec.dtheta(),
                trig: (0..spec.theta_cells)
                    .map(|k| spec.node_pose_ijk(0, 0, k).theta.sin_cos())
                    .collect(),
                times,
                ratio,
            }
        }

        fn corners(&self, v: &[f32], b: usize) -> [f64; 4] {
            let sy = self.loc.stride_y();
            let t = &v[b..b + sy + 2];
            [t[0] as f64, t[1] as f64, t[sy] as f64, t[sy + 1] as f64]
        }

        fn trilinear(&self, v: &[f32], c: &Cell) -> f64 {
            let (b0, b1) = self.loc.bases(c);
            let bilinear = |t: [f64; 4]| {
                let a = t[0] + (t[1] - t[0]) * c.fx;
                let d = t[2] + (t[3] - t[2]) * c.fx;
                a + (d - a) * c.fy
            };
            let (a, b) = (bilinear(self.corners(v, b0)), bilinear(self.corners(v, b1)));
            a + (b - a) * c.ft
        }

        /// Interpolated cost of a relative goal inside the extent.
        pub fn cost_relative(&self, g: &Pose) -> f64 {
            assert!(g.x * g.x + g.y * g.y <= self.extent2);
            let th = if (-PI..=PI).contains(&g.theta) { g.theta } else { wrap_angle(g.theta) };
            if !th.is_finite() {
                return f64::NAN;
            }
            let (_, c) = fold(&Pose::new(g.x, g.y, th));
            let cell = self.loc.locate(c.x, c.y, c.theta);
            normaliser(c.x, c.y, c.theta) * self.trilinear(&self.ratio, &cell)
        }

        /// The lookup of commit 6768668, before the normalised interpolation
        /// (for reference only: plain trilinear interpolation of `T`, less
        /// accurate near the start).
        pub fn cost_relative_v0(&self, g: &Pose) -> f64 {
            assert!(g.x * g.x + g.y * g.y <= self.extent2);
            let th = if (-PI..=PI).contains(&g.theta) { g.theta } else { wrap_angle(g.theta) };
            if !th.is_finite() {
                return f64::NAN;
            }
            let (_, c) = fold(&Pose::new(g.x, g.y, th));
            let cell = self.loc.locate(c.x, c.y, c.theta);
            self.trilinear(&self.times, &cell)
        }

        /// The lower bound of commit 6768668 (for reference only: the
        /// translate-then-spin bound from each corner, a wider gap).
        pub fn lower_bound_relative_v0(&self, g: &Pose) -> f64 {
            let th = wrap_angle(g.theta);
            let r2 = g.x * g.x + g.y * g.y;
            let global = th.abs().max(0.75 * r2.sqrt());
            if !(r2 <= self.extent2) || !th.is_finite() {
                return global;
            }
            let (_, q) = fold(&Pose::new(g.x, g.y, th));
            let c = self.loc.locate(q.x, q.y, q.theta);
            let (b0, b1) = self.loc.bases(&c);
            let (h, dt) = (self.h, self.dtheta);
            let (dx0, dx1, dy0, dy1) = (c.fx * h, (1.0 - c.fx) * h, c.fy * h, (1.0 - c.fy) * h);
            let dp = [
                (dx0 * dx0 + dy0 * dy0).sqrt(),
                (dx1 * dx1 + dy0 * dy0).sqrt(),
                (dx0 * dx0 + dy1 * dy1).sqrt(),
                (dx1 * dx1 + dy1 * dy1).sqrt(),
            ];
            let mut lb = global;
            for (b, dth) in [(b0, c.ft * dt), (b1, (1.0 - c.ft) * dt)] {
                let t = self.corners(&self.times, b);
                for n in 0..4 {
                    lb = lb.max(t[n] * (1.0 - F32_REL) - dp[n] - dth);
                }
            }
            lb
        }

        /// The corner lower bound of a relative goal.
        pub fn lower_bound_relative(&self, g: &Pose) -> f64 {
            let th = wrap_angle(g.theta);
            let r2 = g.x * g.x + g.y * g.y;
            let global = th.abs().max(0.75 * r2.sqrt());
            if !(r2 <= self.extent2) || !th.is_finite() {
                return global;
            }
            let (_, q) = fold(&Pose::new(g.x, g.y, th));
            let cell = self.loc.locate(q.x, q.y, q.theta);
            let (b0, b1) = self.loc.bases(&cell);
            let h = self.h;
            let x0 = cell.i as f64 * h - q.x;
            let y0 = (cell.j as f64 - 1.0) * h - q.y;
            let (sk, ck) = self.trig[cell.k as usize];
            let (se, ce) = sin_cos(cell.ft * self.dtheta);
            let (sq, cq) = (sk * ce + ck * se, ck * ce - sk * se);
            let turn = |dx: f64, dy: f64| (cq * dx + sq * dy, cq * dy - sq * dx);
            let offsets = [turn(x0, y0), turn(x0 + h, y0), turn(x0, y0 + h), turn(x0 + h, y0 + h)];
            let mut lb = global;
            for (b, phi) in [(b0, -cell.ft * self.dtheta), (b1, (1.0 - cell.ft) * self.dtheta)] {
                let t = self.corners(&self.times, b);
                for (tn, &(dx, dy)) in t.iter().zip(&offsets) {
                    let v = tn * (1.0 - F32_REL) - segment_time(dx, dy, phi) - LB_SLACK;
                    if tn.is_finite() {
                        lb = lb.max(v);
                    }
                }
            }
            lb
        }
    }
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

/// The interleaved A/B run (see the module documentation).
fn interleaved_ab(table: &Table, rounds: usize) {
    let base = baseline::Lookup::new(table);
    let uniform = queries(4096, table.spec().extent);
    let near = queries(4096, 0.5);
    let diff = |f: &dyn Fn(&Pose) -> f64, g: &dyn Fn(&Pose) -> f64| {
        uniform.iter().chain(&near).map(|q| (f(q) - g(q)).abs()).fold(0.0, f64::max)
    };
    println!(
        "max |new - old|: cost {:e}, lower_bound {:e}",
        diff(&|q| table.cost_relative(q), &|q| base.cost_relative(q)),
        diff(&|q| table.lower_bound_relative(q), &|q| base.lower_bound_relative(q))
    );
    type Variant<'a> = (&'a str, Box<dyn Fn() -> f64 + 'a>);
    let variants: Vec<Variant> = vec![
        ("cost_relative          new", Box::new(|| pass(&uniform, &|q| table.cost_relative(q)))),
        ("cost_relative          old", Box::new(|| pass(&uniform, &|q| base.cost_relative(q)))),
        (
            "lower_bound_relative   new",
            Box::new(|| pass(&uniform, &|q| table.lower_bound_relative(q))),
        ),
        (
            "lower_bound_relative   old",
            Box::new(|| pass(&uniform, &|q| base.lower_bound_relative(q))),
        ),
        ("cost_relative near    new", Box::new(|| pass(&near, &|q| table.cost_relative(q)))),
        ("cost_relative near    old", Box::new(|| pass(&near, &|q| base.cost_relative(q)))),
        ("cost_relative (6768668)  ", Box::new(|| pass(&uniform, &|q| base.cost_relative_v0(q)))),
        (
            "lower_bound (6768668)    ",
            Box::new(|| pass(&uniform, &|q| base.lower_bound_relative_v0(q))),
        ),
    ];
    let mut secs = vec![Vec::with_capacity(rounds); variants.len()];
    for _ in 0..rounds.max(1) {
        for (v, s) in variants.iter().zip(&mut secs) {
            s.push((v.1)());
        }
    }
    println!(
        "interleaved A/B, {rounds} rounds of 4096 queries (after a warm-up pass), ns per query:"
    );
    let mut medians = Vec::new();
    for (v, s) in variants.iter().zip(&mut secs) {
        s.sort_by(f64::total_cmp);
        let (med, min) = (1e9 * s[s.len() / 2], 1e9 * s[0]);
        println!("  {}: median {med:7.2}, min {min:7.2}", v.0);
        medians.push(med);
    }
    for (pair, name) in medians.chunks(2).zip(["cost", "lower_bound", "cost near"]) {
        println!("  {name}: new/old median ratio {:.3}", pair[0] / pair[1]);
    }
    println!(
        "  new / 6768668 median ratio: cost {:.3}, lower_bound {:.3}",
        medians[0] / medians[6],
        medians[2] / medians[7]
    );
}

/// Rounds of [`per_goal_medians`] over the 4096 goals.
const PER_GOAL_ROUNDS: usize = 3;

/// The per-goal median of `Table::solve` and of `solve` on the bench's
/// goals, printed (criterion's per-iteration figure is a mean over goals,
/// which the few full-solver fallbacks dominate): every goal timed on its
/// own, the two solvers in alternate rounds, [`PER_GOAL_ROUNDS`] rounds.
fn per_goal_medians(table: &Table, qs: &[Pose]) {
    let (mut ts, mut fs) = (Vec::new(), Vec::new());
    for _ in 0..PER_GOAL_ROUNDS {
        for q in qs {
            let t0 = Instant::now();
            black_box(table.solve(&Pose::IDENTITY, black_box(q)).unwrap().time());
            ts.push(t0.elapsed().as_secs_f64());
        }
        for q in qs {
            let t0 = Instant::now();
            black_box(omnisynth::solve(&Pose::IDENTITY, black_box(q)).unwrap().time());
            fs.push(t0.elapsed().as_secs_f64());
        }
    }
    let med = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        1e6 * v[v.len() / 2]
    };
    println!(
        "table_solve per-goal median over {} goals x {PER_GOAL_ROUNDS}: Table::solve {:.2} us, solve {:.2} us",
        qs.len(),
        med(&mut ts),
        med(&mut fs)
    );
}

fn bench(c: &mut Criterion) {
    let table = Table::embedded();
    let base = baseline::Lookup::new(table);
    let qs = queries(4096, table.spec().extent);
    let mut g = c.benchmark_group("lookup");
    let mut k = 0;
    g.bench_function("cost_relative_one_core", |b| {
        b.iter(|| {
            k = (k + 1) & 4095;
            black_box(table.cost_relative(black_box(&qs[k])))
        })
    });
    g.bench_function("cost_relative_baseline_one_core", |b| {
        b.iter(|| {
            k = (k + 1) & 4095;
            black_box(base.cost_relative(black_box(&qs[k])))
        })
    });
    g.bench_function("lower_bound_relative_one_core", |b| {
        b.iter(|| {
            k = (k + 1) & 4095;
            black_box(table.lower_bound_relative(black_box(&qs[k])))
        })
    });
    g.bench_function("lower_bound_relative_baseline_one_core", |b| {
        b.iter(|| {
            k = (k + 1) & 4095;
            black_box(base.lower_bound_relative(black_box(&qs[k])))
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
    per_goal_medians(table, &qs);
    let mut g = c.benchmark_group("table_solve");
    g.sample_size(10);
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

fn main() {
    if let Ok(rounds) = std::env::var("OMNISYNTH_LOOKUP_AB") {
        interleaved_ab(Table::embedded(), rounds.parse().unwrap_or(200));
        return;
    }
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c);
    c.final_summary();
}
