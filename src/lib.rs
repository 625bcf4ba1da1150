#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod atlas;
pub mod error;
pub mod extremal;
pub mod model;
pub mod symmetry;
pub mod tangent;
pub mod trajectory;
pub mod words;

pub use error::{Error, Result};
pub use model::{Controls, Pose, Segment, SegmentKind, Twist};
pub use trajectory::{Family, SwitchingLine, Trajectory};
pub mod plot;
pub mod search;
pub mod robot;
pub mod solve;
pub mod table;

pub use solve::{solve, solve_relative};
pub mod kernels;
#[cfg(feature = "gpu")] pub mod gpu;
