//! Regenerate the embedded extremal atlas, `tables/atlas.bin`
//! (`cargo run --release -p omnisynth-tools --bin gen_atlas`): build it from scratch
//! ([`omnisynth::internal::solver::atlas::Atlas::build`]) and write its compact form. Run it
//! after any change to the atlas's sweep or bins; `tests/atlas.rs` fails
//! until the file is current.
use omnisynth::internal::solver::atlas::Atlas;

fn main() -> std::io::Result<()> {
    let t0 = std::time::Instant::now();
    let atlas = Atlas::build();
    let bytes = atlas.to_bytes();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tables/atlas.bin");
    std::fs::write(path, &bytes)?;
    let (bins, seeds) = atlas.size();
    println!(
        "{path}: {bins} bins, {seeds} seeds, {} bytes (built in {:.2} s)",
        bytes.len(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
