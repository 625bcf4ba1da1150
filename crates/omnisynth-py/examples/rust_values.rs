//! The Rust library's answers for the Python tests to compare with: for each
//! goal (and start) of a file, the exact solve, the embedded table's cost,
//! lower bound and seeded solve.
//!
//! Usage: `rust_values QUERIES.f64` where the file holds little-endian f64
//! sextuples `(sx, sy, stheta, gx, gy, gtheta)`. Prints one JSON object per
//! query; numbers are printed in Rust's shortest round-trip form, so Python's
//! `float()` reads back the very same f64.

use omnisynth::table::Table;
use omnisynth::Pose;

/// A number as JSON (non-finite ones as strings Python's `float()` reads).
fn num(v: f64) -> String {
    if v.is_finite() {
        format!("{v:?}")
    } else {
        format!("\"{v}\"")
    }
}

/// A result as a JSON value: the number, or `{"error": message}`.
fn res(r: omnisynth::Result<f64>) -> String {
    match r {
        Ok(v) => num(v),
        Err(e) => format!("{{\"error\": {:?}}}", e.to_string()),
    }
}

fn main() {
    let path = std::env::args().nth(1).expect("usage: rust_values QUERIES.f64");
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let table = Table::embedded();
    for c in bytes.chunks_exact(48) {
        let f = |k: usize| f64::from_le_bytes(c[8 * k..8 * k + 8].try_into().unwrap());
        let start = Pose::new(f(0), f(1), f(2));
        let goal = Pose::new(f(3), f(4), f(5));
        let solved = omnisynth::solve(&start, &goal);
        let (time, family, structure, segments) = match &solved {
            Ok(t) => (
                num(t.time()),
                format!("{:?}", t.family().name()),
                format!("{:?}", t.structure()),
                format!(
                    "[{}]",
                    t.segments()
                        .iter()
                        .map(|s| format!(
                            "[{}, {}, {}, {}]",
                            num(s.controls()[0]),
                            num(s.controls()[1]),
                            num(s.controls()[2]),
                            num(s.duration())
                        ))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ),
            Err(e) => (
                format!("{{\"error\": {:?}}}", e.to_string()),
                "null".into(),
                "null".into(),
                "null".into(),
            ),
        };
        println!(
            "{{\"time\": {time}, \"family\": {family}, \"structure\": {structure}, \"segments\": {segments}, \
             \"cost\": {}, \"lower_bound\": {}, \"table_time\": {}}}",
            res(table.cost(&start, &goal)),
            res(table.lower_bound(&start, &goal)),
            res(table.solve(&start, &goal).map(|t| t.time())),
        );
    }
}
