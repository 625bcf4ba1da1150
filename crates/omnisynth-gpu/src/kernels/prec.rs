//! The precision paths' scalar types and tolerances, side by side: one
//! list, two modules ([`prec32`], [`prec64`]). WGSL: `shaders/prec32.wgsl`
//! and `shaders/prec64.wgsl`, the same names and values (checked by
//! `tests/wgsl.rs`). The twins of [`crate::kernels`] are compiled with
//! [`prec32`]'s, those of [`crate::kernels64`] with [`prec64`]'s; the f64
//! values are the exact solver's tolerances (`omnisynth::internal::solver`),
//! which f64 kernels can meet. A declaration module: no functions.

/// Declares the modules [`prec32`] and [`prec64`] from one list of
/// constants with their f32 and f64 values.
macro_rules! precision_paths {
    ($($(#[$doc:meta])* $name:ident: $ty:ident = $v32:expr, $v64:expr;)*) => {
        /// The f32 path's scalar type and tolerances.
        pub mod prec32 {
            use crate::Precision;
            /// The kernels' scalar type on this path.
            pub type F = f32;
            /// This path.
            pub const PRECISION: Precision = Precision::F32;
            $($(#[$doc])* pub const $name: $ty = $v32;)*
            /// This path's own constants, for the WGSL check.
            pub const PREC_CONSTANTS: &[(&str, f64)] = &[$((stringify!($name), $name as f64)),*];
        }
        /// The f64 path's scalar type and tolerances.
        pub mod prec64 {
            use crate::Precision;
            /// The kernels' scalar type on this path.
            pub type F = f64;
            /// This path.
            pub const PRECISION: Precision = Precision::F64;
            $($(#[$doc])* pub const $name: $ty = $v64;)*
            /// This path's own constants, for the WGSL check.
            pub const PREC_CONSTANTS: &[(&str, f64)] = &[$((stringify!($name), $name as f64)),*];
        }
    };
}

precision_paths! {
    /// A switch found less than this before a full period is taken as "now".
    SWITCH_EPS: F = 1.0e-4, 1.0e-13;
    /// A switching function this close to 0 is on its switch (the wheel takes
    /// the sign its rate gives).
    ZERO_PHI: F = 1.0e-6, 1.0e-13;
    /// Smallest crossing rate of a switching function at which a switch's
    /// saltation is applied to the sensitivities.
    SALTATION_MIN: F = 1.0e-7, 1.0e-12;
    /// Tangent: admissible intervals narrower than this are single points.
    INTERVAL_EPS: F = 4.0e-6, 1.0e-12;
    /// Tangent: a root must have `|f| ≤ ROOT_TOL·(min(size, 1) + |x| + |y|) + ROOT_FLOOR`.
    ROOT_TOL: F = 2.0e-5, 1.0e-9;
    /// See [`ROOT_TOL`].
    ROOT_FLOOR: F = 2.0e-5, 4.0e-15;
    /// Tangent: Brent's bracket counts as closed at this many ulps of the root.
    ROOT_ULPS: F = 2.0, 2.0;
    /// The unit roundoff of `F` (`F::EPSILON`).
    EPS: F = F::EPSILON, F::EPSILON;
    /// Tangent: dwell accepted down to `−(DWELL_TOL·min(size, 1) + DWELL_FLOOR)`.
    DWELL_TOL: F = 4.0e-6, 1.0e-12;
    /// See [`DWELL_TOL`].
    DWELL_FLOOR: F = 4.0e-6, 4.0e-15;
    /// Newton: iterations per seed.
    NEWTON_ITERS: u32 = 20, 30;
    /// Newton: stop below `max(POLISH_REL·size, POLISH)`.
    POLISH: F = 2.0e-6, 4.0e-15;
    /// See [`POLISH`].
    POLISH_REL: F = 0.0, 1.0e-11;
    /// Newton: converged below `max(ACCEPT_REL·size, ACCEPT)`.
    ACCEPT: F = 5.0e-5, 1.0e-13;
    /// See [`ACCEPT`].
    ACCEPT_REL: F = 0.0, 1.0e-10;
    /// A candidate replaces the best only when faster by more than this
    /// (reversed and word candidates; the reversal of the direct optimum is the
    /// same trajectory, and rounding should not pick between the two).
    REVERSE_MARGIN: F = 1.0e-5, 0.0;
    /// A sweep replaces a record only when faster by more than
    /// `SWEEP_MARGIN·(1 + SWEEP_REL·T)`.
    SWEEP_MARGIN: F = 1.0e-4, 1.0e-6;
    /// See [`SWEEP_MARGIN`].
    SWEEP_REL: F = 0.0, 1.0;
    /// Words: Newton in durations stops below this fraction of the goal's size.
    WORD_TOL: F = 3.0e-5, 1.0e-13;
    /// Words: accepted within this fraction of the goal's size.
    WORD_ACCEPT: F = 2.0e-4, 1.0e-11;
    /// Words: tolerance of the switching law, relative to the word's duration.
    LAW_TOL: F = 1.0e-5, 1.0e-9;
    /// 3×3 solves: determinants below this are singular.
    DET_MIN: F = 1.0e-30, 1.0e-300;
    /// 3×3 solves: determinants above this are not finite enough.
    DET_MAX: F = 1.0e30, 1.0e300;
    /// Newton: a seed is dropped at [`GIVE_UP_ITER`](crate::kernels::GIVE_UP_ITER) while its residual
    /// exceeds this times the acceptance.
    GIVE_UP_FACTOR: F = 1.0, 1.0e4;
    /// Words: relative step of the finite-difference Jacobian.
    FD_STEP: F = 3.0e-4, 1.0e-8;
    /// A positive length below every length that matters.
    TINY: F = 1.0e-37, 1.0e-300;
    /// Words: Gaussian elimination's smallest pivot.
    PIVOT_MIN: F = 1.0e-6, 1.0e-14;
    /// Absolute floor of the words' tolerances (offsets of order 1 in `F`).
    PRECISION_FLOOR: F = 1.0e-6, 4.0e-15;
    /// Word candidates whose times and dwells agree to this are one root (mirror
    /// images on a symmetry axis of the goal space).
    SAME_ROOT: F = 1.0e-6, 1.0e-10;
    /// Candidates of different families within `TIE_BAND·(1 + T)` of the
    /// winner's time tie: the node is left to the host (the exact solver's
    /// choice between them is by order and segment count). On the f64 path
    /// wider than the exact solver's tie window (`TIE_REL`): the kernels'
    /// Newton and root tolerances (1e-10 of the size, 1e-9) move a time by
    /// more than it, and a roll and a tangent walk with a zero dwell (one
    /// motion) then came apart by 1e-11 and went unflagged.
    TIE_BAND: F = 1.5e-6, 1.0e-8;
    /// Candidates replace the record only when faster by more than
    /// `TIE_REL·size` (the exact solver's tie window, its `TIE_REL`; 0 on the
    /// f32 path, whose times are not that precise).
    TIE_REL: F = 0.0, 1.0e-12;
}
