//! `omnisynth build --backend gpu` end to end (needs a GPU adapter; lavapipe in CI).
#![cfg(feature = "gpu")]

/// `omnisynth build --backend gpu` end to end: the table is written, names its
/// adapter, and `omnisynth diff` against a CPU build of the same grid reports
/// small differences (the suspect-node repair leaves no holes).

#[test]
fn cli_gpu_build_and_diff_against_cpu() {
    if omnisynth_gpu::adapter_name().is_none() {
        assert!(std::env::var_os("CI").is_none(), "CI is set but there is no GPU adapter");
        eprintln!("skipping: no GPU adapter");
        return;
    }
    let bin = env!("CARGO_BIN_EXE_omnisynth");
    let dir = std::env::temp_dir().join(format!("omnisynth-gpu-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (g, c) = (dir.join("g.omt"), dir.join("c.omt"));
    let grid = ["--extent", "4", "--xy-cells", "8", "--theta-cells", "12"];
    let o = std::process::Command::new(bin)
        .args(["build", "--out", g.to_str().unwrap(), "--backend", "gpu"])
        .args(grid)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("using GPU adapter"), "{err}");
    let o = std::process::Command::new(bin)
        .args(["build", "--out", c.to_str().unwrap(), "--backend", "cpu", "--quiet"])
        .args(grid)
        .output()
        .unwrap();
    assert!(o.status.success());
    let o = std::process::Command::new(bin)
        .args(["diff", g.to_str().unwrap(), c.to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    println!("GPU vs CPU table (972 nodes): {v}");
    assert!(v["max_abs_dt"].is_number(), "a non-finite node: {v}");
    assert!(v["p99_abs_dt"].as_f64().unwrap() < 1e-4, "{v}");
    assert!(v["max_abs_dt"].as_f64().unwrap() < 0.05, "{v}");
    let _ = std::fs::remove_dir_all(&dir);
}
