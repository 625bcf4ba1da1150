//! The extremal flow of any polytope (docs/MATH.md §11.2).
