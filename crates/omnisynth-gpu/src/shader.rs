//! The kernels' WGSL source: the files of `shaders/`, one per stage, joined
//! in a fixed order into the one module that the device's pipelines, the
//! naga tests, the parity tests and the benches all use ([`SOURCE`]).
//!
//! | file (join order) | holds | CPU twins |
//! |---|---|---|
//! | `layout.wgsl` | constants, structs, bindings | [`crate::kernels::SHARED_CONSTANTS`], [`crate::kernels::layout`] |
//! | `fmath.wgsl` | f32 elementary functions (`fm_` prefix) | [`crate::kernels::fmath`] |
//! | `common.wgsl` | node goal, D3 canonicalisation, extremal integrator | [`crate::kernels::common`] |
//! | `tangent.wgsl` | tangent-walk search, `tangent_eval` | [`crate::kernels::tangent`] |
//! | `refine.wgsl` | roll/shuffle Newton search, `refine_eval` | [`crate::kernels::refine`] |
//! | `sweep.wgsl` | neighbour sweep, `sweep_eval` | [`crate::kernels::sweep`] |
//! | `entry.wgsl` | the `@compute` entry points | `goal_node` in [`crate::kernels`], `S_node` in `kernels::S` |
//!
//! Every WGSL function has a Rust twin of the same name in the twin file of
//! its stage and vice versa (`tests/wgsl.rs` checks both directions): the
//! `fm_X` of `fmath.wgsl` is `fmath::X`, and an entry point `S_node` and its
//! per-node body `S_eval` are both `kernels::S::S_node`. Host-only code (tile
//! plans, table layouts, the sweep loop) lives in the host modules
//! [`crate::kernels::tile`], [`crate::kernels::layout`] and
//! [`crate::kernels::host`], which have no WGSL counterpart. WGSL declarations
//! are order-independent, so the order only fixes the joined text: the files
//! are concatenated as they are, without separators.

/// Declares [`FILES`] and [`SOURCE`] from one list of file names, so the two
/// cannot disagree.
macro_rules! shader_files {
    ($($name:literal),+ $(,)?) => {
        /// The shader files in join order: name (under `shaders/`) and text.
        pub const FILES: &[(&str, &str)] =
            &[$(($name, include_str!(concat!("../../../shaders/", $name)))),+];

        /// The joined WGSL module: the texts of [`FILES`] concatenated in order.
        pub const SOURCE: &str =
            concat!($(include_str!(concat!("../../../shaders/", $name))),+);
    };
}

shader_files!(
    "layout.wgsl",
    "fmath.wgsl",
    "common.wgsl",
    "tangent.wgsl",
    "refine.wgsl",
    "sweep.wgsl",
    "entry.wgsl",
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn source_is_the_files_in_order() {
        let joined: String = FILES.iter().map(|(_, text)| *text).collect();
        assert_eq!(SOURCE, joined);
        assert!(FILES.iter().all(|(name, text)| name.ends_with(".wgsl") && text.ends_with('\n')));
    }
}
