//! Exact time-optimal trajectories for the three-omniwheel ("kiwi") robot, and
//! synthesis tables that answer the optimal time-to-go in nanoseconds.
//!
//! The robot has three omniwheels at 120°, each wheel's speed bounded
//! independently (model units: centre-to-wheel distance 1, speed bound 1; see
//! [`Robot`] for physical units). This crate is the lean core a motion
//! planner links:
//!
//! * [`solve()`] — the globally time-optimal [`Trajectory`] between two poses:
//!   segments of constant wheel speeds, its time and its [`Family`] (spin,
//!   roll, shuffle or tangent);
//! * [`table::Table`] — a gridded table of optimal times (the default one is
//!   embedded with the feature `embedded-table`, on by default):
//!   interpolated [`cost`](table::Table::cost), an admissible
//!   [`lower_bound`](table::Table::lower_bound) and an exact
//!   [`solve`](table::Table::solve) seeded from the table — the heuristic and
//!   steering function of sampling planners;
//! * [`table::TableBuilder`] — the exact table builder on all CPU cores (or
//!   any [`table::Backend`], such as the GPU crate's), writing the
//!   checksummed `.omt` format of `docs/format.md`.
//!
//! The GPU builder (crate `omnisynth-gpu`) and the command line (crate
//! `omnisynth-cli`, binary `omnisynth`) build on this crate; it depends on
//! neither.
//!
//! # Example
//!
//! ```
//! use omnisynth::{solve, Pose};
//! use omnisynth::table::Table;
//!
//! # fn main() -> Result<(), omnisynth::Error> {
//! let start = Pose::new(0.0, 0.0, 0.0);
//! let goal = Pose::new(3.0, 1.0, 0.5);
//!
//! // The exact optimum: segments of wheel controls and durations.
//! let traj = solve(&start, &goal)?;
//! assert!(traj.end_pose().distance(&goal) < 1e-7);
//! println!("T = {:.6} ({}, {})", traj.time(), traj.family(), traj.structure());
//!
//! // The embedded table: interpolated cost, an admissible bound, a seeded re-solve.
//! let table = Table::embedded();
//! let cost = table.cost(&start, &goal)?;
//! let bound = table.lower_bound(&start, &goal)?;
//! assert!(bound <= traj.time() + 1e-9);
//! assert!((cost - traj.time()).abs() < 0.05 * traj.time());
//! let again = table.solve(&start, &goal)?;
//! assert!((again.time() - traj.time()).abs() < 1e-6);
//! # Ok(())
//! # }
//! ```
//!
//! # Conventions
//!
//! A pose `(x, y, θ)` has `θ` the angle of the ray from the centre to wheel 1;
//! wheel `i` sits at `θ + (i−1)·120°`; controls are wheel speeds
//! `(v1, v2, v3) ∈ [−1, 1]³`. Errors are [`Error`]s, never panics.
#![deny(missing_docs)]
// All `unsafe` is in `table::pages` (the huge-page record allocation) and
// `table::sys` (the file mapping and two libc calls).
#![deny(unsafe_code)]

mod commands;
pub mod compare;
mod error;
mod frame;
mod layout;
mod model;
mod robot;
mod solver;
mod symmetry;
pub mod table;
mod trajectory;

pub use commands::{BaseTwist, Command, MAX_COMMANDS};
pub use error::{Error, LayoutError, OutputRefusal, Result};
pub use frame::Frame;
pub use layout::{
    Facet, Layout, LayoutClass, LayoutSpec, LayoutSym, Translation, MAX_WHEELS, MIN_WHEELS,
};
pub use model::{Controls, Pose, Segment, SegmentKind, Twist};
pub use robot::{Robot, Wheel, MIN_ROLLER_COS};
pub use solver::layouts::{solve_relative_with, solve_with, Certificate};
pub use solver::limits::{ENDPOINT_REL, IDENTITY_SIZE, MAX_DISTANCE};
pub use solver::solve::{solve, solve_batch, solve_relative};
pub use trajectory::{Family, SwitchingLine, Trajectory};

/// The solver's and the table's internals, for the workspace's own crates
/// (the GPU builder, the tools, the benches): **not part of the public API
/// and outside semver** — anything here may change in any release.
#[doc(hidden)]
pub mod internal {
    pub use crate::error::{fmt_bytes, fmt_num, panic_message};

    /// The model's constants and helpers beyond the public types.
    pub mod model {
        pub use crate::model::*;
    }
    /// The D3 symmetry and time reversal.
    pub mod symmetry {
        pub use crate::symmetry::*;
    }
    /// The solver's parts (see the crate's `src/solver/`).
    pub mod solver {
        pub use crate::solver::{atlas, extremal, layouts, limits, newton, solve, tangent, words};
    }
    /// The table's parts (see the crate's `src/table/`).
    pub mod table {
        /// The per-node kernel, the sweeps and the polish.
        pub mod build {
            pub use crate::table::build::*;
        }
        /// The side section of per-cell candidate sets.
        pub mod cells {
            pub use crate::table::cells::*;
        }
        /// The build step that finds each cell's candidate set.
        pub mod synthesis {
            pub use crate::table::synthesis::*;
        }
        /// The `.omt` file layout.
        pub mod format {
            pub use crate::table::format::*;
        }
        /// The folded node grid.
        pub mod grid {
            pub use crate::table::grid::*;
        }
        /// The table header.
        pub mod header {
            pub use crate::table::header::*;
        }
        /// The lookup's internals.
        pub mod lookup {
            pub use crate::table::lookup::*;
        }
        /// The main and inner grids.
        pub mod nested {
            pub use crate::table::nested::*;
        }
        /// The interpolation's normaliser.
        pub mod normaliser {
            pub use crate::table::normaliser::*;
        }
        /// Records used in place from a mapped file.
        pub mod mapped {
            pub use crate::table::mapped::*;
        }
        /// Records on huge pages.
        pub mod pages {
            pub use crate::table::pages::*;
        }
        /// The node record.
        pub mod record {
            pub use crate::table::record::*;
        }
        /// The table-seeded solve.
        pub mod seeded {
            pub use crate::table::seeded::*;
        }
        /// Streaming, resumable builds: the partial file and its sweep.
        pub mod stream {
            pub use crate::table::stream::*;
        }
        /// The operating-system calls (mapping, free space, memory).
        pub mod sys {
            pub use crate::table::sys::*;
        }
        /// A layout's canonical wedge and its tables' node positions.
        pub mod wedge {
            pub use crate::table::wedge::*;
        }
    }
}

/// The README's Rust examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

/// The planner guide's Rust examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../docs/planner.md")]
pub struct PlannerDoctests;
