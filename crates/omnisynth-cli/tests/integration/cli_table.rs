//! The table subcommands of the `omnisynth` binary, end to end: `build` a tiny
//! table, then `info`, `lookup`, `diff`, `merge` and `plot` on it.

use super::common::{run, run_stdin, stderr, stdout};
use omnisynth::table::{self, GridSpec};
use serde_json::Value;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::OnceLock;

const TINY: [&str; 7] = ["--extent", "2", "--xy-cells", "4", "--theta-cells", "6", "--quiet"];

fn ok(o: &Output, what: &str) -> String {
    assert!(o.status.success(), "{what}: status {:?}, stderr {}", o.status, stderr(o));
    stdout(o)
}

fn json(o: &Output, what: &str) -> Value {
    let out = ok(o, what);
    assert_eq!(out.lines().count(), 1, "{what}: not one line: {out}");
    serde_json::from_str(out.trim()).unwrap_or_else(|e| panic!("{what}: bad JSON {out:?}: {e}"))
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// A fresh scratch directory for this test process.
fn scratch() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join(format!("cli-table-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    })
}

fn path_in(name: &str) -> String {
    scratch().join(name).display().to_string()
}

/// Build a table with the tiny grid plus `extra` arguments into `name`.
fn build(name: &str, extra: &[&str]) -> Output {
    let out = path_in(name);
    let mut args = vec!["build", "--out", out.as_str(), "--backend", "cpu"];
    args.extend_from_slice(&TINY);
    args.extend_from_slice(extra);
    run(&args)
}

/// The tiny table (extent 2, 4 xy cells, 6 heading cells: 180 nodes), built once.
fn tiny() -> &'static str {
    static T: OnceLock<String> = OnceLock::new();
    T.get_or_init(|| {
        let o = build("tiny.omt", &[]);
        assert!(o.status.success(), "build: {}", stderr(&o));
        assert!(stderr(&o).is_empty(), "--quiet build printed: {}", stderr(&o));
        path_in("tiny.omt")
    })
}

fn solve_time(x: f64, y: f64, th: f64) -> f64 {
    let v =
        json(&run(&["solve", &x.to_string(), &y.to_string(), &th.to_string(), "--json"]), "solve");
    f(&v["time"])
}

fn lookup(table: &str, x: f64, y: f64, th: f64, extra: &[&str]) -> Value {
    let (xs, ys, ts) = (x.to_string(), y.to_string(), th.to_string());
    let mut args =
        vec!["lookup", xs.as_str(), ys.as_str(), ts.as_str(), "--table", table, "--json"];
    args.extend_from_slice(extra);
    json(&run(&args), "lookup")
}

#[test]
fn build_writes_a_valid_table() {
    let data = table::read(tiny()).expect("the built table reads back");
    assert_eq!(*data.spec(), GridSpec::new(2.0, 4, 6).unwrap());
    assert_eq!(data.records().len(), 180);
    let p = &data.header.provenance;
    assert_eq!(p.backend, "cpu");
    assert_eq!(p.created_unix, 0, "CPU builds record no time");
    assert!(p.command.starts_with("omnisynth build --out "), "{}", p.command);
    assert!(
        p.command.ends_with("--extent 2 --xy-cells 4 --theta-cells 6 --quiet"),
        "{}",
        p.command
    );
    // every node holds the exact solver's time
    let spec = *data.spec();
    for idx in [0u64, 7, 42, 99, 179] {
        let g = spec.node_pose(idx);
        if g.x.hypot(g.y) > 0.0 {
            let t = solve_time(g.x, g.y, g.theta);
            let r = data.records()[idx as usize].time as f64;
            assert!((r - t).abs() <= 1e-5 * t.max(1.0), "node {idx}: table {r}, solve {t}");
        }
    }
}

#[test]
fn build_prints_a_summary_unless_quiet() {
    let out = path_in("loud.omt");
    let o =
        run(&["build", "--out", &out, "--extent", "1", "--xy-cells", "1", "--theta-cells", "1"]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    // The summary line, then the builder's sweep and gate report.
    assert!(err.lines().any(|l| l.contains("built 6 nodes") && l.contains("nodes/s")), "{err}");
    // an auto build without the gpu feature says so, and uses the CPU
    let o = run(&[
        "build",
        "--out",
        &out,
        "--extent",
        "1",
        "--xy-cells",
        "1",
        "--theta-cells",
        "1",
        "--backend",
        "auto",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    if !cfg!(feature = "gpu") {
        assert!(stderr(&o).contains("building on the CPU"), "{}", stderr(&o));
    }
}

#[test]
fn info_describes_the_table() {
    let text = ok(&run(&["info", tiny()]), "info");
    for want in [
        "version 1",
        "extent R = 2",
        "xy cells N = 4",
        "heading cells M = 6",
        "180",
        "h = 0.5",
        "cpu",
        "valid",
    ] {
        assert!(text.contains(want), "info lacks {want:?}:\n{text}");
    }
    let v = json(&run(&["info", tiny(), "--json"]), "info --json");
    assert_eq!(v["nodes"], 180);
    assert_eq!(v["format_version"], 1);
    assert_eq!(v["spec"]["xy_cells"], 4);
    assert_eq!(v["spec"]["theta_cells"], 6);
    assert_eq!(f(&v["extent"]), 2.0);
    assert_eq!(f(&v["h"]), 0.5);
    assert!((f(&v["dtheta"]) - PI / 3.0).abs() < 1e-15);
    assert_eq!(v["provenance"]["backend"], "cpu");
    assert_eq!(v["checksum"]["status"], "valid");
    let fam = v["families"].as_object().unwrap();
    let sum: u64 = fam.values().map(|c| c.as_u64().unwrap()).sum();
    assert_eq!(sum, 180, "{v}");
    assert!(f(&v["time"]["min"]) >= 0.0 && f(&v["time"]["max"]) > 0.0, "{v}");
    // without a file: the embedded table
    let v = json(&run(&["info", "--json"]), "info embedded");
    assert_eq!(v["file"], "embedded");
}

#[test]
fn lookup_at_nodes_equals_solve() {
    let spec = GridSpec::new(2.0, 4, 6).unwrap();
    for (i, j, k) in [(2, 2, 3), (4, 1, 1), (1, 2, 5), (3, 3, 0)] {
        let g = spec.node_pose_ijk(i, j, k);
        let v = lookup(tiny(), g.x, g.y, g.theta, &[]);
        assert_eq!(v["method"], "interpolated", "{v}");
        let (c, t) = (f(&v["cost"]), solve_time(g.x, g.y, g.theta));
        assert!((c - t).abs() <= 1e-5 * t, "node ({i},{j},{k}) {g:?}: lookup {c}, solve {t}");
    }
    // the same node seen through a symmetry (mirror y, reverse heading) and from another start
    let g = spec.node_pose_ijk(2, 2, 1);
    let t = solve_time(g.x, -g.y, -g.theta);
    let v = lookup(tiny(), g.x, -g.y, -g.theta, &[]);
    assert!((f(&v["cost"]) - t).abs() <= 1e-5 * t, "{v} vs {t}");
    let v = json(
        &run(&[
            "lookup",
            "1.5",
            "0.5",
            "0",
            "--from",
            "0.5",
            "0",
            "0",
            "--table",
            tiny(),
            "--json",
        ]),
        "lookup --from",
    );
    let t = solve_time(1.0, 0.5, 0.0);
    assert!((f(&v["cost"]) - t).abs() <= 1e-5 * t, "{v} vs {t}");
}

#[test]
fn lookup_off_node_and_outside() {
    for (x, y, th) in [(0.7, 0.3, 0.4), (-1.1, 0.6, 2.5), (0.2, -1.3, -1.0)] {
        let v = lookup(tiny(), x, y, th, &["--bound"]);
        assert_eq!(v["method"], "interpolated", "{v}");
        let (c, b, t) = (f(&v["cost"]), f(&v["bound"]), solve_time(x, y, th));
        assert!(c.is_finite() && c > 0.0, "{v}");
        assert!(b <= t + 1e-9, "bound {b} above the exact time {t} at ({x}, {y}, {th})");
        // a coarse table: the interpolation is near, not equal
        assert!((c - t).abs() < 1.5, "({x}, {y}, {th}): lookup {c}, solve {t}");
    }
    // outside the extent: the exact solver answers
    let v = lookup(tiny(), 3.0, 1.0, 0.5, &["--bound"]);
    assert_eq!(v["method"], "exact", "{v}");
    let t = solve_time(3.0, 1.0, 0.5);
    assert!((f(&v["cost"]) - t).abs() <= 1e-9 * t, "{v} vs {t}");
    assert!(f(&v["bound"]) <= t, "{v}");
    // the human report says which
    let text = ok(&run(&["lookup", "3", "1", "0.5", "--table", tiny()]), "lookup");
    assert!(text.contains("method     exact"), "{text}");
    let text = ok(&run(&["lookup", "0.5", "0.5", "0.5", "--table", tiny(), "--bound"]), "lookup");
    assert!(text.contains("method     interpolated") && text.contains("bound"), "{text}");
}

#[test]
fn lookup_embedded_and_physical_units() {
    let v = json(&run(&["lookup", "1", "2", "0.5", "--json"]), "lookup embedded");
    assert_eq!(v["table"], "embedded");
    let c_model = f(&v["cost"]);
    // L = 0.2 m, V = 0.5 m/s: positions scale by L, times by L/V
    let v = json(
        &run(&[
            "lookup",
            "0.2",
            "0.4",
            "0.5",
            "--wheel-distance",
            "0.2",
            "--rim-speed",
            "0.5",
            "--json",
            "--bound",
        ]),
        "lookup SI",
    );
    assert_eq!(v["units"], "SI");
    assert!((f(&v["cost"]) - 0.4 * c_model).abs() < 1e-12, "{v} vs {c_model}");
    assert!(f(&v["bound"]) <= f(&v["cost"]) + 1e-12, "{v}");
}

#[test]
fn lookup_batch() {
    let input = "x,y,theta\n0.7,0.3,0.4\n\n# comment\n3,1,0.5\n1,zz,0\n0.5,0.5\n";
    let o = run_stdin(&["lookup", "--batch", "-", "--table", tiny(), "--bound"], input);
    assert_eq!(o.status.code(), Some(2), "bad lines give status 2: {}", stderr(&o));
    let lines: Vec<Value> = stdout(&o).lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), 4, "{lines:?}");
    assert_eq!(lines[0]["line"], 2);
    assert_eq!(lines[0]["method"], "interpolated");
    assert!(f(&lines[0]["cost"]) > 0.0 && lines[0]["bound"].is_number());
    assert_eq!(lines[1]["line"], 5);
    assert_eq!(lines[1]["method"], "exact");
    assert!(lines[2]["error"].as_str().unwrap().starts_with("line 6: "), "{:?}", lines[2]);
    assert!(lines[3]["error"].as_str().unwrap().contains("found 2"), "{:?}", lines[3]);
    // all good: status 0, same numbers as single lookups
    let o = run_stdin(&["lookup", "--batch", "-", "--table", tiny()], "0.7,0.3,0.4\n");
    assert!(o.status.success());
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert_eq!(f(&v["cost"]), f(&lookup(tiny(), 0.7, 0.3, 0.4, &[])["cost"]));
}

#[test]
fn diff_with_itself_is_zero() {
    let v = json(&run(&["diff", tiny(), tiny(), "--json"]), "diff");
    let keys: Vec<&String> = v.as_object().unwrap().keys().collect();
    assert_eq!(keys.len(), 4, "{v}");
    assert_eq!(v["nodes"], 180);
    assert_eq!(f(&v["max_abs_dt"]), 0.0);
    assert_eq!(f(&v["p99_abs_dt"]), 0.0);
    assert_eq!(v["label_mismatches"], 0);
    let text = ok(&run(&["diff", tiny(), tiny()]), "diff");
    assert!(text.contains("label mismatches  0"), "{text}");
}

#[test]
fn diff_sees_a_changed_node() {
    let mut data = table::read(tiny()).unwrap();
    let mut recs = data.records.clone().into_vec();
    recs[10].time += 0.25;
    recs[11].label = (recs[11].label & !0xFF) | ((recs[11].family_label() as u32 + 1) % 4);
    data.records = omnisynth::internal::table::format::Records::Owned(recs);
    let changed = path_in("changed.omt");
    table::write_atomic(&changed, &data.header, data.records()).unwrap();
    let v = json(&run(&["diff", tiny(), &changed, "--json"]), "diff");
    assert!((f(&v["max_abs_dt"]) - 0.25).abs() < 1e-6, "{v}");
    assert_eq!(f(&v["p99_abs_dt"]), 0.0, "{v}");
    assert_eq!(v["label_mismatches"], 1, "{v}");
}

/// Shards: merged, they must equal a single build (records byte for byte, the
/// header but for the provenance).
#[test]
fn shards_merge_to_the_single_build() {
    let single = table::read(tiny()).unwrap();
    let same_as_single = |merged: &str| {
        let m = table::read(merged).unwrap();
        assert_eq!(m.records(), single.records());
        let (mut a, mut b) = (m.header.clone(), single.header.clone());
        a.provenance = Default::default();
        b.provenance = Default::default();
        assert_eq!(a, b);
        assert!(
            m.header.provenance.command.starts_with("omnisynth merge "),
            "{:?}",
            m.header.provenance
        );
        let d = json(&run(&["diff", merged, tiny(), "--json"]), "diff merged");
        assert_eq!(d["label_mismatches"], 0);
        assert_eq!(f(&d["max_abs_dt"]), 0.0);
    };

    // the whole grid as one shard
    let o = build("whole.omt", &["--shard", "0/1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let merged = path_in("merged1.omt");
    ok(&run(&["merge", &path_in("whole.omt"), "--out", &merged, "--quiet"]), "merge 0/1");
    same_as_single(&merged);

    let o0 = build("part0.omt", &["--shard", "0/2"]);
    assert!(o0.status.success(), "{}", stderr(&o0));
    let o1 = build("part1.omt", &["--shard", "1/2"]);
    assert!(o1.status.success(), "{}", stderr(&o1));
    // a shard alone is not a table for lookups
    let o = run(&["lookup", "0.5", "0.2", "0.1", "--table", &path_in("part0.omt")]);
    assert!(!o.status.success() && stderr(&o).contains("shard"), "{}", stderr(&o));
    // given out of order: sorted by the recorded node range
    let merged = path_in("merged2.omt");
    ok(&run(&["merge", &path_in("part1.omt"), &path_in("part0.omt"), "--out", &merged]), "merge");
    same_as_single(&merged);
    let o = run(&["merge", &path_in("part1.omt"), "--out", &path_in("merged3.omt")]);
    assert!(!o.status.success() && stderr(&o).contains("missing"), "{}", stderr(&o));
}

#[test]
fn plot_path_writes_svg() {
    let out = path_in("path.svg");
    ok(&run(&["plot", "path", "1", "2", "0.5", "--out", &out]), "plot path");
    let svg = std::fs::read_to_string(&out).unwrap();
    assert!(svg.contains("<svg"), "{}", &svg[..svg.len().min(200)]);
    ok(
        &run(&["plot", "path", "1", "0", "0", "--from", "0.5", "0.5", "1.57", "--out", &out]),
        "plot path --from",
    );
    assert!(std::fs::read_to_string(&out).unwrap().contains("<svg"));
}

#[test]
fn plot_map_writes_png() {
    const SIG: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];
    let out = path_in("map.png");
    ok(
        &run(&["plot", "map", "--theta", "0.5", "--out", &out, "--table", tiny(), "--size", "64"]),
        "plot map",
    );
    let png = std::fs::read(&out).unwrap();
    assert_eq!(&png[..8], &SIG);
    let out2 = path_in("map2.png");
    ok(
        &run(&["plot", "map", "--theta", "-1", "--out", &out2, "--size", "48", "--extent", "3"]),
        "plot map embedded",
    );
    assert_eq!(&std::fs::read(&out2).unwrap()[..8], &SIG);
}

/// `build --inner R/N/M` writes a version-2 table whose inner grid `info`
/// describes and whose nodes near the start are the inner grid's; `--inner`
/// values that make no valid grid are one-line errors and write nothing.
#[test]
fn build_with_an_inner_grid() {
    let o = build("inner.omt", &["--inner", "0.5/4/6"]);
    ok(&o, "build --inner");
    let file = path_in("inner.omt");
    let v = json(&run(&["info", &file, "--json"]), "info --json");
    assert_eq!(v["format_version"], 2);
    assert_eq!(v["nodes"], 180 + 5 * 6 * 6);
    assert_eq!(v["inner"]["xy_cells"], 4);
    assert_eq!(f(&v["inner"]["extent"]), 0.5);
    let text = ok(&run(&["info", &file]), "info");
    assert!(text.contains("inner grid    |p| <= 0.5, h = 0.125"), "{text}");
    // A node of the inner grid is looked up at its own exact time.
    let l = json(&run(&["lookup", "0.25", "0.125", "0", "--table", &file, "--json"]), "lookup");
    let want = omnisynth::solve_relative(&omnisynth::Pose::new(0.25, 0.125, 0.0)).unwrap().time();
    assert!((f(&l["cost"]) - want).abs() < 1e-6 * want, "{l} vs {want}");
    // `auto` gives a grid this small none: version 1.
    ok(&build("auto.omt", &["--inner", "auto"]), "build --inner auto");
    let v = json(&run(&["info", &path_in("auto.omt"), "--json"]), "info --json");
    assert!(v["inner"].is_null() && v["format_version"] == 1, "{v}");
    for (bad, word) in
        [("3/4/6", "below the main grid"), ("1.5/1/6", "no coarser"), ("tiny", "expected auto")]
    {
        let o = build("bad-inner.omt", &["--inner", bad]);
        assert!(!o.status.success(), "--inner {bad} succeeded");
        assert!(stderr(&o).contains(word), "--inner {bad}: {}", stderr(&o));
        assert!(!Path::new(&path_in("bad-inner.omt")).exists());
    }
}
