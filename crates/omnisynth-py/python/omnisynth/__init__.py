"""Exact time-optimal trajectories for the three-omniwheel ("kiwi") robot.

The robot has three omniwheels at 120 degrees, each wheel's speed bounded
independently. In model units (centre-to-wheel distance 1, speed bound 1):

* :func:`solve` -- the globally time-optimal :class:`Trajectory` between two
  poses ``(x, y, theta)``; :func:`solve_batch` does many on all cores;
* :class:`Table` -- a synthesis table of optimal times: interpolated
  :meth:`Table.cost` and an admissible :meth:`Table.lower_bound` in
  nanoseconds per query (NumPy ``(n, 3)`` batches with the GIL released),
  and a seeded exact :meth:`Table.solve`;
* :func:`build_table` -- build a table of your own (CPU or GPU);
* :class:`Robot` -- the same calls in metres and seconds;
* :func:`compare` -- which wheel :class:`Layout` is fastest on a task
  distribution (exact times per layout per goal as NumPy arrays).

Bad poses raise ``ValueError`` (a batch names the offending row); table files
that are missing, corrupt or of another format version raise
:class:`TableError`, a subclass of ``OSError``.

Example::

    import omnisynth
    traj = omnisynth.solve((3.0, 1.0, 0.5))
    print(traj.time, traj.family, traj.structure)
    table = omnisynth.Table.embedded()
    print(table.cost([[3.0, 1.0, 0.5], [1.0, 0.0, 0.0]]))
"""

from ._omnisynth import (
    GPU_SUPPORT,
    GridSpec,
    Layout,
    Robot,
    Table,
    TableError,
    Trajectory,
    __version__,
    build_table,
    compare,
    first_order_time,
    gpu_adapter,
    solve,
    solve_batch,
)

__all__ = [
    "GPU_SUPPORT",
    "GridSpec",
    "Layout",
    "Robot",
    "Table",
    "TableError",
    "Trajectory",
    "__version__",
    "build_table",
    "compare",
    "first_order_time",
    "gpu_adapter",
    "solve",
    "solve_batch",
]
