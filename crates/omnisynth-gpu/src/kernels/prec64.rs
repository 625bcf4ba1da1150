//! The f64 path's scalar type and tolerances (WGSL: `shaders/prec64.wgsl`,
//! same names and values, checked by `tests/wgsl.rs`): the exact solver's
//! tolerances (`omnisynth::internal::solver`), which f64 kernels can meet.
//! The twins of [`crate::kernels64`] are compiled with these. A
//! declaration module: no functions.

use crate::Precision;

/// The kernels' scalar type on this path.
pub type F = f64;
/// This path.
pub const PRECISION: Precision = Precision::F64;

/// A switch found less than this before a full period is taken as "now".
pub const SWITCH_EPS: F = 1.0e-13;
/// A switching function this close to 0 is on its switch (the wheel takes
/// the sign its rate gives).
pub const ZERO_PHI: F = 1.0e-13;
/// Smallest crossing rate of a switching function at which a switch's
/// saltation is applied to the sensitivities.
pub const SALTATION_MIN: F = 1.0e-12;
/// Tangent: admissible intervals narrower than this are single points.
pub const INTERVAL_EPS: F = 1.0e-12;
/// Tangent: a root must have `|f| ≤ ROOT_TOL·(min(size, 1) + |x| + |y|) + ROOT_FLOOR`.
pub const ROOT_TOL: F = 1.0e-9;
/// See [`ROOT_TOL`].
pub const ROOT_FLOOR: F = 4.0e-15;
/// Tangent: Brent's bracket counts as closed at this many ulps of the root.
pub const ROOT_ULPS: F = 2.0;
/// The unit roundoff of `F` (`F::EPSILON`).
pub const EPS: F = F::EPSILON;
/// Tangent: dwell accepted down to `−(DWELL_TOL·min(size, 1) + DWELL_FLOOR)`.
pub const DWELL_TOL: F = 1.0e-12;
/// See [`DWELL_TOL`].
pub const DWELL_FLOOR: F = 4.0e-15;
/// Newton: iterations per seed.
pub const NEWTON_ITERS: u32 = 30;
/// Newton: stop below `max(POLISH_REL·size, POLISH)`.
pub const POLISH: F = 4.0e-15;
/// See [`POLISH`].
pub const POLISH_REL: F = 1.0e-11;
/// Newton: converged below `max(ACCEPT_REL·size, ACCEPT)`.
pub const ACCEPT: F = 1.0e-13;
/// See [`ACCEPT`].
pub const ACCEPT_REL: F = 1.0e-10;
/// A candidate replaces the best only when faster by more than this
/// (reversed and word candidates; the reversal of the direct optimum is the
/// same trajectory, and rounding should not pick between the two).
pub const REVERSE_MARGIN: F = 0.0;
/// A sweep replaces a record only when faster by more than
/// `SWEEP_MARGIN·(1 + SWEEP_REL·T)`.
pub const SWEEP_MARGIN: F = 1.0e-6;
/// See [`SWEEP_MARGIN`].
pub const SWEEP_REL: F = 1.0;
/// Words: Newton in durations stops below this fraction of the goal's size.
pub const WORD_TOL: F = 1.0e-13;
/// Words: accepted within this fraction of the goal's size.
pub const WORD_ACCEPT: F = 1.0e-11;
/// Words: tolerance of the switching law, relative to the word's duration.
pub const LAW_TOL: F = 1.0e-9;
/// 3×3 solves: determinants below this are singular.
pub const DET_MIN: F = 1.0e-300;
/// 3×3 solves: determinants above this are not finite enough.
pub const DET_MAX: F = 1.0e300;
/// Newton: a seed is dropped at [`super::GIVE_UP_ITER`] while its residual
/// exceeds this times the acceptance.
pub const GIVE_UP_FACTOR: F = 1.0e4;
/// Words: relative step of the finite-difference Jacobian.
pub const FD_STEP: F = 1.0e-8;
/// A positive length below every length that matters.
pub const TINY: F = 1.0e-300;
/// Words: Gaussian elimination's smallest pivot.
pub const PIVOT_MIN: F = 1.0e-14;
/// Absolute floor of the words' tolerances (offsets of order 1 in `F`).
pub const PRECISION_FLOOR: F = 4.0e-15;
/// Word candidates whose times and dwells agree to this are one root (mirror
/// images on a symmetry axis of the goal space).
pub const SAME_ROOT: F = 1.0e-10;
/// Candidates of different families within `TIE_BAND·(1 + T)` of the
/// winner's time tie: the node is left to the host (the exact solver's
/// choice between them is by order and segment count).
pub const TIE_BAND: F = 2.0e-12;
/// Candidates replace the record only when faster by more than
/// `TIE_REL·size` (the exact solver's tie window, its `TIE_REL`; 0 on the
/// f32 path, whose times are not that precise).
pub const TIE_REL: F = 1.0e-12;

/// This path's own constants, for [`super::SHARED_CONSTANTS`].
pub const PREC_CONSTANTS: &[(&str, f64)] = &[
    ("SWITCH_EPS", SWITCH_EPS as f64),
    ("ZERO_PHI", ZERO_PHI as f64),
    ("SALTATION_MIN", SALTATION_MIN as f64),
    ("INTERVAL_EPS", INTERVAL_EPS as f64),
    ("ROOT_TOL", ROOT_TOL as f64),
    ("ROOT_FLOOR", ROOT_FLOOR as f64),
    ("ROOT_ULPS", ROOT_ULPS as f64),
    ("EPS", EPS as f64),
    ("DWELL_TOL", DWELL_TOL as f64),
    ("DWELL_FLOOR", DWELL_FLOOR as f64),
    ("NEWTON_ITERS", NEWTON_ITERS as f64),
    ("POLISH", POLISH as f64),
    ("POLISH_REL", POLISH_REL as f64),
    ("ACCEPT", ACCEPT as f64),
    ("ACCEPT_REL", ACCEPT_REL as f64),
    ("REVERSE_MARGIN", REVERSE_MARGIN as f64),
    ("SWEEP_MARGIN", SWEEP_MARGIN as f64),
    ("SWEEP_REL", SWEEP_REL as f64),
    ("WORD_TOL", WORD_TOL as f64),
    ("WORD_ACCEPT", WORD_ACCEPT as f64),
    ("LAW_TOL", LAW_TOL as f64),
    ("DET_MIN", DET_MIN as f64),
    ("DET_MAX", DET_MAX as f64),
    ("GIVE_UP_FACTOR", GIVE_UP_FACTOR as f64),
    ("FD_STEP", FD_STEP as f64),
    ("TINY", TINY as f64),
    ("PIVOT_MIN", PIVOT_MIN as f64),
    ("PRECISION_FLOOR", PRECISION_FLOOR as f64),
    ("SAME_ROOT", SAME_ROOT as f64),
    ("TIE_BAND", TIE_BAND as f64),
    ("TIE_REL", TIE_REL as f64),
];
