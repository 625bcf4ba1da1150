//! The embedded extremal atlas (`tables/atlas.bin`) is current: it decodes to
//! exactly what `Atlas::build` computes now (regenerate it with
//! `cargo run --release -p omnisynth-tools --bin gen_atlas` after changing the sweep), and
//! its compact form round-trips.
use omnisynth::internal::solver::atlas::Atlas;

#[test]
fn embedded_atlas_matches_a_fresh_build() {
    let stored = Atlas::embedded().expect("tables/atlas.bin decodes");
    let built = Atlas::build();
    assert_eq!(
        stored.size(),
        built.size(),
        "regenerate: cargo run --release -p omnisynth-tools --bin gen_atlas"
    );
    assert!(
        stored == built,
        "tables/atlas.bin is stale: cargo run --release -p omnisynth-tools --bin gen_atlas"
    );
    assert_eq!(Atlas::from_bytes(&built.to_bytes()).as_ref(), Some(&built));
    let (bins, seeds) = built.size();
    assert!(bins > 10_000 && seeds > bins, "{bins} bins, {seeds} seeds");
}

#[test]
fn damaged_atlas_bytes_are_rejected() {
    let bytes = Atlas::build().to_bytes();
    for cut in [0, 7, 8, 15, 16, bytes.len() / 2, bytes.len() - 1] {
        assert!(Atlas::from_bytes(&bytes[..cut]).is_none(), "truncated at {cut}");
    }
    let mut longer = bytes.clone();
    longer.push(0);
    assert!(Atlas::from_bytes(&longer).is_none());
    let mut bad = bytes;
    bad[0] ^= 1;
    assert!(Atlas::from_bytes(&bad).is_none());
}
