//! Velocity commands in `base_link` (src/commands.rs): the sampled twists,
//! held for their durations and integrated independently, retrace the
//! trajectory; the wheel speeds are the twists' inverse kinematics in the
//! robot's frame.

use crate::common::{angle_diff, Rng};
use omnisynth::{Frame, Pose, Robot};
use omnisynth_testkit::integrate_twists;

/// How close the integrated commands must stay to the trajectory (metres).
const POSITION_TOL: f64 = 1e-9;

fn robots() -> Vec<Robot> {
    vec![
        Robot::new(0.15, 1.0).unwrap(),
        Robot::new(0.15, 1.0)
            .unwrap()
            .with_frame(Frame::new(std::f64::consts::PI, Some(0.03)).unwrap())
            .unwrap(),
        Robot::new(0.2, 0.5).unwrap().with_frame(Frame::new(-1.1, Some(0.05)).unwrap()).unwrap(),
        Robot::new(0.07, 3.0).unwrap().with_frame(Frame::new(2.0, None).unwrap()).unwrap(),
    ]
}

#[test]
fn sampled_twists_integrate_back_to_the_trajectory() {
    let mut rng = Rng::new(25);
    for robot in robots() {
        for _ in 0..30 {
            let l = robot.wheel_distance;
            let start =
                Pose::new(rng.range(-2.0, 2.0) * l, rng.range(-2.0, 2.0) * l, rng.heading());
            let goal = Pose::new(rng.range(-8.0, 8.0) * l, rng.range(-8.0, 8.0) * l, rng.heading());
            let traj = robot.solve_base(&start, &goal).unwrap();
            let total = traj.time();
            let dt = total / rng.range(3.0, 40.0);
            let cmds = robot.commands(&traj, dt).unwrap();
            // Every switch time is a sample time, in order, each sample held until the next.
            for s in robot.switch_times(&traj) {
                assert!(cmds.iter().any(|c| c.t == s), "switch at {s} not sampled");
            }
            for w in cmds.windows(2) {
                assert!(
                    w[1].t > w[0].t
                        && (w[0].t + w[0].duration - w[1].t).abs() <= 1e-15 * total.max(1.0)
                );
                assert!(w[1].segment == w[0].segment || w[1].segment == w[0].segment + 1);
            }
            let last = cmds.last().unwrap();
            assert_eq!((last.segment, last.duration), (traj.segments().len(), 0.0));
            assert!((last.t - total).abs() <= 1e-15 * total.max(1.0));
            // Integrate sample by sample, comparing with the trajectory's pose
            // (base_link yaw) at every sample time.
            let mut pose = (start.x, start.y, start.theta);
            for c in &cmds {
                let want = robot.base_sample(&traj, c.t);
                let gap = (pose.0 - want.x).hypot(pose.1 - want.y);
                assert!(gap < POSITION_TOL, "{robot:?} goal {goal:?}: {gap} m off at t = {}", c.t);
                assert!(angle_diff(pose.2, want.theta).abs() < 1e-9);
                pose =
                    integrate_twists(pose, [((c.twist.vx, c.twist.vy, c.twist.omega), c.duration)]);
            }
            let gap = (pose.0 - goal.x).hypot(pose.1 - goal.y);
            assert!(gap < 1e-7 * l.max(1.0), "end {pose:?} goal {goal:?}");
            assert!(angle_diff(pose.2, goal.theta).abs() < 1e-7);
        }
    }
}

#[test]
fn wheel_speeds_are_the_inverse_kinematics_in_base_link() {
    let mut rng = Rng::new(103);
    for robot in robots() {
        let betas = robot.frame.wheel_angles();
        for _ in 0..50 {
            let v = [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)];
            let tw = robot.base_twist(&v);
            let speeds = robot.wheel_speeds(&v);
            for i in 0..3 {
                // Wheel i drives perpendicular to its ray at angle beta_i in base_link.
                let (s, c) = betas[i].sin_cos();
                let rim = -s * tw.vx + c * tw.vy + robot.wheel_distance * tw.omega;
                assert!((rim - speeds[i]).abs() < 1e-12, "wheel {i}: {rim} vs {}", speeds[i]);
                assert!((speeds[i] - v[i] * robot.rim_speed).abs() < 1e-15);
            }
            match (robot.frame.wheel_radius, robot.wheel_rates(&v)) {
                (Some(r), Some(w)) => {
                    for i in 0..3 {
                        assert!((w[i] * r - speeds[i]).abs() < 1e-12);
                    }
                }
                (None, None) => {}
                other => panic!("wheel rates {other:?}"),
            }
        }
    }
}

#[test]
fn the_default_frame_keeps_todays_headings() {
    let r = Robot::new(0.2, 0.5).unwrap();
    assert_eq!(r.frame, Frame::DEFAULT);
    assert_eq!(Robot::UNIT.frame, Frame::DEFAULT);
    let goal = Pose::new(0.3, -0.1, 1.0);
    let a = r.solve(&Pose::IDENTITY, &goal).unwrap();
    let b = r.solve_base(&Pose::IDENTITY, &goal).unwrap();
    assert_eq!(a, b);
    // In the default frame base_link +x is the ray to wheel 1: a translation
    // with wheel 1 at rest, (0, -1, 1), moves along +x at 2/sqrt(3) V.
    let tw = r.base_twist(&[0.0, -1.0, 1.0]);
    assert!(
        (tw.vx - 0.5 * 2.0 / 3f64.sqrt()).abs() < 1e-12
            && tw.vy.abs() < 1e-12
            && tw.omega.abs() < 1e-15
    );
    // A robot turned by `forward` solves the same motion between base_link poses.
    let turned = r.with_frame(Frame::new(0.4, None).unwrap()).unwrap();
    let c = turned.solve_base(&Pose::new(0.0, 0.0, 0.4), &Pose::new(0.3, -0.1, 1.4)).unwrap();
    assert!((c.time() - a.time()).abs() < 1e-12);
    assert!(turned.base_sample(&c, c.time()).distance(&Pose::new(0.3, -0.1, 1.4)) < 1e-7);
}
