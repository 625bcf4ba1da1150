"""The Python examples: the README quick start and the OMPL RRT* planner
(small and seeded), checked independently of the code that planned."""

import json
import math
import os
import re
import subprocess
import sys

import pytest

import omnisynth
from conftest import CRATE, REPO, integrate_independent

EXAMPLES = REPO / "examples" / "python"


def test_quickstart_runs_and_is_the_readme_example(tmp_path):
    script = EXAMPLES / "quickstart.py"
    run = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=300,
                         env={**os.environ, "MPLBACKEND": "Agg"}, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert re.search(r"T = 2\.8672\d* \(tangent, CSCP\)", run.stdout), run.stdout
    assert "costs [" in run.stdout
    # The crate README shows exactly this file.
    readme = (CRATE / "README.md").read_text()
    block = re.search(r"```python\n(.*?)```", readme, re.S).group(1)
    assert block == script.read_text()


def _load_example():
    sys.path.insert(0, str(EXAMPLES))
    try:
        import ompl_rrtstar
    finally:
        sys.path.pop(0)
    return ompl_rrtstar


def _inside(px, py, poly):
    n, inside = len(poly), False
    for k in range(n):
        (ax, ay), (bx, by) = poly[k], poly[(k + 1) % n]
        if (ay > py) != (by > py) and px < ax + (py - ay) * (bx - ax) / (by - ay):
            inside = not inside
    return inside


def _clear(x, y, ex):
    """The robot's disc at (x, y) is inside the workspace and off every
    obstacle (written here again, not taken from the example)."""
    r = ex.RADIUS
    if not (r - 1e-12 <= x <= ex.WIDTH - r + 1e-12 and r - 1e-12 <= y <= ex.HEIGHT - r + 1e-12):
        return False
    for poly in ex.OBSTACLES:
        if _inside(x, y, poly):
            return False
        for k in range(len(poly)):
            (ax, ay), (bx, by) = poly[k], poly[(k + 1) % len(poly)]
            dx, dy = bx - ax, by - ay
            t = max(0.0, min(1.0, ((x - ax) * dx + (y - ay) * dy) / (dx * dx + dy * dy)))
            if math.hypot(x - ax - t * dx, y - ay - t * dy) < r:
                return False
    return True


def test_ompl_rrtstar_small_and_seeded(tmp_path):
    import ompl  # noqa: F401  -- a test requirement: fail loudly when it is missing
    ex = _load_example()
    out = tmp_path / "plan.json"
    run = subprocess.run([sys.executable, str(EXAMPLES / "ompl_rrtstar.py"), "--iterations", "500", "--seed", "1",
                          "--json", str(out)], capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stdout + run.stderr
    assert re.search(r"optimal-time objective\): \d+ states, exact optimal time along it \d+\.\d+ s", run.stdout)
    assert re.search(r"path-length objective\): \d+ states, exact optimal time along it \d+\.\d+ s", run.stdout)
    res = json.loads(out.read_text())
    robot, table = ex.ROBOT, omnisynth.Table.embedded()
    for objective in ("time", "length"):
        path = [tuple(p) for p in res[objective]["path"]]
        assert math.dist(path[0][:2], ex.START[:2]) < 1e-9
        assert math.dist(path[-1][:2], ex.GOAL[:2]) <= ex.GOAL_TOLERANCE + 1e-9
        total = 0.0
        for a, b in zip(path, path[1:]):
            # The exact optimum of the edge by the full solver (not the table's
            # seeded one the planner used), in metres and seconds.
            traj = robot.solve(b, a)
            total += traj.time
            # It reaches b when integrated independently (model units).
            model_segments = [(v1, v2, v3, d / robot.time_scale) for v1, v2, v3, d in traj.segments]
            end = integrate_independent(model_segments, robot.to_model(a))
            assert math.dist(end[:2], robot.to_model(b)[:2]) < 1e-6
            # Collision-free along it, sampled finer than the planner did.
            for x, y, _ in traj.sample_many(0.01):
                assert _clear(x, y, ex), (objective, a, b, x, y)
            # Every edge's cost is at least the table's lower bound.
            lb = robot.lower_bound(b, a)
            assert robot.cost(b, a) >= lb - 1e-12
            assert traj.time >= lb - 1e-9
            assert table.lower_bound(robot.to_model(b), robot.to_model(a)) * robot.time_scale == pytest.approx(lb)
        assert res[objective]["exact_time_s"] == pytest.approx(total, rel=1e-6)
