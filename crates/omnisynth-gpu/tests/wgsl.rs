//! The WGSL kernels of both precision paths parse and validate with naga
//! (no GPU needed); every WGSL function has its CPU twin of the same name in
//! the twin file of its stage and vice versa; the kernels define the
//! constants their twins use with the same values (and no others), and the
//! structs the host shares with the same layouts, on each path.

use omnisynth_gpu::shader::{self, FILES};
use omnisynth_gpu::Precision;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Both precision paths.
const PATHS: [Precision; 2] = [Precision::F32, Precision::F64];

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

/// A path's joined kernel source as naga reads it.
fn module(p: Precision) -> naga::Module {
    let src = shader::source(p);
    naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("joined shaders ({p}):\n{}", e.emit_to_string(src)))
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

/// A path's module validated: the f64 one with f64 (and only that) beyond
/// WebGPU's default capabilities, the f32 one with none.
fn validated(p: Precision) -> (naga::Module, naga::valid::ModuleInfo) {
    let module = module(p);
    let caps = match p {
        Precision::F32 => naga::valid::Capabilities::default(),
        Precision::F64 => naga::valid::Capabilities::default() | naga::valid::Capabilities::FLOAT64,
    };
    let mut v = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps);
    match v.validate(&module) {
        Ok(info) => (module, info),
        Err(e) => panic!(
            "the joined {p} shaders do not validate:\n{}",
            e.emit_to_string(shader::source(p))
        ),
    }
}

#[test]
fn joined_sources_parse_and_validate() {
    for p in PATHS {
        let (module, _) = validated(p);
        eprintln!(
            "{p}: {} files, {} lines: {} functions, {} entry points",
            shader::files(p).len(),
            shader::source(p).lines().count(),
            module.functions.len(),
            module.entry_points.len()
        );
    }
}

/// Shader files with their functions' twin file under `src/kernels/`.
const TWIN_FILES: &[(&str, &str)] = &[
    ("fmath.wgsl", "fmath.rs"),
    ("fmath64.wgsl", "fmath64.rs"),
    ("common.wgsl", "common.rs"),
    ("tangent.wgsl", "tangent.rs"),
    ("refine.wgsl", "refine.rs"),
    ("words.wgsl", "words.rs"),
    ("sweep.wgsl", "sweep.rs"),
    // goal_node's twin; the other entry points' twins are in their stage's file.
    ("entry.wgsl", "shared.rs"),
];

/// Shader files of declarations only (constants, structs, bindings: their
/// twins are checked by the constant and layout tests below).
const DECLARATION_FILES: &[&str] = &["layout.wgsl", "prec32.wgsl", "prec64.wgsl"];

/// The elementary-function files (their functions carry [`FMATH_PREFIX`]).
const FMATH_FILES: &[&str] = &["fmath.wgsl", "fmath64.wgsl"];

/// WGSL functions without a Rust twin, each with the reason.
const WGSL_ONLY: &[(&str, &str)] = &[(
    "local_index",
    "an invocation's node index `gid.x + gid.y * row_stride` in a 2-D dispatch: \
     the twins are called with the node index itself",
)];

/// The prefix of `fmath.wgsl`'s functions (WGSL has built-ins of the twins' names).
const FMATH_PREFIX: &str = "fm_";

/// Names of the functions declared in WGSL text (`fn name(` at the start of
/// a line, entry points included), in order.
fn wgsl_fns(text: &str) -> Vec<String> {
    text.lines()
        .filter_map(|l| l.trim_start().strip_prefix("fn "))
        .map(|rest| rest.split(|c: char| c == '(' || c.is_whitespace()).next().unwrap().to_string())
        .collect()
}

/// Names of the functions declared in a Rust source file outside its test
/// module (`fn name(` or `fn name<`, after visibility and `const`/`unsafe`).
fn rust_fns(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut out = Vec::new();
    let mut lines = text.lines();
    while let Some(line) = lines.next() {
        let mut l = line.trim_start();
        if l == "#[cfg(test)]" {
            let next = lines.next().unwrap_or_default();
            assert_eq!(next, "mod tests {", "{}: #[cfg(test)] on something else", path.display());
            // The test module is the file's last item.
            assert_eq!(text.trim_end().lines().last(), Some("}"), "{}", path.display());
            break;
        }
        for p in ["pub(crate) ", "pub(super) ", "pub ", "const ", "unsafe "] {
            l = l.strip_prefix(p).unwrap_or(l);
        }
        if let Some(rest) = l.strip_prefix("fn ") {
            let name = rest.split(['(', '<']).next().unwrap();
            out.push(name.trim().to_string());
        }
    }
    out
}

/// The Rust twin `(file under src/kernels/, function)` of the WGSL function
/// `name` of shader file `file` (`entries`: the entry points' names).
fn twin_of(file: &str, name: &str, entries: &BTreeSet<String>) -> Result<(String, String), String> {
    let twin_file = |f: &str| TWIN_FILES.iter().find(|(w, _)| *w == f).map(|(_, r)| r.to_string());
    let own = twin_file(file).ok_or_else(|| format!("{file} has functions but no twin file"))?;
    if entries.contains(name) {
        // Entry point `S_node`: the Rust `S_node` of stage S's twin file
        // (`goal_node`, with no stage file, in the entry file's twin).
        let stage = name
            .strip_suffix("_node")
            .ok_or_else(|| format!("entry point {name} ({file}) is not named `<stage>_node`"))?;
        let f = twin_file(&format!("{stage}.wgsl")).unwrap_or(own);
        return Ok((f, name.to_string()));
    }
    if FMATH_FILES.contains(&file) {
        let bare = name
            .strip_prefix(FMATH_PREFIX)
            .ok_or_else(|| format!("{file}: {name} lacks the `{FMATH_PREFIX}` prefix"))?;
        return Ok((own, bare.to_string()));
    }
    // The per-node body `S_eval` of entry point `S_node`, in `S.wgsl`: the
    // Rust twin has no buffers to write, so it is `S_node` itself.
    if let Some(stage) = name.strip_suffix("_eval") {
        let node = format!("{stage}_node");
        if entries.contains(&node) && file == format!("{stage}.wgsl") {
            return Ok((own, node));
        }
    }
    Ok((own, name.to_string()))
}

/// Every WGSL function has a Rust function of the same name (by the rules
/// of [`twin_of`]) in the twin file of its stage, and every function of a
/// twin file is some WGSL function's twin, on both paths (a path joins
/// each function once).
#[test]
fn every_function_has_its_twin() {
    let kernels = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/kernels");
    let mut errors = Vec::new();
    // What each twin file must define: function -> the WGSL functions it twins.
    let mut expected: BTreeMap<String, BTreeMap<String, Vec<String>>> =
        TWIN_FILES.iter().map(|(_, r)| (r.to_string(), BTreeMap::new())).collect();
    let files: BTreeSet<&str> = FILES.iter().map(|(f, _)| *f).collect();
    let declared: BTreeSet<&str> =
        TWIN_FILES.iter().map(|(w, _)| *w).chain(DECLARATION_FILES.iter().copied()).collect();
    assert_eq!(files, declared, "every shader file is a twin or declaration file, and no other");
    for p in PATHS {
        let module = module(p);
        let entries: BTreeSet<String> =
            module.entry_points.iter().map(|e| e.name.clone()).collect();
        let in_module: BTreeSet<String> = module
            .functions
            .iter()
            .filter_map(|(_, f)| f.name.clone())
            .chain(entries.iter().cloned())
            .collect();
        let mut found = BTreeSet::new();
        for file in shader::files(p) {
            let text = shader::text(file).unwrap();
            let fns = wgsl_fns(text);
            if DECLARATION_FILES.contains(file) && !fns.is_empty() {
                errors.push(format!("{file} holds declarations only, but defines {fns:?}"));
            }
            for name in fns {
                if !found.insert(name.clone()) {
                    errors.push(format!("{p}: {file}: function {name} defined twice"));
                }
                if WGSL_ONLY.iter().any(|(n, _)| *n == name) {
                    continue;
                }
                match twin_of(file, &name, &entries) {
                    Ok((rfile, rname)) => {
                        let from = format!("{file}: {name}");
                        let v = expected.entry(rfile).or_default().entry(rname).or_default();
                        if !v.contains(&from) {
                            v.push(from);
                        }
                    }
                    Err(e) => errors.push(e),
                }
            }
        }
        // The line scan saw exactly the functions naga saw.
        assert_eq!(found, in_module, "{p}: `fn name(` lines vs naga's functions and entry points");
        for (name, why) in WGSL_ONLY {
            assert!(
                found.contains(*name),
                "WGSL_ONLY lists {name}, which no shader defines ({why})"
            );
        }
    }
    for (rfile, want) in &expected {
        let have: BTreeSet<String> = rust_fns(&kernels.join(rfile)).into_iter().collect();
        for (rname, from) in want {
            if !have.contains(rname) {
                errors.push(format!(
                    "WGSL {} has no twin: no fn {rname} in src/kernels/{rfile}",
                    from.join(", ")
                ));
            }
        }
        for rname in &have {
            if !want.contains_key(rname) {
                errors.push(format!(
                    "src/kernels/{rfile}: fn {rname} has no WGSL twin (host-only code belongs \
                     in kernels/host.rs, tile.rs or layout.rs)"
                ));
            }
        }
        eprintln!("src/kernels/{rfile}: {} functions paired", have.len());
    }
    assert!(errors.is_empty(), "WGSL/Rust twins do not pair:\n  {}", errors.join("\n  "));
}

/// The value of a module-scope constant whose initializer is a literal,
/// and whether it is an f64.
fn constant(module: &naga::Module, name: &str) -> Option<(f64, bool)> {
    let (_, c) = module.constants.iter().find(|(_, c)| c.name.as_deref() == Some(name))?;
    Some(literal(module, c.init, name))
}

fn literal(module: &naga::Module, init: naga::Handle<naga::Expression>, name: &str) -> (f64, bool) {
    match module.global_expressions[init] {
        naga::Expression::Literal(naga::Literal::F32(x)) => (x as f64, false),
        naga::Expression::Literal(naga::Literal::F64(x)) => (x, true),
        naga::Expression::Literal(naga::Literal::U32(x)) => (x as f64, false),
        naga::Expression::Literal(naga::Literal::I32(x)) => (x as f64, false),
        ref e => panic!("constant {name} is not a literal: {e:?}"),
    }
}

/// Each path's Rust constants (shared, the path's tolerances, its
/// elementary functions').
fn rust_constants(p: Precision) -> Vec<(&'static str, f64)> {
    match p {
        Precision::F32 => {
            use omnisynth_gpu::kernels as k;
            k::SHARED_CONSTANTS
                .iter()
                .chain(k::PREC_CONSTANTS)
                .chain(k::fmath::CONSTANTS)
                .copied()
                .collect()
        }
        Precision::F64 => {
            use omnisynth_gpu::kernels64 as k;
            k::SHARED_CONSTANTS
                .iter()
                .chain(k::PREC_CONSTANTS)
                .chain(k::fmath::CONSTANTS)
                .copied()
                .collect()
        }
    }
}

/// Every constant of each path's module has the Rust value, as the path's
/// scalar (f32 constants the very same f32, f64 ones the very same f64),
/// and the module defines no constant the twins lack.
#[test]
fn kernels_share_the_twins_constants() {
    for p in PATHS {
        let module = module(p);
        let want = rust_constants(p);
        for &(name, value) in &want {
            let (got, is64) = constant(&module, name)
                .unwrap_or_else(|| panic!("the {p} shaders lack constant {name}"));
            if is64 {
                assert_eq!(
                    got.to_bits(),
                    value.to_bits(),
                    "{p} {name}: WGSL {got} vs Rust {value}"
                );
            } else {
                assert_eq!(
                    (got as f32).to_bits(),
                    (value as f32).to_bits(),
                    "{p} {name}: WGSL {got} vs Rust {value}"
                );
            }
        }
        let names: BTreeSet<&str> = want.iter().map(|(n, _)| *n).collect();
        for (_, c) in module.constants.iter() {
            let name = c.name.as_deref().unwrap_or_default();
            assert!(names.contains(name), "{p}: WGSL constant {name} has no Rust twin");
        }
        // The entry points the host dispatches, with the workgroup size it assumes.
        for ep in ["goal_node", "tangent_node", "refine_node", "words_node", "sweep_node"] {
            let e = module
                .entry_points
                .iter()
                .find(|e| e.name == ep)
                .unwrap_or_else(|| panic!("no entry point {ep}"));
            assert_eq!(
                e.workgroup_size,
                [omnisynth_gpu::kernels::tile::WORKGROUP_SIZE, 1, 1],
                "{ep}"
            );
        }
    }
}

/// A struct of a module: its size and its members' names and offsets.
fn layout(module: &naga::Module, name: &str) -> (u32, Vec<(String, u32)>) {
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
}

/// The WGSL struct `name` has size `size` and the field offsets `fields`.
fn check_struct(
    module: &naga::Module,
    p: Precision,
    name: &str,
    size: usize,
    fields: &[(&str, usize)],
) {
    let (span, members) = layout(module, name);
    assert_eq!(span as usize, size, "{p} {name}: WGSL size {span} vs Rust {size}");
    for &(f, off) in fields {
        let m = members
            .iter()
            .find(|(n, _)| n == f)
            .unwrap_or_else(|| panic!("{p} {name}.{f} missing in WGSL"));
        assert_eq!(m.1 as usize, off, "{p} {name}.{f}: WGSL offset {} vs Rust {off}", m.1);
    }
}

/// The checks of [`struct_layouts_match_rust`] against one path's layout module.
macro_rules! check_layouts {
    ($module:expr, $p:expr, $k:path) => {{
        use omnisynth::table::NodeRecord;
        use std::mem::{offset_of, size_of};
        use $k as k;
        let (m, p) = (&$module, $p);
        check_struct(
            m,
            p,
            "GridParams",
            size_of::<k::GridParams>(),
            &[
                ("h", offset_of!(k::GridParams, h)),
                ("dtheta", offset_of!(k::GridParams, dtheta)),
                ("extent", offset_of!(k::GridParams, extent)),
                ("generic_radius", offset_of!(k::GridParams, generic_radius)),
                ("nx", offset_of!(k::GridParams, nx)),
                ("ny", offset_of!(k::GridParams, ny)),
                ("nt", offset_of!(k::GridParams, nt)),
                ("slice_len", offset_of!(k::GridParams, slice_len)),
                ("k_base", offset_of!(k::GridParams, k_base)),
                ("rem_base", offset_of!(k::GridParams, rem_base)),
                ("count", offset_of!(k::GridParams, count)),
                ("row_stride", offset_of!(k::GridParams, row_stride)),
                ("first_lo", offset_of!(k::GridParams, first_lo)),
                ("first_hi", offset_of!(k::GridParams, first_hi)),
                ("n_active", offset_of!(k::GridParams, n_active)),
                ("pad1", offset_of!(k::GridParams, pad1)),
            ],
        );
        check_struct(
            m,
            p,
            "ArcEntry",
            size_of::<k::ArcEntry>(),
            &[
                ("piece", offset_of!(k::ArcEntry, piece)),
                ("cum_w", offset_of!(k::ArcEntry, cum_w)),
                ("cum_t", offset_of!(k::ArcEntry, cum_t)),
                ("cum_x", offset_of!(k::ArcEntry, cum_x)),
                ("cum_y", offset_of!(k::ArcEntry, cum_y)),
                ("cum_th", offset_of!(k::ArcEntry, cum_th)),
                ("cum_sin", offset_of!(k::ArcEntry, cum_sin)),
                ("cum_cos", offset_of!(k::ArcEntry, cum_cos)),
                ("info", offset_of!(k::ArcEntry, info)),
                ("link", offset_of!(k::ArcEntry, link)),
                ("ctrl", offset_of!(k::ArcEntry, ctrl)),
            ],
        );
        check_struct(m, p, "ArcTable", size_of::<k::ArcTable>(), &[("arcs", 0)]);
        check_struct(
            m,
            p,
            "Seed",
            size_of::<k::GpuSeed>(),
            &[
                ("theta0", offset_of!(k::GpuSeed, theta0)),
                ("y0", offset_of!(k::GpuSeed, y0)),
                ("t", offset_of!(k::GpuSeed, t)),
            ],
        );
        check_struct(
            m,
            p,
            "TanSeed",
            size_of::<k::TanSeed>(),
            &[
                ("theta0", offset_of!(k::TanSeed, theta0)),
                ("y0", offset_of!(k::TanSeed, y0)),
                ("t", offset_of!(k::TanSeed, t)),
                ("end_theta", offset_of!(k::TanSeed, end_theta)),
                ("end_y", offset_of!(k::TanSeed, end_y)),
                ("dwell", offset_of!(k::TanSeed, dwell)),
                ("u0", offset_of!(k::TanSeed, u0)),
                ("w1", offset_of!(k::TanSeed, w1)),
                ("walk", offset_of!(k::TanSeed, walk)),
            ],
        );
        check_struct(
            m,
            p,
            "Rec",
            size_of::<k::Rec>(),
            &[
                ("time", offset_of!(k::Rec, time)),
                ("theta0", offset_of!(k::Rec, theta0)),
                ("y0", offset_of!(k::Rec, y0)),
                ("bound", offset_of!(k::Rec, bound)),
                ("label", offset_of!(k::Rec, label)),
            ],
        );
        check_struct(
            m,
            p,
            "NodeRecord",
            size_of::<NodeRecord>(),
            &[
                ("time", offset_of!(NodeRecord, time)),
                ("theta0", offset_of!(NodeRecord, theta0)),
                ("y0", offset_of!(NodeRecord, y0)),
                ("label", offset_of!(NodeRecord, label)),
            ],
        );
    }};
}

/// The WGSL structs have the Rust structs' sizes and field offsets (naga's
/// layout, i.e. WGSL's uniform/storage rules), on both paths.
#[test]
fn struct_layouts_match_rust() {
    check_layouts!(module(Precision::F32), Precision::F32, omnisynth_gpu::kernels::layout);
    check_layouts!(module(Precision::F64), Precision::F64, omnisynth_gpu::kernels64::layout);
}

/// Each path's module goes through naga's SPIR-V backend (what wgpu's
/// Vulkan backend runs), every entry point: the WGSL front end and
/// validator accept constructs that backend cannot write.
#[test]
fn joined_sources_compile_to_spirv() {
    for p in PATHS {
        let (module, info) = validated(p);
        for ep in &module.entry_points {
            let opts = naga::back::spv::Options::default();
            let pipeline = naga::back::spv::PipelineOptions {
                shader_stage: naga::ShaderStage::Compute,
                entry_point: ep.name.clone(),
            };
            let words = naga::back::spv::write_vec(&module, &info, &opts, Some(&pipeline))
                .unwrap_or_else(|e| panic!("{p} {}: {e}", ep.name));
            assert!(words.len() > 100, "{p} {}", ep.name);
        }
    }
}
