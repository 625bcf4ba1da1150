//! How far from the start each family is optimal, measured on a table's nodes
//! (`cargo run --release -p omnisynth-tools --bin family_extent [-- TABLE]`).
use omnisynth::table::Table;
use omnisynth::Family;
fn main() {
    let t = match std::env::args().nth(1) {
        Some(p) => Box::leak(Box::new(Table::load(p).expect("table"))),
        None => Table::embedded(),
    };
    let s = *t.spec();
    for f in Family::ALL {
        let mut far: f64 = 0.0;
        let mut at = None;
        for (i, r) in t.records().iter().enumerate() {
            if r.family() == Some(f) {
                let p = s.node_pose(i as u64);
                let d = p.x.hypot(p.y);
                if d <= s.extent && d > far {
                    far = d;
                    at = Some(p);
                }
            }
        }
        println!("{f:8} optimal out to |p| = {far:.3} (node {at:?})");
    }
}
