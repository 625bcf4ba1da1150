"""omnisynth.compare (issue 24): every layout's time on every pair is its
exact solve (solve_batch with layout=, bit for bit), the summary follows
from the times, the sampler is seeded, and bad arguments raise ValueError."""

import numpy as np
import pytest

import omnisynth


def test_compare_times_are_exact_solves():
    rng = np.random.default_rng(24)
    goals = np.column_stack([rng.uniform(-3, 3, 40), rng.uniform(-3, 3, 40), rng.uniform(-np.pi, np.pi, 40)])
    starts = np.column_stack([rng.uniform(-1, 1, 40), rng.uniform(-1, 1, 40), rng.uniform(-np.pi, np.pi, 40)])
    layouts = [omnisynth.Layout.kiwi(), omnisynth.Layout.xdrive()]
    r = omnisynth.compare(layouts, goals, starts)
    assert r["names"] == ["kiwi", "xdrive"]
    assert r["times"].shape == (2, 40) and r["times"].dtype == np.float64
    for k, layout in enumerate(layouts):
        direct = omnisynth.solve_batch(goals, starts, times=True, layout=layout)
        np.testing.assert_array_equal(r["times"][k], direct)
    np.testing.assert_allclose(r["mean"], r["times"].mean(axis=1), rtol=1e-12)
    np.testing.assert_allclose(r["median"], np.median(r["times"], axis=1), rtol=1e-12)
    np.testing.assert_allclose(r["p95"], np.percentile(r["times"], 95, axis=1), rtol=1e-12)
    np.testing.assert_array_equal(r["max"], r["times"].max(axis=1))
    best = r["times"].argmin(axis=0)
    np.testing.assert_allclose(r["fastest"], np.bincount(best, minlength=2) / 40, atol=1e-12)
    assert r["certified"].tolist() == [40, 40]


def test_footprint_normalisation_scales_mecanum():
    # Mecanum (0.5, 0.4) at footprint radius 1 is mecanum (0.5 s, 0.4 s), s = 1/|(0.5, 0.4)|.
    s = 1 / np.hypot(0.5, 0.4)
    goals = np.array([[1.0, 0.5, 0.3], [-2.0, 1.0, 2.5]])
    r = omnisynth.compare([omnisynth.Layout.mecanum(0.5, 0.4)], goals)
    direct = omnisynth.solve_batch(goals, times=True, layout=omnisynth.Layout.mecanum(0.5 * s, 0.4 * s))
    np.testing.assert_array_equal(r["times"][0], direct)
    plain = omnisynth.compare([omnisynth.Layout.mecanum(0.5, 0.4)], goals, normalise="as-given")
    np.testing.assert_array_equal(
        plain["times"][0], omnisynth.solve_batch(goals, times=True, layout=omnisynth.Layout.mecanum(0.5, 0.4))
    )


def test_sampler_is_seeded_and_arguments_are_checked():
    layouts = [omnisynth.Layout.xdrive()]
    a = omnisynth.compare(layouts, samples=50, seed=7)
    b = omnisynth.compare(layouts, samples=50, seed=7)
    c = omnisynth.compare(layouts, samples=50, seed=8)
    np.testing.assert_array_equal(a["times"], b["times"])
    assert not np.array_equal(a["times"], c["times"])
    assert a["times"].shape == (1, 50)
    with pytest.raises(ValueError, match="normalise"):
        omnisynth.compare(layouts, normalise="fastest")
    with pytest.raises(ValueError, match="radius"):
        omnisynth.compare(layouts, radius=-1.0)
    with pytest.raises(ValueError, match="at least one layout"):
        omnisynth.compare([])
    with pytest.raises(ValueError):
        omnisynth.compare(layouts, np.array([[np.nan, 0.0, 0.0]]))
