//! CPU twins of the GPU table builder's WGSL kernels (the files of
//! `shaders/`, joined by [`crate::shader`]).
//!
//! # Twin files
//!
//! The WGSL is split by stage, and each stage's file has a twin module here
//! with the same functions: same names, same structure, same constants.
//!
//! | WGSL (`shaders/`) | Rust twin (`kernels/`) | stage |
//! |---|---|---|
//! | `layout.wgsl` | constants here ([`SHARED_CONSTANTS`]), structs in [`layout`] | shared declarations and bindings |
//! | `fmath.wgsl` | [`fmath`] | f32 elementary functions |
//! | `common.wgsl` | [`common`] | node goal, D3 canonicalisation, extremal integrator |
//! | `tangent.wgsl` | [`tangent`] | the tangent-walk search |
//! | `refine.wgsl` | [`refine`] | the roll/shuffle Newton search, the node's record |
//! | `sweep.wgsl` | [`sweep`] | the neighbour sweep |
//! | `entry.wgsl` | [`goal_node`] here, [`tangent_node`], [`refine_node`], [`sweep_node`] | the entry points |
//!
//! `tests/wgsl.rs` checks, in both directions, that every WGSL function has
//! a Rust function of the same name in its stage's twin file: `fm_X` in
//! `fmath.wgsl` is [`fmath`]`::X` (WGSL has built-ins of those names), and an
//! entry point `S_node` and its per-node body `S_eval` are both the one Rust
//! `S_node` of module `S` (a twin has no buffers to write: it returns the
//! record). `local_index` (invocation to node index) is the one WGSL function
//! without a twin: the twins are called with the node index itself. It also
//! checks the constants against [`SHARED_CONSTANTS`] and the structs against
//! [`layout`]'s. Code that runs only on the host has no place in a twin
//! file: the tile plan ([`tile`]), the shared tables ([`layout`]) and the
//! first-pass and sweep loops ([`host`]).
//!
//! # The kernels
//!
//! The GPU builder ([`crate::GpuBuilder`]) evaluates every table node with two
//! compute kernels, in f32, then sweeps with a third:
//!
//! * `tangent_node` — the spin closed form for goals at the origin, otherwise
//!   the tangent-walk search of [`omnisynth::internal::solver::tangent`] on the canonical goal:
//!   walks of 2..=4 arcs enumerated by walk-id code (no recursion), the
//!   heading equation for `m ∈ −2..=2`, a 16-sample scan of the offset
//!   residual with bisection of every sign change, dwell `D ≥ 0`; it also
//!   keeps the [`TAN_SEEDS`] shortest roots with `D < 0` as seeds;
//! * `sweep_node` — after the first pass, retries the six neighbours' stored
//!   extremals at every active node ([`sweep`]);
//! * `refine_node` — the roll/shuffle search of [`omnisynth::internal::solver::newton`]: the
//!   [`MAX_SEEDS`] shortest atlas seeds of the canonical goal's bin and its
//!   six face neighbours, then the negative-dwell tangent roots, then the
//!   same for the time-reversed goal, each refined by damped Newton
//!   (Levenberg–Marquardt) on `(θ0, y0, T)`; the extremal is integrated in
//!   closed form piece by piece (switch times by `asin`/`atan2`) together
//!   with its exact Jacobian (the SE(2) flow's derivative through each piece
//!   and the saltation matrix at each switch) — f32 forward differences are
//!   too coarse for the steep maps next to `λ0 = 2√3`. The better of this and
//!   the tangent result is the node's [`NodeRecord`] (family tangent, or roll
//!   when `λ0 > 2√3`, shuffle otherwise; bit 8 for the reversal).
//!
//! Each kernel's twin ([`tangent::tangent_node`], [`refine::refine_node`],
//! [`sweep::sweep_node`]) is a pure per-node function that [`build_twin`]'s
//! rayon loop and the parity tests call. Shared tables (the twelve arcs, the
//! atlas) are computed on the host once ([`layout`]) and read by both. The
//! elementary functions are the polynomial ones of [`fmath`] on both sides.
//!
//! **Differences from the exact CPU builder** ([`node_kernel`](omnisynth::internal::table::build::node_kernel)):
//! f32 arithmetic; Newton accepted at a residual of [`ACCEPT`] rather than
//! 1e-10; no Lipschitz subdivision of the tangent root scan; at most
//! [`TAN_SEEDS`] negative-dwell roots as seeds and no duration-space
//! refinement of near-tangent walks; no "short words" step
//! ([`omnisynth::internal::solver::words`]) and no fallback search. The first pass alone is
//! therefore sometimes worse (larger times) than the exact solver, mostly at
//! small goals where the short words matter (e.g. the goal (0, 1, 0): 0.97575
//! against the exact 0.97237), and its f32 times can lie a little *below* the
//! exact optimum (an f32 Newton residual of 2e-4 is not a trajectory that
//! reaches the goal: (0, 0.125, 0) had 0.124391 against 0.124575).
//!
//! Three steps make a GPU table the exact table: the neighbour sweeps
//! ([`sweep::sweep_node`], a kernel with its twin) carry basins from node to
//! node; `refine_node` flags with [`WORDS_HINT`] the nodes where the exact
//! solver's short-words step could win; and the CPU's f64 gate
//! ([`crate::gate`]) polishes every record to the exact solver's tolerance
//! or re-solves it exactly (flagged nodes, records whose extremal does not
//! reach the goal), then runs the exact builder's f64 neighbour sweep.

// Twin modules: functions paired one to one with `shaders/` (tests/wgsl.rs).
pub mod common;
pub mod fmath;
pub mod refine;
pub mod sweep;
pub mod tangent;
// Host modules: no WGSL counterpart.
pub mod host;
pub mod layout;
pub mod tile;

use layout::GridParams;
use omnisynth::internal::table::record::NodeRecord;

pub use host::{build_twin, finish, node_twin, sweep_twin};
pub use refine::refine_node;
pub use sweep::sweep_node;
pub use tangent::tangent_node;
pub use tile::{tile_plan, Tile, TileLimits};

/// "No candidate" time inside the kernels (WGSL cannot write `inf` as a
/// constant); [`finish`] turns it into `+∞`.
pub const BIG: f32 = 1.0e30;
/// Most constant-control pieces of an integrated extremal (as [`omnisynth::internal::solver::extremal::MAX_PIECES`]).
pub const MAX_PIECES: u32 = omnisynth::internal::solver::extremal::MAX_PIECES as u32;
/// A switch found less than this before a full period is taken as "now".
pub const SWITCH_EPS: f32 = 1.0e-4;
/// Goals with `|p|` at most this are pure rotations.
pub const SPIN_EPS: f32 = 1.0e-6;

/// Tangent: admissible intervals narrower than this are single points.
pub const INTERVAL_EPS: f32 = 4.0e-6;
/// Tangent: samples of the offset residual per admissible interval.
pub const SAMPLES: u32 = 16;
/// Tangent: bisection steps per sign change.
pub const BISECT_ITERS: u32 = 40;
/// Tangent: a bracketed root must have `|f| ≤ ROOT_TOL · (1 + |x| + |y|)`.
pub const ROOT_TOL: f32 = 1.0e-4;
/// Tangent: dwell accepted down to `−DWELL_TOL · (1 + |x| + |y|)` (f32 rounding of a zero dwell).
pub const DWELL_TOL: f32 = 4.0e-6;
/// Tangent: `2/√3`.
pub const DWELL_SPEED: f32 = omnisynth::internal::solver::tangent::DWELL_SPEED as f32;

/// Tangent: negative-dwell roots kept per node as generic seeds.
pub const TAN_SEEDS: u32 = 4;

/// Newton: seeds tried per goal direction, at most (the best by duration).
/// Smaller than the exact solver's 40 on purpose: the kernel keeps its seed
/// list in registers and has no basin de-duplication, and the sweeps and
/// the f64 gate recover what the shorter list misses.
pub const MAX_SEEDS: u32 = 24;
/// Newton: seeds longer than the best time plus this are skipped (wider
/// than the exact solver's 0.6 on purpose: f32 seeds converge less often).
pub const SEED_SLACK: f32 = 1.0;
/// Newton: iterations per seed.
pub const NEWTON_ITERS: u32 = 20;
/// Newton: a seed that has not reduced its residual fourfold by this
/// iteration is dropped.
pub const GIVE_UP_ITER: u32 = 5;
/// Newton: damping tries per iteration.
pub const LM_TRIES: u32 = 8;
/// Newton: stop iterating below this residual.
pub const POLISH: f32 = 2.0e-6;
/// Newton: a seed has converged when its final residual is below this.
pub const ACCEPT: f32 = 2.0e-4;
/// Newton: a solution of the time-reversed goal replaces the best one only
/// when it is faster by more than this.
pub const REVERSE_MARGIN: f32 = 1.0e-5;
/// Words hint: a negative-dwell tangent root within this much of feasible
/// marks a node the exact solver's short-words step might improve (the
/// bound of [`omnisynth::solve()`]'s word refinement).
pub const WORD_DWELL: f32 = 0.5;
/// Words hint: the slack by which the root's arcs less its missing dwell
/// must beat the record (the exact solver's `WORD_SLACK`).
pub const WORD_SLACK: f32 = 0.2;
/// A reserved label bit the kernels set on a record the short-words step
/// might improve ([`refine::words_hint`]); the host clears it (valid table
/// records have it zero, [`omnisynth::internal::table::record::LABEL_RESERVED_MASK`]).
pub const WORDS_HINT: u32 = 1 << 9;
const _: () =
    assert!(WORDS_HINT & omnisynth::internal::table::record::LABEL_RESERVED_MASK == WORDS_HINT);
/// `2√3`, the tangent level of `λ0` (roll above, shuffle below).
pub const LAMBDA_TANGENT: f32 = omnisynth::internal::solver::extremal::LAMBDA_TANGENT as f32;

/// The constants the WGSL source must define with the same values
/// (checked by `tests/wgsl.rs`): name and value as f64.
pub const SHARED_CONSTANTS: &[(&str, f64)] = &[
    ("BIG", BIG as f64),
    ("MAX_PIECES", MAX_PIECES as f64),
    ("SWITCH_EPS", SWITCH_EPS as f64),
    ("SPIN_EPS", SPIN_EPS as f64),
    ("INTERVAL_EPS", INTERVAL_EPS as f64),
    ("SAMPLES", SAMPLES as f64),
    ("BISECT_ITERS", BISECT_ITERS as f64),
    ("ROOT_TOL", ROOT_TOL as f64),
    ("DWELL_TOL", DWELL_TOL as f64),
    ("DWELL_SPEED", DWELL_SPEED as f64),
    ("MAX_SEEDS", MAX_SEEDS as f64),
    ("TAN_SEEDS", TAN_SEEDS as f64),
    ("SEED_SLACK", SEED_SLACK as f64),
    ("NEWTON_ITERS", NEWTON_ITERS as f64),
    ("LM_TRIES", LM_TRIES as f64),
    ("GIVE_UP_ITER", GIVE_UP_ITER as f64),
    ("POLISH", POLISH as f64),
    ("ACCEPT", ACCEPT as f64),
    ("LAMBDA_TANGENT", LAMBDA_TANGENT as f64),
    ("REVERSE_MARGIN", REVERSE_MARGIN as f64),
    ("BIN", refine::BIN as f64),
    ("PI", fmath::PI as f64),
    ("TWO_PI", fmath::TWO_PI as f64),
    ("HALF_PI", fmath::HALF_PI as f64),
    ("THIRD_PI", fmath::THIRD_PI as f64),
    ("QUARTER_PI", fmath::QUARTER_PI as f64),
    ("TWO_OVER_PI", fmath::TWO_OVER_PI as f64),
    ("DP1", fmath::DP1 as f64),
    ("DP2", fmath::DP2 as f64),
    ("DP3", fmath::DP3 as f64),
    ("INV_SQRT3", common::INV_SQRT3 as f64),
    ("SIN_120", common::SIN_120 as f64),
    ("WORKGROUP_SIZE", tile::WORKGROUP_SIZE as f64),
    ("SWEEP_MARGIN", sweep::SWEEP_MARGIN as f64),
    ("NO_NODE", sweep::NO_NODE as f64),
    ("WORD_SLACK", WORD_SLACK as f64),
    ("WORD_DWELL", WORD_DWELL as f64),
    ("WORDS_HINT", WORDS_HINT as f64),
];

/// The `goal_node` entry point's twin (a probe kernel, no per-node body):
/// the node's goal in the record's float fields and the local index in
/// `label` (host-plumbing checks).
pub fn goal_node(p: &GridParams, l: u32) -> NodeRecord {
    let g = common::node_goal(p, l);
    NodeRecord { time: g.x, theta0: g.y, y0: g.th, label: l }
}
