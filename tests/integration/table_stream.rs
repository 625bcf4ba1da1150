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
