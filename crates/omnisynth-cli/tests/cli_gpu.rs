//! `omnisynth build --backend gpu` end to end, and its `--quiet` (needs a
//! GPU adapter; lavapipe in CI). Under the GPU crate's small harness (`harness = false`): without
//! an adapter, or built without the `gpu` feature, the test shows as ignored
//! with the reason; with `CI` set a missing adapter fails it.

#[path = "../../omnisynth-gpu/tests/harness/mod.rs"]
mod harness;

use harness::Test;

/// `omnisynth build --backend gpu` end to end: the table is written, names
/// its adapter and precision path, reports its sweep and check counts and
/// writes its `--report` JSON, and `omnisynth diff` against a CPU build of
/// the same grid finds no time differing by more than 1e-4 and no family
/// label differing.
#[cfg(feature = "gpu")]
fn cli_gpu_build_and_diff_against_cpu() {
    let bin = env!("CARGO_BIN_EXE_omnisynth");
    let dir = std::env::temp_dir().join(format!("omnisynth-gpu-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (g, c, r) = (dir.join("g.omt"), dir.join("c.omt"), dir.join("g.json"));
    let grid = ["--extent", "4", "--xy-cells", "8", "--theta-cells", "12"];
    let o = std::process::Command::new(bin)
        .args(["build", "--out", g.to_str().unwrap(), "--backend", "gpu"])
        .args(["--report", r.to_str().unwrap()])
        .args(grid)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("using GPU adapter") && err.contains(" kernels"), "{err}");
    assert!(err.contains("neighbour sweeps:") && err.contains("records checked in f64"), "{err}");
    eprintln!("{err}");
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&r).unwrap()).unwrap();
    assert_eq!(report["nodes"].as_u64(), Some(972), "{report}");
    assert!(matches!(report["precision"].as_str(), Some("f32" | "f64")), "{report}");
    assert!(
        report["adapter"].is_string() && report["device_s"].as_f64().unwrap() > 0.0,
        "{report}"
    );
    assert!(
        report["cpu_stage_s"].as_f64().unwrap() <= report["wall_s"].as_f64().unwrap(),
        "{report}"
    );
    assert!(report["resolved_on_cpu"].as_u64().unwrap() <= 972, "{report}");
    let o = std::process::Command::new(bin)
        .args(["build", "--out", c.to_str().unwrap(), "--backend", "cpu"])
        .args(grid)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("f64 neighbour sweep:"), "{err}");
    let o = std::process::Command::new(bin)
        .args(["diff", g.to_str().unwrap(), c.to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    println!("GPU vs CPU table (972 nodes): {v}");
    assert!(v["max_abs_dt"].is_number(), "a non-finite node: {v}");
    assert!(v["max_abs_dt"].as_f64().unwrap() <= 1e-4, "{v}");
    assert_eq!(v["label_mismatches"].as_u64(), Some(0), "{v}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `build --quiet` on the GPU prints nothing, also where `XDG_RUNTIME_DIR`
/// is unset, empty or relative (the Vulkan layers' Wayland probe printed
/// `error: XDG_RUNTIME_DIR is invalid or not set in the environment.` lines
/// there, which read as our own error line), with backend `gpu` and `auto`;
/// and no private runtime directory is left behind.
#[cfg(feature = "gpu")]
fn quiet_gpu_builds_print_nothing_without_a_runtime_dir() {
    let bin = env!("CARGO_BIN_EXE_omnisynth");
    let dir = std::env::temp_dir().join(format!("omnisynth-gpu-quiet-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("q.omt");
    let grid = ["--extent", "2", "--xy-cells", "4", "--theta-cells", "6", "--quiet"];
    let leftovers = || {
        std::fs::read_dir(std::env::temp_dir())
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().starts_with("omnisynth-runtime-"))
            .count()
    };
    let before = leftovers();
    for runtime in [None, Some(""), Some("relative/dir")] {
        for backend in ["gpu", "auto"] {
            let mut c = std::process::Command::new(bin);
            c.args(["build", "--out", out.to_str().unwrap(), "--backend", backend]).args(grid);
            match runtime {
                None => c.env_remove("XDG_RUNTIME_DIR"),
                Some(v) => c.env("XDG_RUNTIME_DIR", v),
            };
            let o = c.output().unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(o.status.success(), "{backend}, XDG_RUNTIME_DIR {runtime:?}: {err}");
            assert_eq!(err, "", "{backend}, XDG_RUNTIME_DIR {runtime:?}: --quiet printed");
            assert!(o.stdout.is_empty());
        }
    }
    assert_eq!(leftovers(), before, "a private runtime directory was left behind");
    let _ = std::fs::remove_dir_all(&dir);
}

fn main() {
    let name = "cli_gpu_build_and_diff_against_cpu";
    let quiet = "quiet_gpu_builds_print_nothing_without_a_runtime_dir";
    #[cfg(feature = "gpu")]
    let tests = vec![
        Test::gpu(name, cli_gpu_build_and_diff_against_cpu),
        Test::gpu(quiet, quiet_gpu_builds_print_nothing_without_a_runtime_dir),
    ];
    #[cfg(not(feature = "gpu"))]
    let tests = vec![
        Test::cpu(name, || {}).ignored("built without the `gpu` feature"),
        Test::cpu(quiet, || {}).ignored("built without the `gpu` feature"),
    ];
    harness::run(tests, || {
        #[cfg(feature = "gpu")]
        {
            omnisynth_gpu::adapter_name().ok_or_else(|| {
                match omnisynth_gpu::GpuBuilder::new(None, None) {
                    Err(omnisynth_gpu::Error::NoAdapter { reason }) => reason,
                    Err(e) => e.to_string(),
                    Ok(_) => "the adapter vanished".into(),
                }
            })
        }
        #[cfg(not(feature = "gpu"))]
        Err("built without the `gpu` feature".to_string())
    })
}
