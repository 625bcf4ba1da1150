//! Developer aid: nearly pure rotations and the whole plane (issue 19), per
//! decade of `|p|`: goals solved, outside the bounds, failing, reversal
//! mismatches and endpoint misses, checked with the independent integrator
//! of tests/common/mod.rs.
//!
//! `cargo run --release -p omnisynth-tools --bin rotation_sweep -- [N] [LOG_P_MIN] [LOG_P_MAX] [SEED]`
//!
//! Goals: `|p|` log-uniform in `[10^LOG_P_MIN, 10^LOG_P_MAX]` (default
//! `[1e-12, 1e-2]`), bearing and heading uniform in `[−π, π]`. Checks, with
//! `REL = 1e-9` of the goal's size `max(|p|, |θ|)`: the bounds
//! `max(|θ|, 0.75|p|) ≤ T ≤ |p| + |θ|`, `T(q) = T(q⁻¹)` (an error on the
//! reversal counts as a mismatch) and the end within `REL` of the size.
//! The tight columns use `TIGHT = 1e-12` of the size instead: the bounds
//! `0 ≤ T − |θ| ≤ |p|` and the reversal (with the largest reversal gap and
//! the range of `(T − |θ|)/|p|`). The table columns: `Table::solve` off
//! `solve`'s time or the goal by more than `REL` of the size, the lower
//! bound above `T` by more than `TIGHT` of it, and the largest relative
//! error of `Table::cost`. `VERBOSE=1` (`TIGHT_VERBOSE=1`) lists the goals
//! that fail the ordinary (tight) checks.
use omnisynth::internal::model::goal_size;
use omnisynth::table::Table;
use omnisynth::{solve, Pose};
use omnisynth_testkit::{angle_gap, Rng};
use rayon::prelude::*;
use std::f64::consts::PI;

/// Relative tolerance (of the goal's size) of the ordinary checks.
const REL: f64 = 1e-9;
/// Relative tolerance (of the goal's size) of the tight checks.
const TIGHT: f64 = 1e-12;

#[derive(Default, Clone, Copy)]
struct Row {
    goals: usize,
    solved: usize,
    outside: usize,
    failing: usize,
    reversal: usize,
    endpoint: usize,
    tight_outside: usize,
    tight_reversal: usize,
    excess_min: f64,
    excess_max: f64,
    reversal_max: f64,
    table_solve: usize,
    table_bound: usize,
    cost_max: f64,
}

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = a.first().map_or(2000, |s| s.parse().unwrap());
    let lo: f64 = a.get(1).map_or(-12.0, |s| s.parse().unwrap());
    let hi: f64 = a.get(2).map_or(-2.0, |s| s.parse().unwrap());
    let seed: u64 = a.get(3).map_or(0x0019_5EED, |s| s.parse().unwrap());
    let mut rng = Rng(seed);
    let goals: Vec<Pose> = (0..n)
        .map(|_| {
            let r = 10f64.powf(rng.range(lo, hi));
            let b = rng.range(-PI, PI);
            Pose::new(r * b.cos(), r * b.sin(), rng.range(-PI, PI))
        })
        .collect();
    let verbose = std::env::var_os("VERBOSE").is_some();
    let tight_verbose = std::env::var_os("TIGHT_VERBOSE").is_some();
    let t0 = std::time::Instant::now();
    let results: Vec<(i32, Row)> = goals
        .par_iter()
        .map(|g| {
            let p = g.x.hypot(g.y);
            let th = g.theta.abs();
            let size = goal_size(g);
            let dec = p.log10().floor() as i32;
            let mut row = Row {
                goals: 1,
                excess_min: f64::INFINITY,
                excess_max: f64::NEG_INFINITY,
                ..Row::default()
            };
            let tag = format!("Pose::new({:e}, {:e}, {:e})", g.x, g.y, g.theta);
            let t = match solve(&Pose::IDENTITY, g) {
                Ok(t) => t,
                Err(e) => {
                    row.failing = 1;
                    if verbose {
                        eprintln!("{tag}: {e}");
                    }
                    return (dec, row);
                }
            };
            row.solved = 1;
            let time = t.time();
            let (lower, upper) = (th.max(0.75 * p), p + th);
            let mut why = Vec::new();
            if !(time >= lower - REL * size && time <= upper + REL * size) {
                row.outside = 1;
                why.push(format!("T = {time:.12} outside [{lower:.12}, {upper:.12}]"));
            }
            let excess = time - th;
            if !(excess >= -TIGHT * size && excess <= p + TIGHT * size) {
                row.tight_outside = 1;
                if tight_verbose {
                    eprintln!(
                        "{tag}: T - |θ| = {excess:e} = {:.4} |p| ({})",
                        excess / p,
                        t.structure()
                    );
                }
            }
            row.excess_min = excess / p;
            row.excess_max = excess / p;
            match solve(&Pose::IDENTITY, &g.inverse()) {
                Ok(r) => {
                    let d = (r.time() - time).abs();
                    row.reversal_max = d / size;
                    if !(d <= REL * size) {
                        row.reversal = 1;
                        why.push(format!("reversed T = {:.12}", r.time()));
                    }
                    if !(d <= TIGHT * size) {
                        row.tight_reversal = 1;
                        if tight_verbose {
                            eprintln!(
                                "{tag}: |ΔT| = {d:e} = {:.1e} of the size ({} vs {})",
                                d / size,
                                t.structure(),
                                r.structure()
                            );
                        }
                    }
                }
                Err(e) => {
                    row.reversal = 1;
                    row.tight_reversal = 1;
                    why.push(format!("reversed: {e}"));
                }
            }
            let (x, y, h) = integrate_relative(t.segments());
            let end = (x - g.x).hypot(y - g.y).max(angle_gap(h, g.theta).abs());
            if !(end <= REL * size) {
                row.endpoint = 1;
                why.push(format!("ends {:.1e} of its size away", end / size));
            }
            let table = Table::embedded();
            match table.solve(&Pose::IDENTITY, g) {
                Ok(ts) => {
                    let (x, y, h) = integrate_relative(ts.segments());
                    let end = (x - g.x).hypot(y - g.y).max(angle_gap(h, g.theta).abs());
                    if !((ts.time() - time).abs() <= REL * size && end <= REL * size) {
                        row.table_solve = 1;
                        why.push(format!(
                            "Table::solve T = {:.12}, end {:.1e}",
                            ts.time(),
                            end / size
                        ));
                    }
                }
                Err(e) => {
                    row.table_solve = 1;
                    why.push(format!("Table::solve: {e}"));
                }
            }
            let lb = table.lower_bound(&Pose::IDENTITY, g).unwrap();
            if !(lb <= time + TIGHT * size) {
                row.table_bound = 1;
                why.push(format!("lower bound {lb:.12}"));
            }
            let cost = table.cost(&Pose::IDENTITY, g).unwrap();
            row.cost_max = (cost - time).abs() / time;
            if verbose && !why.is_empty() {
                eprintln!("{tag}: {} ({})", why.join("; "), t.structure());
            }
            (dec, row)
        })
        .collect();
    let secs = t0.elapsed().as_secs_f64();
    let mut rows: std::collections::BTreeMap<i32, Row> = std::collections::BTreeMap::new();
    for (d, r) in results {
        let e = rows.entry(d).or_insert(Row {
            excess_min: f64::INFINITY,
            excess_max: f64::NEG_INFINITY,
            ..Row::default()
        });
        e.goals += r.goals;
        e.solved += r.solved;
        e.outside += r.outside;
        e.failing += r.failing;
        e.reversal += r.reversal;
        e.endpoint += r.endpoint;
        e.tight_outside += r.tight_outside;
        e.tight_reversal += r.tight_reversal;
        e.excess_min = e.excess_min.min(r.excess_min);
        e.excess_max = e.excess_max.max(r.excess_max);
        e.reversal_max = e.reversal_max.max(r.reversal_max);
        e.table_solve += r.table_solve;
        e.table_bound += r.table_bound;
        e.cost_max = e.cost_max.max(r.cost_max);
    }
    println!(
        "{n} goals, log10|p| in [{lo}, {hi}], seed {seed:#x}, {secs:.1} s \
         (REL = {REL:e}, TIGHT = {TIGHT:e} of the size)"
    );
    println!(
        "decade  goals  solved  outside  failing  reversal  endpoint | tight: outside  reversal  max|ΔT|/size  (T-|θ|)/|p| min..max | Table: solve  bound  cost max rel err"
    );
    let mut tot = Row::default();
    for (d, r) in &rows {
        println!(
            "1e{d:<4} {:>6} {:>7} {:>8} {:>8} {:>9} {:>9} | {:>14} {:>9}  {:>11.1e}  {:.4}..{:.4} | {:>5} {:>6} {:>9.2e}",
            r.goals,
            r.solved,
            r.outside,
            r.failing,
            r.reversal,
            r.endpoint,
            r.tight_outside,
            r.tight_reversal,
            r.reversal_max,
            r.excess_min,
            r.excess_max,
            r.table_solve,
            r.table_bound,
            r.cost_max
        );
        tot.goals += r.goals;
        tot.solved += r.solved;
        tot.outside += r.outside;
        tot.failing += r.failing;
        tot.reversal += r.reversal;
        tot.endpoint += r.endpoint;
        tot.tight_outside += r.tight_outside;
        tot.tight_reversal += r.tight_reversal;
    }
    println!(
        "total  {:>6} {:>7} {:>8} {:>8} {:>9} {:>9} | {:>14} {:>9}",
        tot.goals,
        tot.solved,
        tot.outside,
        tot.failing,
        tot.reversal,
        tot.endpoint,
        tot.tight_outside,
        tot.tight_reversal
    );
}

/// The end of `segs` from the identity by the testkit's relative-precision
/// integrator.
fn integrate_relative(segs: &[omnisynth::Segment]) -> (f64, f64, f64) {
    omnisynth_testkit::integrate_relative(segs.iter().map(|s| (s.controls(), s.duration())))
}
