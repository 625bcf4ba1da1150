//! CPU twins of the GPU table builder's WGSL kernels (the files of
//! `shaders/`, joined by [`crate::shader`]), on the f32 path; the same
//! twins on the f64 path are [`crate::kernels64`].
//!
//! # Twin files
//!
//! The WGSL is split by stage, and each stage's file has a twin module here
//! with the same functions: same names, same structure, same constants.
//! Both the WGSL stage files and their twins are written in the scalar type
//! `F`; the f32 path compiles them with `F = f32` and its tolerances
//! ([`prec32`], `shaders/prec32.wgsl`), the f64 path with `F = f64`
//! ([`crate::kernels64`], `shaders/prec64.wgsl`): one source, two
//! precisions.
//!
//! | WGSL (`shaders/`) | Rust twin (`kernels/`) | stage |
//! |---|---|---|
//! | `prec32.wgsl` / `prec64.wgsl` | [`prec32`] / [`prec::prec64`] (`prec.rs`) | the scalar type and the path's tolerances |
//! | `layout.wgsl` | constants in `shared.rs` ([`SHARED_CONSTANTS`]), structs in [`layout`] | shared declarations and bindings |
//! | `fmath.wgsl` / `fmath64.wgsl` | [`fmath`] / `fmath64.rs` | the path's elementary functions |
//! | `common.wgsl` | [`common`] | node goal, D3 canonicalisation, extremal integrator |
//! | `tangent.wgsl` | [`tangent`] | the tangent-walk search |
//! | `refine.wgsl` | [`refine`] | the roll/shuffle Newton search |
//! | `words.wgsl` | [`words`] | the short words, the node's record |
//! | `sweep.wgsl` | [`sweep`] | the neighbour sweep |
//! | `entry.wgsl` | [`goal_node`] (`shared.rs`), [`tangent_node`], [`refine_node`], [`words_node`], [`sweep_node`] | the entry points |
//!
//! `tests/wgsl.rs` checks, in both directions and for both paths, that every
//! WGSL function has a Rust function of the same name in its stage's twin
//! file: `fm_X` in `fmath.wgsl` is [`fmath`]`::X` (WGSL has built-ins of
//! those names), and an entry point `S_node` and its per-node body `S_eval`
//! are both the one Rust `S_node` of module `S` (a twin has no buffers to
//! write: it returns the record). `local_index` (invocation to node index)
//! is the one WGSL function without a twin: the twins are called with the
//! node index itself. It also checks the constants against
//! [`SHARED_CONSTANTS`], [`prec32::PREC_CONSTANTS`] and
//! [`fmath::CONSTANTS`], and the structs against [`layout`]'s. Code that
//! runs only on the host has no place in a twin file: the tile plan
//! ([`tile`]), the shared tables ([`layout`]) and the first-pass and sweep
//! loops ([`host`]).
//!
//! # The kernels
//!
//! The GPU builder ([`crate::GpuBuilder`]) evaluates every table node with
//! three compute kernels, then sweeps with a fourth:
//!
//! * `tangent_node` — the spin closed form for goals at the origin, otherwise
//!   the tangent-walk search of [`omnisynth::internal::solver::tangent`] on the canonical goal:
//!   walks of 2..=4 arcs enumerated by walk-id code (no recursion), the
//!   heading equation for `m ∈ −2..=2`, a 16-sample scan of the offset
//!   residual with Brent's method on every sign change, dwell `D ≥ 0`; it
//!   also keeps the [`TAN_SEEDS`] shortest roots with `D < 0` as seeds and
//!   the [`WORD_SEEDS`] nearly feasible ones as word candidates;
//! * `refine_node` — the roll/shuffle search of [`omnisynth::internal::solver::newton`]: the
//!   [`MAX_SEEDS`] shortest atlas seeds of the canonical goal's bin and its
//!   six face neighbours, then the negative-dwell tangent roots, then the
//!   same for the time-reversed goal, each refined by damped Newton
//!   (Levenberg–Marquardt) on `(θ0, y0, T)`; the extremal is integrated in
//!   closed form piece by piece (switch times by `asin`/`atan2`) together
//!   with its exact Jacobian (the SE(2) flow's derivative through each piece
//!   and the saltation matrix at each switch) — f32 forward differences are
//!   too coarse for the steep maps next to `λ0 = 2√3`;
//! * `words_node` — the exact solver's short words ([`words`]): the
//!   neighbouring word of every nearly feasible walk and every
//!   three-segment word of a near goal, solved in their durations, and the
//!   node's final [`NodeRecord`] (family tangent, or roll when
//!   `λ0 > 2√3`, shuffle otherwise; bit 8 for the reversal; [`INCOMPLETE`]
//!   when the node could not be settled);
//! * `sweep_node` — after the first pass, retries the six neighbours'
//!   stored records at every active node ([`sweep`]).
//!
//! Each kernel's twin ([`tangent::tangent_node`], [`refine::refine_node`],
//! [`words::words_node`], [`sweep::sweep_node`]) is a pure per-node function
//! that [`build_twin`]'s rayon loop and the parity tests call. Shared tables
//! (the twelve arcs, the atlas) are computed on the host once ([`layout`])
//! and read by both. The elementary functions are the polynomial ones of
//! [`fmath`] on both sides.
//!
//! **Differences from the exact CPU builder** ([`node_kernel`](omnisynth::internal::table::build::node_kernel)):
//! on the f32 path, f32 arithmetic and Newton accepted at a residual of
//! [`ACCEPT`] (the host checks and corrects every record in f64,
//! [`crate::gate`]); on both paths, no Lipschitz subdivision of the tangent
//! root scan, at most [`MAX_SEEDS`] atlas seeds and [`TAN_SEEDS`]
//! negative-dwell roots as seeds per direction and no basin
//! de-duplication, and no continuation or exhaustive fallback (a node where
//! nothing is found is [`INCOMPLETE`] and re-solved on the host). The
//! neighbour sweeps ([`sweep::sweep_node`]) carry basins a node's own
//! seeds missed from node to node.

// Twin modules: functions paired one to one with `shaders/` (tests/wgsl.rs).
pub mod common;
pub mod fmath;
pub mod refine;
pub mod sweep;
pub mod tangent;
pub mod words;
// Declarations: both paths' scalar types and tolerances.
pub mod prec;
// Host modules: no WGSL counterpart.
pub mod host;
pub mod layout;
pub mod tile;

pub use prec::prec32;
pub use prec::prec32::*;

include!("shared.rs");
