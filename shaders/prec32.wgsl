// The f32 path's scalar type and tolerances: joined first into the f32
// module (`omnisynth_gpu::shader::SOURCE_F32`), for adapters without
// `SHADER_F64`. Every other stage file is written in `F`; this file and
// `prec64.wgsl` are the only ones that differ between the two paths (with
// the elementary functions, `fmath.wgsl` and `fmath64.wgsl`). Twins: the
// constants of `kernels/prec32.rs` (same values, checked by `tests/wgsl.rs`).

alias F = f32;

const SWITCH_EPS: F = 1.0e-4;
const ZERO_PHI: F = 1.0e-6;
const SALTATION_MIN: F = 1.0e-7;
const INTERVAL_EPS: F = 4.0e-6;
const ROOT_TOL: F = 2.0e-5;
const ROOT_FLOOR: F = 2.0e-5;
const ROOT_ULPS: F = 2.0;
const EPS: F = 1.1920929e-7;
const DWELL_TOL: F = 4.0e-6;
const DWELL_FLOOR: F = 4.0e-6;
const NEWTON_ITERS: u32 = 20u;
const POLISH: F = 2.0e-6;
const POLISH_REL: F = 0.0;
const ACCEPT: F = 5.0e-5;
const ACCEPT_REL: F = 0.0;
const REVERSE_MARGIN: F = 1.0e-5;
const SWEEP_MARGIN: F = 1.0e-4;
const WORD_TOL: F = 3.0e-5;
const WORD_ACCEPT: F = 2.0e-4;
const LAW_TOL: F = 1.0e-5;
const DET_MIN: F = 1.0e-30;
const DET_MAX: F = 1.0e30;
const GIVE_UP_FACTOR: F = 1.0;
const FD_STEP: F = 3.0e-4;
const TINY: F = 1.0e-37;
const PIVOT_MIN: F = 1.0e-6;
const PRECISION_FLOOR: F = 1.0e-6;
const SWEEP_REL: F = 0.0;
const SAME_ROOT: F = 1.0e-6;
const TIE_BAND: F = 1.5e-6;
const TIE_REL: F = 0.0;
