//! The Nav2 State Lattice primitive file as `nav2_smac_planner` reads it
//! (`include/nav2_smac_planner/utils.hpp`, `src/node_lattice.cpp`) and as its
//! generator (`lattice_primitives/`) writes it: key names, the heading
//! discretisation, and the keys omnisynth adds (Nav2 ignores unknown keys).

use std::f64::consts::TAU;

/// The file format version Nav2's generator writes (`constants.VERSION`).
pub const VERSION: f64 = 1.0;
/// Our files' `motion_model`.
pub const MOTION_MODEL: &str = "omni";
/// The motion models Nav2's generator knows.
pub const MOTION_MODELS: [&str; 3] = ["ackermann", "diff", "omni"];

/// Metadata keys Nav2's parser requires (`fromJsonToMetaData`).
pub const METADATA_KEYS: [&str; 6] = [
    "turning_radius",
    "grid_resolution",
    "num_of_headings",
    "heading_angles",
    "number_of_trajectories",
    "motion_model",
];
/// Primitive keys Nav2's parser requires (`fromJsonToMotionPrimitive`).
pub const PRIMITIVE_KEYS: [&str; 9] = [
    "trajectory_id",
    "start_angle_index",
    "end_angle_index",
    "trajectory_radius",
    "trajectory_length",
    "arc_length",
    "straight_length",
    "left_turn",
    "poses",
];

/// Our metadata key declaring how `trajectory_length` is defined; absent in
/// ordinary files, whose `trajectory_length` is the path length.
pub const CONVENTION_KEY: &str = "trajectory_length_convention";
/// The value of [`CONVENTION_KEY`] in our files: `trajectory_length` is
/// `nominal_speed × time`, so that Nav2, which charges length, ranks
/// primitives by their optimal time.
pub const TIME_CONVENTION: &str = "nominal_speed_times_time";
/// Our metadata key: the nominal speed (m/s) of [`TIME_CONVENTION`].
pub const NOMINAL_SPEED_KEY: &str = "nominal_speed";
/// Our metadata key: the robot (`wheel_distance`, `rim_speed`, `forward`).
pub const ROBOT_KEY: &str = "robot";
/// Our metadata key: the largest yaw change between consecutive poses (rad).
pub const YAW_STEP_KEY: &str = "max_yaw_step";
/// Our primitive key: the optimal time (s).
pub const TIME_KEY: &str = "time";

/// Nav2's trajectory length below which a primitive counts as a rotation in
/// place (`NodeLattice::getTraversalCost` charges its `rotation_penalty`).
pub const ROTATION_LENGTH: f64 = 1e-4;
/// Nav2's arc length below which a primitive counts as straight.
pub const STRAIGHT_ARC: f64 = 0.001;

/// The heading angles of Nav2's lattice generator for `n` headings, in its
/// order (`LatticeGenerator.get_heading_discretization`, then
/// `create_heading_angle_list`): the directions from the centre to the
/// boundary cells of a square of half-size `k = n / 8`, as angles in
/// `[0, 2π)` ascending. They are not uniform (for 16: 0°, 26.57°, 45°, …) but
/// every one is the direction of a lattice vector, so straight motions end
/// on cells. `None` unless `n` is a positive multiple of 8.
#[must_use]
pub fn nav2_headings(n: u32) -> Option<Vec<f64>> {
    if n == 0 || !n.is_multiple_of(8) {
        return None;
    }
    let k = i64::from(n / 8);
    let mut points = Vec::new();
    for i in -k..=k {
        points.push((i, -k));
        points.push((i, k));
        if i.abs() != k {
            points.push((-k, i));
            points.push((k, i));
        }
    }
    let mut angles: Vec<f64> = points
        .into_iter()
        .map(|(x, y)| {
            let a = (y as f64).atan2(x as f64);
            if a < 0.0 {
                a + TAU
            } else {
                a
            }
        })
        .collect();
    angles.sort_by(f64::total_cmp);
    Some(angles)
}

/// An angle in `[0, 2π)`, the range of the yaws in Nav2's files (its
/// collision checker turns a yaw into a bin index; a negative one is not).
#[must_use]
pub fn wrap_2pi(a: f64) -> f64 {
    let r = a.rem_euclid(TAU);
    if r >= TAU {
        0.0
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sixteen_headings_are_nav2s() {
        let h = nav2_headings(16).unwrap();
        let deg: Vec<f64> = h.iter().map(|a| a.to_degrees()).collect();
        let want = [
            0.0, 26.565, 45.0, 63.435, 90.0, 116.565, 135.0, 153.435, 180.0, 206.565, 225.0,
            243.435, 270.0, 296.565, 315.0, 333.435,
        ];
        assert_eq!(deg.len(), want.len());
        for (a, b) in deg.iter().zip(want) {
            assert!((a - b).abs() < 1e-3, "{deg:?}");
        }
        assert_eq!(h[0], 0.0);
        assert_eq!(nav2_headings(8).unwrap().len(), 8);
        assert_eq!(nav2_headings(32).unwrap().len(), 32);
        for n in [0, 4, 12, 20] {
            assert!(nav2_headings(n).is_none(), "{n}");
        }
    }

    #[test]
    fn wrap_stays_below_a_turn() {
        assert_eq!(wrap_2pi(-1e-17), 0.0);
        assert!((wrap_2pi(-0.5) - (TAU - 0.5)).abs() < 1e-15);
        assert_eq!(wrap_2pi(1.0), 1.0);
    }
}
