"""omnisynth.Layout and the layout= argument (issue 23): other wheel layouts
reach their goals (integrated independently from the twists), match or beat
the layouts' reference goals, are certified, keep the kiwi bit for bit, and
refuse bad layouts with ValueError."""

import csv
import math
import pathlib

import numpy as np
import pytest

import omnisynth

REFS = pathlib.Path(__file__).resolve().parents[3] / "tests" / "data" / "layouts"

LAYOUTS = {
    "xdrive": lambda: omnisynth.Layout.xdrive(),
    "mecanum": lambda: omnisynth.Layout.mecanum(0.5, 0.4),
    "omni_60_135_225_300": lambda: omnisynth.Layout.omni([60, 135, 225, 300]),
}


def integrate_twists(twists):
    """The end pose of (ux, uy, omega, duration) rows from the origin, written
    here: the world velocity turns at omega along each segment."""
    x = y = th = 0.0
    for ux, uy, w, h in twists:
        vx, vy = math.cos(th) * ux - math.sin(th) * uy, math.sin(th) * ux + math.cos(th) * uy
        a = w * h
        if abs(a) < 1e-6:
            f, g = 1 - a * a / 6, a / 2
        else:
            f, g = math.sin(a) / a, 2 * math.sin(a / 2) ** 2 / a
        x += h * (f * vx - g * vy)
        y += h * (f * vy + g * vx)
        th += a
    return x, y, th


def gap(end, goal):
    dth = math.remainder(end[2] - goal[2], 2 * math.pi)
    return max(math.hypot(end[0] - goal[0], end[1] - goal[1]), abs(dth))


def refs(name):
    with open(REFS / f"{name}.csv") as f:
        return [r for r in csv.DictReader(f)]


@pytest.mark.parametrize("name", sorted(LAYOUTS))
def test_reference_goals_are_matched_reached_and_certified(name):
    layout = LAYOUTS[name]()
    rows = refs(name)
    assert rows
    for r in rows:
        goal = (float(r["gx"]), float(r["gy"]), float(r["gth"]))
        t = omnisynth.solve(goal, layout=layout)
        assert t.time <= float(r["T_ref"]) * (1 + 1e-6), r["id"]
        assert gap(integrate_twists(t.twists), goal) < 1e-7, r["id"]
        assert t.certificate_gap() < 1e-6, r["id"]
        # Every wheel's speed, within its bound, then the duration.
        seg = t.segments
        assert seg.shape == (len(t.twists), layout.wheels + 1)
        assert np.all(np.abs(seg[:, :-1]) <= 1 + 1e-12)
        np.testing.assert_array_equal(seg[:, -1], t.twists[:, 3])
        assert t.layout is not None and t.layout.wheels == layout.wheels


def test_batch_equals_single_solves_with_starts():
    layout = omnisynth.Layout.omni([60, 135, 225, 300])
    rng = np.random.default_rng(23)
    goals = rng.uniform(-2, 2, size=(12, 3))
    starts = rng.uniform(-1, 1, size=(12, 3))
    times = omnisynth.solve_batch(goals, starts, times=True, layout=layout)
    trajs = omnisynth.solve_batch(goals, starts, layout=layout)
    for g, s, t, tr in zip(goals, starts, times, trajs):
        one = omnisynth.solve(g, s, layout=layout)
        assert one.time == t == tr.time
        assert tr.start == tuple(s)


def test_the_kiwi_layout_is_the_default_bit_for_bit():
    kiwi = omnisynth.Layout.kiwi()
    assert kiwi.is_kiwi and kiwi.wheels == 3
    assert omnisynth.Layout.omni([0, 120, 240]).is_kiwi
    for goal in [(1.0, 0.5, 0.3), (-2.0, 1.0, 3.0), (1e-6, 0.0, 1e-6)]:
        a, b = omnisynth.solve(goal), omnisynth.solve(goal, layout=kiwi)
        assert a.time == b.time and a.structure == b.structure
        assert a.segments.tolist() == b.segments.tolist()
        assert b.layout is None


def test_constructors_and_accessors():
    x = omnisynth.Layout.xdrive()
    assert x.wheels == 4 and not x.is_kiwi
    s = math.sqrt(0.5)
    assert np.allclose(x.matrix, [(-s, s, 1), (-s, -s, 1), (s, -s, 1), (s, s, 1)])
    assert math.isclose(x.max_spin, 1.0) and math.isclose(x.max_speed, math.sqrt(2))
    assert len(x.vertices) == 6
    m = omnisynth.Layout.mecanum(0.5, 0.4)
    assert m.matrix[0] == (1.0, -1.0, -0.9)
    r = omnisynth.Layout.rows(m.matrix)
    assert r.matrix == m.matrix
    # Lists and an (n, 3) array are rows too.
    assert omnisynth.Layout.rows([list(row) for row in m.matrix]).matrix == m.matrix
    assert omnisynth.Layout.rows(np.array(m.matrix)).matrix == m.matrix
    assert omnisynth.solve((1, 2, 3), layout=r).time == omnisynth.solve((1, 2, 3), layout=m).time
    assert "mecanum" in repr(m) and "xdrive" in repr(x)


@pytest.mark.parametrize(
    "make",
    [
        lambda: omnisynth.Layout.mecanum(-1.0, 0.0),
        lambda: omnisynth.Layout.mecanum(math.nan, 0.4),
        lambda: omnisynth.Layout.omni([0.0, 180.0]),
        lambda: omnisynth.Layout.omni([0.0, 90.0, math.inf]),
        lambda: omnisynth.Layout.omni([float(k) for k in range(17)]),
        lambda: omnisynth.Layout.rows([(1, 0, 0), (2, 0, 0), (0, 1, 0)]),
        lambda: omnisynth.Layout.rows([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]),
        lambda: omnisynth.Layout.rows([]),
    ],
)
def test_bad_layouts_raise_value_error(make):
    with pytest.raises(ValueError):
        make()


def test_bad_layout_arguments_raise_type_or_value_errors():
    with pytest.raises(TypeError):
        omnisynth.solve((1, 0, 0), layout="xdrive")
    with pytest.raises(ValueError, match="length 3"):
        omnisynth.Layout.rows([(1, 0)])
    with pytest.raises(ValueError):
        omnisynth.solve((math.nan, 0, 0), layout=omnisynth.Layout.xdrive())
    with pytest.raises(ValueError, match="row 1"):
        omnisynth.solve_batch([[1, 0, 0], [2e6, 0, 0]], layout=omnisynth.Layout.xdrive())


def test_robot_solves_any_layout_in_metres_and_seconds():
    """Robot.solve(layout=...) is the model solve scaled by L and L/V, ends on
    its goal in metres, and certifies; Robot.layout rebuilds the presets'
    rows from wheels given in metres; bad wheels raise ValueError."""
    L, V = 0.3, 1.5
    robot = omnisynth.Robot(L, V)
    rng = np.random.default_rng(23)
    for name, make in LAYOUTS.items():
        layout = make()
        for _ in range(8):
            r, b, th = rng.uniform(0.01, 3.0), rng.uniform(-math.pi, math.pi), rng.uniform(-3, 3)
            goal = (r * math.cos(b), r * math.sin(b), th)
            model = omnisynth.solve(goal, layout=layout)
            phys = robot.solve((goal[0] * L, goal[1] * L, th), layout=layout)
            assert phys.layout is not None, name
            assert abs(phys.time - L / V * model.time) <= 1e-12 * phys.time, (name, goal)
            end = phys.sample(phys.time)
            assert math.hypot(end[0] - goal[0] * L, end[1] - goal[1] * L) < 1e-8, (name, goal, end)
            assert phys.certificate_gap() < 1e-6, (name, goal)
            assert phys.segments.shape[1] == layout.wheels + 1
    kiwi = robot.solve((0.2, 0.1, 1.0), layout=omnisynth.Layout.kiwi())
    assert kiwi.time == robot.solve((0.2, 0.1, 1.0)).time

    def omni(degrees):
        return [
            (L * math.cos(math.radians(d)), L * math.sin(math.radians(d)), math.radians(d) + math.pi / 2, 0.0)
            for d in degrees
        ]

    for wheels, want in [
        (omni([0, 120, 240]), omnisynth.Layout.kiwi()),
        (omni([45, 135, 225, 315]), omnisynth.Layout.xdrive()),
        (
            [(0.15, 0.12, 0.0, -math.pi / 4), (0.15, -0.12, 0.0, math.pi / 4),
             (-0.15, 0.12, 0.0, math.pi / 4), (-0.15, -0.12, 0.0, -math.pi / 4)],
            omnisynth.Layout.mecanum(0.15 / L, 0.12 / L),
        ),
    ]:
        got = np.array(robot.layout(wheels).matrix)
        assert np.allclose(got, np.array(want.matrix), atol=1e-12, rtol=0), (got, want.matrix)
    with pytest.raises(ValueError, match="wheel 2"):
        robot.layout([(0.3, 0, 1, 0), (0.3, 0, 1), (0.3, 0, 2, 0)])
    with pytest.raises(ValueError, match="parallel"):
        robot.layout([(0.3, 0, 1, 0), (0.3, 0, 1, math.pi / 2), (0.3, 0, 2, 0)])
    with pytest.raises(ValueError, match="finite"):
        robot.layout([(0.3, 0, 1, 0), (float("nan"), 0, 1, 0), (0.3, 0, 2, 0)])
