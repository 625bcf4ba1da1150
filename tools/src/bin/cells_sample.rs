//! `cells_sample [N] [SEED] [REPEATS]`: the cell candidate sets measured on
//! a sample, without synthesising the whole table. Draws `N` goals (default
//! 2000) uniform in the embedded table's extent and in heading (seed
//! default 21, as `benches/lookup.rs`), synthesises the sets of only the
//! cells they fall in (on all cores; reports the cost per cell), attaches
//! them to a copy of the embedded table, and then, on one core, times
//! `Table::solve` per goal (fastest of `REPEATS`, default 3) without and
//! with the sets, and `solve`; checks that both `Table::solve` answers equal
//! `solve` (1e-9 relative). Prints the distributions (mean, p50, p90, p99,
//! max) and the fraction answered by the full solver.
use omnisynth::internal::table::cells::CellSetsBuilder;
use omnisynth::internal::table::grid::{fold, Locator};
use omnisynth::internal::table::synthesis::{synthesize_cell, SynthesisOptions};
use omnisynth::table::Table;
use omnisynth::{solve_relative, Pose};
use omnisynth_testkit::Rng;
use rayon::prelude::*;
use std::collections::BTreeSet;
use std::hint::black_box;
use std::time::Instant;

fn quantiles(name: &str, v: &mut [f64]) {
    v.sort_by(f64::total_cmp);
    let at = |f: f64| 1e6 * v[((v.len() as f64 * f) as usize).min(v.len() - 1)];
    let mean = 1e6 * v.iter().sum::<f64>() / v.len() as f64;
    println!(
        "{name:<22} mean {mean:8.2}  p50 {:7.2}  p90 {:7.2}  p99 {:8.2}  max {:9.1} us",
        at(0.5),
        at(0.9),
        at(0.99),
        at(1.0)
    );
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args.first().map_or(2000, |s| s.parse().expect("N"));
    let seed: u64 = args.get(1).map_or(21, |s| s.parse().expect("SEED"));
    let reps: usize = args.get(2).map_or(3, |s| s.parse().expect("REPEATS"));
    let base = Table::embedded();
    let spec = *base.spec();
    let loc = Locator::new(&spec);
    let mut rng = Rng(seed);
    let r = spec.extent;
    let goals: Vec<Pose> = (0..n)
        .map(|_| {
            let rad = r * rng.unit().sqrt();
            let a = std::f64::consts::TAU * rng.unit();
            Pose::new(rad * a.cos(), rad * a.sin(), std::f64::consts::PI * (2.0 * rng.unit() - 1.0))
        })
        .collect();
    let cells: BTreeSet<(u32, u32, u32)> = goals
        .iter()
        .map(|g| {
            let (_, c) = fold(&g.wrapped());
            let cell = loc.locate(c.x, c.y, c.theta);
            (cell.i, cell.j, cell.k)
        })
        .collect();
    let cells: Vec<_> = cells.into_iter().collect();
    let opts = SynthesisOptions::for_grid(&spec);
    let records = &base.data().records()[..spec.node_count() as usize];
    let t0 = Instant::now();
    let outcomes: Vec<_> = cells
        .par_iter()
        .map(|&c| {
            let t = Instant::now();
            (c, synthesize_cell(&spec, &loc, records, c, &opts), t.elapsed().as_secs_f64())
        })
        .collect();
    let wall = t0.elapsed().as_secs_f64();
    let mut b = CellSetsBuilder::new(&spec);
    let mut cost: Vec<f64> = Vec::new();
    let (mut incomplete, mut cands, mut with) = (0usize, 0usize, 0usize);
    for (c, o, t) in &outcomes {
        cost.push(*t);
        if let Some(o) = o {
            with += 1;
            incomplete += usize::from(o.incomplete.is_some());
            cands += o.candidates.len();
            b.put(*c, &o.candidates, o.incomplete.is_some(), o.lattice);
        }
    }
    println!(
        "{} cells synthesised in {wall:.1} s wall ({:.1} ms CPU per cell); {with} with a set, {incomplete} incomplete, {:.2} candidates per set",
        cells.len(),
        1e3 * cost.iter().sum::<f64>() / cost.len() as f64,
        cands as f64 / with.max(1) as f64
    );
    quantiles("synthesis per cell", &mut cost);
    let mut data = base.data().clone();
    data.header.format_version = omnisynth::internal::table::header::CELLS_FORMAT_VERSION;
    data.cells = Some(b.finish());
    let with_sets = Table::from_data(data).expect("table with sets");
    let _ = solve_relative(&Pose::new(1.0, 1.0, 1.0));
    let time = |f: &dyn Fn(&Pose) -> f64| -> Vec<f64> {
        goals
            .iter()
            .map(|g| {
                let mut best = f64::INFINITY;
                for _ in 0..reps {
                    let t0 = Instant::now();
                    black_box(f(black_box(g)));
                    best = best.min(t0.elapsed().as_secs_f64());
                }
                best
            })
            .collect()
    };
    let sets = with_sets.cells().expect("sets");
    let describe = |g: &Pose| -> String {
        let (_, c) = fold(&g.wrapped());
        let cell = loc.locate(c.x, c.y, c.theta);
        let set = sets.set(cell.i, cell.j, cell.k).expect("a set");
        let (mut w, mut k, mut s) = (0, 0, 0);
        for c in set.candidates() {
            match c {
                omnisynth::internal::table::cells::Candidate::Walk(_) => w += 1,
                omnisynth::internal::table::cells::Candidate::Corners { .. } => k += 1,
                omnisynth::internal::table::cells::Candidate::Seed { .. } => s += 1,
            }
        }
        format!(
            "{w} walks {k} corner basins {s} seeds, lattice {}, incomplete {}, |p| {:.2}, family {:?}",
            set.lattice(),
            set.incomplete(),
            c.x.hypot(c.y),
            solve_relative(g).unwrap().family()
        )
    };
    let mut before = time(&|g| base.solve(&Pose::IDENTITY, g).unwrap().time());
    let mut after = time(&|g| with_sets.solve(&Pose::IDENTITY, g).unwrap().time());
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| after[b].total_cmp(&after[a]));
    for &i in order.iter().take(n / 100 + 1) {
        let g = &goals[i];
        let full = with_sets.solve_seeded(g).is_none();
        println!("SLOW {:8.2} us full {full}: {g:?} {}", 1e6 * after[i], describe(g));
    }
    let mut full = time(&|g| solve_relative(g).unwrap().time());
    let (mut bad, mut full_before, mut full_after) = (0, 0, 0);
    for g in &goals {
        let exact = solve_relative(g).unwrap().time();
        for t in [base, &with_sets] {
            let a = t.solve(&Pose::IDENTITY, g).unwrap().time();
            if (a - exact).abs() > 1e-9 * exact.max(1.0) {
                bad += 1;
                println!("DIFF {g:?}: {a} vs {exact}");
            }
        }
        full_before += usize::from(base.solve_seeded(g).is_none());
        full_after += usize::from(with_sets.solve_seeded(g).is_none());
    }
    println!("{n} goals (seed {seed}), one core, fastest of {reps}:");
    quantiles("Table::solve before", &mut before);
    quantiles("Table::solve after", &mut after);
    quantiles("solve", &mut full);
    println!(
        "full solver: before {:.2}%, after {:.2}%; {bad} answers differ from solve",
        100.0 * full_before as f64 / n as f64,
        100.0 * full_after as f64 / n as f64
    );
}
