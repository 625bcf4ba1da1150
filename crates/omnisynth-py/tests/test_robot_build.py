"""omnisynth.Robot (physical units) and omnisynth.build_table."""

import math

import numpy as np
import pytest

import omnisynth
from conftest import integrate_independent, pose_gap


def test_robot_scaling(rng):
    r = omnisynth.Robot(0.2, 0.5)
    assert (r.wheel_distance, r.rim_speed, r.time_scale) == (0.2, 0.5, pytest.approx(0.4))
    assert repr(r) == "Robot(wheel_distance=0.2, rim_speed=0.5)"
    table = omnisynth.Table.embedded()
    for g in rng.poses(10, 5.0):
        gm = (g[0] * 0.2, g[1] * 0.2, g[2])
        phys = r.solve(gm)
        model = omnisynth.solve(g)
        assert phys.time == pytest.approx(0.4 * model.time, rel=1e-9)
        assert phys.structure == model.structure and phys.robot is not None and " s," in repr(phys)
        assert max(pose_gap(phys.end_pose, gm)) < 1e-7
        assert np.allclose(phys.segments[:, :3], model.segments[:, :3])
        assert r.cost(gm) == pytest.approx(0.4 * table.cost(g), rel=1e-12)
        assert r.lower_bound(gm) == pytest.approx(0.4 * table.lower_bound(g), rel=1e-12)
        mid = phys.sample(phys.time / 2)
        mm = model.sample(model.time / 2)
        assert max(pose_gap(mid, (mm[0] * 0.2, mm[1] * 0.2, mm[2]))) < 1e-9
        many = phys.sample_many(phys.time / 10)
        assert max(pose_gap(tuple(many[-1]), gm)) < 1e-7
    goals = rng.poses(20, 1.0)
    starts = rng.poses(20, 0.5)
    times = r.solve_batch(goals, starts, times=True)
    trajs = r.solve_batch(goals, starts)
    assert [t.time for t in trajs] == times.tolist() == [r.solve(g, s).time for g, s in zip(goals, starts)]
    assert r.cost(goals, starts).tolist() == [r.cost(g, s) for g, s in zip(goals, starts)]
    assert r.lower_bound(goals, starts).tolist() == [r.lower_bound(g, s) for g, s in zip(goals, starts)]
    assert r.cost(goals, table=table).tolist() == r.cost(goals).tolist()
    assert np.allclose(r.to_model(goals), goals * [5.0, 5.0, 1.0])
    assert np.allclose(r.from_model(r.to_model(goals)), goals)
    assert r.to_model((0.2, 0.4, 1.0)) == pytest.approx((1.0, 2.0, 1.0))


@pytest.mark.parametrize(
    "l, v, what",
    [(0.0, 1.0, "wheel distance"), (-0.2, 0.5, "wheel distance"), (math.nan, 1.0, "wheel distance"),
     (math.inf, 1.0, "wheel distance"), (1.0, 0.0, "rim speed"), (1.0, -1.0, "rim speed"), (1.0, math.nan, "rim speed"),
     (1e-300, 1e300, "time scale")],
)
def test_robot_bad_parameters(l, v, what):
    with pytest.raises(ValueError, match=what):
        omnisynth.Robot(l, v)


def test_robot_bad_poses():
    r = omnisynth.Robot(0.2, 0.5)
    with pytest.raises(ValueError, match="not finite"):
        r.solve((np.nan, 0, 0))
    with pytest.raises(ValueError, match=r"^row 1: .*not finite"):
        r.cost([[0.1, 0, 0], [0, np.inf, 0]])
    tiny = omnisynth.Robot(1e-300, 1e-300)
    with pytest.raises(ValueError, match="out of range"):
        tiny.solve((1e300, 0.0, 0.0))
    with pytest.raises(ValueError, match=r"^row 0: pose .* out of range"):
        tiny.cost([[1e300, 0.0, 0.0]])
    with pytest.raises(TypeError):
        omnisynth.Robot("0.2", 0.5)


def test_build_table_cpu(tmp_path, rng):
    calls = []
    path = tmp_path / "small.omt"
    t = omnisynth.build_table(path, 1.5, 4, 6, backend="cpu", progress=lambda d, n: calls.append((d, n)))
    assert path.exists() and t.path == str(path)
    n = t.spec.node_count
    assert (t.spec.extent, t.spec.xy_cells, t.spec.theta_cells) == (1.5, 4, 6) and t.backend == "cpu"
    assert calls and calls[-1] == (n, n) and all(d <= n for d, _ in calls)
    # Each node holds the exact time (f32): the cost at a node pose is it.
    h = 1.5 / 4
    for g in [(h, 0.0, 0.0), (2 * h, h, -math.pi / 3), (0.0, 0.0, math.pi / 3)]:
        assert t.cost(g) == pytest.approx(omnisynth.solve(g).time, rel=1e-6, abs=1e-6)
    goals = rng.poses(60, 1.0)
    exact = omnisynth.solve_batch(goals, times=True)
    assert np.all(t.lower_bound(goals) <= exact + 1e-9)
    assert np.all(t.cost(goals) >= 0)


def test_build_table_inner_grid(tmp_path, rng):
    # An explicit inner grid: its nodes hold exact times, progress counts both grids.
    calls = []
    t = omnisynth.build_table(
        tmp_path / "n.omt", 2.0, 4, 6, backend="cpu", inner=(0.5, 4, 6), progress=lambda d, n: calls.append((d, n))
    )
    i = t.inner_spec
    assert (i.extent, i.xy_cells, i.theta_cells) == (0.5, 4, 6)
    assert calls[-1][0] == calls[-1][1] == t.spec.node_count + i.node_count
    assert "nodes=%d" % (t.spec.node_count + i.node_count) in repr(t)
    for g in [(0.125, 0.0, 0.0), (0.25, 0.125, math.pi / 3)]:  # inner nodes
        assert t.cost(g) == pytest.approx(omnisynth.solve(g).time, rel=1e-6, abs=1e-6)
    goals = rng.poses(60, 0.5)
    assert np.all(t.lower_bound(goals) <= omnisynth.solve_batch(goals, times=True) + 1e-9)
    # "auto" (the default) gives small grids none; "none" never; the embedded table has one.
    assert omnisynth.build_table(tmp_path / "a.omt", 2.0, 4, 6, backend="cpu", progress=False).inner_spec is None
    assert omnisynth.build_table(tmp_path / "b.omt", 2.0, 4, 6, backend="cpu", progress=False, inner="none").inner_spec is None
    e = omnisynth.Table.embedded().inner_spec
    assert (e.extent, e.xy_cells, e.theta_cells) == (0.75, 24, 48)


@pytest.mark.parametrize(
    "inner, exc, match",
    [
        ((2.0, 8, 6), ValueError, "below the main grid"),
        ((1.5, 1, 6), ValueError, "no coarser"),
        ((0.5, 0, 6), ValueError, "xy_cells"),
        ((0.5, -1, 6), ValueError, "inner xy_cells"),
        ("tiny", ValueError, "inner must be"),
        (5, TypeError, "inner must be"),
        ((0.5, 4), TypeError, "inner must be"),
    ],
)
def test_build_table_bad_inner_grid(tmp_path, inner, exc, match):
    with pytest.raises(exc, match=match):
        omnisynth.build_table(tmp_path / "x.omt", 2.0, 4, 6, backend="cpu", progress=False, inner=inner)
    assert not (tmp_path / "x.omt").exists()


def test_build_table_progress_bar_and_cancel(tmp_path, capfd):
    omnisynth.build_table(tmp_path / "a.omt", 1.0, 2, 4, backend="cpu", progress=True)
    assert "building table" in capfd.readouterr().err
    omnisynth.build_table(tmp_path / "b.omt", 1.0, 2, 4, backend="cpu", progress=False)
    assert "building table" not in capfd.readouterr().err

    def stop(done, total):
        raise KeyboardInterrupt("stop the build")

    with pytest.raises(KeyboardInterrupt, match="stop the build"):
        omnisynth.build_table(tmp_path / "c.omt", 1.0, 4, 8, backend="cpu", progress=stop)
    assert not (tmp_path / "c.omt").exists()
    with pytest.raises(TypeError, match="progress must be"):
        omnisynth.build_table(tmp_path / "d.omt", 1.0, 2, 4, backend="cpu", progress="loud")


@pytest.mark.parametrize(
    "args, match",
    [((0.0, 4, 4), "extent"), ((-1.0, 4, 4), "extent"), ((math.nan, 4, 4), "extent"), ((math.inf, 4, 4), "extent"),
     ((1.0, 0, 4), "xy_cells"), ((1.0, -3, 4), "xy_cells"), ((1.0, 70000, 4), "xy_cells"), ((1.0, 4, 0), "theta_cells"),
     ((1.0, 4, 2**40), "theta_cells"), ((100.0, 65535, 65535), "node")],
)
def test_build_table_bad_grid(tmp_path, args, match):
    with pytest.raises(ValueError, match=match):
        omnisynth.build_table(tmp_path / "x.omt", *args, backend="cpu", progress=False)


def test_build_table_bad_backend_and_path(tmp_path):
    with pytest.raises(ValueError, match="unknown backend `tpu`"):
        omnisynth.build_table(tmp_path / "x.omt", 1.0, 2, 4, backend="tpu")
    with pytest.raises(omnisynth.TableError) as e:
        omnisynth.build_table(tmp_path / "no" / "such" / "dir" / "x.omt", 1.0, 2, 4, backend="cpu")
    assert e.value.errno == 2 and isinstance(e.value, OSError)
    with pytest.raises(TypeError):
        omnisynth.build_table(tmp_path / "x.omt", 1.0, 2.5, 4)


def test_build_table_gpu_or_clear_error(tmp_path, rng):
    """With an adapter (lavapipe in CI) the GPU build matches the CPU's
    within the GPU kernels' f32 accuracy; without one "gpu" is a clear error
    and "auto" builds on the CPU."""
    cpu = omnisynth.build_table(tmp_path / "cpu.omt", 1.0, 3, 6, backend="cpu", progress=False)
    adapter = omnisynth.gpu_adapter()
    if omnisynth.GPU_SUPPORT and adapter is not None:
        gpu = omnisynth.build_table(tmp_path / "gpu.omt", 1.0, 3, 6, backend="gpu", progress=False)
        assert gpu.backend.startswith("gpu")
        goals = rng.poses(50, 0.7)
        assert np.allclose(gpu.cost(goals), cpu.cost(goals), rtol=1e-3, atol=1e-3)
        auto = omnisynth.build_table(tmp_path / "auto.omt", 1.0, 3, 6, progress=False)
        assert auto.backend.startswith("gpu")
    else:
        with pytest.raises((RuntimeError, ValueError), match="GPU|gpu"):
            omnisynth.build_table(tmp_path / "gpu.omt", 1.0, 3, 6, backend="gpu", progress=False)
        auto = omnisynth.build_table(tmp_path / "auto.omt", 1.0, 3, 6, progress=False)
        assert auto.backend == "cpu"
