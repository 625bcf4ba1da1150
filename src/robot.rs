//! Physical units: a robot description and the scaling of MATH.md §1.
