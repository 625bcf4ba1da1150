//! Developer aid: build a table without the CLI (`cargo run --release --example build_table -- OUT R N M`).
use omnisynth::table::{build_cpu, write_atomic, GridSpec};
fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let spec = GridSpec::new(a[1].parse().unwrap(), a[2].parse().unwrap(), a[3].parse().unwrap()).unwrap();
    let t0 = std::time::Instant::now();
    let (h, r) = build_cpu(&spec, None, &format!("build_table {}", a.join(" ")), &|_| {}).unwrap();
    eprintln!("{} nodes in {:?}", r.len(), t0.elapsed());
    write_atomic(&a[0], &h, &r).unwrap();
}
