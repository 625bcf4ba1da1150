//! The exact solver: the globally time-optimal trajectory to a goal, as the
//! best of every candidate family (docs/MATH.md §4–§7).
//!
//! * [`solve`](mod@solve) — the orchestration: validate, fold the goal by the
//!   D3 symmetry, take the best candidate of the searches below for the goal
//!   and its time reversal, map it back;
//! * [`limits`] — the scales and tolerances every part shares (refused,
//!   identity and spin goals, endpoint accuracy, time bounds);
//! * [`extremal`] — switching functions and the generic extremal flow from a
//!   switching line, piece by piece in closed form;
//! * [`atlas`] — generic extremals swept once, indexed by where they end:
//!   the seeds of the roll/shuffle search;
//! * [`newton`] — damped Newton on `(θ0, y0, T)` from a seed to the goal;
//! * [`words`] — bang-bang words solved in their durations (short goals,
//!   nearly feasible walks), and the durations polish;
//! * [`tangent`] — the tangent class: the lobe graph, the walk search and its
//!   root finding, and the certified one-walk solve the table seeds.

pub mod atlas;
pub mod extremal;
pub mod layouts;
pub mod limits;
pub mod newton;
pub mod solve;
pub mod tangent;
pub mod words;

pub use solve::solve;
