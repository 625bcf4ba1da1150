"""Nearly pure rotations (issue 19: |p| ~ 1e-10 with any heading came back a
full turn too slow or failed) through the Python entry points: the same times
as the Rust library, f64 for f64, for solve, solve_batch and the table; each
within the bounds |theta| <= T <= |p| + |theta|, with the time of the reversed
goal (to 5e-12 of the goal's size, as tests/rotations.rs) and ending at the
goal under the independent integrator."""

import math

import numpy as np

import omnisynth
from conftest import SplitMix64, integrate_independent, pose_gap, rust_values

# Bounds and reversal hold to this fraction of the goal's size.
TIGHT_REL = 5e-12
# The trajectory ends within this fraction of the goal's size.
END_REL = 1e-9

# Goals of the issue: a full turn too slow, or no solution.
REPORTED = [
    (2.7337779416138433e-10, -3.0348974847766556e-10, -2.0920365965222665),
    (3.426193221678916e-10, -1.911342501518823e-10, -2.3180324552250964),
    (1.207047428129344e-10, 3.334426205043659e-10, 1.357405993607422),
    (-3.514418493838346e-10, 4.7352324209328285e-11, -1.357405993607422),
]


def rotation_goals(n):
    """n seeded goals, |p| log-uniform in [1e-12, 1e-2], bearing and heading uniform."""
    rng = SplitMix64(0x0019_0005)
    out = []
    for _ in range(n):
        r = 10.0 ** rng.range(-12.0, -2.0)
        b = rng.range(-math.pi, math.pi)
        out.append((r * math.cos(b), r * math.sin(b), rng.range(-math.pi, math.pi)))
    return np.array(out + REPORTED)


def inverse(g):
    x, y, th = g
    c, s = math.cos(th), math.sin(th)
    return (-(c * x + s * y), -(-s * x + c * y), -th)


def test_nearly_pure_rotations_match_rust(tmp_path):
    goals = rotation_goals(150)
    rust = rust_values(np.zeros_like(goals), goals, tmp_path)
    batch = omnisynth.solve_batch(goals, times=True)
    table = omnisynth.Table.embedded()
    for g, want, tb in zip(goals, rust, batch):
        g = tuple(g)
        t = omnisynth.solve(g)
        assert t.time == want["time"] == tb, g
        assert t.segments.tolist() == want["segments"], g
        p, th = math.hypot(g[0], g[1]), abs(g[2])
        size = max(p, th)
        tol = TIGHT_REL * size
        assert th - tol <= t.time <= p + th + tol, (g, t.time)
        assert abs(omnisynth.solve(inverse(g)).time - t.time) <= tol, g
        dp, dth = pose_gap(integrate_independent(t.segments), g)
        assert dp <= END_REL * size and dth <= END_REL * size, (g, dp, dth)
        assert math.isclose(table.solve(g).time, want["table_time"], rel_tol=1e-12), g
        assert table.lower_bound(g) <= t.time + tol, g
        assert math.isclose(table.cost(g), want["cost"], rel_tol=1e-12, abs_tol=1e-12), g
