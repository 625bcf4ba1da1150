// GPU table builder kernels, in f32 — constants, structs and bindings.
//
// The kernels' WGSL is split by stage into the files of `shaders/`;
// `crates/omnisynth-gpu/src/shader.rs` joins them, in this order, into the
// one module that every pipeline, test and bench uses:
//   layout.wgsl  — constants, structs, bindings (this file);
//   fmath.wgsl   — f32 elementary functions;
//   common.wgsl  — node goal, D3 canonicalisation, extremal integrator;
//   tangent.wgsl — the tangent-walk search;
//   refine.wgsl  — the roll/shuffle Newton search, the node's record;
//   sweep.wgsl   — the neighbour sweep;
//   entry.wgsl   — the entry points.
// Every function of `X.wgsl` has a CPU twin of the same name, structure and
// constants in `crates/omnisynth-gpu/src/kernels/X.rs`, and every function
// there has its WGSL twin here (checked by `tests/wgsl.rs`). Two naming
// rules: the elementary functions carry an `fm_` prefix here (`fm_sincos` is
// `fmath::sincos`), since WGSL has built-ins of those names; an entry point
// `S_node` (entry.wgsl) and its per-node body `S_eval` (S.wgsl) are both the
// one Rust function `kernels::S::S_node`, a twin having no buffers to write
// (`goal_node` has no body; its twin is in `kernels/mod.rs`).
//
// This file's twins: the constants are `kernels::SHARED_CONSTANTS` (same
// values, checked), the structs those of `kernels/layout.rs` (same layout,
// checked) and the bindings are the bind groups of `src/device.rs`.

// ---------------------------------------------------------------- constants

const BIG: f32 = 1.0e30;
const MAX_PIECES: u32 = 24u;
const SWITCH_EPS: f32 = 1.0e-4;
const SPIN_EPS: f32 = 1.0e-6;
const INTERVAL_EPS: f32 = 4.0e-6;
const SAMPLES: u32 = 16u;
const BISECT_ITERS: u32 = 40u;
const ROOT_TOL: f32 = 1.0e-4;
const DWELL_TOL: f32 = 4.0e-6;
const DWELL_SPEED: f32 = 1.1547005;
const TAN_SEEDS: u32 = 4u;
const MAX_SEEDS: u32 = 24u;
const SEED_SLACK: f32 = 1.0;
const NEWTON_ITERS: u32 = 20u;
const GIVE_UP_ITER: u32 = 5u;
const LM_TRIES: u32 = 8u;
const POLISH: f32 = 2.0e-6;
const ACCEPT: f32 = 2.0e-4;
const LAMBDA_TANGENT: f32 = 3.4641016;
const REVERSE_MARGIN: f32 = 1.0e-5;
const SWEEP_MARGIN: f32 = 1.0e-4;
const NO_NODE: u32 = 0xFFFFFFFFu;
const WORD_SLACK: f32 = 0.2;
const WORD_DWELL: f32 = 0.5;
const WORDS_HINT: u32 = 512u;
const BIN: f32 = 0.2;
const WORKGROUP_SIZE: u32 = 64u;

const PI: f32 = 3.1415927;
const TWO_PI: f32 = 6.2831855;
const HALF_PI: f32 = 1.5707964;
const THIRD_PI: f32 = 1.0471976;
const QUARTER_PI: f32 = 0.7853982;
const TWO_OVER_PI: f32 = 0.63661977;
const DP1: f32 = 1.5703125;
const DP2: f32 = 4.837513e-4;
const DP3: f32 = 7.54979e-8;
const INV_SQRT3: f32 = 0.57735026;
const SIN_120: f32 = 0.8660254;

// ------------------------------------------------------------------ structs

struct GridParams {
    h: f32,
    dtheta: f32,
    extent: f32,
    generic_radius: f32,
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
    piece: array<vec4<f32>, 3>,
    cum_w: vec4<f32>,
    cum_t: vec4<f32>,
    cum_x: vec4<f32>,
    cum_y: vec4<f32>,
    cum_th: vec4<f32>,
    cum_sin: vec4<f32>,
    cum_cos: vec4<f32>,
    info: vec4<f32>,
    link: vec4<u32>,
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
    theta0: f32,
    y0: f32,
    t: f32,
    end_theta: f32,
    end_y: f32,
    dwell: f32,
    p1: f32,
    p2: f32,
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
@group(0) @binding(5) var<storage, read_write> tan_out: array<NodeRecord>;
@group(0) @binding(6) var<storage, read_write> tan_seeds: array<TanSeed>;
@group(0) @binding(7) var<storage, read_write> records: array<NodeRecord>;
// The sweep's own bindings (its pipeline binds only 0 and these).
@group(0) @binding(8) var<storage, read> sweep_active: array<u32>;
@group(0) @binding(9) var<storage, read> sweep_in: array<NodeRecord>;
@group(0) @binding(10) var<storage, read_write> sweep_out: array<NodeRecord>;
