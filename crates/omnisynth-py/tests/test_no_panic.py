"""Hostile inputs from Python: every call either answers or raises an
ordinary exception; no Rust panic reaches Python (pyo3's PanicException
derives from BaseException, so `except Exception` would not catch it)."""

import math

import numpy as np
import pytest

import omnisynth
from conftest import SplitMix64

EXTREMES = [0.0, -0.0, 5e-324, -5e-324, 1e-300, 1e-12, 1.0, math.pi, -math.pi, 2 * math.pi, 1e6, 1e6 + 1, -1e6, 1e15,
            1e300, -1e300, 1.7976931348623157e308, -1.7976931348623157e308, math.nan, math.inf, -math.inf]

ALLOWED = (ValueError, TypeError, OverflowError, omnisynth.TableError)


def _call(fn, *args, **kw):
    try:
        out = fn(*args, **kw)
    except ALLOWED:
        return None
    except BaseException as e:  # a PanicException (or anything else) fails the test
        pytest.fail(f"{fn.__name__}{args!r} raised {type(e).__module__}.{type(e).__name__}: {e}")
    return out


def test_extreme_scalars():
    rng = SplitMix64(7)
    table = omnisynth.Table.embedded()
    robot = omnisynth.Robot(0.2, 0.5)
    pick = lambda: EXTREMES[rng.next_u64() % len(EXTREMES)]
    for _ in range(400):
        g = (pick(), pick(), pick())
        s = (pick(), pick(), pick()) if rng.unit() < 0.5 else None
        for fn in (table.cost, table.lower_bound, robot.cost, robot.lower_bound):
            v = _call(fn, g, s)
            assert v is None or not math.isnan(v), (fn, g, s)
        for fn in (table.family_at, table.covers, omnisynth.first_order_time):
            _call(fn, g) if fn is omnisynth.first_order_time else _call(fn, g, s)
        # Exact solves only of goals refused before any search (cheap).
        if not all(map(math.isfinite, g)) or math.hypot(g[0], g[1]) > 1e6:
            assert _call(omnisynth.solve, g) is None


def test_extreme_batches():
    rng = SplitMix64(11)
    table = omnisynth.Table.embedded()
    for _ in range(30):
        n = int(rng.next_u64() % 9000)
        a = rng.poses(n, 11.0) if n < 200 else np.tile(rng.poses(50, 11.0), (n // 50 + 1, 1))[:n]
        for _ in range(int(rng.next_u64() % 4)):
            if n:
                a[int(rng.next_u64() % n), int(rng.next_u64() % 3)] = EXTREMES[rng.next_u64() % len(EXTREMES)]
        for fn in (table.cost, table.lower_bound):
            out = _call(fn, a)
            assert out is None or (out.shape == (n,) and not np.isnan(out).any())
            with np.errstate(over="ignore"):
                _call(fn, a.astype(np.float32))
            _call(fn, a[::-1], a[0] if n else None)


def test_odd_objects():
    table = omnisynth.Table.embedded()
    odd = [None, "", "abc", b"\x00\x01\x02", [], [[]], [1, 2], [1, [2], 3], {1, 2, 3}, {"x": 1}, object(), 10**400,
           [10**400, 0, 0], (1j, 0, 0), np.zeros((0,)), np.zeros((3, 0)), np.zeros((0, 3, 3)), np.array([None] * 3),
           np.array(["1", "2", "3"]), np.zeros(3, dtype=[("a", "f8")]), np.ma.masked_array([1.0, 2.0, 3.0]),
           np.zeros((2, 3), dtype=np.float16), np.zeros((2, 3), dtype=np.uint64), np.zeros((2, 3), dtype=bool),
           np.zeros((2, 3), dtype=object), np.zeros((2, 3), dtype=np.longdouble), float("nan")]
    for o in odd:
        for fn in (table.cost, table.lower_bound, table.solve, table.family_at, omnisynth.solve,
                   omnisynth.solve_batch, omnisynth.first_order_time):
            _call(fn, o)
        _call(table.cost, (1.0, 0.0, 0.0), o)
        _call(omnisynth.solve_batch, np.zeros((2, 3)), o)
    t = omnisynth.solve((1.0, 2.0, 3.0))
    for v in [None, "x", math.nan, math.inf, -math.inf, -1.0, 0.0, 5e-324, 1e300, 10**400]:
        _call(t.sample, v)
        _call(t.sample_many, v)
    for args in [(None, 1.0), (1.0, None), ("a", 1.0), (1e-320, 1e-320), (1e308, 1e-308)]:
        _call(omnisynth.Robot, *args)
    for args in [("", 1.0, 2, 2), (b"\x00", 1.0, 2, 2), (None, 1.0, 2, 2)]:
        _call(omnisynth.build_table, *args, backend="cpu", progress=False)
    for p in [None, 5, "", "\x00", b"\xff"]:
        _call(omnisynth.Table.load, p)
