//! The general extremal search (docs/MATH.md §11.5).

use crate::layout::Layout;
use crate::model::{Pose, Segment};

/// The best trajectory found for goal `g`.
pub fn solve(_layout: &Layout, _g: &Pose) -> Option<Vec<Segment>> {
    None
}
