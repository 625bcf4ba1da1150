//! The library stays lean: its normal dependencies never include the CLI, GPU,
//! plotting or benchmarking stacks, nor another crate of the workspace
//! (ARCHITECTURE.md, "who depends on whom").

/// The dependency names listed in one `[section]` of a manifest.
fn section_deps(manifest: &str, section: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut inside = false;
    for line in manifest.lines() {
        let l = line.trim();
        if l.starts_with('[') {
            inside = l == section;
            continue;
        }
        if inside && !l.is_empty() && !l.starts_with('#') {
            if let Some((name, _)) = l.split_once('=') {
                out.push(name.trim().trim_end_matches(".workspace").to_string());
            }
        }
    }
    out
}

#[test]
fn library_has_no_heavy_or_workspace_dependencies() {
    let manifest = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml"))
        .expect("the root manifest");
    let deps = section_deps(&manifest, "[dependencies]");
    assert!(deps.contains(&"rayon".to_string()), "parsed {deps:?}");
    const FORBIDDEN: [&str; 9] =
        ["clap", "anyhow", "indicatif", "png", "wgpu", "pollster", "criterion", "naga", "pyo3"];
    for d in &deps {
        assert!(!FORBIDDEN.contains(&d.as_str()), "the library depends on {d}");
        assert!(!d.starts_with("omnisynth"), "the library depends on the workspace crate {d}");
    }
    assert!(section_deps(&manifest, "[build-dependencies]").is_empty());
}
