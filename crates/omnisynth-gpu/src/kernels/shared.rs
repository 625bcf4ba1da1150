// The items every precision path's twin root has in common: included by
// `kernels/mod.rs` (f32) and `kernels64.rs` (f64), each of which declares
// the scalar type `F` and the path's tolerances first. Constants here match
// `shaders/layout.wgsl`; `goal_node` is the twin of the entry point of that
// name (`shaders/entry.wgsl`).

/// "No candidate" time inside the kernels (WGSL cannot write `inf` as a
/// constant); [`finish`] turns it into `+∞`.
pub const BIG: F = 1.0e30;
/// Most constant-control pieces of an integrated extremal (as [`omnisynth::internal::solver::extremal::MAX_PIECES`]).
pub const MAX_PIECES: u32 = omnisynth::internal::solver::extremal::MAX_PIECES as u32;
/// Goals with `|p|` at most this are pure rotations.
pub const SPIN_EPS: F = 1.0e-6;
/// Tangent: samples of the offset residual per admissible interval.
pub const SAMPLES: u32 = 16;
/// Sweeps: samples per admissible interval when a neighbour's walk is
/// solved at a node (one walk, so a finer scan).
pub const SWEEP_SAMPLES: u32 = 64;
/// Tangent: Brent iterations per sign change, at most.
pub const BRENT_ITERS: u32 = 60;
/// Tangent: `2/√3`.
pub const DWELL_SPEED: F = omnisynth::internal::solver::tangent::DWELL_SPEED as F;
/// Tangent: negative-dwell roots kept per node as generic seeds (the
/// shortest).
pub const TAN_SEEDS: u32 = 4;
/// Tangent: negative-dwell roots with `−WORD_DWELL < D < 0` kept per node
/// for the words stage (smallest `T + D` first); a node with more that
/// could still win is marked [`INCOMPLETE`].
pub const WORD_SEEDS: u32 = 6;
/// Newton: seeds tried per goal direction, at most (the best by duration).
/// Smaller than the exact solver's 40 on purpose: the kernel keeps its seed
/// list in registers and has no basin de-duplication, and the sweeps
/// recover what the shorter list misses.
pub const MAX_SEEDS: u32 = 24;
/// Newton: seeds longer than the best time plus this are skipped (wider
/// than the exact solver's 0.6 on purpose: the kernels try fewer seeds).
pub const SEED_SLACK: F = 1.0;
/// Newton: a seed that has not reduced its residual fourfold by this
/// iteration is dropped.
pub const GIVE_UP_ITER: u32 = 5;
/// Newton: damping tries per iteration.
pub const LM_TRIES: u32 = 8;
/// Newton: largest step (as [`omnisynth::internal::solver::newton::STEP_MAX`]).
pub const STEP_MAX: F = omnisynth::internal::solver::newton::STEP_MAX as F;
/// Newton: the step is also at most this multiple of the goal's size (or
/// the seed's duration).
pub const STEP_PER_SIZE: F = omnisynth::internal::solver::newton::STEP_PER_SIZE as F;
/// Newton: bound of `|y0|`.
pub const Y0_CLAMP: F = omnisynth::internal::solver::newton::Y0_CLAMP as F;
/// `2√3`, the tangent level of `λ0` (roll above, shuffle below).
pub const LAMBDA_TANGENT: F = omnisynth::internal::solver::extremal::LAMBDA_TANGENT as F;
/// "No such neighbour" (and "no walk").
pub const NO_NODE: u32 = 0xFFFF_FFFF;
/// Words: a negative-dwell root is refined as a word unless its arcs less
/// its missing dwell and this slack are slower than the bound (the exact
/// solver's `WORD_SLACK`).
pub const WORD_SLACK: F = 0.2;
/// Words: roots with dwell in `(−WORD_DWELL, 0)` are refined as words.
pub const WORD_DWELL: F = 0.5;
/// Slacks shrink with goals smaller than this (as the solver's
/// [`omnisynth::internal::solver::limits::REFERENCE_SIZE`]).
pub const REFERENCE_SIZE: F = omnisynth::internal::solver::limits::REFERENCE_SIZE as F;
/// Words: goals nearer than this try every three-segment word.
pub const SHORT_GOAL: F = 3.0;
/// Words: the longest word refined in its durations.
pub const MAX_WORD: u32 = 12;
/// Words: Newton iterations per start.
pub const WORD_ITERS: u32 = omnisynth::internal::solver::words::WORD_ITERS as u32;
/// Words: iteration by which the residual must have dropped by [`WORD_GIVE_UP_GAIN`].
pub const WORD_GIVE_UP_ITER: u32 = omnisynth::internal::solver::words::WORD_GIVE_UP_ITER as u32;
/// Words: the required reduction.
pub const WORD_GIVE_UP_GAIN: F = omnisynth::internal::solver::words::WORD_GIVE_UP_GAIN as F;
/// Words: durations beyond this are not a short word.
pub const WORD_T_MAX: F = omnisynth::internal::solver::words::WORD_T_MAX as F;
/// Words: most closed-form starts of one word.
pub const MAX_CLOSED_FORM: u32 = 16;
/// Words: a law-of-cosines argument this far beyond ±1 is clamped.
pub const KAPPA_SLACK: F = 1.0e-9;
/// Words: a duration within this fraction of its period below the period
/// is also tried as 0.
pub const WRAP_EPS: F = 1.0e-9;
/// Words: relative margin on the bound of the closed-form durations.
pub const CLOSED_FORM_MARGIN: F = 1.0e-9;
/// Words: switching points closer than this (relative to the word's
/// duration, at most 1) fix no line.
pub const LINE_SPAN_MIN: F = 1.0e-9;
/// Words: goals smaller than this also start from first-order durations
/// and fixed starts.
pub const FIRST_ORDER_SIZE: F = omnisynth::internal::solver::words::FIRST_ORDER_SIZE as F;
/// Words: a first-order duration this far below zero (relative to the
/// goal's size) still starts Newton.
pub const FIRST_ORDER_SLACK: F = omnisynth::internal::solver::words::FIRST_ORDER_SLACK as F;
/// Words: the best word is re-solved less its first or last segment when it
/// has 4 to this many segments.
pub const MAX_DROP_WORD: u32 = 8;
/// A reserved label bit (inside the kernels only): the tangent stage kept
/// [`WORD_SEEDS`] word candidates of more.
pub const WORDS_OVERFLOW: u32 = 1 << 9;
/// A reserved label bit the kernels set on a record they could not settle
/// (no candidate found, or word candidates dropped that could have won):
/// the host re-solves such nodes exactly and clears the bit (valid table
/// records have it zero, [`omnisynth::internal::table::record::LABEL_RESERVED_MASK`]).
pub const INCOMPLETE: u32 = 1 << 10;
/// A reserved label bit the kernels set on a record when a candidate of
/// another family came within the path's `TIE_BAND` of it: the tying
/// candidate is in the kernels' second output (`alts`), and the host
/// decides between the two in f64 (or re-solves the node) and clears the
/// bit.
pub const TIE: u32 = 1 << 11;
const _: () = assert!(
    (WORDS_OVERFLOW | INCOMPLETE | TIE) & omnisynth::internal::table::record::LABEL_RESERVED_MASK
        == WORDS_OVERFLOW | INCOMPLETE | TIE
);
/// Bin side at unit scale (as the atlas's).
pub const BIN: F = omnisynth::internal::solver::atlas::BIN as F;

/// π.
pub const PI: F = std::f64::consts::PI as F;
/// 2π.
pub const TWO_PI: F = std::f64::consts::TAU as F;
/// π/2.
pub const HALF_PI: F = std::f64::consts::FRAC_PI_2 as F;
/// π/3.
pub const THIRD_PI: F = std::f64::consts::FRAC_PI_3 as F;
/// π/4.
pub const QUARTER_PI: F = std::f64::consts::FRAC_PI_4 as F;
/// `1/√3`.
pub const INV_SQRT3: F = 0.577_350_269_189_625_8_f64 as F;
/// `sin 120° = √3/2`.
pub const SIN_120: F = 0.866_025_403_784_438_6_f64 as F;

/// The constants the path's WGSL module must define with the same values
/// (checked by `tests/wgsl.rs`): name and value as f64.
pub const SHARED_CONSTANTS: &[(&str, f64)] = &[
    ("BIG", BIG as f64),
    ("MAX_PIECES", MAX_PIECES as f64),
    ("SPIN_EPS", SPIN_EPS as f64),
    ("SAMPLES", SAMPLES as f64),
    ("SWEEP_SAMPLES", SWEEP_SAMPLES as f64),
    ("BRENT_ITERS", BRENT_ITERS as f64),
    ("DWELL_SPEED", DWELL_SPEED as f64),
    ("TAN_SEEDS", TAN_SEEDS as f64),
    ("WORD_SEEDS", WORD_SEEDS as f64),
    ("MAX_SEEDS", MAX_SEEDS as f64),
    ("SEED_SLACK", SEED_SLACK as f64),
    ("GIVE_UP_ITER", GIVE_UP_ITER as f64),
    ("LM_TRIES", LM_TRIES as f64),
    ("STEP_MAX", STEP_MAX as f64),
    ("STEP_PER_SIZE", STEP_PER_SIZE as f64),
    ("Y0_CLAMP", Y0_CLAMP as f64),
    ("LAMBDA_TANGENT", LAMBDA_TANGENT as f64),
    ("NO_NODE", NO_NODE as f64),
    ("WORD_SLACK", WORD_SLACK as f64),
    ("WORD_DWELL", WORD_DWELL as f64),
    ("REFERENCE_SIZE", REFERENCE_SIZE as f64),
    ("SHORT_GOAL", SHORT_GOAL as f64),
    ("MAX_WORD", MAX_WORD as f64),
    ("WORD_ITERS", WORD_ITERS as f64),
    ("WORD_GIVE_UP_ITER", WORD_GIVE_UP_ITER as f64),
    ("WORD_GIVE_UP_GAIN", WORD_GIVE_UP_GAIN as f64),
    ("WORD_T_MAX", WORD_T_MAX as f64),
    ("MAX_CLOSED_FORM", MAX_CLOSED_FORM as f64),
    ("KAPPA_SLACK", KAPPA_SLACK as f64),
    ("WRAP_EPS", WRAP_EPS as f64),
    ("CLOSED_FORM_MARGIN", CLOSED_FORM_MARGIN as f64),
    ("LINE_SPAN_MIN", LINE_SPAN_MIN as f64),
    ("FIRST_ORDER_SIZE", FIRST_ORDER_SIZE as f64),
    ("FIRST_ORDER_SLACK", FIRST_ORDER_SLACK as f64),
    ("MAX_DROP_WORD", MAX_DROP_WORD as f64),
    ("WORDS_OVERFLOW", WORDS_OVERFLOW as f64),
    ("INCOMPLETE", INCOMPLETE as f64),
    ("TIE", TIE as f64),
    ("BIN", BIN as f64),
    ("WORKGROUP_SIZE", tile::WORKGROUP_SIZE as f64),
    ("PI", PI as f64),
    ("TWO_PI", TWO_PI as f64),
    ("HALF_PI", HALF_PI as f64),
    ("THIRD_PI", THIRD_PI as f64),
    ("QUARTER_PI", QUARTER_PI as f64),
    ("INV_SQRT3", INV_SQRT3 as f64),
    ("SIN_120", SIN_120 as f64),
];

/// The `goal_node` entry point's twin (a probe kernel, no per-node body):
/// the node's goal in the record's float fields and the local index in
/// `label` (host-plumbing checks).
pub fn goal_node(p: &GridParams, l: u32) -> NodeRecord {
    let g = common::node_goal(p, l);
    NodeRecord { time: g.x as f32, theta0: g.y as f32, y0: g.th as f32, label: l }
}

use layout::GridParams;
use omnisynth::internal::table::record::NodeRecord;

pub use host::{build_twin, build_twin_full, finish, node_twin, sweep_twin};
pub use refine::refine_node;
pub use sweep::sweep_node;
pub use tangent::tangent_node;
pub use tile::{tile_plan, Tile, TileLimits};
pub use words::words_node;
