//! The CPU builder: reproducible bytes, shards that tile the whole build, and
//! suspect-node detection.

use crate::common::build_cpu_grids;
use omnisynth::internal::table::build::suspect_nodes;
use omnisynth::table::{to_bytes, GridSpec};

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
