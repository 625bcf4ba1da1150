"""Velocity commands in base_link (Robot frame, Trajectory.commands) and the
ROS 2 streaming example of docs/ros2.md, whose planning runs without ROS."""

import math
import re
import sys

import numpy as np
import pytest

import omnisynth
from conftest import REPO, angle_diff

EXAMPLES = REPO / "examples" / "python"


def integrate_twists(start, twists, durations):
    """Hold each base_link twist (vx, vy, omega) for its duration, written here
    independently: a rotation about the instantaneous centre, or a translation."""
    x, y, yaw = start
    for (bx, by, w), h in zip(twists, durations):
        vx, vy = math.cos(yaw) * bx - math.sin(yaw) * by, math.sin(yaw) * bx + math.cos(yaw) * by
        if abs(w) < 1e-12:
            x, y = x + vx * h, y + vy * h
        else:
            cx, cy = x - vy / w, y + vx / w
            dx, dy = x - cx, y - cy
            c, s = math.cos(w * h), math.sin(w * h)
            x, y, yaw = cx + c * dx - s * dy, cy + s * dx + c * dy, yaw + w * h
    return x, y, yaw


@pytest.mark.parametrize("forward", [0.0, math.pi, -1.1])
def test_commands_integrate_back_to_the_goal(rng, forward):
    r = omnisynth.Robot(0.15, 1.0, forward=forward, wheel_radius=0.03)
    assert (r.forward, r.wheel_radius) == (forward, 0.03)
    for goal, start in zip(rng.poses(10, 0.6), rng.poses(10, 0.2)):
        traj = r.solve_base(goal, start)
        c = traj.commands(traj.time / 7.3)
        k = len(c["t"])
        assert c["twist"].shape == c["wheel_speeds"].shape == c["wheel_rates"].shape == (k, 3)
        assert c["segment"].dtype == np.int64 and c["segment"][-1] == len(traj.segments)
        assert np.all(np.diff(c["t"]) > 0) and np.allclose(c["t"][:-1] + c["duration"][:-1], c["t"][1:], atol=1e-15)
        assert set(c["switch_times"].tolist()) <= set(c["t"].tolist())
        assert np.allclose(c["wheel_rates"] * 0.03, c["wheel_speeds"], atol=1e-12)
        assert np.all(np.abs(c["wheel_speeds"]) <= 1.0 + 1e-12)
        end = integrate_twists(start, c["twist"], c["duration"])
        assert math.hypot(end[0] - goal[0], end[1] - goal[1]) < 1e-9
        assert abs(angle_diff(end[2], goal[2])) < 1e-9
        # The trajectory keeps the model's heading (to wheel 1): yaw - forward.
        assert abs(angle_diff(traj.start[2], start[2] - forward)) < 1e-12


def test_frame_defaults_and_errors():
    r = omnisynth.Robot(0.2, 0.5)
    assert (r.forward, r.wheel_radius) == (0.0, None)
    assert repr(r) == "Robot(wheel_distance=0.2, rim_speed=0.5)"
    assert repr(omnisynth.Robot(0.2, 0.5, forward=1.0, wheel_radius=0.04)) == (
        "Robot(wheel_distance=0.2, rim_speed=0.5, forward=1.0, wheel_radius=0.04)"
    )
    t = r.solve((0.3, 0.1, 0.5))
    assert r.solve_base((0.3, 0.1, 0.5)).time == t.time
    c = t.commands(0.05)
    assert c["wheel_rates"] is None
    # Model-unit trajectories: model units, the default frame.
    m = omnisynth.solve((1.0, 0.0, 0.0)).commands(0.1)
    assert m["twist"].shape[1] == 3 and m["t"][-1] == pytest.approx(omnisynth.solve((1.0, 0.0, 0.0)).time)
    for dt in (0.0, -1.0, math.nan, math.inf, 1e-12):
        with pytest.raises(ValueError, match="dt"):
            t.commands(dt)
    with pytest.raises(ValueError, match="wheel radius"):
        omnisynth.Robot(0.2, 0.5, wheel_radius=0.0)
    with pytest.raises(ValueError, match="forward"):
        omnisynth.Robot(0.2, 0.5, forward=math.nan)


def test_ros2_example_plans_without_ros_and_is_the_docs_snippet():
    sys.path.insert(0, str(EXAMPLES))
    try:
        import ros2_cmd_vel as ex
    finally:
        sys.path.pop(0)
    goal = (0.6, 0.2, 1.5)
    traj, cmds = ex.plan(goal)
    assert traj.robot.forward == math.pi
    end = integrate_twists((0.0, 0.0, 0.0), cmds["twist"], cmds["duration"])
    assert math.hypot(end[0] - goal[0], end[1] - goal[1]) < 1e-9
    assert np.all(np.diff(cmds["t"]) <= 1.0 / ex.RATE + 1e-12)
    assert tuple(cmds["twist"][-1]) == (0.0, 0.0, 0.0)
    # docs/ros2.md shows exactly this file.
    doc = (REPO / "docs" / "ros2.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", doc, re.S)
    assert (EXAMPLES / "ros2_cmd_vel.py").read_text() in blocks
