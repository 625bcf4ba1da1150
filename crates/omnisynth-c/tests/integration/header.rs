//! The committed header `include/omnisynth.h` is what cbindgen generates from
//! this crate: regenerate it and fail on any difference. Run with
//! `OMNISYNTH_BLESS=1` to rewrite the committed file after an API change.

use std::path::PathBuf;

/// Environment variable that makes the test rewrite the committed header.
const BLESS: &str = "OMNISYNTH_BLESS";

#[test]
fn committed_header_matches_cbindgen() {
    let crate_dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let config =
        cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).expect("cbindgen.toml parses");
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_crate(&crate_dir)
        .with_config(config)
        .generate()
        .expect("cbindgen generates the header")
        .write(&mut generated);
    let generated = String::from_utf8(generated).expect("the header is UTF-8");
    let path = crate_dir.join("include/omnisynth.h");
    if std::env::var_os(BLESS).is_some() {
        std::fs::write(&path, &generated).expect("write include/omnisynth.h");
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    if committed != generated {
        let line = committed
            .lines()
            .zip(generated.lines())
            .position(|(a, b)| a != b)
            .map_or_else(|| "length".to_string(), |i| format!("line {}", i + 1));
        panic!(
            "include/omnisynth.h differs from cbindgen's output (first difference: {line}); \
             rerun with {BLESS}=1 and commit the header"
        );
    }
    for name in [
        "omnisynth_solve",
        "omnisynth_trajectory_time",
        "omnisynth_trajectory_segment_count",
        "omnisynth_trajectory_segments",
        "omnisynth_trajectory_sample",
        "omnisynth_trajectory_free",
        "omnisynth_table_embedded",
        "omnisynth_table_load",
        "omnisynth_table_free",
        "omnisynth_table_cost",
        "omnisynth_table_lower_bound",
        "omnisynth_last_error",
        "omnisynth_version",
        "omnisynth_trajectory_commands",
        "omnisynth_robot_model_pose",
        "typedef struct omnisynth_robot {",
        "typedef struct omnisynth_command {",
        "typedef struct omnisynth_trajectory omnisynth_trajectory;",
        "typedef struct omnisynth_table omnisynth_table;",
        "typedef struct omnisynth_pose {",
    ] {
        assert!(generated.contains(name), "the header lacks {name}");
    }
}
