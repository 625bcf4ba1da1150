//! The CPU builder: reproducible bytes, shards that tile the whole build, and
//! suspect-node detection.

use omnisynth::internal::table::build::suspect_nodes;
use omnisynth::table::{to_bytes, GridSpec};

/// The exact CPU build of `grids` (or one shard `(k, n)` of them): header and records.
fn build_cpu_grids(
    grids: &omnisynth::table::TableGrids,
    shard: Option<(u64, u64)>,
    command: &str,
) -> (omnisynth::table::Header, Vec<omnisynth::table::NodeRecord>) {
    use omnisynth::table::{Cpu, InnerGrid, Shard, TableBuilder};
    let inner = grids.inner.map_or(InnerGrid::None, InnerGrid::Grid);
    let shard = shard.map(|(index, count)| Shard { index, count });
    let b = TableBuilder::new(grids.outer).inner(inner).shard(shard).command(command);
    let built = b.build(&Cpu).unwrap();
    (built.header, built.records)
}

#[test]
fn rebuild_gives_identical_bytes_and_shards_tile_the_build() {
    let spec = GridSpec::new(3.0, 6, 8).unwrap();
    let (h1, r1) = build_cpu_grids(&spec.into(), None, "test");
    let (h2, r2) = build_cpu_grids(&spec.into(), None, "test");
    assert_eq!(to_bytes(&h1, &r1).unwrap(), to_bytes(&h2, &r2).unwrap());
    let mut joined = Vec::new();
    for k in 0..3 {
        let (h, r) = build_cpu_grids(&spec.into(), Some((k, 3)), "test");
        assert_eq!(h.first_node, joined.len() as u64);
        assert_eq!(h.node_count, r.len() as u64);
        joined.extend(r);
    }
    assert_eq!(joined, r1);
    assert!(suspect_nodes(&spec, 0, &r1).is_empty(), "an exact build has no suspect nodes");
    // a node made wrong on purpose is caught
    let mut bad = r1.clone();
    bad[40].time += 3.0;
    assert_eq!(suspect_nodes(&spec, 0, &bad), vec![40]);
}
