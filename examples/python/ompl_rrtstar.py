"""Time-optimal planning for a kiwi robot with OMPL's own RRT* and omnisynth.

OMPL (the PyPI package ``ompl``) plans in SE(2) among polygon obstacles; the
robot is a disc whose centre follows omnisynth's exact time-optimal
trajectory between consecutive states:

* the optimisation objective's motion cost is the optimal time in seconds
  (``Robot.cost``: the table inside its extent, the exact solver beyond), its
  heuristic the table's admissible lower bound;
* the motion validator solves each edge exactly (``Table.solve``) and checks
  the disc, inflated by the farthest the centre can move between samples,
  at poses every ``SAMPLE_DT`` seconds along it.

The same planner runs again under OMPL's path-length objective (same
validator); both paths are re-costed as exact times. Run::

    python ompl_rrtstar.py [--iterations N] [--seed S] [--json OUT]
"""

import argparse
import json
import math
import sys

import omnisynth
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

#: The robot: wheels 0.2 m from the centre, rims at most 0.5 m/s.
ROBOT = omnisynth.Robot(wheel_distance=0.2, rim_speed=0.5)
#: Footprint radius of the robot's disc (m).
RADIUS = 0.2
#: Largest speed of the robot's centre (m/s): with wheel speeds in [-1, 1]
#: the body velocity is (2/3)·Σ v_i·u_i over three unit vectors at 120°,
#: at most (2/3)·2 times the rim speed.
CENTRE_SPEED = 4.0 / 3.0 * ROBOT.rim_speed
#: Time between the poses checked along an edge (s).
SAMPLE_DT = 0.05
#: The workspace (m): x in [0, WIDTH], y in [0, HEIGHT].
WIDTH, HEIGHT = 4.0, 2.5
#: Polygon obstacles (m), counter-clockwise vertex lists.
OBSTACLES = [
    [(1.2, 0.0), (1.5, 0.0), (1.5, 1.5), (1.2, 1.5)],
    [(2.4, 1.0), (2.7, 1.0), (2.7, 2.5), (2.4, 2.5)],
    [(3.0, 0.3), (3.5, 0.3), (3.25, 0.8)],
]
START = (0.4, 0.4, 0.0)
GOAL = (3.6, 2.1, math.pi / 2)
#: How close (OMPL's SE(2) distance) the path must end to the goal.
GOAL_TOLERANCE = 0.05
#: Longest edge RRT* adds (m in OMPL's SE(2) metric).
RANGE = 1.0

TABLE = omnisynth.Table.embedded()


def pose(s):
    """An OMPL SE(2) state as a pose tuple."""
    return (s.getX(), s.getY(), s.getYaw())


def _segment_distance(px, py, ax, ay, bx, by):
    dx, dy = bx - ax, by - ay
    t = ((px - ax) * dx + (py - ay) * dy) / (dx * dx + dy * dy)
    t = min(1.0, max(0.0, t))
    return math.hypot(px - ax - t * dx, py - ay - t * dy)


def _inside(px, py, poly):
    inside = False
    for (ax, ay), (bx, by) in zip(poly, poly[1:] + poly[:1]):
        if (ay > py) != (by > py) and px < ax + (py - ay) * (bx - ax) / (by - ay):
            inside = not inside
    return inside


def disc_free(x, y, r=RADIUS):
    """True when the disc of radius r at (x, y) is inside the workspace and
    clear of every obstacle."""
    if not (r <= x <= WIDTH - r and r <= y <= HEIGHT - r):
        return False
    for poly in OBSTACLES:
        if _inside(x, y, poly):
            return False
        for (ax, ay), (bx, by) in zip(poly, poly[1:] + poly[:1]):
            if _segment_distance(x, y, ax, ay, bx, by) < r:
                return False
    return True


def edge(a, b):
    """The exact optimal trajectory from pose a to pose b (metres), in model
    units: the table's seeded exact solve (the full solver where no seed
    converges)."""
    return TABLE.solve(ROBOT.to_model(b), ROBOT.to_model(a))


def edge_poses(a, b, dt=SAMPLE_DT):
    """Poses (metres) every dt seconds along the exact trajectory a -> b."""
    poses = edge(a, b).sample_many(dt / ROBOT.time_scale)
    poses[:, :2] *= ROBOT.wheel_distance
    return poses


def edge_free(a, b, dt=SAMPLE_DT):
    """True when the exact optimal trajectory from pose a to pose b keeps the
    robot clear: every pose is at most dt/2 in time from a checked one, so the
    disc is checked inflated by the centre's largest move in dt/2."""
    margin = 0.5 * CENTRE_SPEED * dt
    return all(disc_free(x, y, RADIUS + margin) for x, y, _ in edge_poses(a, b, dt))


class KiwiMotionValidator(ob.MotionValidator):
    """OMPL motion check along omnisynth's exact trajectory of each edge."""

    def checkMotion(self, s1, s2):
        return edge_free(pose(s1), pose(s2))


class KiwiTimeObjective(ob.OptimizationObjective):
    """Minimum time: each motion costs omnisynth's optimal time (seconds)."""

    def __init__(self, si):
        super().__init__(si)
        self.setCostThreshold(ob.Cost(0.0))  # never satisfied: optimise until stopped

    def stateCost(self, s):
        return ob.Cost(0.0)

    def motionCost(self, s1, s2):
        return ob.Cost(ROBOT.cost(pose(s2), pose(s1)))

    def motionCostHeuristic(self, s1, s2):
        return ob.Cost(ROBOT.lower_bound(pose(s2), pose(s1)))


def exact_time(path):
    """A path's time when every edge is run as its exact optimal trajectory (s)."""
    return ROBOT.time_scale * sum(edge(a, b).time for a, b in zip(path, path[1:]))


def plan(objective, iterations, seed=None):
    """Plan with RRT* for `iterations` iterations under `objective`
    ("time" or "length"); return the path's poses (or None)."""
    if seed is not None:
        ou.RNG.setSeed(seed)
    ou.setLogLevel(ou.LogLevel.LOG_WARN)
    space = ob.SE2StateSpace()
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, RADIUS)
    bounds.setHigh(0, WIDTH - RADIUS)
    bounds.setLow(1, RADIUS)
    bounds.setHigh(1, HEIGHT - RADIUS)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(lambda s: disc_free(s.getX(), s.getY()))
    validator = KiwiMotionValidator(si)
    si.setMotionValidator(validator)
    si.setup()
    start, goal = space.allocState(), space.allocState()
    for s, (x, y, th) in ((start, START), (goal, GOAL)):
        s.setX(x)
        s.setY(y)
        s.setYaw(th)
    pdef = ob.ProblemDefinition(si)
    pdef.setStartAndGoalStates(start, goal, GOAL_TOLERANCE)
    obj = KiwiTimeObjective(si) if objective == "time" else ob.PathLengthOptimizationObjective(si)
    pdef.setOptimizationObjective(obj)
    planner = og.RRTstar(si)
    planner.setRange(RANGE)
    planner.setProblemDefinition(pdef)
    planner.setup()
    count = [0]

    def done():
        count[0] += 1
        return count[0] > iterations

    planner.solve(ob.PlannerTerminationCondition(done))
    if not pdef.hasExactSolution():
        return None
    return [pose(s) for s in pdef.getSolutionPath().getStates()]


def main(argv=None):
    ap = argparse.ArgumentParser(description="RRT* with omnisynth's optimal time as the motion cost")
    ap.add_argument("--iterations", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json", help="write both paths and their exact times here")
    args = ap.parse_args(argv)
    ou.RNG.setSeed(args.seed)
    out = {}
    for objective in ("time", "length"):
        path = plan(objective, args.iterations)
        if path is None:
            print(f"RRT* ({objective} objective): no path in {args.iterations} iterations")
            out[objective] = None
            continue
        t = exact_time(path)
        out[objective] = {"path": path, "exact_time_s": t}
        label = "omnisynth optimal-time" if objective == "time" else "OMPL path-length"
        print(f"RRT* ({label} objective): {len(path)} states, exact optimal time along it {t:.3f} s")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f)
    return 0 if all(out.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
