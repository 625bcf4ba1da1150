//! The kernels' WGSL source: the files of `shaders/`, one per stage, joined
//! in a fixed order into the one module of each precision path that the
//! device's pipelines, the naga tests, the parity tests and the benches all
//! use ([`SOURCE_F32`], [`SOURCE_F64`], [`source`]).
//!
//! | file (join order) | holds | CPU twins |
//! |---|---|---|
//! | `prec32.wgsl` / `prec64.wgsl` | `alias F` (f32 / f64) and the path's tolerances | [`crate::kernels::prec32`], [`crate::kernels64::prec64`] |
//! | `layout.wgsl` | constants, structs, bindings | [`crate::kernels::SHARED_CONSTANTS`], [`crate::kernels::layout`] |
//! | `fmath.wgsl` / `fmath64.wgsl` | the path's elementary functions (`fm_` prefix) | [`crate::kernels::fmath`], [`crate::kernels64::fmath`] |
//! | `common.wgsl` | node goal, D3 canonicalisation, extremal integrator | [`crate::kernels::common`] |
//! | `tangent.wgsl` | tangent-walk search, `tangent_eval` | [`crate::kernels::tangent`] |
//! | `refine.wgsl` | roll/shuffle Newton search, `refine_eval` | [`crate::kernels::refine`] |
//! | `words.wgsl` | the short words, `words_eval` | [`crate::kernels::words`] |
//! | `sweep.wgsl` | neighbour sweep, `sweep_eval` | [`crate::kernels::sweep`] |
//! | `entry.wgsl` | the `@compute` entry points | `goal_node` in [`crate::kernels`], `S_node` in `kernels::S` |
//!
//! The two paths share every file but the first and the elementary
//! functions: the stage files are written in the scalar type `F`, which the
//! path's first file declares (`alias F = f32;` or `alias F = f64;`), so the
//! f64 kernels are the f32 kernels, operation for operation, in f64. Every
//! WGSL function has a Rust twin of the same name in the twin file of its
//! stage and vice versa (`tests/wgsl.rs` checks both directions): the `fm_X`
//! of `fmath.wgsl` is `fmath::X`, and an entry point `S_node` and its
//! per-node body `S_eval` are both `kernels::S::S_node`. The twin files are
//! written in `F` too and compiled once per path ([`crate::kernels`] in f32,
//! [`crate::kernels64`] in f64). Host-only code (tile plans, table layouts,
//! the sweep loop) lives in the host modules [`crate::kernels::tile`],
//! [`crate::kernels::layout`] and [`crate::kernels::host`], which have no
//! WGSL counterpart. WGSL declarations are order-independent, so the order
//! only fixes the joined text: the files are concatenated as they are,
//! without separators.

use crate::Precision;

/// Declares [`FILES`], [`SOURCE_F32`] and [`SOURCE_F64`] from the lists of
/// file names, so that they cannot disagree.
macro_rules! shader_files {
    (f32: [$($a:literal),+ $(,)?], f64: [$($b:literal),+ $(,)?], shared: [$($name:literal),+ $(,)?] $(,)?) => {
        /// Every shader file, each once: name (under `shaders/`) and text,
        /// the f32 path's own files first, then the f64 path's, then the
        /// shared ones in join order.
        pub const FILES: &[(&str, &str)] = &[
            $(($a, include_str!(concat!("../../../shaders/", $a))),)+
            $(($b, include_str!(concat!("../../../shaders/", $b))),)+
            $(($name, include_str!(concat!("../../../shaders/", $name))),)+
        ];

        /// The files of the f32 path in join order.
        pub const FILES_F32: &[&str] = &[$($a,)+ $($name,)+];

        /// The files of the f64 path in join order.
        pub const FILES_F64: &[&str] = &[$($b,)+ $($name,)+];

        /// The f32 path's module: its own files, then the shared ones.
        pub const SOURCE_F32: &str = concat!(
            $(include_str!(concat!("../../../shaders/", $a)),)+
            $(include_str!(concat!("../../../shaders/", $name)),)+
        );

        /// The f64 path's module: its own files, then the shared ones.
        pub const SOURCE_F64: &str = concat!(
            $(include_str!(concat!("../../../shaders/", $b)),)+
            $(include_str!(concat!("../../../shaders/", $name)),)+
        );
    };
}

shader_files!(
    f32: ["prec32.wgsl", "fmath.wgsl"],
    f64: ["prec64.wgsl", "fmath64.wgsl"],
    shared: [
        "layout.wgsl",
        "common.wgsl",
        "tangent.wgsl",
        "refine.wgsl",
        "words.wgsl",
        "sweep.wgsl",
        "entry.wgsl",
    ],
);

/// The joined module of a precision path.
#[must_use]
pub fn source(p: Precision) -> &'static str {
    match p {
        Precision::F32 => SOURCE_F32,
        Precision::F64 => SOURCE_F64,
    }
}

/// The names of a path's files in join order.
#[must_use]
pub fn files(p: Precision) -> &'static [&'static str] {
    match p {
        Precision::F32 => FILES_F32,
        Precision::F64 => FILES_F64,
    }
}

/// The text of the shader file `name`.
#[must_use]
pub fn text(name: &str) -> Option<&'static str> {
    FILES.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sources_are_the_files_in_order() {
        for p in [Precision::F32, Precision::F64] {
            let joined: String = files(p).iter().map(|n| text(n).unwrap()).collect();
            assert_eq!(source(p), joined);
        }
        assert!(FILES.iter().all(|(name, text)| name.ends_with(".wgsl") && text.ends_with('\n')));
    }
}
