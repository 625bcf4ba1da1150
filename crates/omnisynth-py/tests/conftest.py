"""Shared helpers: the oracle goals, the Rust library's own answers, an
independent integrator and a seeded generator (SplitMix64, as the Rust tests)."""

import csv
import json
import math
import os
import pathlib
import subprocess

import numpy as np
import pytest

CRATE = pathlib.Path(__file__).resolve().parents[1]
REPO = CRATE.parents[1]
ORACLE = REPO / "tests" / "data" / "oracle_vectors.csv"
EXAMPLES = pathlib.Path(os.environ.get("OMNISYNTH_RUST_EXAMPLES", REPO / "target" / "release" / "examples"))

FAMILIES = {"spin", "roll", "shuffle", "tangent"}


class SplitMix64:
    """The seeded generator of tests/common/mod.rs."""

    MASK = (1 << 64) - 1

    def __init__(self, seed):
        self.state = seed & self.MASK

    def next_u64(self):
        self.state = (self.state + 0x9E3779B97F4A7C15) & self.MASK
        z = self.state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & self.MASK
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & self.MASK
        return z ^ (z >> 31)

    def unit(self):
        return (self.next_u64() >> 11) / float(1 << 53)

    def range(self, lo, hi):
        return lo + (hi - lo) * self.unit()

    def poses(self, n, radius):
        """n poses uniform in the square of half-side `radius`, headings in [-pi, pi)."""
        return np.array(
            [[self.range(-radius, radius), self.range(-radius, radius), self.range(-math.pi, math.pi)] for _ in range(n)]
        )


@pytest.fixture
def rng():
    return SplitMix64(0x0DD5_1A7E)


def oracle_rows():
    with open(ORACLE, newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) >= 60, f"{ORACLE} has {len(rows)} rows"
    return [
        {"id": int(r["id"]), "goal": (float(r["gx"]), float(r["gy"]), float(r["gth"])), "t_best": float(r["T_best"])}
        for r in rows
    ]


@pytest.fixture(scope="session")
def oracle():
    return oracle_rows()


def rust_values(starts, goals, tmp_path):
    """The Rust library's answers (examples/rust_values.rs) for each (start, goal)."""
    exe = EXAMPLES / "rust_values"
    if not exe.exists():
        pytest.fail(
            f"{exe} is missing: build it with `cargo build --release -p omnisynth-py --example rust_values` "
            "(or set OMNISYNTH_RUST_EXAMPLES)"
        )
    q = np.hstack([np.asarray(starts, dtype=np.float64), np.asarray(goals, dtype=np.float64)])
    path = tmp_path / "queries.f64"
    q.astype("<f8").tofile(path)
    out = subprocess.run([str(exe), str(path)], check=True, capture_output=True, text=True).stdout
    return [json.loads(line) for line in out.splitlines()]


def integrate_independent(segments, start=(0.0, 0.0, 0.0)):
    """Integrate wheel-speed segments with the world-frame kinematics of
    docs/MATH.md §1, written independently of the library (a port of
    tests/common/mod.rs): each segment is a rotation about its instantaneous
    centre, or a translation."""
    a = [0.0, 2.0 * math.pi / 3.0, 4.0 * math.pi / 3.0]
    x, y, th = start
    for v1, v2, v3, h in np.asarray(segments):
        v = (v1, v2, v3)
        omega = (v1 + v2 + v3) / 3.0
        vx = -(2.0 / 3.0) * sum(math.sin(th + a[i]) * v[i] for i in range(3))
        vy = (2.0 / 3.0) * sum(math.cos(th + a[i]) * v[i] for i in range(3))
        if abs(omega) < 1e-12:
            x += vx * h
            y += vy * h
        else:
            cx, cy = x - vy / omega, y + vx / omega
            s2, c2 = math.sin(omega * h), math.cos(omega * h)
            dx, dy = x - cx, y - cy
            x, y = cx + c2 * dx - s2 * dy, cy + s2 * dx + c2 * dy
            th += omega * h
    return x, y, th


def angle_diff(a, b):
    d = (a - b) % (2 * math.pi)
    return d - 2 * math.pi if d > math.pi else d


def pose_gap(p, q):
    """Position gap and wrapped heading gap."""
    return math.hypot(p[0] - q[0], p[1] - q[1]), abs(angle_diff(p[2], q[2]))
