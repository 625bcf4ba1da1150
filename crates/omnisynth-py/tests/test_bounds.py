"""The boundaries an independent probe found (issue 28): table outputs that
must not be replaced, a killed writer's temporary file, every table entry
point refusing alike, one name for the identity, text refused as poses, short
numbers in messages, and batches that Ctrl-C stops."""

import math
import os
import signal
import stat
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import omnisynth

SMALL = (2.0, 4, 6)


def build(path):
    return omnisynth.build_table(path, *SMALL, backend="cpu", progress=False, inner="none")


def test_build_table_refuses_what_it_must_not_replace(tmp_path):
    fifo = tmp_path / "f.omt"
    os.mkfifo(fifo)
    with pytest.raises(omnisynth.TableError, match="named pipe"):
        build(fifo)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)

    target = tmp_path / "target.omt"
    target.write_bytes(b"keep")
    link = tmp_path / "l.omt"
    link.symlink_to(target)
    with pytest.raises(omnisynth.TableError, match="symbolic link"):
        build(link)
    assert link.is_symlink() and target.read_bytes() == b"keep"

    ro = tmp_path / "ro.omt"
    ro.write_bytes(b"old")
    ro.chmod(0o444)
    with pytest.raises(omnisynth.TableError, match=r"read-only \(mode 0444\)"):
        build(ro)
    assert ro.read_bytes() == b"old" and stat.S_IMODE(os.stat(ro).st_mode) == 0o444

    kept = tmp_path / "kept.omt"
    kept.write_bytes(b"old")
    kept.chmod(0o640)
    assert build(kept).spec.node_count > 0
    assert stat.S_IMODE(os.stat(kept).st_mode) == 0o640
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.omt", "kept.omt", "l.omt", "ro.omt", "target.omt"]


def test_killed_writers_temporary_file_is_removed(tmp_path):
    child = subprocess.Popen(
        ["sh", "-c", "head -c 100000 /dev/zero > .t.omt.$$.0.tmp && echo ready && exec sleep 60"],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        text=True,
    )
    assert child.stdout.readline().strip() == "ready"
    child.kill()  # SIGKILL
    child.wait()
    stale = tmp_path / f".t.omt.{child.pid}.0.tmp"
    live = tmp_path / f".t.omt.{os.getpid()}.0.tmp"  # this live process's name for its first write
    live.write_bytes(b"")
    assert stale.exists()
    build(tmp_path / "t.omt")
    assert not stale.exists(), "the killed writer's temporary file is still there"
    assert live.exists()


# (start, goal) pairs every table entry point must refuse, each as the solver does.
REFUSED = [
    ((0.0, 0.0, 0.0), (math.nan, 0.0, 0.0)),
    ((0.0, 0.0, 0.0), (0.0, math.inf, 0.0)),
    ((0.0, 0.0, 0.0), (0.0, 0.0, -math.inf)),
    ((0.0, math.nan, 0.0), (1.0, 0.0, 0.0)),
    ((0.0, 0.0, 0.0), (2e6, 0.0, 0.0)),
    ((0.0, 0.0, 0.0), (1e6 * (1 + 2**-52), 0.0, 0.0)),
    ((0.0, 0.0, 0.0), (8e5, -8e5, 0.3)),
    ((1e6, 0.0, 0.0), (-1e6, 0.0, 0.0)),
    ((0.0, 0.0, 0.0), (1e300, 1e300, 0.0)),
]


def error_of(f):
    with pytest.raises(Exception) as e:
        f()
    return type(e.value), str(e.value)


@pytest.mark.parametrize("start, goal", REFUSED)
def test_every_table_entry_point_refuses_alike(start, goal):
    """Table.cost, lower_bound and solve, single and batch, with and without
    a start, raise what omnisynth.solve raises, word for word (a batch
    prefixes the row)."""
    t = omnisynth.Table.embedded()
    want = error_of(lambda: omnisynth.solve(goal, start=start))
    assert want[0] is ValueError
    calls = {
        "cost": lambda: t.cost(goal, start),
        "lower_bound": lambda: t.lower_bound(goal, start),
        "solve": lambda: t.solve(goal, start),
        "cost batch": lambda: t.cost(np.array([goal]), np.array([start])),
        "lower_bound batch": lambda: t.lower_bound(np.array([goal]), np.array([start])),
        "solve_batch": lambda: omnisynth.solve_batch(np.array([goal]), np.array([start])),
    }
    if start == (0.0, 0.0, 0.0):
        calls["cost from the origin"] = lambda: t.cost(goal)
        calls["lower_bound from the origin"] = lambda: t.lower_bound(goal)
        calls["lower_bound batch from the origin"] = lambda: t.lower_bound(np.array([goal, goal]))
        calls["cost batch from the origin"] = lambda: t.cost(np.array([goal, goal]))
    for name, call in calls.items():
        kind, msg = error_of(call)
        assert kind is want[0], f"{name}: {kind} {msg}"
        assert msg.removeprefix("row 0: ") == want[1], f"{name}: {msg!r} vs {want[1]!r}"
        assert len(msg) < 200, msg


def test_just_inside_the_limit_every_entry_point_answers():
    t = omnisynth.Table.embedded()
    g = (1e6, 0.0, 0.0)
    exact = omnisynth.solve(g).time
    assert t.lower_bound(g) <= exact
    assert t.cost(g) == exact
    assert t.lower_bound(np.array([g]))[0] == t.lower_bound(g)


def test_the_identity_is_a_spin():
    traj = omnisynth.solve((0.0, 0.0, 0.0))
    assert traj.family == "spin" and traj.time == 0.0 and len(traj.segments) == 0
    assert omnisynth.Table.embedded().solve((0.0, 0.0, 0.0)).family == "spin"


@pytest.mark.parametrize(
    "bad",
    [
        ("1", "2", "3"),
        ["1", 2.0, 3.0],
        (b"1", 2, 3),
        np.array(["1", "2", "3"]),
        np.array([[1, 2, 3], ["4", 5, 6]], dtype=object),
        [["1", "2", "3"], ["4", "5", "6"]],
        "1 2 3",
    ],
)
def test_text_is_not_a_pose(bad):
    t = omnisynth.Table.embedded()
    for call in [
        lambda: omnisynth.solve(bad),
        lambda: omnisynth.solve((1.0, 0.0, 0.0), start=bad),
        lambda: omnisynth.solve_batch(bad),
        lambda: t.cost(bad),
        lambda: t.lower_bound(bad),
        lambda: omnisynth.Robot(0.2, 1.0).solve(bad),
    ]:
        with pytest.raises(TypeError, match="must be numbers, not text"):
            call()


def test_numbers_that_are_not_text_still_convert():
    from decimal import Decimal
    from fractions import Fraction

    want = omnisynth.solve((1.0, 0.5, 0.25)).time
    for ok in [(Decimal(1), Fraction(1, 2), 0.25), np.array([1, 0.5, 0.25], dtype=object), [True * 1.0, 0.5, 0.25]]:
        assert omnisynth.solve(ok).time == want


def test_messages_keep_numbers_short():
    for call, word in [
        (lambda: omnisynth.solve((1e300, 0.0, 0.0)), "goal distance 1e300 exceeds the solver's limit of 1000000"),
        (lambda: omnisynth.solve((1000000.0001, 0.0, 0.0)), "goal distance 1000000.0001 exceeds"),
        (lambda: omnisynth.Robot(1e300, 1e-300), "1e300 / 1e-300"),
        (lambda: omnisynth.Robot(-1e300, 1.0), "got -1e300"),
        (lambda: omnisynth.Robot(1e-300, 1.0).solve((1e300, 0.0, 0.0)), "1e-300 m"),
    ]:
        kind, msg = error_of(call)
        assert word in msg, msg
        assert len(msg) < 200, msg


INTERRUPTED = textwrap.dedent(
    """
    import sys, time
    import numpy as np
    import omnisynth

    def goals(n):
        rng = np.random.default_rng(28)
        r = rng.uniform(13.0, 40.0, n)  # outside the embedded table: exact solves
        a = rng.uniform(-np.pi, np.pi, n)
        return np.column_stack([r * np.cos(a), r * np.sin(a), rng.uniform(-np.pi, np.pi, n)])

    t = omnisynth.Table.embedded()
    calls = {
        "solve_batch": lambda g: omnisynth.solve_batch(g, times=True),
        "solve_batch trajectories": lambda g: omnisynth.solve_batch(g),
        "Table.cost": lambda g: t.cost(g),
    }
    call = calls[sys.argv[1]]
    probe = goals(64)
    t0 = time.monotonic()
    call(probe)
    per_row = (time.monotonic() - t0) / len(probe)
    g = goals(max(1000, int(6.0 / per_row)))  # about six seconds of work
    print("ready", flush=True)
    t0 = time.monotonic()
    try:
        call(g)
        print("finished", time.monotonic() - t0, flush=True)
    except KeyboardInterrupt:
        print("interrupted", time.monotonic(), time.monotonic() - t0, flush=True)
    """
)


@pytest.mark.parametrize("call", ["solve_batch", "solve_batch trajectories", "Table.cost"])
def test_long_batches_stop_within_a_tenth_of_a_second_of_sigint(call):
    child = subprocess.Popen(
        [sys.executable, "-c", INTERRUPTED, call], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        assert child.stdout.readline().strip() == "ready", child.stderr.read()
        time.sleep(0.5)
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=60)
    finally:
        child.kill()
    words = out.split()
    assert words[:1] == ["interrupted"], f"{out} {err}"
    latency = float(words[1]) - sent
    print(f"{call}: KeyboardInterrupt {latency * 1000:.1f} ms after SIGINT (0.5 s into the batch)")
    assert 0 <= latency < 0.1, f"{call}: KeyboardInterrupt {latency:.3f} s after SIGINT"
