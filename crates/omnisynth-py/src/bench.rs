//! Benchmark hooks (private, `omnisynth._omnisynth._bench_*`): the Rust
//! library calls that the Python API wraps, timed inside this process on the
//! same data, so the Python-to-Rust ratios compare like with like.

use numpy::PyReadonlyArray2;
use omnisynth::table::Table;
use omnisynth::Pose;
use pyo3::prelude::*;
use rayon::prelude::*;
use std::hint::black_box;
use std::time::Instant;

/// Copy an `(n, 3)` array into poses.
fn poses(a: &PyReadonlyArray2<'_, f64>) -> Vec<Pose> {
    a.as_array().rows().into_iter().map(|r| Pose::new(r[0], r[1], r[2])).collect()
}

/// Seconds per repeat of `Table::cost_slice` (the embedded table) over `goals`.
#[pyfunction]
pub fn _bench_cost_slice(
    py: Python<'_>,
    goals: PyReadonlyArray2<'_, f64>,
    repeats: usize,
) -> Vec<f64> {
    let g = poses(&goals);
    let t = Table::embedded();
    py.detach(|| {
        (0..repeats)
            .map(|_| {
                let mut out = vec![0.0; g.len()];
                let s = Instant::now();
                t.cost_slice(black_box(&g), &mut out);
                black_box(&out);
                s.elapsed().as_secs_f64()
            })
            .collect()
    })
}

/// Seconds per call of `Table::cost(&IDENTITY, goal)`, cycling through `goals`
/// `calls` times, one figure per repeat.
#[pyfunction]
pub fn _bench_cost_scalar(
    py: Python<'_>,
    goals: PyReadonlyArray2<'_, f64>,
    calls: usize,
    repeats: usize,
) -> Vec<f64> {
    let g = poses(&goals);
    let t = Table::embedded();
    py.detach(|| {
        (0..repeats)
            .map(|_| {
                let s = Instant::now();
                let mut acc = 0.0;
                for k in 0..calls {
                    acc += t.cost(&Pose::IDENTITY, black_box(&g[k % g.len()])).unwrap_or(0.0);
                }
                black_box(acc);
                s.elapsed().as_secs_f64() / calls.max(1) as f64
            })
            .collect()
    })
}

/// Seconds per repeat of `omnisynth::solve` over `goals` on all cores (rayon).
#[pyfunction]
pub fn _bench_solve_batch(
    py: Python<'_>,
    goals: PyReadonlyArray2<'_, f64>,
    repeats: usize,
) -> Vec<f64> {
    let g = poses(&goals);
    py.detach(|| {
        (0..repeats)
            .map(|_| {
                let s = Instant::now();
                let r: Vec<_> = g
                    .par_iter()
                    .map(|p| omnisynth::solve(&Pose::IDENTITY, p).map(|t| t.time()))
                    .collect();
                black_box(&r);
                s.elapsed().as_secs_f64()
            })
            .collect()
    })
}
