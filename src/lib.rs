#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod atlas;
pub mod error;
pub mod extremal;
#[cfg(feature = "gpu")]
pub mod gpu;
pub mod kernels;
pub mod model;
pub mod plot;
pub mod robot;
pub mod search;
pub mod solve;
pub mod symmetry;
pub mod table;
pub mod tangent;
pub mod trajectory;
pub mod words;

pub use error::{Error, Result};
pub use model::{Controls, Pose, Segment, SegmentKind, Twist};
pub use solve::{solve, solve_relative};
pub use trajectory::{Family, SwitchingLine, Trajectory};
