//! The C ABI of omnisynth: exact time-optimal trajectories of the
//! three-omniwheel ("kiwi") robot and synthesis-table lookups, callable from
//! C, C++ and anything with a C FFI (OMPL, ROS 2 plugins, Python's ctypes).
//!
//! The header `include/omnisynth.h` is generated from this crate by cbindgen
//! and committed; the test `tests/header.rs` regenerates it and fails when the
//! committed file has drifted (`OMNISYNTH_BLESS=1` rewrites it).
//!
//! # Conventions
//!
//! * Every fallible entry point returns an `int` status: [`OMNISYNTH_OK`] (0)
//!   or one of the `OMNISYNTH_ERR_*` codes, with a message for the calling
//!   thread in [`omnisynth_last_error`].
//! * No Rust panic crosses the boundary: each entry point catches unwinds and
//!   reports [`OMNISYNTH_ERR_PANIC`].
//! * Every pointer argument is checked for NULL ([`OMNISYNTH_ERR_NULL`]).
//! * Objects returned through `out` pointers are owned by the caller and freed
//!   with the matching `*_free` function (which accepts NULL). The embedded
//!   table is static: freeing it is a no-op.
//! * Other wheel layouts (docs/MATH.md §11): an [`omnisynth_layout`] handle
//!   from a preset, wheel angles or rows, solved with [`omnisynth_solve_with`].
//! * Units are the library's model units: centre-to-wheel distance 1 and
//!   wheel-speed bound 1 (scale by `L` and `L/V` for a physical robot);
//!   the velocity commands ([`omnisynth_trajectory_commands`]) are in SI
//!   units and ROS's `base_link` frame of an [`omnisynth_robot`].
#![deny(missing_docs)]
// The C names are the ABI; Rust's naming conventions yield to them.
#![allow(non_camel_case_types)]

mod commands;
mod guard;
mod layout;
mod table;
mod trajectory;

pub use commands::{
    omnisynth_command, omnisynth_robot, omnisynth_robot_model_pose, omnisynth_trajectory_commands,
};
pub use guard::{omnisynth_last_error, omnisynth_status_string};
pub use layout::{
    omnisynth_layout, omnisynth_layout_certificate_gap, omnisynth_layout_free,
    omnisynth_layout_kiwi, omnisynth_layout_mecanum, omnisynth_layout_omni, omnisynth_layout_rows,
    omnisynth_layout_wheel_speeds, omnisynth_layout_wheels, omnisynth_layout_xdrive,
    omnisynth_robot_layout, omnisynth_solve_with, omnisynth_wheel,
};
pub use table::{
    omnisynth_table, omnisynth_table_cost, omnisynth_table_embedded, omnisynth_table_free,
    omnisynth_table_load, omnisynth_table_lower_bound, omnisynth_table_solve,
};
pub use trajectory::{
    omnisynth_solve, omnisynth_trajectory, omnisynth_trajectory_end_pose,
    omnisynth_trajectory_family, omnisynth_trajectory_free, omnisynth_trajectory_sample,
    omnisynth_trajectory_segment_count, omnisynth_trajectory_segments, omnisynth_trajectory_start,
    omnisynth_trajectory_structure, omnisynth_trajectory_time, omnisynth_trajectory_twists,
};

use std::ffi::{c_char, c_int};

/// Success.
pub const OMNISYNTH_OK: c_int = 0;
/// A required pointer argument was NULL.
pub const OMNISYNTH_ERR_NULL: c_int = 1;
/// A pose coordinate (or a time) was NaN or infinite.
pub const OMNISYNTH_ERR_NON_FINITE: c_int = 2;
/// The goal is farther from the start than the solver supports (1e6 model units).
pub const OMNISYNTH_ERR_TOO_FAR: c_int = 3;
/// An argument was outside the range the operation supports.
pub const OMNISYNTH_ERR_INVALID_ARGUMENT: c_int = 4;
/// No candidate family reached the goal (a solver bug: please report the goal).
pub const OMNISYNTH_ERR_NO_SOLUTION: c_int = 5;
/// A table file is malformed (bad magic, checksum, truncation, bad header).
pub const OMNISYNTH_ERR_INVALID_TABLE: c_int = 6;
/// A table file has a format version this build does not read.
pub const OMNISYNTH_ERR_UNSUPPORTED_VERSION: c_int = 7;
/// The table file is one shard of a larger grid (merge the shards first).
pub const OMNISYNTH_ERR_IS_SHARD: c_int = 8;
/// A file could not be read.
pub const OMNISYNTH_ERR_IO: c_int = 9;
/// An output buffer is too small; nothing was written to it.
pub const OMNISYNTH_ERR_BUFFER_TOO_SMALL: c_int = 10;
/// A Rust panic was caught at the boundary (a bug: please report the call).
pub const OMNISYNTH_ERR_PANIC: c_int = 11;
/// An error of a kind this build of the C ABI does not name.
pub const OMNISYNTH_ERR_OTHER: c_int = 12;
/// The wheels given do not make a layout (fewer than 3 or more than 16,
/// non-finite entries, a zero row, rank below 3, mecanum `a + b ≤ 0`).
pub const OMNISYNTH_ERR_INVALID_LAYOUT: c_int = 13;

/// Number of `double`s per segment written by [`omnisynth_trajectory_segments`]:
/// the wheel speeds `v1, v2, v3` and the duration.
pub const OMNISYNTH_SEGMENT_DOUBLES: usize = 4;

/// A pose: centre `(x, y)` and heading `theta`, the angle (radians) of the ray
/// from the centre to wheel 1; wheel `i` sits at `theta + (i−1)·120°`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct omnisynth_pose {
    /// Centre x.
    pub x: f64,
    /// Centre y.
    pub y: f64,
    /// Heading (radians).
    pub theta: f64,
}

impl From<omnisynth_pose> for omnisynth::Pose {
    fn from(p: omnisynth_pose) -> Self {
        omnisynth::Pose::new(p.x, p.y, p.theta)
    }
}

impl From<omnisynth::Pose> for omnisynth_pose {
    fn from(p: omnisynth::Pose) -> Self {
        omnisynth_pose { x: p.x, y: p.y, theta: p.theta }
    }
}

/// The version of this library, e.g. `"0.1.0"` (a static string; never NULL).
#[no_mangle]
pub extern "C" fn omnisynth_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}
