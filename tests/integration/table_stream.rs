//! Streaming builds (`TableBuilder::write_to`): the same bytes as an
//! in-memory build, resumed after a failure at any chunk to the same bytes,
//! partial files refused by every reader, and mapped tables answering as
//! tables read into memory do.

use crate::common::Rng;
use omnisynth::table::{
    Backend, BuildReport, Cpu, GridSpec, InnerGrid, NodeRecord, Shard, Table, TableBuilder,
};
use omnisynth::{Error, Pose};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A fresh scratch directory.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("omnisynth-stream-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The grid of these tests: 2,457 main nodes and an inner grid, with a
/// far field where some sweeps improve nodes.
fn builder() -> TableBuilder<'static> {
    TableBuilder::new(GridSpec::new(6.0, 12, 12).unwrap())
        .inner(InnerGrid::Grid(GridSpec::new(1.0, 4, 12).unwrap()))
        .command("stream test")
}

/// The exact CPU backend that fails once `fail_at` chunks have been built:
/// an interrupted build, in process.
struct Failing {
    fail_at: u64,
    chunks: AtomicU64,
}

impl Backend for Failing {
    fn name(&self) -> String {
        Cpu.name()
    }
    fn build_grid(
        &self,
        spec: &GridSpec,
        range: Range<u64>,
        progress: &(dyn Fn(u64) + Sync),
    ) -> omnisynth::Result<(Vec<NodeRecord>, BuildReport)> {
        Cpu.build_grid(spec, range, progress)
    }
    fn build_chunk(
        &self,
        spec: &GridSpec,
        range: Range<u64>,
        progress: &(dyn Fn(u64) + Sync),
    ) -> omnisynth::Result<(Vec<NodeRecord>, BuildReport)> {
        if self.chunks.fetch_add(1, Ordering::SeqCst) == self.fail_at {
            return Err(Error::Backend { backend: "cpu".into(), message: "interrupted".into() });
        }
        Cpu.build_chunk(spec, range, progress)
    }
}

fn files_in(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// A streamed build writes the bytes of the in-memory build (whole tables
/// and shards), with the same sweep statistics.
#[test]
fn streamed_builds_equal_in_memory_builds() {
    let d = scratch("equal");
    let whole = builder().build(&Cpu).unwrap();
    let a = d.join("memory.omt");
    whole.write(&a).unwrap();
    let b = d.join("streamed.omt");
    let s = builder().chunk_nodes(300).write_to(&b, &Cpu).unwrap();
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    assert_eq!(s.header, whole.header_as_written());
    assert_eq!((s.report.sweeps, s.report.improved), (whole.report.sweeps, whole.report.improved));
    assert!(whole.report.sweeps >= 1);
    for k in 0..3 {
        let shard = Some(Shard::new(k, 3).unwrap());
        let m = d.join(format!("m{k}.omt"));
        builder().shard(shard).build(&Cpu).unwrap().write(&m).unwrap();
        let p = d.join(format!("s{k}.omt"));
        builder().shard(shard).chunk_nodes(97).write_to(&p, &Cpu).unwrap();
        assert_eq!(std::fs::read(&m).unwrap(), std::fs::read(&p).unwrap(), "shard {k}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

trait AsWritten {
    fn header_as_written(&self) -> omnisynth::table::Header;
}

impl AsWritten for omnisynth::table::Built {
    fn header_as_written(&self) -> omnisynth::table::Header {
        let bytes = omnisynth::table::to_bytes(&self.header, &self.records).unwrap();
        omnisynth::table::TableData::from_bytes(&bytes).unwrap().header
    }
}

/// A build that fails at a random chunk leaves a partial file that every
/// reader refuses as incomplete; resumed, it finishes to the bytes of an
/// uninterrupted build. Without `resume` the partial file is removed and
/// the build starts afresh.
#[test]
fn interrupted_builds_resume_to_the_same_bytes() {
    let d = scratch("resume");
    let want = d.join("want.omt");
    builder().chunk_nodes(256).write_to(&want, &Cpu).unwrap();
    let want = std::fs::read(&want).unwrap();
    let chunks = (want.len() as u64 / 16).div_ceil(256);
    let mut rng = Rng::new(0x5172_EA11);
    for round in 0..3 {
        let out = d.join(format!("t{round}.omt"));
        let fail_at = rng.below(chunks);
        let failing = Failing { fail_at, chunks: AtomicU64::new(0) };
        let e = builder().chunk_nodes(256).write_to(&out, &failing).unwrap_err();
        assert!(e.to_string().contains("interrupted"), "{e}");
        assert!(!out.exists());
        let partial: Vec<String> = files_in(&d)
            .into_iter()
            .filter(|f| f.starts_with(&format!(".t{round}.omt.")))
            .collect();
        assert_eq!(partial.len(), 1, "{partial:?}");
        let p = d.join(&partial[0]);
        for e in [
            omnisynth::table::read(&p).unwrap_err(),
            Table::load(&p).unwrap_err(),
            Table::load_mapped(&p).unwrap_err(),
        ] {
            assert!(matches!(e, Error::IncompleteTable { .. }), "{e:?}");
            assert!(e.to_string().contains("incomplete table file"), "{e}");
        }
        // The partial file belongs to this (live) process: make it a dead writer's.
        let dead = d.join(partial[0].replace(&format!(".{}.", std::process::id()), ".999999999."));
        std::fs::rename(&p, &dead).unwrap();
        let s = builder().chunk_nodes(256).resume(true).write_to(&out, &Cpu).unwrap();
        assert_eq!(s.resumed_from, Some(fail_at * 256), "round {round}");
        assert_eq!(std::fs::read(&out).unwrap(), want, "round {round}: fail at chunk {fail_at}");
        assert_eq!(files_in(&d).iter().filter(|f| f.starts_with('.')).count(), 0);
    }
    // Without resume: removed, and built afresh.
    let out = d.join("fresh.omt");
    let failing = Failing { fail_at: 2, chunks: AtomicU64::new(0) };
    builder().chunk_nodes(256).write_to(&out, &failing).unwrap_err();
    let p = files_in(&d).into_iter().find(|f| f.starts_with(".fresh.omt.")).unwrap();
    let dead = d.join(p.replace(&format!(".{}.", std::process::id()), ".999999999."));
    std::fs::rename(d.join(&p), &dead).unwrap();
    let s = builder().chunk_nodes(256).write_to(&out, &Cpu).unwrap();
    assert_eq!(s.resumed_from, None);
    assert_eq!(s.removed, vec![(dead, Some(512))]);
    assert_eq!(std::fs::read(&out).unwrap(), want);
    let _ = std::fs::remove_dir_all(&d);
}

/// A mapped table answers every lookup exactly as the same table read into
/// memory, bit for bit, and holds no per-node arrays.
#[test]
fn mapped_tables_answer_as_tables_in_memory() {
    let d = scratch("mapped");
    let p = d.join("t.omt");
    builder().write_to(&p, &Cpu).unwrap();
    let mem = Table::from_data(omnisynth::table::read(&p).unwrap()).unwrap();
    let map = Table::load_mapped(&p).unwrap();
    assert!(map.is_mapped() && !mem.is_mapped());
    assert_eq!(map.records(), mem.records());
    let mut rng = Rng::new(0x3A99_ED01);
    for _ in 0..20_000 {
        let r = 6.5 * rng.unit().sqrt();
        let a = std::f64::consts::TAU * rng.unit();
        let th = std::f64::consts::PI * (2.0 * rng.unit() - 1.0);
        let g = Pose::new(r * a.cos(), r * a.sin(), th);
        assert_eq!(map.cost_relative(&g).to_bits(), mem.cost_relative(&g).to_bits(), "{g:?}");
        let (lm, lb) = (map.lower_bound_relative(&g), mem.lower_bound_relative(&g));
        assert_eq!(lm.to_bits(), lb.to_bits(), "{g:?}");
    }
    for g in [Pose::new(0.3, 0.1, 0.2), Pose::new(4.0, -1.0, 2.5)] {
        let o = Pose::IDENTITY;
        assert_eq!(map.solve(&o, &g).unwrap().time(), mem.solve(&o, &g).unwrap().time());
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// Where [`mapped_rss_probe`] finds its table (set by
/// [`mapped_tables_keep_anonymous_memory_small`] for its child process).
const RSS_TABLE_VAR: &str = "OMNISYNTH_TEST_RSS_TABLE";

/// Grid of the memory test: a large extent keeps it fast to build (the far
/// field is tangent-only), ~1.3 million nodes, a 20 MB file.
fn rss_builder() -> TableBuilder<'static> {
    TableBuilder::new(GridSpec::new(2000.0, 200, 36).unwrap())
        .inner(InnerGrid::None)
        .command("rss test")
}

/// A mapped table opens and answers queries while this process's
/// anonymous memory grows by a small fraction of the table's size, where the
/// same table read into memory grows it by the whole size. Loading leaves
/// the resident set small too; lookups then map the file's pages they touch
/// (in the kernel's fault-around blocks of 64 KiB: on this 20 MB table even
/// queries near the start touch most of them), which are the page cache's,
/// dropped again under memory pressure, not the process's. Measured
/// from `/proc/self/status` in a child process (this test binary rerun on
/// [`mapped_rss_probe`] alone), so that no other test's allocations count.
#[cfg(target_os = "linux")]
#[test]
fn mapped_tables_keep_anonymous_memory_small() {
    let d = scratch("rss");
    let p = d.join("t.omt");
    rss_builder().write_to(&p, &Cpu).unwrap();
    let o = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["table_stream::mapped_rss_probe", "--exact", "--ignored", "--nocapture"])
        .args(["--test-threads", "1"])
        .env(RSS_TABLE_VAR, &p)
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.contains("1 passed") && out.contains("mapped table of"), "{out}");
    let _ = std::fs::remove_dir_all(&d);
}

/// `n` seeded goals with |p| up to `radius`.
fn goals_within(rng: &mut Rng, n: usize, radius: f64) -> Vec<Pose> {
    (0..n)
        .map(|_| {
            let (x, y, th) = rng.disc_goal(radius);
            Pose::new(x, y, th)
        })
        .collect()
}

/// The measurement of [`mapped_tables_keep_anonymous_memory_small`], run by
/// it in a child process (ignored otherwise: it needs the table it builds).
#[cfg(target_os = "linux")]
#[test]
#[ignore = "run by mapped_tables_keep_anonymous_memory_small in a child process"]
fn mapped_rss_probe() {
    use omnisynth::internal::table::sys::Memory;
    let p =
        std::env::var_os(RSS_TABLE_VAR).expect("run by mapped_tables_keep_anonymous_memory_small");
    let size = std::fs::metadata(&p).unwrap().len();
    let mut rng = Rng::new(0x55AA_0022);
    // Goals near the start (where a robot's queries are), then everywhere.
    let near = goals_within(&mut rng, 20_000, 100.0);
    let far = goals_within(&mut rng, 20_000, 1900.0);
    let before = Memory::now().unwrap();
    let map = Table::load_mapped(&p).unwrap();
    let loaded = Memory::now().unwrap();
    let near_costs: Vec<f64> = near.iter().map(|g| map.cost_relative(g)).collect();
    let queried_near = Memory::now().unwrap();
    let far_costs: Vec<f64> = far.iter().map(|g| map.cost_relative(g)).collect();
    let after = Memory::now().unwrap();
    assert!(map.is_mapped());
    let grew = |m: Memory| (m.anon.saturating_sub(before.anon), m.rss.saturating_sub(before.rss));
    let ((la, lr), (na, nr), (fa, fr)) = (grew(loaded), grew(queried_near), grew(after));
    println!(
        "mapped table of {size} bytes: RssAnon/VmRSS growth +{la}/+{lr} loaded, \
         +{na}/+{nr} after {} near lookups, +{fa}/+{fr} after {} more everywhere",
        near.len(),
        far.len()
    );
    assert!(lr < size / 16, "loading grew the resident set by {lr} bytes ({size}-byte table)");
    assert!(na < size / 16, "near lookups grew anonymous memory by {na} bytes ({size} bytes)");
    assert!(fa < size / 16, "anonymous memory grew by {fa} bytes for a {size}-byte table");
    // The measurement sees a table read into memory: it grows by the file's size.
    let mem = Table::from_data(omnisynth::table::read(&p).unwrap()).unwrap();
    let grown = Memory::now().unwrap().anon.saturating_sub(after.anon);
    assert!(grown > size * 9 / 10, "a table read into memory grew RssAnon by only {grown} bytes");
    for (g, c) in near.iter().chain(&far).zip(near_costs.iter().chain(&far_costs)) {
        assert!(c.is_finite() && *c > 0.0, "{g:?}: {c}");
        assert_eq!(mem.cost_relative(g).to_bits(), c.to_bits(), "{g:?}");
    }
}

/// A backend whose chunks come already swept (as the GPU's do): the exact
/// CPU build of each chunk, its own sweep included, with the nodes `lost`
/// then given no time (`+∞`, a record any neighbour's seed replaces).
struct ChunkSwept {
    lost: Vec<u64>,
}

impl Backend for ChunkSwept {
    fn name(&self) -> String {
        Cpu.name()
    }
    fn build_grid(
        &self,
        spec: &GridSpec,
        range: Range<u64>,
        progress: &(dyn Fn(u64) + Sync),
    ) -> omnisynth::Result<(Vec<NodeRecord>, BuildReport)> {
        let first = range.start;
        let (mut recs, report) = Cpu.build_grid(spec, range.clone(), progress)?;
        for &i in self.lost.iter().filter(|i| range.contains(i)) {
            recs[(i - first) as usize].time = f32::INFINITY;
        }
        Ok((recs, report))
    }
    fn sweeps_within_chunks(&self) -> bool {
        true
    }
}

/// A streamed build from chunks swept within themselves sweeps from the
/// chunks' seams only: a node lost on a seam (its chunk's first heading
/// layer) is recovered from the next chunk's neighbour, while one lost in
/// a chunk's interior stays lost — the backend vouched for it — until a
/// full sweep over the same records, which recovers exactly that one.
#[test]
fn chunk_swept_backends_are_swept_from_their_seams_only() {
    use omnisynth::internal::table::build::sweep_f64;
    let spec = GridSpec::new(6.0, 12, 12).unwrap();
    let n = spec.node_count();
    let at = |ijk: (u32, u32, u32)| (0..n).find(|&x| spec.ijk(x) == ijk).unwrap();
    // Chunks of four heading layers: layers 4 and 7 are seams of the second.
    let chunk = 4 * spec.slice_len();
    let (seam, interior) = (at((3, 3, 4)), at((9, 9, 5)));
    let d = scratch("seams");
    let p = d.join("seams.omt");
    let b = TableBuilder::new(spec).command("seam test").chunk_nodes(chunk);
    let backend = ChunkSwept { lost: vec![seam, interior] };
    let s = b.write_to(&p, &backend).unwrap();
    assert_eq!(s.report.improved, 1, "{:?}", s.report);
    let data = omnisynth::table::TableData::from_bytes(&std::fs::read(&p).unwrap()).unwrap();
    let mut recs = data.records.to_vec();
    let exact = Cpu.build_grid(&spec, 0..n, &|_| {}).unwrap().0;
    let (got, want) = (recs[seam as usize].time, exact[seam as usize].time);
    assert!((got - want).abs() <= 1e-6 * want, "seam node: {got} vs the exact {want}");
    assert!(recs[interior as usize].time.is_infinite(), "the interior node was swept");
    let again = sweep_f64(&spec, 0, &mut recs, None);
    assert_eq!(again.improved, 1, "{again:?}");
    assert!(recs[interior as usize].time.is_finite());
    let _ = std::fs::remove_dir_all(&d);
}
