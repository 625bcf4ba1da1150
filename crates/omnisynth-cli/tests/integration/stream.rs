//! Streaming builds end to end: a build child killed (SIGKILL) at a random
//! chunk and rerun with `--resume` writes the bytes of an uninterrupted
//! build; the `deploy/` scripts (one resumable shard per Slurm array task or
//! Kubernetes index, then the merge) run locally with their index
//! variables, a killed shard rerun, and give the single build's records;
//! the one-line errors of a full disk, an impossible grid and an unwritable
//! directory.

use omnisynth::internal::table::stream::partial::PartialFile;
use omnisynth::table;
use omnisynth_testkit::Rng;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use super::common::BIN;
/// A grid of 20,000 nodes or so (main and inner), some seconds to build here.
const GRID: [&str; 8] =
    ["--extent", "8", "--xy-cells", "24", "--theta-cells", "24", "--inner", "1/4/24"];
const CHUNK: u64 = 512;

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("cli-stream-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `omnisynth build --out t.omt GRID --backend cpu --chunk-nodes 512 [extra]` in `dir`.
fn build_cmd(dir: &Path, extra: &[&str]) -> Command {
    let mut c = loud_build_cmd(dir, extra);
    c.arg("--quiet");
    c
}

/// [`build_cmd`] without `--quiet` (its notes on stderr).
fn loud_build_cmd(dir: &Path, extra: &[&str]) -> Command {
    let mut c = Command::new(BIN);
    c.current_dir(dir)
        .args(["build", "--out", "t.omt"])
        .args(GRID)
        .args(["--backend", "cpu", "--chunk-nodes", &CHUNK.to_string()])
        .args(extra);
    c
}

/// The temporary files in `dir`.
fn temps(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "tmp"))
        .collect();
    v.sort();
    v
}

/// Nodes solved in the partial file `p` of a table of `n` nodes (0 until readable).
fn solved(p: &Path, n: u64) -> u64 {
    let Ok(bytes) = std::fs::read(p).map(|b| b[..b.len().min(32)].to_vec()) else { return 0 };
    if bytes.len() < 32 {
        return 0;
    }
    let hlen = u64::from_le_bytes(bytes[16..24].try_into().unwrap());
    let poff = omnisynth::internal::table::format::payload_offset(hlen);
    PartialFile::open(p.to_path_buf(), poff, n).ok().and_then(|(_, s)| s).map_or(0, |s| s.solved)
}

/// Kill `child` (SIGKILL) once its partial file in `dir` has `at` nodes
/// solved; panics if it finishes first.
fn kill_at(mut child: Child, dir: &Path, n: u64, at: u64) {
    let t0 = Instant::now();
    loop {
        if let Some(p) = temps(dir).first() {
            if solved(p, n) >= at {
                child.kill().unwrap();
                child.wait().unwrap();
                return;
            }
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the build ended ({status}) before node {at} of {n} could be seen");
        }
        assert!(t0.elapsed() < Duration::from_secs(600), "no progress");
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// Nodes of the test grid.
fn nodes() -> u64 {
    let g = table::GridSpec::new(8.0, 24, 24).unwrap();
    let inner = table::GridSpec::new(1.0, 4, 24).unwrap();
    table::TableGrids::new(g, Some(inner)).unwrap().node_count()
}

/// SIGKILL at a random chunk (seeded), then `--resume`: the same bytes as
/// an uninterrupted build; the killed build's file is refused as incomplete
/// by `info`; without `--resume` a new build removes it and says so.
#[test]
fn killed_builds_resume_to_identical_files() {
    let n = nodes();
    let chunks = n.div_ceil(CHUNK);
    let whole = scratch("whole");
    let o = build_cmd(&whole, &[]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let want = std::fs::read(whole.join("t.omt")).unwrap();
    let mut rng = Rng::new(0x4B11_1ED0);
    for round in 0..2 {
        let d = scratch(&format!("killed{round}"));
        let at = (1 + rng.below(chunks - 2)) * CHUNK;
        let child = build_cmd(&d, &["--resume"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        kill_at(child, &d, n, at);
        assert!(!d.join("t.omt").exists());
        let partial = temps(&d);
        assert_eq!(partial.len(), 1, "{partial:?}");
        let info = Command::new(BIN).arg("info").arg(&partial[0]).output().unwrap();
        let err = String::from_utf8_lossy(&info.stderr);
        assert!(!info.status.success() && err.contains("is incomplete"), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        let o = build_cmd(&d, &["--resume"]).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let got = std::fs::read(d.join("t.omt")).unwrap();
        assert!(got == want, "killed at node {at}: the resumed table's bytes differ");
        assert!(temps(&d).is_empty());
        let _ = std::fs::remove_dir_all(&d);
    }
    // Without --resume: removed, with a note, and built afresh.
    let d = scratch("fresh");
    let child = build_cmd(&d, &[]).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    kill_at(child, &d, n, 2 * CHUNK);
    let o = loud_build_cmd(&d, &[]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && err.contains("an interrupted build's temporary file"), "{err}");
    assert!(!err.contains("resumed"), "{err}");
    // Its provenance records the command without --quiet; the records are the same.
    let got = table::read(d.join("t.omt")).unwrap();
    let whole_table = table::read(whole.join("t.omt")).unwrap();
    assert!(got.records() == whole_table.records(), "the fresh build's records differ");
    assert!(temps(&d).is_empty());
    let _ = std::fs::remove_dir_all(&d);
    let _ = std::fs::remove_dir_all(&whole);
}

/// The repository's `deploy/` directory.
fn deploy() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../deploy")
}

/// `deploy/build-shard.sh` for shard `k` of `shards` with the scheduler's
/// index variable `var`.
fn shard_cmd(out: &Path, shards: u64, var: &str, k: u64) -> Command {
    let mut c = Command::new("sh");
    c.arg(deploy().join("build-shard.sh"))
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .env(var, k.to_string())
        .env("SHARDS", shards.to_string())
        .env("OUT_DIR", out)
        .env("GRID_ARGS", GRID.join(" ") + &format!(" --chunk-nodes {CHUNK}"))
        .env("BACKEND", "cpu")
        .env("OMNISYNTH", BIN);
    c
}

/// The deploy scripts, run as their schedulers would: every shard (Slurm
/// array tasks and Kubernetes indices), one shard killed mid-build and run
/// again, then the merge with a single build as the reference; the merged
/// table holds the single build's records. The manifests name the scripts
/// and the index variables they are run with.
#[test]
fn deploy_scripts_build_shards_resume_and_merge() {
    let d = scratch("deploy");
    let out = d.join("shards");
    let shards = 3;
    let n = nodes();
    for k in 0..shards {
        let var = if k % 2 == 0 { "SLURM_ARRAY_TASK_ID" } else { "JOB_COMPLETION_INDEX" };
        let mut c = shard_cmd(&out, shards, var, k);
        if k == 1 {
            // Pre-empted: killed once its shard is under way, then requeued.
            std::fs::create_dir_all(&out).unwrap();
            let child = c.stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
            let range = table::TableGrids::new(
                table::GridSpec::new(8.0, 24, 24).unwrap(),
                Some(table::GridSpec::new(1.0, 4, 24).unwrap()),
            )
            .unwrap()
            .shard(1, shards);
            kill_at(child, &out, range.end - range.start, 2 * CHUNK);
            assert!(!out.join("shard-1-of-3.omt").exists());
        }
        let o = shard_cmd(&out, shards, var, k).output().unwrap();
        assert!(o.status.success(), "shard {k}: {}", String::from_utf8_lossy(&o.stderr));
    }
    assert!(temps(&out).is_empty());
    let single = d.join("single");
    std::fs::create_dir_all(&single).unwrap();
    let o = build_cmd(&single, &[]).output().unwrap();
    assert!(o.status.success());
    let o = Command::new("sh")
        .arg(deploy().join("merge.sh"))
        .env("SHARDS", shards.to_string())
        .env("OUT_DIR", &out)
        .env("OMNISYNTH", BIN)
        .env("REFERENCE", single.join("t.omt"))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{text}{}", String::from_utf8_lossy(&o.stderr));
    assert!(text.contains("records differing 0"), "{text}");
    let merged = table::read(out.join("table.omt")).unwrap();
    let whole = table::read(single.join("t.omt")).unwrap();
    assert_eq!(merged.records(), whole.records());
    assert_eq!(merged.header.payload_checksum, whole.header.payload_checksum);
    assert_eq!(merged.records().len() as u64, n);
    // The schedulers' files run these scripts with these variables.
    let slurm = std::fs::read_to_string(deploy().join("slurm/build-table.sbatch")).unwrap();
    assert!(slurm.contains("#SBATCH --requeue") && slurm.contains("deploy/build-shard.sh"));
    let k8s = std::fs::read_to_string(deploy().join("kubernetes/build-table.yaml")).unwrap();
    for want in ["completionMode: Indexed", "/deploy/build-shard.sh", "completions: 16"] {
        assert!(k8s.contains(want), "{want}");
    }
    assert!(k8s.contains("name: SHARDS\n              value: \"16\""));
    let script = std::fs::read_to_string(deploy().join("build-shard.sh")).unwrap();
    assert!(script.contains("JOB_COMPLETION_INDEX") && script.contains("--resume"));
    let _ = std::fs::remove_dir_all(&d);
}

/// A table that cannot fit in the free space is refused before anything is
/// written, in one line with the numbers; so is a grid too large to index.
#[test]
fn impossible_builds_are_one_line_errors() {
    let d = scratch("errors");
    // 2^34 nodes exceed the index; the largest grids are refused by name.
    let o = Command::new(BIN)
        .current_dir(&d)
        .args(["build", "--out", "t.omt", "--extent", "1", "--xy-cells", "65535"])
        .args(["--theta-cells", "65535", "--backend", "cpu", "--quiet"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.lines().count() == 1 && err.contains("2^34"), "{err}");
    // The largest grid that can be indexed: 1.5e10 nodes, a 238 GB file.
    let o = Command::new(BIN)
        .current_dir(&d)
        .args(["build", "--out", "t.omt", "--extent", "1", "--xy-cells", "65535"])
        .args(["--theta-cells", "4", "--inner", "none", "--backend", "cpu", "--quiet"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    let need = 65_536u64 * 56_757 * 4 * 16;
    let free = omnisynth::internal::table::sys::free_space(&d).unwrap();
    assert!(free < need, "this test needs a file system with less than {need} bytes free");
    assert!(!o.status.success(), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("not enough disk space") && err.contains("238.1 GB"), "{err}");
    assert!(std::fs::read_dir(&d).unwrap().next().is_none(), "something was written");
    let _ = std::fs::remove_dir_all(&d);
}

/// A directory nobody may create files in (sysfs refuses even root): one
/// line naming the file and the reason, nothing written.
#[cfg(target_os = "linux")]
#[test]
fn unwritable_directories_are_one_line_errors() {
    let o = Command::new(BIN)
        .args(["build", "--out", "/sys/omnisynth-test.omt", "--extent", "2", "--xy-cells", "4"])
        .args(["--theta-cells", "6", "--backend", "cpu", "--quiet"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("error: cannot write table file /sys/omnisynth-test.omt: "), "{err}");
    assert!(!Path::new("/sys/omnisynth-test.omt").exists());
}
