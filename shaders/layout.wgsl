// GPU table builder kernels — constants, structs and bindings, in the
// scalar type `F` (f32 or f64, declared by the path's prelude).
//
// The kernels' WGSL is split by stage into the files of `shaders/`;
// `crates/omnisynth-gpu/src/shader.rs` joins them, in this order, into the
// module of each precision path that every pipeline, test and bench uses:
//   prec32.wgsl | prec64.wgsl  — `alias F` and the path's tolerances;
//   fmath.wgsl | fmath64.wgsl  — the path's elementary functions;
//   layout.wgsl                — constants, structs, bindings (this file);
//   common.wgsl  — node goal, D3 canonicalisation, extremal integrator;
//   tangent.wgsl — the tangent-walk search;
//   refine.wgsl  — the roll/shuffle Newton search;
//   words.wgsl   — the short words: duration-space Newton, the node's record;
//   sweep.wgsl   — the neighbour sweep;
//   entry.wgsl   — the entry points.
// Every function of `X.wgsl` has a CPU twin of the same name, structure and
// constants in `crates/omnisynth-gpu/src/kernels/X.rs`, and every function
// there has its WGSL twin here (checked by `tests/wgsl.rs`); the twin files
// are written in `F` too and compiled once per path (`kernels` and
// `kernels64`). Two naming rules: the elementary functions carry an `fm_`
// prefix here (`fm_sincos` is `fmath::sincos`), since WGSL has built-ins of
// those names; an entry point `S_node` (entry.wgsl) and its per-node body
// `S_eval` (S.wgsl) are both the one Rust function `kernels::S::S_node`, a
// twin having no buffers to write (`goal_node` has no body; its twin is in
// `kernels/shared.rs`).
//
// This file's twins: the constants are `kernels::SHARED_CONSTANTS` (same
// values, checked), the structs those of `kernels/layout.rs` (same layout,
// checked) and the bindings are the bind groups of `src/device.rs`.
// Mathematical constants carry f64 digits; the f32 path rounds them.

// ---------------------------------------------------------------- constants

const BIG: F = 1.0e30;
const MAX_PIECES: u32 = 24u;
const SPIN_EPS: F = 1.0e-6;
const SAMPLES: u32 = 16u;
const SWEEP_SAMPLES: u32 = 64u;
const BRENT_ITERS: u32 = 60u;
const DWELL_SPEED: F = 1.1547005383792515;
const TAN_SEEDS: u32 = 4u;
const WORD_SEEDS: u32 = 6u;
const MAX_SEEDS: u32 = 24u;
const SEED_SLACK: F = 1.0;
const GIVE_UP_ITER: u32 = 5u;
const LM_TRIES: u32 = 8u;
const STEP_MAX: F = 0.5;
const STEP_PER_SIZE: F = 8.0;
const Y0_CLAMP: F = 2.2;
const LAMBDA_TANGENT: F = 3.4641016151377546;
const NO_NODE: u32 = 0xFFFFFFFFu;
const WORD_SLACK: F = 0.2;
const WORD_DWELL: F = 0.5;
const REFERENCE_SIZE: F = 0.01;
const SHORT_GOAL: F = 3.0;
const MAX_WORD: u32 = 12u;
const WORD_ITERS: u32 = 30u;
const WORD_GIVE_UP_ITER: u32 = 6u;
const WORD_GIVE_UP_GAIN: F = 0.01;
const WORD_T_MAX: F = 50.0;
const MAX_CLOSED_FORM: u32 = 16u;
const KAPPA_SLACK: F = 1.0e-9;
const WRAP_EPS: F = 1.0e-9;
const CLOSED_FORM_MARGIN: F = 1.0e-9;
const LINE_SPAN_MIN: F = 1.0e-9;
const FIRST_ORDER_SIZE: F = 0.1;
const FIRST_ORDER_SLACK: F = 0.05;
const MAX_DROP_WORD: u32 = 8u;
const WORDS_OVERFLOW: u32 = 512u;
const INCOMPLETE: u32 = 1024u;
const TIE: u32 = 2048u;
const BIN: F = 0.2;
const WORKGROUP_SIZE: u32 = 64u;

const PI: F = 3.141592653589793;
const TWO_PI: F = 6.283185307179586;
const HALF_PI: F = 1.5707963267948966;
const THIRD_PI: F = 1.0471975511965979;
const QUARTER_PI: F = 0.7853981633974483;
const INV_SQRT3: F = 0.5773502691896258;
const SIN_120: F = 0.8660254037844386;

// ------------------------------------------------------------------ structs

struct GridParams {
    h: F,
    dtheta: F,
    extent: F,
    generic_radius: F,
    nx: u32,
    ny: u32,
    nt: u32,
    slice_len: u32,
    k_base: u32,
    rem_base: u32,
    count: u32,
    row_stride: u32,
    first_lo: u32,
    first_hi: u32,
    n_active: u32,
    pad1: u32,
}

struct ArcEntry {
    piece: array<vec4<F>, 3>,
    cum_w: vec4<F>,
    cum_t: vec4<F>,
    cum_x: vec4<F>,
    cum_y: vec4<F>,
    cum_th: vec4<F>,
    cum_sin: vec4<F>,
    cum_cos: vec4<F>,
    info: vec4<F>,
    link: vec4<u32>,
    ctrl: vec4<u32>,
}

struct ArcTable {
    arcs: array<ArcEntry, 12>,
}

struct Seed {
    theta0: f32,
    y0: f32,
    t: f32,
}

struct TanSeed {
    theta0: F,
    y0: F,
    t: F,
    end_theta: F,
    end_y: F,
    dwell: F,
    u0: F,
    w1: F,
    walk: u32,
}

struct Fams {
    t: array<F, 3>,
    th: array<F, 3>,
    y: array<F, 3>,
    label: array<u32, 3>,
}

struct Rec {
    time: F,
    theta0: F,
    y0: F,
    bound: F,
    fams: Fams,
    label: u32,
}

struct NodeRecord {
    time: f32,
    theta0: f32,
    y0: f32,
    label: u32,
}

@group(0) @binding(0) var<uniform> grid: GridParams;
@group(0) @binding(1) var<uniform> arcs: ArcTable;
@group(0) @binding(2) var<storage, read> atlas_keys: array<vec2<u32>>;
@group(0) @binding(3) var<storage, read> atlas_starts: array<u32>;
@group(0) @binding(4) var<storage, read> atlas_seeds: array<Seed>;
@group(0) @binding(5) var<storage, read_write> tan_out: array<Rec>;
@group(0) @binding(6) var<storage, read_write> tan_seeds: array<TanSeed>;
@group(0) @binding(7) var<storage, read_write> records: array<NodeRecord>;
@group(0) @binding(11) var<storage, read_write> alts: array<NodeRecord>;
// The sweep's own bindings (its pipeline binds 0, 1 and these).
@group(0) @binding(8) var<storage, read> sweep_active: array<u32>;
@group(0) @binding(9) var<storage, read> sweep_in: array<NodeRecord>;
@group(0) @binding(10) var<storage, read_write> sweep_out: array<NodeRecord>;
