//! Bad input never panics the `omnisynth` binary: every case below exits
//! non-zero with exactly one `error: ...` line on stderr (or, for batch
//! lines, an error object in the output and status 2).

use super::common::{run, run_stdin, stderr};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Non-zero exit, exactly one `error: ...` line on stderr, no panic; returns the line.
pub(crate) fn fails(args: &[&str]) -> String {
    let o = run(args);
    let err = stderr(&o);
    assert!(!o.status.success(), "{args:?}: exit status {:?}, stderr {err}", o.status);
    assert!(o.status.code().is_some(), "{args:?}: killed by a signal");
    assert!(!err.contains("panicked"), "{args:?}: panicked: {err}");
    assert!(err.starts_with("error: "), "{args:?}: stderr {err:?}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: stderr not one line: {err:?}");
    err
}

pub(crate) fn scratch() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join(format!("hardening-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    })
}

pub(crate) fn path_in(name: &str) -> String {
    scratch().join(name).display().to_string()
}

/// A small table built by the binary (extent 2, 4 xy cells, 6 heading cells).
pub(crate) fn small() -> &'static str {
    static T: OnceLock<String> = OnceLock::new();
    T.get_or_init(|| {
        let out = path_in("small.omt");
        let o = run(&[
            "build",
            "--out",
            &out,
            "--extent",
            "2",
            "--xy-cells",
            "4",
            "--theta-cells",
            "6",
            "--backend",
            "cpu",
            "--quiet",
        ]);
        assert!(o.status.success(), "build: {}", stderr(&o));
        out
    })
}

/// A copy of the small table's bytes, changed by `edit`, written to `name`.
pub(crate) fn broken(name: &str, edit: impl FnOnce(&mut Vec<u8>)) -> String {
    let mut bytes = std::fs::read(small()).unwrap();
    edit(&mut bytes);
    let p = path_in(name);
    std::fs::write(&p, &bytes).unwrap();
    p
}

const BAD_NUMBERS: [&str; 6] = ["NaN", "nan", "inf", "-inf", "1e300", "-1.7976931348623157e308"];

#[test]
fn solve_rejects_non_finite_and_huge() {
    for bad in BAD_NUMBERS {
        fails(&["solve", bad, "0", "0"]);
        fails(&["solve", "0", bad, "0", "--json"]);
        if !bad.contains('e') {
            fails(&["solve", "1", "0", bad]);
        }
        fails(&["solve", "1", "0", "0", "--from", bad, "0", "0"]);
    }
    fails(&["solve", "1", "0", "0", "--wheel-distance", "0", "--rim-speed", "1"]);
    fails(&["solve", "1", "0", "0", "--wheel-distance", "nan", "--rim-speed", "1"]);
}

#[test]
fn lookup_rejects_non_finite_and_huge() {
    for bad in BAD_NUMBERS {
        let e = fails(&["lookup", bad, "0", "0"]);
        if bad.to_lowercase().contains("n") {
            assert!(e.contains("not a finite") || e.contains("exceeds"), "{e}");
        }
        fails(&["lookup", "0", bad, "0", "--json"]);
        fails(&["lookup", "0", bad, "0", "--bound", "--json"]);
        if !bad.contains('e') {
            fails(&["lookup", "1", "0", bad]);
        }
        fails(&["lookup", "1", "0", "0", "--from", bad, "0", "0"]);
    }
    // opposite huge start and goal: the relative goal overflows
    fails(&[
        "lookup",
        "-1.7976931348623157e308",
        "0",
        "0",
        "--from",
        "1.7976931348623157e308",
        "0",
        "0",
    ]);
    // scaling to model units overflows
    fails(&["lookup", "1e300", "0", "0", "--wheel-distance", "1e-300", "--rim-speed", "1"]);
    fails(&["lookup", "1", "0", "0", "--wheel-distance", "-1", "--rim-speed", "1"]);
    fails(&["lookup", "1", "0", "0", "--wheel-distance", "1"]);
    fails(&["lookup", "1", "0"]);
    fails(&["lookup", "1", "0", "zz"]);
}

#[test]
fn bad_batch_lines_become_error_objects() {
    let input: &[u8] =
        b"x,y,theta\n\n   \n,,\n1,,3\n1,2,\ngarbage\n1,2,3,4\nnan,0,0\n0,inf,0\n1e300,0,0\n\xff\xfe\x00,1,2\n1,2,0.5\n";
    for cmd in ["solve", "lookup"] {
        let o = run_stdin(&[cmd, "--batch", "-"], input);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{cmd}: {err}");
        assert!(!err.contains("panicked"), "{cmd}: {err}");
        let lines: Vec<Value> = String::from_utf8(o.stdout.clone())
            .unwrap()
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        // blank lines and the header are skipped; every other line answers
        assert_eq!(lines.len(), 10, "{cmd}: {lines:?}");
        for v in &lines[..9] {
            let e = v["error"].as_str().unwrap_or_else(|| panic!("{cmd}: no error in {v}"));
            assert!(e.starts_with(&format!("line {}: ", v["line"])), "{cmd}: {v}");
        }
        assert!(lines[9].get("error").is_none(), "{cmd}: {}", lines[9]);
    }
    // an empty batch is not an error
    for cmd in ["solve", "lookup"] {
        let o = run_stdin(&[cmd, "--batch", "-"], b"");
        assert!(o.status.success() && o.stdout.is_empty(), "{cmd}: {}", stderr(&o));
    }
    fails(&["lookup", "--batch", "/nonexistent/goals.csv"]);
    fails(&["lookup", "--batch", "/"]);
}

/// Every way a table file can be bad, for every command that reads one.
#[test]
fn bad_table_files() {
    let small = small();
    let hlen = {
        let b = std::fs::read(small).unwrap();
        u64::from_le_bytes(b[16..24].try_into().unwrap()) as usize
    };
    let empty = path_in("empty.omt");
    std::fs::write(&empty, b"").unwrap();
    let garbage = path_in("garbage.omt");
    std::fs::write(&garbage, b"this is not a table\n").unwrap();
    let cases: Vec<(String, &str)> = vec![
        (path_in("missing.omt"), "No such file"),
        (empty, "empty"),
        (garbage, "bad magic"),
        (scratch().display().to_string(), "directory"),
        (
            broken("payload.omt", |b| {
                let n = b.len();
                b[n - 20] ^= 0xFF;
                b[n - 7] ^= 0x55;
            }),
            "checksum",
        ),
        (broken("header.omt", |b| b[32 + hlen / 2] ^= 0x01), "checksum"),
        (broken("truncated.omt", |b| b.truncate(b.len() - 16)), "truncated"),
        (broken("truncated_prelude.omt", |b| b.truncate(20)), "truncated"),
        (broken("trailing.omt", |b| b.extend_from_slice(&[0; 16])), "trailing"),
        (broken("version.omt", |b| b[8..12].copy_from_slice(&9u32.to_le_bytes())), "version 9"),
        (
            broken("endian.omt", |b| b[12..16].copy_from_slice(&0x0102_0304u32.to_be_bytes())),
            "big-endian",
        ),
    ];
    for (file, word) in &cases {
        for args in [
            vec!["lookup", "1", "0", "0", "--table", file],
            vec!["lookup", "--batch", "-", "--table", file],
            vec!["info", file],
            vec!["info", file, "--json"],
            vec!["diff", file, small],
            vec!["diff", small, file, "--json"],
            vec!["plot", "map", "--theta", "0", "--table", file, "--out", &path_in("bad.png")],
            vec!["merge", file, "--out", &path_in("merged.omt")],
        ] {
            let e = fails(&args);
            assert!(e.contains(file.as_str()), "{args:?}: message does not name the file: {e}");
            assert!(e.contains(word), "{args:?}: message lacks {word:?}: {e}");
        }
    }
    assert!(!Path::new(&path_in("merged.omt")).exists());
}

#[test]
fn unwritable_outputs() {
    let e = fails(&[
        "build",
        "--out",
        "/nonexistent/dir/x.omt",
        "--extent",
        "1",
        "--xy-cells",
        "1",
        "--theta-cells",
        "1",
    ]);
    assert!(e.contains("/nonexistent/dir/x.omt"), "{e}");
    fails(&[
        "build",
        "--out",
        &scratch().display().to_string(),
        "--extent",
        "1",
        "--xy-cells",
        "1",
        "--theta-cells",
        "1",
    ]);
    let e = fails(&["plot", "path", "1", "2", "0.5", "--out", "/nonexistent/dir/x.svg"]);
    assert!(e.contains("/nonexistent/dir/x.svg"), "{e}");
    let e =
        fails(&["plot", "map", "--theta", "0", "--out", "/nonexistent/dir/x.png", "--size", "16"]);
    assert!(e.contains("/nonexistent/dir/x.png"), "{e}");
    fails(&["merge", small(), "--out", "/nonexistent/dir/x.omt"]);
}

#[test]
fn bad_build_arguments() {
    let out = path_in("never.omt");
    for args in [
        vec!["--extent", "0"],
        vec!["--extent", "-2"],
        vec!["--extent", "nan"],
        vec!["--extent", "inf"],
        vec!["--xy-cells", "0"],
        vec!["--xy-cells", "-3"],
        vec!["--theta-cells", "0"],
        vec!["--xy-cells", "65536"],
        vec!["--xy-cells", "65535", "--theta-cells", "65535"],
        vec!["--shard", "3"],
        vec!["--shard", "a/b"],
        vec!["--shard", "1/1"],
        vec!["--shard", "0/0"],
        vec!["--shard", "-1/2"],
        vec!["--backend", "tpu"],
    ] {
        let mut a = vec!["build", "--out", out.as_str()];
        a.extend_from_slice(&args);
        let e = fails(&a);
        if args[0] == "--shard" {
            assert!(e.contains("K/N"), "{args:?}: {e}");
        }
    }
    if !cfg!(feature = "gpu") {
        let e = fails(&[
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
            "gpu",
        ]);
        assert!(e.contains("no GPU support (feature `gpu`)"), "{e}");
    }
    assert!(!Path::new(&out).exists());
}

#[test]
fn diff_of_different_grids() {
    let other = path_in("other.omt");
    let o = run(&[
        "build",
        "--out",
        &other,
        "--extent",
        "1",
        "--xy-cells",
        "1",
        "--theta-cells",
        "1",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = fails(&["diff", small(), &other, "--json"]);
    assert!(e.contains("different grids"), "{e}");
    assert!(
        e.contains("extent 2, 4 xy cells, 6 heading cells")
            && e.contains("extent 1, 1 xy cells, 1 heading cells"),
        "{e}"
    );
    // merging parts of different grids is refused too
    let e = fails(&["merge", small(), &other, "--out", &path_in("m.omt")]);
    assert!(e.contains("different grids"), "{e}");
}

#[test]
fn merge_with_missing_parts() {
    let e = fails(&["merge", &path_in("nope0.omt"), "--out", &path_in("m.omt")]);
    assert!(e.contains("nope0.omt"), "{e}");
    let e = fails(&["merge", small(), &path_in("nope1.omt"), "--out", &path_in("m.omt")]);
    assert!(e.contains("nope1.omt"), "{e}");
    // no parts at all is a usage error
    let o = run(&["merge", "--out", &path_in("m.omt")]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).starts_with("error: "));
    // the same whole table twice holds every node twice
    let e = fails(&["merge", small(), small(), "--out", &path_in("m.omt")]);
    assert!(e.contains("overlaps"), "{e}");
    assert!(!Path::new(&path_in("m.omt")).exists());
}

#[test]
fn bad_plot_arguments() {
    let out = path_in("p.png");
    fails(&["plot", "map", "--theta", "nan", "--out", &out]);
    fails(&["plot", "map", "--theta", "0", "--out", &out, "--size", "0"]);
    fails(&["plot", "map", "--theta", "0", "--out", &out, "--size", "100000"]);
    fails(&["plot", "map", "--theta", "0", "--out", &out, "--extent", "-1"]);
    fails(&["plot", "map", "--theta", "0", "--out", &out, "--extent", "inf"]);
    fails(&["plot", "map", "--out", &out]);
    let svg = path_in("p.svg");
    fails(&["plot", "path", "nan", "0", "0", "--out", &svg]);
    fails(&["plot", "path", "1e300", "0", "0", "--out", &svg]);
    fails(&["plot", "path", "1", "0", "0", "--out", &svg, "--width", "-5"]);
    let o = run(&["plot"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!stderr(&o).contains("panicked") && stderr(&o).contains("Usage"));
    assert!(!Path::new(&out).exists() && !Path::new(&svg).exists());
}

/// A seeded fuzz of the batch parser: random lines built from numbers,
/// separators, signs, exponents, NaN/inf spellings, letters and raw bytes.
/// Every line gets a JSON answer (a result or an error object), in order, and
/// nothing panics. (Found while writing it: nothing; kept as a regression net.)
#[test]
fn batch_parser_fuzz() {
    let mut rng = omnisynth_testkit::Rng::new(0x0F0F_F00D);
    let mut next = move || rng.next_u64();
    let atoms: [&[u8]; 24] = [
        b"0",
        b"1.5",
        b"-2",
        b"1e3",
        b"-1e-300",
        b"1e309",
        b"nan",
        b"NaN",
        b"inf",
        b"-inf",
        b",",
        b",",
        b",",
        b" ",
        b"\t",
        b"x",
        b"theta",
        b"0x10",
        b"+",
        b"-",
        b".",
        b"e",
        b"\xff\xfe",
        b"3.14159",
    ];
    let mut input = Vec::new();
    let mut lines = 0;
    for _ in 0..400 {
        let n = (next() % 8) as usize;
        let mut line = Vec::new();
        for _ in 0..n {
            line.extend_from_slice(atoms[(next() % atoms.len() as u64) as usize]);
        }
        // keep lines non-blank so each one must be answered
        line.push(b'9');
        input.extend_from_slice(&line);
        input.push(b'\n');
        lines += 1;
    }
    // a header line first would be skipped; start with a number line instead
    let mut all = b"1,2,0.5\n".to_vec();
    all.extend_from_slice(&input);
    let o = run_stdin(&["solve", "--batch", "-"], &all);
    let err = stderr(&o);
    assert!(!err.contains("panicked"), "{err}");
    assert!(matches!(o.status.code(), Some(0) | Some(2)), "{:?}", o.status);
    let out = String::from_utf8_lossy(&o.stdout);
    let answers: Vec<Value> =
        out.lines().map(|l| serde_json::from_str(l).expect("each answer is JSON")).collect();
    assert_eq!(answers.len(), lines + 1, "one answer per line");
    for a in &answers {
        assert!(a.get("time").is_some() || a.get("error").is_some(), "{a}");
    }
}

/// `omnisynth --help` points to the crate README, and the README documents
/// every subcommand and every long flag that `--help` lists (so the reference
/// cannot silently fall behind the binary).
#[test]
fn help_points_to_a_reference_that_covers_every_flag() {
    let readme_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md");
    let readme = std::fs::read_to_string(&readme_path).expect("crates/omnisynth-cli/README.md");
    let top = run(&["--help"]);
    assert!(top.status.success());
    let top = String::from_utf8(top.stdout).unwrap();
    assert!(top.contains("crates/omnisynth-cli/README.md"), "--help lacks the pointer: {top}");
    let commands: &[&[&str]] = &[
        &["solve"],
        &["lookup"],
        &["build"],
        &["merge"],
        &["info"],
        &["diff"],
        &["plot", "path"],
        &["plot", "map"],
        &["lattice"],
        &["compare"],
        &["design"],
    ];
    for cmd in commands {
        let title = format!("## `omnisynth {}`", cmd.join(" "));
        assert!(readme.contains(&title), "README lacks the section {title:?}");
        let mut args = cmd.to_vec();
        args.push("--help");
        let o = run(&args);
        assert!(o.status.success(), "{args:?}");
        let help = String::from_utf8(o.stdout).unwrap();
        let flags: Vec<&str> = help
            .split(|c: char| !(c.is_ascii_alphanumeric() || c == '-'))
            .filter(|w| w.starts_with("--") && w.len() > 2 && *w != "--help")
            .collect();
        assert!(!flags.is_empty(), "{args:?}: no flags found in --help");
        for flag in flags {
            assert!(readme.contains(flag), "README does not document {flag} of {cmd:?}");
        }
    }
}

/// A shard is not a table for the commands that need a whole one, a merge
/// with a shard missing in the middle names the hole, and odd output paths
/// (empty, a directory, below a regular file) fail before any work: each one
/// `error:` line, nothing written.
#[test]
fn shards_gaps_and_odd_output_paths() {
    let grid = ["--extent", "1", "--xy-cells", "2", "--theta-cells", "3", "--quiet"];
    let shard = |k: u32| {
        let out = path_in(&format!("gap-{k}of3.omt"));
        let mut args = vec!["build", "--out", out.as_str(), "--backend", "cpu"];
        let spec = format!("{k}/3");
        args.extend_from_slice(&grid);
        args.extend_from_slice(&["--shard", spec.as_str()]);
        let o = run(&args);
        assert!(o.status.success(), "build shard {k}: {}", stderr(&o));
        out
    };
    let (s0, s2) = (shard(0), shard(2));
    let png = path_in("shard.png");
    for args in [
        vec!["lookup", "0.5", "0", "0", "--table", s0.as_str()],
        vec!["lookup", "--batch", "-", "--table", s0.as_str()],
        vec!["info", s0.as_str()],
        vec!["diff", s0.as_str(), s2.as_str()],
        vec!["plot", "map", "--theta", "0", "--table", s0.as_str(), "--out", png.as_str()],
    ] {
        let e = fails(&args);
        assert!(e.contains(&s0) && e.contains("is a shard"), "{args:?}: {e}");
    }
    assert!(!Path::new(&png).exists());

    let merged = path_in("gap-merged.omt");
    let e = fails(&["merge", &s2, &s0, "--out", &merged]);
    assert!(e.contains("are in no part") && e.contains("a shard is missing"), "{e}");
    assert!(!Path::new(&merged).exists());

    let dir = scratch().display().to_string();
    let below_file = format!("{}/x.svg", small());
    for (args, word) in [
        (vec!["plot", "path", "1", "0", "0", "--out", ""], "a value is required"),
        (vec!["plot", "path", "1", "0", "0", "--out", dir.as_str()], "is a directory"),
        (vec!["plot", "path", "1", "0", "0", "--out", below_file.as_str()], "not a directory"),
        (vec!["plot", "map", "--theta", "0", "--size", "8", "--out", ""], "a value is required"),
        (vec!["plot", "map", "--theta", "0", "--contour-step", "-1", "--out", &png], "contour"),
        (vec!["plot", "path", "1", "0", "0", "--from", "0", "nan", "0", "--out", &png], "finite"),
        (vec!["merge", small(), "--out", ""], "a value is required"),
        (vec!["merge", small(), "--out", dir.as_str()], "is a directory"),
    ] {
        let e = fails(&args);
        assert!(e.contains(word), "{args:?}: message lacks {word:?}: {e}");
    }
    assert!(!Path::new(&png).exists());
}
