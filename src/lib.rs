//! Exact time-optimal trajectories for the three-omniwheel ("kiwi") robot, and
//! synthesis tables that answer the optimal time-to-go in nanoseconds.
//!
//! The robot has three omniwheels at 120°, each wheel's speed bounded
//! independently (model units: centre-to-wheel distance 1, speed bound 1; see
//! [`robot::Robot`] for physical units). This crate is the lean core a motion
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
//! * [`table::build_cpu`] — the exact table builder on all CPU cores, and the
//!   checksummed `.omt` file format ([`table::format`]).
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
// All `unsafe` is in `table::pages` (the huge-page record allocation).
#![deny(unsafe_code)]

pub mod atlas;
pub mod error;
pub mod extremal;
pub mod model;
pub mod robot;
pub mod search;
pub mod solve;
pub mod symmetry;
pub mod table;
pub mod tangent;
#[cfg(test)]
mod test_rng;
pub mod trajectory;
pub mod words;

pub use error::{Error, Result};
pub use model::{Controls, Pose, Segment, SegmentKind, Twist};
pub use solve::{solve, solve_relative};
pub use trajectory::{Family, SwitchingLine, Trajectory};

/// The README's Rust examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
