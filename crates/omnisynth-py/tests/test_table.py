"""omnisynth.Table: values equal the Rust library's, batch equals scalar,
dtypes, strides, shapes and every error path."""

import math
import shutil

import numpy as np
import pytest

import omnisynth
from conftest import rust_values


@pytest.fixture(scope="module")
def table():
    return omnisynth.Table.embedded()


def test_embedded_table_properties(table):
    assert table.extent == 12.0
    spec = table.spec
    assert isinstance(spec, omnisynth.GridSpec)
    assert (spec.extent, spec.xy_cells, spec.theta_cells, spec.node_count) == (12.0, 96, 48, 400416)
    assert spec.cell_size == pytest.approx(12.0 / 96) and spec.heading_step == pytest.approx(2 * math.pi / 48)
    assert spec == omnisynth.Table.embedded().spec
    assert table.path is None and "embedded" in repr(table) and "GridSpec(extent=12" in repr(spec)
    assert isinstance(table.backend, str) and table.backend


def test_values_equal_rust_on_oracle_goals(table, oracle, rng, tmp_path):
    goals = np.array([r["goal"] for r in oracle])
    # From the origin, and from random starts.
    for starts in [np.zeros_like(goals), rng.poses(len(goals), 4.0)]:
        rust = rust_values(starts, goals, tmp_path)
        origin = not starts.any()
        for i, (g, want) in enumerate(zip(goals, rust)):
            s = None if origin else starts[i]
            c, lb = table.cost(g, s), table.lower_bound(g, s)
            if origin:
                # From the origin the Python call skips the start transform
                # (as Table::cost_slice does); the library's wraps the heading.
                assert c == pytest.approx(want["cost"], rel=1e-12, abs=1e-12)
                assert lb == pytest.approx(want["lower_bound"], rel=1e-12, abs=1e-12)
            else:
                assert c == want["cost"] and lb == want["lower_bound"], i
            ts = table.solve(g, s)
            assert ts.time == pytest.approx(want["table_time"], rel=1e-12)
            exact = omnisynth.solve(g, s).time
            assert lb <= exact + 1e-9
            assert ts.time == pytest.approx(exact, rel=1e-6)


def test_cost_is_close_and_bound_admissible(table, rng):
    goals = rng.poses(200, 7.0)
    exact = omnisynth.solve_batch(goals, times=True)
    cost = table.cost(goals)
    lb = table.lower_bound(goals)
    assert np.all(lb <= exact + 1e-9)
    assert np.all(np.abs(cost - exact) <= 0.05 * exact + 0.05)
    # Outside the extent the cost is the exact time.
    far = np.array([[20.0, 3.0, 1.0], [-15.0, -9.0, -2.0]])
    assert not table.covers(far[0]) and table.covers((1.0, 1.0, 0.0))
    assert np.array_equal(table.cost(far), omnisynth.solve_batch(far, times=True))
    assert table.cost(far[1]) == omnisynth.solve(far[1]).time
    assert table.family_at(far[0]) is None
    assert table.family_at((0.0, 0.0, 1.0)) == "spin"
    assert table.family_at((5.0, 0.0, 0.0)) in {"roll", "shuffle", "tangent"}


def test_batch_equals_scalar(table, rng):
    goals = rng.poses(300, 9.0)
    goals[:5] = [[0, 0, 0], [0, 0, 3.5], [11.9, 0, 0], [13, 1, 0], [1e-9, 0, -3.2]]
    starts = rng.poses(300, 3.0)
    for fn in (table.cost, table.lower_bound):
        b = fn(goals)
        assert b.shape == (300,) and b.dtype == np.float64
        assert b.tolist() == [fn(g) for g in goals]
        b = fn(goals, starts)
        assert b.tolist() == [fn(g, s) for g, s in zip(goals, starts)]
        b = fn(goals, starts[7])
        assert b.tolist() == [fn(g, starts[7]) for g in goals]
        # A batch of starts for one goal.
        b = fn(goals[3], starts)
        assert b.tolist() == [fn(goals[3], s) for s in starts]


def test_large_batch_equals_scalar_in_chunks(table, rng):
    """Past the serial limit and the chunk size, in place and copied."""
    goals = rng.poses(20_000, 13.0)
    goals[:, :2] *= 0.9
    b = table.cost(goals)
    idx = list(range(0, 20_000, 97)) + [4095, 4096, 4097, 8191, 8192, 19_999]
    assert all(b[i] == table.cost(goals[i]) for i in idx)
    assert np.array_equal(table.cost(np.asfortranarray(goals)), b)
    assert np.array_equal(table.lower_bound(np.asfortranarray(goals)), table.lower_bound(goals))


def test_float32_and_strides(table, rng):
    goals = rng.poses(500, 8.0)
    want = table.cost(goals)
    g32 = goals.astype(np.float32)
    assert np.array_equal(table.cost(g32), table.cost(g32.astype(np.float64)))
    assert table.cost(g32[3]) == table.cost(g32[3].astype(np.float64))
    # Non-contiguous views of the same numbers.
    assert np.array_equal(table.cost(np.asfortranarray(goals)), want)
    assert np.array_equal(table.cost(goals[::-1]), want[::-1])
    assert np.array_equal(table.cost(goals[::3]), want[::3])
    assert np.array_equal(table.cost(np.ascontiguousarray(goals.T).T), want)
    wide = np.zeros((500, 6))
    wide[:, 1::2] = goals
    assert np.array_equal(table.cost(wide[:, 1::2]), want)
    assert np.array_equal(table.lower_bound(wide[:, 1::2]), table.lower_bound(goals))
    # Other dtypes and plain lists are converted to float64.
    ints = np.array([[3, 1, 0], [-2, 4, 1]])
    assert np.array_equal(table.cost(ints), table.cost(ints.astype(np.float64)))
    assert np.array_equal(table.cost(ints.tolist()), table.cost(ints.astype(np.float64)))
    big_endian = goals.astype(">f8")
    assert np.array_equal(table.cost(big_endian), want)
    # Read-only arrays are fine.
    ro = goals.copy()
    ro.setflags(write=False)
    assert np.array_equal(table.cost(ro), want)


def test_shapes(table):
    assert isinstance(table.cost((3.0, 1.0, 0.5)), float)
    assert isinstance(table.cost(np.array([3.0, 1.0, 0.5])), float)
    one = table.cost(np.array([[3.0, 1.0, 0.5]]))
    assert isinstance(one, np.ndarray) and one.shape == (1,)
    assert one[0] == table.cost((3.0, 1.0, 0.5))
    empty = table.cost(np.zeros((0, 3)))
    assert empty.shape == (0,) and empty.dtype == np.float64
    for bad, shape in [((1.0, 2.0), r"\(2,\)"), (np.zeros((4, 2)), r"\(4, 2\)"), (np.zeros((2, 3, 1)), r"\(2, 3, 1\)"),
                       (np.zeros(()), r"\(\)"), (np.zeros((3, 4)), r"\(3, 4\)"), (7.0, r"\(\)")]:
        for fn in (table.cost, table.lower_bound):
            with pytest.raises(ValueError, match=r"goals must be one pose \(x, y, theta\) or an \(n, 3\) array; got shape " + shape):
                fn(bad)
    with pytest.raises(ValueError, match=r"starts must be one pose"):
        table.cost((1, 2, 3), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="starts has 3 rows but goals has 2"):
        table.cost(np.zeros((2, 3)), np.zeros((3, 3)))
    with pytest.raises(ValueError, match="not an .n, 3. array"):
        table.solve(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="not an .n, 3. array"):
        table.family_at(np.zeros((2, 3)))
    with pytest.raises(TypeError, match="dtype kind 'c'"):
        table.cost(np.zeros((2, 3), dtype=complex))
    with pytest.raises(TypeError, match="dtype kind 'U'|numbers"):
        table.cost(np.array([["a", "b", "c"]]))
    with pytest.raises(TypeError):
        table.cost([[1, 2, 3], [4, 5]])  # ragged


@pytest.mark.parametrize("row", [0, 1, 4999])
@pytest.mark.parametrize("value, coord", [(np.nan, 0), (np.inf, 1), (-np.inf, 2)])
def test_bad_rows_are_named(table, row, value, coord):
    goals = np.ones((5000, 3))
    goals[row, coord] = value
    name = "xyz"[coord] if coord < 2 else "theta"
    name = {0: "x", 1: "y", 2: "theta"}[coord]
    for fn in (table.cost, table.lower_bound):
        with pytest.raises(ValueError, match=rf"^row {row}: pose coordinate `{name}` is not finite"):
            fn(goals)
        with pytest.raises(ValueError, match=rf"^row {row}: pose coordinate `{name}` is not finite"):
            fn(np.ones((5000, 3)), goals)
        with pytest.raises(ValueError, match=rf"^pose coordinate `{name}` is not finite"):
            fn(goals[row])
    # The first bad row is the one named.
    goals[row + 1:, 0] = np.nan
    with pytest.raises(ValueError, match=rf"^row {row}: "):
        table.cost(goals)


def test_out_of_range_goals(table):
    with pytest.raises(ValueError, match="exceeds the solver's limit"):
        table.cost((2e6, 0.0, 0.0))
    with pytest.raises(ValueError, match=r"^row 2: goal distance .* exceeds"):
        table.cost([[1, 0, 0], [20, 0, 0], [3e6, 1, 0], [np.nan, 0, 0]])
    with pytest.raises(ValueError, match="exceeds"):
        table.solve((5e6, 0.0, 0.0))
    # The lower bound refuses what cost refuses (issue 28), and far out
    # within the limit it is the global bound (3/4)|p|.
    with pytest.raises(ValueError, match="exceeds the solver's limit"):
        table.lower_bound((2e6, 0.0, 0.0))
    with pytest.raises(ValueError, match=r"^row 1: goal distance .* exceeds"):
        table.lower_bound([[1, 0, 0], [3e6, 1, 0]])
    assert table.lower_bound((5e5, 0.0, 0.0)) == pytest.approx(3.75e5)
    for fn in (table.solve, table.family_at, table.covers):
        with pytest.raises(ValueError, match="not finite"):
            fn((np.nan, 0.0, 0.0))
        with pytest.raises(ValueError, match="not finite"):
            fn((0.0, 0.0, 0.0), (0.0, np.inf, 0.0))


def test_table_errors(tmp_path):
    missing = tmp_path / "missing.omt"
    with pytest.raises(omnisynth.TableError) as e:
        omnisynth.Table.load(missing)
    assert isinstance(e.value, OSError) and e.value.errno == 2 and e.value.filename == str(missing)
    assert "No such file or directory" in str(e.value)
    with pytest.raises(omnisynth.TableError):
        omnisynth.Table.load(str(tmp_path))  # a directory
    with pytest.raises(TypeError):
        omnisynth.Table.load(42)
    small = tmp_path / "small.omt"
    omnisynth.build_table(small, 1.0, 3, 4, backend="cpu", progress=False)
    data = small.read_bytes()
    cases = {
        "garbage.omt": (b"not a table at all, just bytes" * 10, "bad magic"),
        "empty.omt": (b"", "truncated|bad magic|empty"),
        "truncated.omt": (data[: len(data) - 20], "truncat|length|size"),
        "checksum.omt": (data[:-1] + bytes([data[-1] ^ 0xFF]), "checksum"),
        "header.omt": (data[:40] + bytes([data[40] ^ 0xFF]) + data[41:], "checksum"),
    }
    for name, (content, why) in cases.items():
        p = tmp_path / name
        p.write_bytes(content)
        with pytest.raises(omnisynth.TableError, match=why) as e:
            omnisynth.Table.load(p)
        assert str(p) in str(e.value) and isinstance(e.value, OSError)
    v = bytearray(data)
    v[8:12] = (99).to_bytes(4, "little")
    p = tmp_path / "version.omt"
    p.write_bytes(bytes(v))
    with pytest.raises(omnisynth.TableError, match="format version 99 not supported"):
        omnisynth.Table.load(p)
    # The good file still loads after all that.
    assert omnisynth.Table.load(small).spec.xy_cells == 3


def test_loaded_table_equals_embedded_copy(tmp_path, rng):
    # A file copy of a built table answers exactly like the table returned by the build.
    p = tmp_path / "t.omt"
    built = omnisynth.build_table(p, 2.0, 6, 8, backend="cpu", progress=False)
    q = tmp_path / "copy.omt"
    shutil.copy(p, q)
    loaded = omnisynth.Table.load(q)
    assert loaded.path == str(q) and str(q) in repr(loaded)
    goals = rng.poses(100, 1.4)
    assert np.array_equal(loaded.cost(goals), built.cost(goals))
    assert loaded.backend == "cpu"
