"""Python against Rust, in one run: table.cost on 10^6 goals, the scalar
table.cost call, and solve_batch of 1,000 goals.

Usage: python bench.py [--repeats N] [--rounds R] [--json OUT]

The Rust figures are the library calls the Python API wraps (Table::cost_slice,
Table::cost, omnisynth::solve over a rayon par_iter), timed in Rust inside this
same process on the very same goals (the private hooks
omnisynth._omnisynth._bench_*); Rust and Python rounds alternate. Medians are
printed; the machine is whatever runs this (say which when quoting).
"""

import argparse
import json
import os
import statistics
import sys
import time
import timeit

import numpy as np

import omnisynth
from omnisynth import _omnisynth

#: Goals in the table lookups (the issue's figure).
LOOKUP_GOALS = 1_000_000
#: Goals in the exact batch.
SOLVE_GOALS = 1_000
#: Radius the lookup goals are drawn in (inside the embedded table's extent 12).
LOOKUP_RADIUS = 11.5
#: Radius of the exact-solve goals.
SOLVE_RADIUS = 6.0
#: Calls per timing of the scalar lookup.
SCALAR_CALLS = 200_000


def goals(rng, n, radius):
    """n goals uniform in the disc of `radius`, headings uniform."""
    r = radius * np.sqrt(rng.uniform(0.0, 1.0, n))
    a = rng.uniform(-np.pi, np.pi, n)
    th = rng.uniform(-np.pi, np.pi, n)
    return np.ascontiguousarray(np.column_stack([r * np.cos(a), r * np.sin(a), th]))


def python_side(table, lookup, solve, repeats):
    out = {}
    table.cost(lookup)
    secs = []
    for _ in range(repeats):
        t = time.perf_counter()
        table.cost(lookup)
        secs.append(time.perf_counter() - t)
    out["cost_slice"] = secs
    few = [tuple(map(float, g)) for g in lookup[:1000]]
    timer = timeit.Timer("for g in few: cost(g)", globals={"few": few, "cost": table.cost})
    loops = SCALAR_CALLS // len(few)
    out["cost_scalar"] = [timer.timeit(loops) / (loops * len(few)) for _ in range(repeats)]
    secs = []
    for _ in range(repeats):
        t = time.perf_counter()
        omnisynth.solve_batch(solve)
        secs.append(time.perf_counter() - t)
    out["solve_batch"] = secs
    secs = []
    for _ in range(repeats):
        t = time.perf_counter()
        omnisynth.solve_batch(solve, times=True)
        secs.append(time.perf_counter() - t)
    out["solve_batch_times"] = secs
    return out


def rust_side(lookup, solve, repeats):
    """The library calls themselves, timed in Rust inside this process."""
    few = np.ascontiguousarray(lookup[:1000])
    return {
        "cost_slice": _omnisynth._bench_cost_slice(lookup, repeats),
        "cost_scalar": _omnisynth._bench_cost_scalar(few, SCALAR_CALLS, repeats),
        "solve_batch": _omnisynth._bench_solve_batch(solve, repeats),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--rounds", type=int, default=3, help="alternate Rust and Python this many times")
    ap.add_argument("--json", help="write the medians here")
    args = ap.parse_args()
    rng = np.random.default_rng(20261216)
    lookup = goals(rng, LOOKUP_GOALS, LOOKUP_RADIUS)
    solve = goals(rng, SOLVE_GOALS, SOLVE_RADIUS)
    table = omnisynth.Table.embedded()
    rust, py = {}, {}
    for _ in range(args.rounds):
        for k, v in rust_side(lookup, solve, args.repeats).items():
            rust.setdefault(k, []).extend(v)
        for k, v in python_side(table, lookup, solve, args.repeats).items():
            py.setdefault(k, []).extend(v)
    med = lambda xs: statistics.median(xs)
    res = {
        "cpus": os.cpu_count(),
        "lookup_goals": LOOKUP_GOALS,
        "solve_goals": SOLVE_GOALS,
        "rust_cost_slice_s": med(rust["cost_slice"]),
        "py_cost_s": med(py["cost_slice"]),
        "rust_cost_scalar_ns": 1e9 * med(rust["cost_scalar"]),
        "py_cost_scalar_ns": 1e9 * med(py["cost_scalar"]),
        "rust_solve_batch_s": med(rust["solve_batch"]),
        "py_solve_batch_s": med(py["solve_batch"]),
        "py_solve_batch_times_s": med(py["solve_batch_times"]),
    }
    res["py_cost_queries_per_s"] = LOOKUP_GOALS / res["py_cost_s"]
    res["cost_ratio"] = res["py_cost_s"] / res["rust_cost_slice_s"]
    res["scalar_overhead_ns"] = res["py_cost_scalar_ns"] - res["rust_cost_scalar_ns"]
    res["solve_batch_ratio"] = res["py_solve_batch_s"] / res["rust_solve_batch_s"]
    print(f"table.cost, {LOOKUP_GOALS} goals: Python {res['py_cost_s']*1e3:.2f} ms "
          f"({res['py_cost_queries_per_s']/1e6:.1f} M queries/s), Rust cost_slice "
          f"{res['rust_cost_slice_s']*1e3:.2f} ms, ratio {res['cost_ratio']:.2f}")
    print(f"scalar table.cost: Python {res['py_cost_scalar_ns']:.0f} ns, Rust {res['rust_cost_scalar_ns']:.0f} ns, "
          f"overhead {res['scalar_overhead_ns']:.0f} ns")
    print(f"solve_batch, {SOLVE_GOALS} goals: Python {res['py_solve_batch_s']*1e3:.2f} ms "
          f"(times only {res['py_solve_batch_times_s']*1e3:.2f} ms), Rust {res['rust_solve_batch_s']*1e3:.2f} ms, "
          f"ratio {res['solve_batch_ratio']:.2f}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(res, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
