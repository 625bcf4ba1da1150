// The f64 path's scalar type and tolerances: joined first into the f64
// module (`omnisynth_gpu::shader::SOURCE_F64`), for adapters with
// `SHADER_F64`; the tolerances are the exact solver's (docs/MATH.md §7).
// Twins: the constants of `kernels/prec64.rs` (same values, checked by
// `tests/wgsl.rs`).

alias F = f64;

const SWITCH_EPS: F = 1.0e-13;
const ZERO_PHI: F = 1.0e-13;
const SALTATION_MIN: F = 1.0e-12;
const INTERVAL_EPS: F = 1.0e-12;
const ROOT_TOL: F = 1.0e-9;
const ROOT_FLOOR: F = 4.0e-15;
const ROOT_ULPS: F = 2.0;
const EPS: F = 2.220446049250313e-16;
const DWELL_TOL: F = 1.0e-12;
const DWELL_FLOOR: F = 4.0e-15;
const NEWTON_ITERS: u32 = 30u;
const POLISH: F = 4.0e-15;
const POLISH_REL: F = 1.0e-11;
const ACCEPT: F = 1.0e-13;
const ACCEPT_REL: F = 1.0e-10;
const REVERSE_MARGIN: F = 0.0;
const SWEEP_MARGIN: F = 1.0e-6;
const WORD_TOL: F = 1.0e-13;
const WORD_ACCEPT: F = 1.0e-11;
const LAW_TOL: F = 1.0e-9;
const DET_MIN: F = 1.0e-300;
const DET_MAX: F = 1.0e300;
const GIVE_UP_FACTOR: F = 1.0e4;
const FD_STEP: F = 1.0e-8;
const TINY: F = 1.0e-300;
const PIVOT_MIN: F = 1.0e-14;
const PRECISION_FLOOR: F = 4.0e-15;
const SWEEP_REL: F = 1.0;
const SAME_ROOT: F = 1.0e-10;
const TIE_BAND: F = 1.0e-8;
const TIE_REL: F = 1.0e-12;
