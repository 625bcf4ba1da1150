//! The boundaries an independent probe found (issue 28), end to end: output
//! paths that are not regular files are refused and kept, a killed build's
//! temporary file is removed by the next build, an answer that cannot be
//! written is an error exit, the identity is a spin, and numbers in messages
//! and output stay short. (The GPU build's `--quiet` is in `cli_gpu`; the
//! probe script `tests/probe/run.sh` repeats every reproducer, Python and C
//! included.)

use super::common::{run, stderr};
use super::hardening::{fails, path_in, small};
use omnisynth::internal::table::format::checksum;
use std::os::unix::fs::{FileTypeExt, PermissionsExt};
use std::path::Path;
use std::process::{Command, Output, Stdio};

use super::common::BIN;

/// `omnisynth build` of the small grid to `out`.
fn build(out: &str) -> Output {
    run(&[
        "build",
        "--out",
        out,
        "--extent",
        "2",
        "--xy-cells",
        "4",
        "--theta-cells",
        "6",
        "--backend",
        "cpu",
        "--quiet",
    ])
}

/// `build` and `merge` to `out` both fail with one line saying `word`.
fn refused(out: &str, word: &str) {
    for args in [
        vec![
            "build",
            "--out",
            out,
            "--extent",
            "2",
            "--xy-cells",
            "4",
            "--theta-cells",
            "6",
            "--backend",
            "cpu",
            "--quiet",
        ],
        vec!["merge", small(), "--out", out],
    ] {
        let e = fails(&args);
        assert!(e.contains(word) && e.contains("refusing to replace"), "{args:?}: {e}");
        assert!(e.contains(out), "{args:?}: {e}");
    }
}

fn mode(p: &str) -> u32 {
    std::fs::metadata(p).unwrap().permissions().mode() & 0o7777
}

/// A FIFO, a symbolic link, a directory, a device node and a read-only file
/// at `--out` are refused and left as they were; a writable file is
/// replaced and keeps its permission bits.
#[test]
fn out_paths_that_are_not_regular_files_are_refused_and_kept() {
    let fifo = path_in("bounds-fifo.omt");
    let _ = std::fs::remove_file(&fifo);
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    refused(&fifo, "named pipe");
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());

    let target = path_in("bounds-link-target.omt");
    std::fs::write(&target, b"not a table").unwrap();
    let link = path_in("bounds-link.omt");
    let _ = std::fs::remove_file(&link);
    std::os::unix::fs::symlink(&target, &link).unwrap();
    refused(&link, "symbolic link");
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    assert_eq!(std::fs::read(&target).unwrap(), b"not a table");

    let dir = path_in("bounds-dir.omt");
    std::fs::create_dir_all(&dir).unwrap();
    refused(&dir, "directory");

    // A copy of /dev/full's node (root only): as root the old build replaced
    // `--out /dev/full` itself.
    let dev = path_in("bounds-full.omt");
    let _ = std::fs::remove_file(&dev);
    if Command::new("mknod").arg(&dev).args(["c", "1", "7"]).status().unwrap().success() {
        refused(&dev, "character device");
        assert!(std::fs::symlink_metadata(&dev).unwrap().file_type().is_char_device());
        std::fs::remove_file(&dev).unwrap();
    }

    let ro = path_in("bounds-ro.omt");
    let _ = std::fs::remove_file(&ro);
    std::fs::write(&ro, b"old").unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o444)).unwrap();
    refused(&ro, "read-only (mode 0444)");
    assert_eq!((std::fs::read(&ro).unwrap(), mode(&ro)), (b"old".to_vec(), 0o444));

    let kept = path_in("bounds-640.omt");
    std::fs::write(&kept, b"old").unwrap();
    std::fs::set_permissions(&kept, std::fs::Permissions::from_mode(0o640)).unwrap();
    let o = build(&kept);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(mode(&kept), 0o640);
    assert!(run(&["info", &kept]).status.success());
}

/// The temporary file of a build killed with SIGKILL is removed by the next
/// build of the same file; a live process's is kept.
#[test]
fn killed_build_temporaries_are_removed() {
    let dir = Path::new(&path_in("bounds-stale")).to_path_buf();
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // A writer that leaves its temporary file (named by its own pid, as a
    // build's) and is killed.
    let mut child = Command::new("sh")
        .arg("-c")
        .arg("head -c 1000000 /dev/zero > .k.omt.$$.0.tmp && echo ready && exec sleep 60")
        .current_dir(&dir)
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    std::io::BufRead::read_line(
        &mut std::io::BufReader::new(child.stdout.take().unwrap()),
        &mut line,
    )
    .unwrap();
    assert_eq!(line.trim(), "ready");
    let dead = child.id();
    child.kill().unwrap();
    child.wait().unwrap();
    let stale = dir.join(format!(".k.omt.{dead}.0.tmp"));
    let live = dir.join(format!(".k.omt.{}.0.tmp", std::process::id()));
    std::fs::write(&live, b"").unwrap();
    assert!(stale.exists());
    let o = build(dir.join("k.omt").to_str().unwrap());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stale.exists(), "the killed writer's temporary file is still there");
    assert!(live.exists(), "a live process's temporary file was removed");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `omnisynth ARGS` with standard output closed (`>&-`).
fn closed_stdout(args: &[&str]) -> Output {
    Command::new("sh").arg("-c").arg("exec \"$0\" \"$@\" >&-").arg(BIN).args(args).output().unwrap()
}

/// An answer written to a closed standard output is an error exit with one
/// line; a closed pipe is a quiet failure; `/dev/null` is a success.
#[test]
fn answers_to_a_closed_stdout_are_errors() {
    let goals = path_in("bounds-goals.csv");
    std::fs::write(&goals, "1,2,0.5\n3,1,0.5\n").unwrap();
    for args in [
        vec!["solve", "3", "1", "0.5"],
        vec!["solve", "3", "1", "0.5", "--json"],
        vec!["solve", "--batch", &goals],
        vec!["lookup", "1", "1", "0.5"],
        vec!["lookup", "--batch", &goals, "--bound"],
        vec!["info"],
        vec!["diff", small(), small()],
    ] {
        let o = closed_stdout(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.starts_with("error: ") && err.contains("standard output is closed"), "{err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        let o = Command::new(BIN).args(&args).stdout(Stdio::null()).output().unwrap();
        assert!(o.status.success(), "{args:?} >/dev/null: {}", stderr(&o));
    }
    // A pipe whose reader has gone: status 1, nothing on stderr.
    let many = path_in("bounds-many.csv");
    std::fs::write(&many, "1,2,0.5\n".repeat(20_000)).unwrap();
    let mut child = Command::new(BIN)
        .args(["solve", "--batch", &many])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(stderr(&o), "");
}

/// Numbers in output and messages: short (no hundreds of digits) and
/// distinct where the values differ.
#[test]
fn numbers_stay_short_and_distinct() {
    let o = run(&["lookup", "1", "1", "0.5", "--wheel-distance", "1", "--rim-speed", "1e-300"]);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.contains("cost       1.218037475e300 s\n"), "{out}");
    assert!(out.lines().all(|l| l.len() < 120), "{out}");
    let o = run(&["solve", "1", "1", "0.5", "--wheel-distance", "1", "--rim-speed", "1e300"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).lines().all(|l| l.len() < 120));
    for (args, want) in [
        (
            vec!["solve", "1", "1", "0.5", "--wheel-distance", "1e300", "--rim-speed", "1e-300"],
            "wheel distance / rim speed = 1e300 / 1e-300 is not",
        ),
        (
            vec!["solve", "1", "1", "0.5", "--wheel-distance", "-1e300", "--rim-speed", "1"],
            "-1e300",
        ),
        (vec!["lookup", "1e300", "0", "0", "--bound"], "distance 1e300 exceeds"),
        (
            vec!["solve", "1000000.0001", "0", "0"],
            "goal distance 1000000.0001 exceeds the solver's limit of 1000000 model units",
        ),
        (
            vec![
                "build",
                "--out",
                "x.omt",
                "--extent",
                "2",
                "--xy-cells",
                "4",
                "--inner",
                "1e300/4/6",
            ],
            "its extent 1e300 must be below the main grid's 2",
        ),
        (vec!["build", "--out", "x.omt", "--extent", "-1e300"], "(got -1e300)"),
    ] {
        let e = fails(&args);
        assert!(e.contains(want), "{args:?}: {e}");
        assert!(e.len() < 200, "{args:?}: {} bytes: {e}", e.len());
    }
    // A huge heading is a valid goal (wrapped), not a solver bug to report.
    let o = run(&["solve", "1", "0", "1e300", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// A header that does not decode is described in words, not as a dump of
/// the decoder's error value.
#[test]
fn header_decode_errors_are_words() {
    let bytes = std::fs::read(small()).unwrap();
    let hlen = u64::from_le_bytes(bytes[16..24].try_into().unwrap()) as usize;
    let mut b = bytes.clone();
    let header = &mut b[32..32 + hlen];
    let at = header.windows(9).position(|w| w == b"omnisynth").expect("the command string");
    header[at] = 0xFF; // invalid UTF-8 in the provenance's command
    let sum = checksum(header);
    b[24..32].copy_from_slice(&sum.to_le_bytes());
    let file = path_in("bounds-utf8.omt");
    std::fs::write(&file, &b).unwrap();
    for args in [vec!["info", file.as_str()], vec!["lookup", "1", "0", "0", "--table", &file]] {
        let e = fails(&args);
        assert!(e.contains("cannot decode header: a text field is not valid UTF-8"), "{e}");
        assert!(!e.contains(['{', '}']), "{e}");
    }
}
