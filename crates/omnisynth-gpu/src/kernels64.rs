//! The CPU twins of the kernels on the f64 path: the very files of
//! [`crate::kernels`] (`src/kernels/*.rs`), compiled a second time with
//! `F = f64` and the f64 path's tolerances ([`prec64`],
//! `shaders/prec64.wgsl`) and the f64 elementary functions ([`fmath`],
//! `src/kernels/fmath64.rs`, twin of `shaders/fmath64.wgsl`). See
//! [`crate::kernels`] for the algorithm and the twin rules; everything there
//! has its f64 counterpart here under the same path.

// The same files as `kernels`' (clippy's `duplicate_mod`: on purpose).
#![allow(clippy::duplicate_mod)]

// Twin modules: the f32 path's files, in f64.
#[path = "kernels/common.rs"]
pub mod common;
#[path = "kernels/fmath64.rs"]
pub mod fmath;
#[path = "kernels/refine.rs"]
pub mod refine;
#[path = "kernels/sweep.rs"]
pub mod sweep;
#[path = "kernels/tangent.rs"]
pub mod tangent;
#[path = "kernels/words.rs"]
pub mod words;
// Host modules.
#[path = "kernels/host.rs"]
pub mod host;
#[path = "kernels/layout.rs"]
pub mod layout;
#[path = "kernels/tile.rs"]
pub mod tile;

pub use crate::kernels::prec::prec64;
pub use crate::kernels::prec::prec64::*;

include!("kernels/shared.rs");
