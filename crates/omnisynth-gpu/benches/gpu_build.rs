//! Criterion bench: nodes/s of the GPU table builder (first pass, and the
//! whole pipeline with sweeps and the CPU gate), of its CPU twin (first
//! pass, sweeps), of the CPU gate with the f64 sweep, and of the exact CPU
//! builder on the same small grid, in one run
//! (`cargo bench -p omnisynth-gpu --bench gpu_build`). Without an adapter the
//! GPU case is skipped with a note.

mod bench {
    use criterion::{BenchmarkId, Criterion, Throughput};
    use omnisynth::internal::table::build::build_range;
    use omnisynth::table::GridSpec;
    use omnisynth_gpu::gate::gate_and_sweep;
    use omnisynth_gpu::kernels::{
        build_twin,
        layout::{ArcTable, AtlasTables},
        sweep_twin,
    };
    use omnisynth_gpu::{GpuBuilder, Kernels};
    use std::hint::black_box;
    use std::time::Duration;

    pub fn gpu_build(c: &mut Criterion) {
        // 240 nodes: |p| ≤ 4, 8 headings.
        let spec = GridSpec::new(4.0, 4, 8).unwrap();
        let n = spec.node_count();
        let _ = (
            ArcTable::global(),
            AtlasTables::global(),
            omnisynth::internal::solver::atlas::Atlas::global(),
        );
        let mut g = c.benchmark_group("table_build");
        g.sample_size(10)
            .warm_up_time(Duration::from_secs(1))
            .measurement_time(Duration::from_secs(10));
        g.throughput(Throughput::Elements(n));
        match GpuBuilder::new(None) {
            Ok(b) => {
                eprintln!("GPU adapter: {}", b.name());
                g.bench_function(BenchmarkId::new("gpu", n), |bch| {
                    bch.iter(|| black_box(b.run(&spec, 0..n, Kernels::Full, &|_| {}).unwrap()))
                });
                g.bench_function(BenchmarkId::new("gpu_pipeline", n), |bch| {
                    bch.iter(|| {
                        black_box(omnisynth_gpu::pipeline_on(&b, &spec, 0..n, &|_| {}).unwrap())
                    })
                });
            }
            Err(e) => eprintln!("skipping the GPU case: {e}"),
        }
        g.bench_function(BenchmarkId::new("twin", n), |bch| {
            bch.iter(|| black_box(build_twin(&spec, 0..n)))
        });
        let first = build_twin(&spec, 0..n);
        g.bench_function(BenchmarkId::new("twin_sweeps", n), |bch| {
            bch.iter(|| {
                let mut r = first.clone();
                black_box(sweep_twin(&spec, 0, &mut r))
            })
        });
        let mut swept = first.clone();
        sweep_twin(&spec, 0, &mut swept);
        g.bench_function(BenchmarkId::new("cpu_gate_and_f64_sweep", n), |bch| {
            bch.iter(|| {
                let mut r = swept.clone();
                black_box(gate_and_sweep(&spec, 0, &mut r).unwrap())
            })
        });
        g.bench_function(BenchmarkId::new("exact_cpu", n), |bch| {
            bch.iter(|| black_box(build_range(&spec, 0..n, &|_| {}).unwrap()))
        });
        g.finish();
    }
}

criterion::criterion_group!(benches, bench::gpu_build);

criterion::criterion_main!(benches);
