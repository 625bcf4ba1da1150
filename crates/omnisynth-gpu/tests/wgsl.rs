//! The WGSL kernels parse and validate with naga (no GPU needed); they
//! define the constants their twins use with the same values, and the
//! structs the host shares with the same layouts.

use omnisynth_gpu::shader::{FILES, SOURCE};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The `.wgsl` files in `shaders/`, sorted.
fn shader_files() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shaders");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "wgsl"))
        .collect();
    v.sort();
    assert!(!v.is_empty(), "no .wgsl files in {}", dir.display());
    v
}

/// The joined kernel source as naga reads it.
fn module() -> naga::Module {
    naga::front::wgsl::parse_str(SOURCE)
        .unwrap_or_else(|e| panic!("joined shaders:\n{}", e.emit_to_string(SOURCE)))
}

/// Every `.wgsl` file in `shaders/` is one of the joined files, with the
/// text on disk.
#[test]
fn every_shader_file_is_joined() {
    let on_disk: BTreeSet<String> = shader_files()
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    let joined: BTreeSet<String> = FILES.iter().map(|(name, _)| name.to_string()).collect();
    assert_eq!(joined.len(), FILES.len(), "a file is joined twice");
    assert_eq!(on_disk, joined, "shaders/ and omnisynth_gpu::shader::FILES differ");
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shaders");
    for (name, text) in FILES {
        assert_eq!(std::fs::read_to_string(dir.join(name)).unwrap(), *text, "{name}");
    }
}

#[test]
fn joined_source_parses_and_validates() {
    let module = module();
    let mut v = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    );
    if let Err(e) = v.validate(&module) {
        panic!("the joined shaders do not validate:\n{}", e.emit_to_string(SOURCE));
    }
    eprintln!(
        "{} files, {} lines: {} functions, {} entry points",
        FILES.len(),
        SOURCE.lines().count(),
        module.functions.len(),
        module.entry_points.len()
    );
}

/// The value of a module-scope constant whose initializer is a literal.
fn constant(module: &naga::Module, name: &str) -> Option<f64> {
    let (_, c) = module.constants.iter().find(|(_, c)| c.name.as_deref() == Some(name))?;
    match module.global_expressions[c.init] {
        naga::Expression::Literal(naga::Literal::F32(x)) => Some(x as f64),
        naga::Expression::Literal(naga::Literal::U32(x)) => Some(x as f64),
        naga::Expression::Literal(naga::Literal::I32(x)) => Some(x as f64),
        ref e => panic!("constant {name} is not a literal: {e:?}"),
    }
}

#[test]
fn kernels_share_the_twins_constants() {
    let module = module();
    for &(name, want) in omnisynth_gpu::kernels::SHARED_CONSTANTS {
        let got =
            constant(&module, name).unwrap_or_else(|| panic!("the shaders lack constant {name}"));
        // f32 constants must be the very same f32 (compare as f32 bits).
        assert_eq!(
            (got as f32).to_bits(),
            (want as f32).to_bits(),
            "{name}: WGSL {got} vs Rust {want}"
        );
    }
    // The entry points the host dispatches, with the workgroup size it assumes.
    for ep in ["goal_node", "tangent_node", "refine_node", "sweep_node"] {
        let e = module
            .entry_points
            .iter()
            .find(|e| e.name == ep)
            .unwrap_or_else(|| panic!("no entry point {ep}"));
        assert_eq!(e.workgroup_size, [omnisynth_gpu::kernels::tile::WORKGROUP_SIZE, 1, 1], "{ep}");
    }
}

/// The WGSL structs have the Rust structs' sizes and field offsets (naga's
/// layout, i.e. WGSL's uniform/storage rules).
#[test]
fn struct_layouts_match_rust() {
    use omnisynth::table::NodeRecord;
    use omnisynth_gpu::kernels::layout::{ArcEntry, ArcTable, GpuSeed, GridParams, TanSeed};
    use std::mem::{offset_of, size_of};
    let module = module();
    let layout = |name: &str| -> (u32, Vec<(String, u32)>) {
        let ty = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("no struct {name}"))
            .1;
        match &ty.inner {
            naga::TypeInner::Struct { members, span } => (
                *span,
                members.iter().map(|m| (m.name.clone().unwrap_or_default(), m.offset)).collect(),
            ),
            other => panic!("{name} is not a struct: {other:?}"),
        }
    };
    let check = |name: &str, size: usize, fields: &[(&str, usize)]| {
        let (span, members) = layout(name);
        assert_eq!(span as usize, size, "{name}: WGSL size {span} vs Rust {size}");
        for &(f, off) in fields {
            let m = members
                .iter()
                .find(|(n, _)| n == f)
                .unwrap_or_else(|| panic!("{name}.{f} missing in WGSL"));
            assert_eq!(m.1 as usize, off, "{name}.{f}: WGSL offset {} vs Rust {off}", m.1);
        }
    };
    check(
        "GridParams",
        size_of::<GridParams>(),
        &[
            ("h", offset_of!(GridParams, h)),
            ("dtheta", offset_of!(GridParams, dtheta)),
            ("extent", offset_of!(GridParams, extent)),
            ("generic_radius", offset_of!(GridParams, generic_radius)),
            ("nx", offset_of!(GridParams, nx)),
            ("ny", offset_of!(GridParams, ny)),
            ("nt", offset_of!(GridParams, nt)),
            ("slice_len", offset_of!(GridParams, slice_len)),
            ("k_base", offset_of!(GridParams, k_base)),
            ("rem_base", offset_of!(GridParams, rem_base)),
            ("count", offset_of!(GridParams, count)),
            ("row_stride", offset_of!(GridParams, row_stride)),
            ("first_lo", offset_of!(GridParams, first_lo)),
            ("first_hi", offset_of!(GridParams, first_hi)),
            ("n_active", offset_of!(GridParams, n_active)),
            ("pad1", offset_of!(GridParams, pad1)),
        ],
    );
    check(
        "ArcEntry",
        size_of::<ArcEntry>(),
        &[
            ("piece", offset_of!(ArcEntry, piece)),
            ("cum_w", offset_of!(ArcEntry, cum_w)),
            ("cum_t", offset_of!(ArcEntry, cum_t)),
            ("cum_x", offset_of!(ArcEntry, cum_x)),
            ("cum_y", offset_of!(ArcEntry, cum_y)),
            ("cum_th", offset_of!(ArcEntry, cum_th)),
            ("cum_sin", offset_of!(ArcEntry, cum_sin)),
            ("cum_cos", offset_of!(ArcEntry, cum_cos)),
            ("info", offset_of!(ArcEntry, info)),
            ("link", offset_of!(ArcEntry, link)),
        ],
    );
    check("ArcTable", size_of::<ArcTable>(), &[("arcs", 0)]);
    check(
        "Seed",
        size_of::<GpuSeed>(),
        &[
            ("theta0", offset_of!(GpuSeed, theta0)),
            ("y0", offset_of!(GpuSeed, y0)),
            ("t", offset_of!(GpuSeed, t)),
        ],
    );
    check(
        "TanSeed",
        size_of::<TanSeed>(),
        &[
            ("theta0", offset_of!(TanSeed, theta0)),
            ("y0", offset_of!(TanSeed, y0)),
            ("t", offset_of!(TanSeed, t)),
            ("end_theta", offset_of!(TanSeed, end_theta)),
            ("end_y", offset_of!(TanSeed, end_y)),
            ("dwell", offset_of!(TanSeed, dwell)),
            ("p1", offset_of!(TanSeed, pad)),
        ],
    );
    check(
        "NodeRecord",
        size_of::<NodeRecord>(),
        &[
            ("time", offset_of!(NodeRecord, time)),
            ("theta0", offset_of!(NodeRecord, theta0)),
            ("y0", offset_of!(NodeRecord, y0)),
            ("label", offset_of!(NodeRecord, label)),
        ],
    );
}
