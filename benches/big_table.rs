//! Criterion bench of a large table (10,562,580 nodes, a 169 MB file):
//! load time and lookup cost of the table memory-mapped (`Table::load`,
//! which maps files over `MAP_ABOVE_BYTES`, with the file's pages cold —
//! evicted from the page cache before each load — and warm) against the
//! same table read into memory (what `Table::load` did before, and still
//! does for small files) and the default (embedded) table.
//!
//! The table (extent 2000, 580 cells, 36 headings, no inner grid: the far
//! field is tangent-only, so it builds in minutes) is built once, by a
//! streaming, resumable build, to a cache path under `target/bench-cache/`
//! and reused by later runs: the first run takes about five minutes on two
//! cores before it measures anything. `OMNISYNTH_BIG_TABLE=FILE` uses
//! another table file instead. Before the criterion groups, one-off figures
//! (load seconds and the growth of `RssAnon` and `VmRSS` from
//! `/proc/self/status`) are printed. `cargo bench --bench big_table`;
//! benches/README.md has the figures of this machine.
use criterion::Criterion;
use omnisynth::internal::table::sys::Memory;
use omnisynth::table::{read, Cpu, GridSpec, InnerGrid, Table, TableBuilder};
use omnisynth::Pose;
use omnisynth_testkit::Rng;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The bench table's grid: extent, cells across, headings.
const GRID: (f64, u32, u32) = (2000.0, 580, 36);
/// Queries per lookup variant.
const QUERIES: usize = 4096;
/// Relative goals near the start (|p| up to this), as a planner asks.
const NEAR: f64 = 20.0;

/// `n` seeded goals with |p| up to `r`.
fn queries(n: usize, r: f64) -> Vec<Pose> {
    let mut rng = Rng(22);
    (0..n)
        .map(|_| {
            let (x, y, th) = rng.disc_goal(r);
            Pose::new(x, y, th)
        })
        .collect()
}

/// The bench table's path: `OMNISYNTH_BIG_TABLE`, or the cache under
/// `target/`, built (or an interrupted build of it resumed) if missing.
fn table_path() -> PathBuf {
    if let Some(p) = std::env::var_os("OMNISYNTH_BIG_TABLE") {
        return PathBuf::from(p);
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench-cache");
    std::fs::create_dir_all(&dir).unwrap();
    let (e, n, m) = GRID;
    let path = dir.join(format!("big-{e}-{n}-{m}.omt"));
    if !path.exists() {
        eprintln!("building the bench table once (minutes): {}", path.display());
        let t0 = Instant::now();
        TableBuilder::new(GridSpec::new(e, n, m).unwrap())
            .inner(InnerGrid::None)
            .command("omnisynth bench big_table")
            .resume(true)
            .write_to(&path, &Cpu)
            .unwrap();
        eprintln!("built in {:.0} s", t0.elapsed().as_secs_f64());
    }
    path
}

/// Evict `path`'s pages from the page cache (`POSIX_FADV_DONTNEED`), so that
/// the next load reads it from the disk: a cold start.
fn evict(path: &Path) {
    use std::os::fd::AsRawFd;
    let f = std::fs::File::open(path).unwrap();
    f.sync_all().unwrap();
    // SAFETY: a plain call on an open descriptor.
    let rc = unsafe { libc::posix_fadvise(f.as_raw_fd(), 0, 0, libc::POSIX_FADV_DONTNEED) };
    assert_eq!(rc, 0, "posix_fadvise failed");
}

/// Load with `load`, printing its seconds and memory growth.
fn one_off(what: &str, load: impl FnOnce() -> Table, qs: &[Pose]) -> Table {
    let before = Memory::now().unwrap_or_default();
    let t0 = Instant::now();
    let t = load();
    let secs = t0.elapsed().as_secs_f64();
    let loaded = Memory::now().unwrap_or_default();
    let t1 = Instant::now();
    let sum: f64 = qs.iter().map(|q| t.cost_relative(q)).sum();
    let per = t1.elapsed().as_secs_f64() / qs.len() as f64;
    let after = Memory::now().unwrap_or_default();
    let mb = |a: u64, b: u64| a.saturating_sub(b) as f64 / 1e6;
    println!(
        "{what}: load {secs:.3} s, RssAnon +{:.1} MB, VmRSS +{:.1} MB; \
         {} near lookups (first touch {:.2} us each): RssAnon +{:.1} MB, VmRSS +{:.1} MB [sum {sum:.3}]",
        mb(loaded.anon, before.anon),
        mb(loaded.rss, before.rss),
        qs.len(),
        per * 1e6,
        mb(after.anon, before.anon),
        mb(after.rss, before.rss),
    );
    t
}

fn bench(c: &mut Criterion) {
    let path = table_path();
    let size = std::fs::metadata(&path).unwrap().len();
    let near = queries(QUERIES, NEAR);
    println!("table {} ({size} bytes)", path.display());
    evict(&path);
    let mapped = one_off("mapped, cold", || Table::load(&path).unwrap(), &near);
    assert!(mapped.is_mapped(), "Table::load did not map a {size}-byte table");
    drop(mapped);
    let mapped = one_off("mapped, warm", || Table::load(&path).unwrap(), &near);
    let memory = one_off(
        "read into memory, warm",
        || Table::from_data(read(&path).unwrap()).unwrap(),
        &near,
    );
    let embedded = Table::embedded();

    let mut g = c.benchmark_group("big_table_load");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    g.bench_function("load_mapped_cold", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                evict(&path);
                let t0 = Instant::now();
                black_box(Table::load(&path).unwrap());
                total += t0.elapsed();
            }
            total
        })
    });
    g.bench_function("load_mapped_warm", |b| b.iter(|| black_box(Table::load(&path).unwrap())));
    g.bench_function("load_read_into_memory_warm", |b| {
        b.iter(|| black_box(Table::from_data(read(&path).unwrap()).unwrap()))
    });
    g.finish();

    let mut g = c.benchmark_group("big_table_lookup");
    let uniform = queries(QUERIES, GRID.0 * 0.95);
    let mut k = 0;
    for (name, t, qs) in [
        ("mapped_uniform", &mapped, &uniform),
        ("in_memory_uniform", &memory, &uniform),
        ("mapped_near", &mapped, &near),
        ("in_memory_near", &memory, &near),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                k = (k + 1) % QUERIES;
                black_box(t.cost_relative(black_box(&qs[k])))
            })
        });
    }
    let default_qs = queries(QUERIES, embedded.spec().extent);
    g.bench_function("default_table_uniform", |b| {
        b.iter(|| {
            k = (k + 1) % QUERIES;
            black_box(embedded.cost_relative(black_box(&default_qs[k])))
        })
    });
    // Cold lookups: the file's pages evicted before each pass of 256 queries.
    g.sample_size(10);
    g.bench_function("mapped_uniform_cold_pages", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                evict(&path);
                let t0 = Instant::now();
                for q in &uniform[..256] {
                    black_box(mapped.cost_relative(black_box(q)));
                }
                total += t0.elapsed() / 256;
            }
            total
        })
    });
    g.finish();
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c);
    c.final_summary();
}
