//! `omnisynth compare`, `design` and `build --layout` end to end: compare's
//! JSON agrees with the library's exact times, a CSV of pairs is read, the
//! SVG is well formed, design is reproducible, and the GPU backend refuses
//! other layouts in one line.

use crate::common::{run, stderr, stdout};
use omnisynth::compare::{compare, Disc, Entry, Scale};
use omnisynth::Layout;
use serde_json::Value;
use std::path::PathBuf;

/// A scratch file path of this test process.
fn scratch(name: &str) -> PathBuf {
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("cli-compare-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// The JSON object a successful run printed.
fn json(args: &[&str]) -> Value {
    let o = run(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    serde_json::from_str(stdout(&o).trim()).unwrap()
}

/// The default layouts on 40 sampled pairs: the statistics are the
/// library's on the same pairs (exact solve_with times), and the wins sum to 1.
#[test]
fn compare_json_matches_the_library() {
    let v = json(&["compare", "--samples", "40", "--seed", "5", "--json", "--quiet"]);
    let specs = ["kiwi", "xdrive", "mecanum:0.5,0.4"];
    let entries: Vec<Entry> = specs
        .iter()
        .map(|s| {
            let l = match *s {
                "kiwi" => Layout::kiwi(),
                "xdrive" => Layout::xdrive(),
                _ => Layout::mecanum(0.5, 0.4).unwrap(),
            };
            Entry::new(*s, l, Scale::default()).unwrap()
        })
        .collect();
    let pairs = Disc { samples: 40, seed: 5, ..Disc::default() }.sample().unwrap();
    let c = compare(&entries, &pairs, &|_| {}).unwrap();
    let layouts = v["layouts"].as_array().unwrap();
    assert_eq!(layouts.len(), 3);
    assert_eq!(v["pairs"], 40);
    assert_eq!(v["exact"], true);
    let mut wins = 0.0;
    for (l, j) in layouts.iter().enumerate() {
        assert_eq!(j["name"], specs[l]);
        assert_eq!(j["mean"].as_f64().unwrap(), c.stats[l].mean);
        assert_eq!(j["max"].as_f64().unwrap(), c.stats[l].max);
        assert_eq!(j["p95"].as_f64().unwrap(), c.stats[l].p95);
        wins += j["fastest"].as_f64().unwrap();
    }
    assert!((wins - 1.0).abs() < 1e-12);
}

/// Pairs from a CSV (a header, a comment, 3- and 6-column lines), the SVG
/// written, the human report naming every layout; a bad CSV line is one
/// error line naming it.
#[test]
fn compare_reads_csv_and_writes_svg() {
    let csv = scratch("pairs.csv");
    std::fs::write(
        &csv,
        "x0,y0,t0,x1,y1,t1\n# a comment\n0,0,0,1,2,0.5\n1,1,0.2,-1,0.5,3\n2,0,1\n",
    )
    .unwrap();
    let svg = scratch("cmp.svg");
    let o = run(&[
        "compare",
        "--layout",
        "kiwi",
        "--layout",
        "xdrive",
        "--goals",
        csv.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        out.contains("3 start/goal pairs") && out.contains("kiwi") && out.contains("xdrive"),
        "{out}"
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    roxmltree::Document::parse(&text).expect("the SVG is well-formed XML");
    std::fs::write(&csv, "0,0,0,1,2\n").unwrap();
    let o = run(&["compare", "--goals", csv.to_str().unwrap(), "--quiet"]);
    let e = stderr(&o);
    assert!(!o.status.success() && e.lines().count() == 1 && e.contains("line 1"), "{e}");
}

/// design: the same command twice gives the same search (JSON minus the
/// wall time); the best is no worse than the X drive it starts from.
#[test]
fn design_is_reproducible() {
    let args = ["design", "--samples", "40", "--evals", "6", "--json", "--quiet"];
    let (mut a, mut b) = (json(&args), json(&args));
    a["wall_s"] = Value::Null;
    b["wall_s"] = Value::Null;
    assert_eq!(a, b);
    assert_eq!(a["history"].as_array().unwrap().len(), 6);
    let best = a["best"]["value"].as_f64().unwrap();
    let x = a["presets"].as_array().unwrap().iter().find(|p| p["layout"] == "xdrive").unwrap();
    assert!(best <= x["value"].as_f64().unwrap() * (1.0 + 1e-9));
    let o = run(&["design", "--family", "mecanum", "--quiet"]);
    assert!(!o.status.success() && stderr(&o).contains("unknown family"));
}

/// build --layout: a small X drive table builds on the CPU and records its
/// layout (format version 3); the GPU backend refuses it in one line.
#[test]
fn build_layout_tables() {
    let out = scratch("x.omt");
    let path = out.to_str().unwrap();
    let build = |backend: &str| {
        run(&[
            "build",
            "--layout",
            "xdrive",
            "--out",
            path,
            "--extent",
            "1",
            "--xy-cells",
            "2",
            "--theta-cells",
            "4",
            "--inner",
            "none",
            "--backend",
            backend,
            "--quiet",
        ])
    };
    let o = build("cpu");
    assert!(o.status.success(), "{}", stderr(&o));
    let t = omnisynth::table::Table::load(&out).unwrap();
    assert!(t.check_layout(&Layout::xdrive()).is_ok());
    assert_eq!(t.data().header.format_version, 3);
    let o = build("gpu");
    let e = stderr(&o);
    assert!(!o.status.success() && e.lines().count() == 1, "{e}");
    assert!(e.contains("kiwi only") && e.contains("xdrive") && e.contains("--backend cpu"), "{e}");
}
