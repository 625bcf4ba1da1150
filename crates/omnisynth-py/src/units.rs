//! The Python `Robot` class itself (its methods are in `robot`): a
//! physical robot's size and wheel speed, which trajectories keep too.

use omnisynth::Robot;
use pyo3::prelude::*;

/// A physical three-omniwheel robot: ``wheel_distance`` (metres from the
/// centre to each wheel's contact point) and ``rim_speed`` (the largest rim
/// speed of any wheel, metres per second).
///
/// Its methods take poses in metres and radians and answer in seconds:
/// ``T_phys = (L / V) · T(p / L, θ)``. Raises ``ValueError`` unless both
/// numbers are finite and positive.
#[pyclass(frozen, name = "Robot", module = "omnisynth")]
#[derive(Clone, Copy)]
pub struct PyRobot {
    pub(crate) r: Robot,
}

impl From<Robot> for PyRobot {
    fn from(r: Robot) -> PyRobot {
        PyRobot { r }
    }
}
