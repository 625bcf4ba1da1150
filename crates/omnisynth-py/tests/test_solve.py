"""omnisynth.solve / solve_batch / Trajectory against the Rust library and
an independent integrator."""

import math
import threading
import time

import numpy as np
import pytest

import omnisynth
from conftest import FAMILIES, integrate_independent, pose_gap, rust_values


def test_oracle_times_equal_rust_and_reach_the_goal(oracle, tmp_path):
    goals = np.array([r["goal"] for r in oracle])
    rust = rust_values(np.zeros_like(goals), goals, tmp_path)
    for r, want in zip(oracle, rust):
        t = omnisynth.solve(r["goal"])
        # The very same f64s as the Rust library.
        assert t.time == want["time"], r["id"]
        assert t.family == want["family"] and t.structure == want["structure"], r["id"]
        assert t.segments.tolist() == want["segments"], r["id"]
        # Never slower than the best known time.
        assert t.time <= r["t_best"] * (1 + 1e-6) + 1e-9, r["id"]
        # Reaches the goal when integrated independently.
        dp, dth = pose_gap(integrate_independent(t.segments), r["goal"])
        assert dp < 1e-7 and dth < 1e-7, (r["id"], dp, dth)


def test_trajectory_api():
    t = omnisynth.solve((3.0, 1.0, 0.5))
    seg = t.segments
    assert seg.dtype == np.float64 and seg.ndim == 2 and seg.shape[1] == 4
    assert seg.shape[0] == len(t.structure) == t.switches + 1
    assert np.all(np.abs(seg[:, :3]) <= 1.0 + 1e-12) and np.all(seg[:, 3] > 0)
    assert math.isclose(seg[:, 3].sum(), t.time, rel_tol=1e-12)
    assert t.family in FAMILIES
    assert t.start == (0.0, 0.0, 0.0)
    assert max(pose_gap(t.end_pose, (3.0, 1.0, 0.5))) < 1e-7
    assert t.sample(0.0) == t.start
    assert t.sample(-1.0) == t.start and max(pose_gap(t.sample(t.time + 5.0), t.end_pose)) < 1e-12
    assert max(pose_gap(t.sample(t.time), t.end_pose)) < 1e-12
    # Halfway along, the pose is what integrating the first half gives.
    half, acc, cut = t.time / 2, 0.0, []
    for v1, v2, v3, d in seg:
        take = min(d, half - acc)
        if take <= 0:
            break
        cut.append((v1, v2, v3, take))
        acc += take
    assert max(pose_gap(t.sample(half), integrate_independent(cut))) < 1e-9
    many = t.sample_many(0.1)
    assert many.shape == (math.floor(t.time / 0.1) + 2, 3) or many.shape == (math.ceil(t.time / 0.1) + 1, 3)
    assert tuple(many[0]) == t.start and max(pose_gap(tuple(many[-1]), t.end_pose)) < 1e-12
    assert np.all(np.diff(np.hypot(many[:, 0], many[:, 1])) > -0.2)  # steps of at most speed 1.2 * 0.1
    r = repr(t)
    assert r.startswith("Trajectory(time=2.8672") and "family='" in r and t.structure in r
    line = t.switching_line
    assert line is None or len(line) == 2
    assert t.robot is None


def test_spin_and_start():
    t = omnisynth.solve([0.0, 0.0, 1.0])
    assert t.family == "spin" and t.time == pytest.approx(1.0, abs=1e-15) and t.switching_line is None
    start = (1.0, -2.0, 0.7)
    goal = (2.5, 0.5, -1.2)
    a = omnisynth.solve(goal, start)
    assert a.start == start
    assert max(pose_gap(a.end_pose, goal)) < 1e-7
    # The end pose integrated independently from the start.
    assert max(pose_gap(integrate_independent(a.segments, start), goal)) < 1e-7
    # Left-invariance: the same time as the relative goal from the origin.
    c, s = math.cos(start[2]), math.sin(start[2])
    dx, dy = goal[0] - start[0], goal[1] - start[1]
    rel = (c * dx + s * dy, -s * dx + c * dy, goal[2] - start[2])
    assert a.time == pytest.approx(omnisynth.solve(rel).time, rel=1e-9)
    assert omnisynth.solve(goal, start=None).start == (0.0, 0.0, 0.0)


def test_pose_kinds_agree():
    want = omnisynth.solve((3.0, 1.0, 0.5)).time
    for g in [(3.0, 1.0, 0.5), [3, 1, 0.5], np.array([3.0, 1.0, 0.5]), np.array([3.0, 1.0, 0.5], dtype=np.float32),
              np.array([[3.0, 1.0, 0.5]])[0], np.array([3.0, 9.0, 1.0, 9.0, 0.5])[::2], (np.float64(3), np.int64(1), 0.5)]:
        got = omnisynth.solve(g).time
        if isinstance(g, np.ndarray) and g.dtype == np.float32:
            assert got == pytest.approx(want, rel=1e-6)
        else:
            assert got == want, g


def test_batch_equals_scalar(rng):
    goals = rng.poses(40, 6.0)
    goals[0] = (0.0, 0.0, 2.0)  # a spin
    batch = omnisynth.solve_batch(goals)
    times = omnisynth.solve_batch(goals, times=True)
    assert isinstance(batch, list) and len(batch) == len(goals)
    assert times.shape == (len(goals),) and times.dtype == np.float64
    for g, b, tt in zip(goals, batch, times):
        s = omnisynth.solve(g)
        assert b.time == s.time == tt
        assert b.structure == s.structure and np.array_equal(b.segments, s.segments)
    # With starts: one for all, and one per goal.
    starts = rng.poses(40, 3.0)
    one = omnisynth.solve_batch(goals, starts[0], times=True)
    each = omnisynth.solve_batch(goals, starts)
    for i, g in enumerate(goals):
        assert one[i] == omnisynth.solve(g, starts[0]).time
        s = omnisynth.solve(g, starts[i])
        assert each[i].time == s.time and each[i].start == tuple(starts[i])
    # float32 and strided input.
    g32 = goals.astype(np.float32)
    assert np.array_equal(omnisynth.solve_batch(g32, times=True),
                          omnisynth.solve_batch(g32.astype(np.float64), times=True))
    wide = np.zeros((40, 7))
    wide[:, ::3] = goals
    assert np.array_equal(omnisynth.solve_batch(wide[:, ::3], times=True), times)
    assert omnisynth.solve_batch(np.zeros((0, 3))) == []
    assert omnisynth.solve_batch(np.zeros((0, 3)), times=True).shape == (0,)


def test_batch_errors_name_the_row():
    goals = np.array([[1.0, 0.0, 0.0], [2.0, 1.0, 0.0], [np.nan, 0.0, 0.0], [np.inf, 0.0, 0.0]])
    with pytest.raises(ValueError, match=r"^row 2: pose coordinate `x` is not finite"):
        omnisynth.solve_batch(goals)
    with pytest.raises(ValueError, match=r"^row 1: goal distance .* exceeds"):
        omnisynth.solve_batch([[0, 0, 0], [2e6, 0, 0]], times=True)
    with pytest.raises(ValueError, match=r"starts has 2 rows but goals has 4"):
        omnisynth.solve_batch(goals, np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"^row 0: pose coordinate `theta` is not finite"):
        omnisynth.solve_batch([[1, 0, 0]], [[0, 0, np.nan]])


@pytest.mark.parametrize(
    "bad, match",
    [
        ((np.nan, 0.0, 0.0), "pose coordinate `x` is not finite"),
        ((0.0, -np.inf, 0.0), "pose coordinate `y` is not finite"),
        ((0.0, 0.0, np.inf), "pose coordinate `theta` is not finite"),
        ((2e6, 0.0, 0.0), "exceeds the solver's limit"),
        ((1e308, 1e308, 0.0), "exceeds the solver's limit"),
    ],
)
def test_solve_value_errors(bad, match):
    with pytest.raises(ValueError, match=match):
        omnisynth.solve(bad)
    with pytest.raises(ValueError, match=match):
        omnisynth.solve((0.0, 0.0, 0.0), start=bad)


def test_shape_and_type_errors():
    for bad in [(1.0, 2.0), [1, 2, 3, 4], np.zeros(4), np.zeros((3, 2)), np.zeros((2, 3, 1)), 5.0, np.float64(1)]:
        with pytest.raises(ValueError, match="one pose .x, y, theta."):
            omnisynth.solve(bad)
    with pytest.raises(ValueError, match="not an .n, 3. array"):
        omnisynth.solve(np.zeros((2, 3)))
    for bad in ["abc", ("a", "b", "c"), None, {"x": 1}, np.array([1 + 1j, 0, 0])]:
        with pytest.raises((TypeError, ValueError)):
            omnisynth.solve(bad)
    with pytest.raises(ValueError, match=r"got shape \(5, 2\)"):
        omnisynth.solve_batch(np.zeros((5, 2)))
    with pytest.raises(TypeError, match="dtype kind 'c'"):
        omnisynth.solve_batch(np.zeros((5, 3), dtype=complex))
    with pytest.raises(TypeError):
        omnisynth.solve_batch([[1, 2, "x"]])
    with pytest.raises(TypeError):
        omnisynth.solve_batch(np.zeros((2, 3)), times="yes please")  # not a bool
    t = omnisynth.solve((1.0, 0.0, 0.0))
    for dt in [0.0, -1.0, np.nan, np.inf]:
        with pytest.raises(ValueError, match="dt must be a finite number greater than 0"):
            t.sample_many(dt)
    with pytest.raises(ValueError, match="more than"):
        t.sample_many(1e-12)
    with pytest.raises(ValueError, match="finite"):
        t.sample(np.nan)


def _main_thread_gaps(work):
    """Run `work` in a thread; return (its duration, the longest stretch the
    main thread could not run Python meanwhile)."""
    done = threading.Event()
    span = {}

    def run():
        t0 = time.perf_counter()
        work()
        span["d"] = time.perf_counter() - t0
        done.set()

    th = threading.Thread(target=run)
    last = time.perf_counter()
    gap = 0.0
    th.start()
    while not done.is_set():
        now = time.perf_counter()
        gap = max(gap, now - last)
        last = now
    th.join()
    return span["d"], gap


def test_gil_is_released_during_batches(rng):
    # Enough goals for a batch of well over 0.05 s on 2 cores (300 took
    # 0.04 s once the solver got faster).
    goals = rng.poses(1200, 8.0)
    d, gap = _main_thread_gaps(lambda: omnisynth.solve_batch(goals, times=True))
    # With the GIL held the main thread would stall for the whole batch.
    assert d > 0.05, f"batch too short to tell ({d:.3f} s)"
    assert gap < 0.5 * d, f"main thread stalled {gap:.3f} s of a {d:.3f} s batch"
    table = omnisynth.Table.embedded()
    many = np.tile(goals[:300], (10000, 1))
    d, gap = _main_thread_gaps(lambda: table.cost(many))
    assert d > 0.02, f"batch too short to tell ({d:.3f} s)"
    assert gap < 0.5 * d, f"main thread stalled {gap:.3f} s of a {d:.3f} s table batch"
