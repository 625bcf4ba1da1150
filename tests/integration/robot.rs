//! Physical units through the public API: `T_phys(x, y, θ) = (L/V) · T(x/L, y/L, θ)`.

use omnisynth::{solve, Error, Pose, Robot};

#[test]
fn physical_time_is_scaled_model_time() {
    let robot = Robot::new(0.2, 0.5).unwrap();
    assert!((robot.time_scale() - 0.4).abs() < 1e-15);
    for (x, y, th) in [(3.49, -5.91, 1.14), (1.0, 1.732_050_807_568_877_2, 0.0), (0.0, 0.0, -1.0)] {
        let t_model = solve(&Pose::IDENTITY, &Pose::new(x, y, th)).unwrap();
        let goal_m = Pose::new(0.2 * x, 0.2 * y, th);
        let t_phys = robot.solve(&Pose::IDENTITY, &goal_m).unwrap();
        assert!((t_phys.time() - 0.4 * t_model.time()).abs() < 1e-9, "goal ({x}, {y}, {th})");
        assert!(robot.end_pose(&t_phys).distance(&goal_m) < 1e-8);
        for s in t_phys.segments() {
            assert!(s.controls().iter().all(|c| (-1.0..=1.0).contains(c)));
        }
    }
}

#[test]
fn invalid_robots_are_out_of_range_errors() {
    for (l, v) in [(0.0, 1.0), (1.0, -1.0), (f64::NAN, 1.0), (1.0, f64::INFINITY)] {
        assert!(matches!(Robot::new(l, v), Err(Error::InvalidArgument { .. })), "L={l} V={v}");
    }
    let r = Robot::UNIT;
    assert_eq!((r.wheel_distance, r.rim_speed), (1.0, 1.0));
}
