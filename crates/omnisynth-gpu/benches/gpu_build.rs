//! Criterion bench: nodes/s of the GPU table builder on each precision path
//! the adapter has (first pass, and the whole pipeline with sweeps and the
//! CPU stage), of the CPU twins (first pass, sweeps), of the CPU stage
//! alone (the check of every record) and of the `--verify` pass (the full
//! f64 gate and sweep), and of the exact CPU builder on the same small
//! grid, in one run (`cargo bench -p omnisynth-gpu --bench gpu_build`).
//! Without an adapter the GPU cases are skipped with a note.

mod bench {
    use criterion::{BenchmarkId, Criterion, Throughput};
    use omnisynth::internal::table::build::build_range;
    use omnisynth::table::GridSpec;
    use omnisynth_gpu::gate::{check, gate_and_sweep};
    use omnisynth_gpu::kernels::layout::{ArcTable, AtlasTables};
    use omnisynth_gpu::{kernels, kernels64, GpuBuilder, Kernels, Precision};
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
        let _ = kernels64::layout::ArcTable::global();
        for p in [Precision::F32, Precision::F64] {
            match GpuBuilder::new(None, Some(p)) {
                Ok(b) => {
                    eprintln!("GPU adapter: {} ({p} kernels)", b.name());
                    g.bench_function(BenchmarkId::new(format!("gpu_{p}"), n), |bch| {
                        bch.iter(|| black_box(b.run(&spec, 0..n, Kernels::Full, &|_| {}).unwrap()))
                    });
                    g.bench_function(BenchmarkId::new(format!("gpu_pipeline_{p}"), n), |bch| {
                        bch.iter(|| {
                            black_box(
                                omnisynth_gpu::pipeline_on(&b, &spec, 0..n, false, &|_| {})
                                    .unwrap(),
                            )
                        })
                    });
                }
                Err(e) => eprintln!("skipping the GPU case on the {p} path: {e}"),
            }
            let build = |spec: &GridSpec| match p {
                Precision::F32 => kernels::build_twin_full(spec, 0..n),
                Precision::F64 => kernels64::build_twin_full(spec, 0..n),
            };
            let sweep = |spec: &GridSpec, r: &mut [omnisynth::table::NodeRecord]| match p {
                Precision::F32 => kernels::sweep_twin(spec, 0, r),
                Precision::F64 => kernels64::sweep_twin(spec, 0, r),
            };
            g.bench_function(BenchmarkId::new(format!("twin_{p}"), n), |bch| {
                bch.iter(|| black_box(build(&spec)))
            });
            let (first, alts) = build(&spec);
            g.bench_function(BenchmarkId::new(format!("twin_sweeps_{p}"), n), |bch| {
                bch.iter(|| {
                    let mut r = first.clone();
                    black_box(sweep(&spec, &mut r))
                })
            });
            let mut swept = first.clone();
            sweep(&spec, &mut swept);
            g.bench_function(BenchmarkId::new(format!("cpu_stage_{p}"), n), |bch| {
                bch.iter(|| {
                    let mut r = swept.clone();
                    black_box(check(&spec, 0, &mut r, &alts, p).unwrap())
                })
            });
            if p == Precision::F32 {
                g.bench_function(BenchmarkId::new("verify_gate_and_f64_sweep", n), |bch| {
                    bch.iter(|| {
                        let mut r = swept.clone();
                        black_box(gate_and_sweep(&spec, 0, &mut r).unwrap())
                    })
                });
            }
        }
        g.bench_function(BenchmarkId::new("exact_cpu", n), |bch| {
            bch.iter(|| black_box(build_range(&spec, 0..n, &|_| {}).unwrap()))
        });
        g.finish();
    }
}

criterion::criterion_group!(benches, bench::gpu_build);

criterion::criterion_main!(benches);
