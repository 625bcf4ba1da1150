//! The tangent class (docs/MATH.md §5): trajectories on the `λ0 = 2√3` level
//! set, walks through the lobe graph with dwells on singular translations.
//!
//! * [`graph`] — the twelve directed arcs, walks, their ids and trajectories;
//! * [`walk`] — the search over walks: heading, offset and along-line
//!   equations, pruned by time;
//! * [`roots`] — the one-dimensional root finding the walk search uses;
//! * [`certified`] — one walk solved with a proof that no root is missed
//!   (the table-seeded solve's tangent case).

pub mod certified;
pub mod graph;
pub mod roots;
pub mod walk;

pub use graph::{arc_from, arcs, walk_id, walk_of_id, Arc, DWELL_CONTROLS, DWELL_SPEED};
pub use walk::{
    best_tangent, best_tangent_only, scan_evaluations, search, solve_walk_id, TangentRoot,
    WalkSearch,
};
