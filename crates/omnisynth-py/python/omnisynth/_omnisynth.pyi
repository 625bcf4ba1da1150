"""Type stubs of the native module omnisynth._omnisynth (re-exported by omnisynth)."""

import os
from typing import Callable, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

Pose = Tuple[float, float, float]
#: One pose: a sequence of three numbers or a (3,) array.
PoseLike = Union[Sequence[float], npt.NDArray[np.floating]]
#: Many poses: an (n, 3) array (float64 or float32, any strides) or nested sequences.
PosesLike = Union[npt.NDArray[np.floating], Sequence[Sequence[float]]]
FloatArray = npt.NDArray[np.float64]

__version__: str
#: True when this build has the GPU table builder (cargo feature `gpu`).
GPU_SUPPORT: bool

class TableError(OSError):
    """A table file is missing, unreadable, corrupt, of an unsupported format
    version, or a shard that must be merged first."""

class Trajectory:
    """An exact time-optimal trajectory: constant-wheel-speed segments."""

    @property
    def time(self) -> float:
        """Total duration (model units, or seconds for a Robot's trajectory)."""
    @property
    def family(self) -> str:
        """"spin", "roll", "shuffle" or "tangent"."""
    @property
    def structure(self) -> str:
        """The segment structure as letters, e.g. "CPCSC"."""
    @property
    def segments(self) -> FloatArray:
        """(n, 4) float64: wheel speeds v1, v2, v3 and the duration ((n, wheels + 1) for other layouts)."""
    @property
    def twists(self) -> FloatArray:
        """(n, 4) float64: body twists ux, uy, omega (model units) and the duration."""
    @property
    def layout(self) -> Optional[Layout]:
        """The wheel layout (None for the kiwi's)."""
    def certificate_gap(self) -> float:
        """The largest violation of the support condition under the certifying costate."""
    @property
    def switches(self) -> int:
        """Number of control switches (segments minus one)."""
    @property
    def start(self) -> Pose:
        """The start pose."""
    @property
    def end_pose(self) -> Pose:
        """The pose reached at the end."""
    @property
    def switching_line(self) -> Optional[Tuple[float, float]]:
        """(theta0, y0) of the extremal's switching line, or None (spins)."""
    @property
    def robot(self) -> Optional[Robot]:
        """The robot whose physical units this trajectory is in, or None."""
    def sample(self, t: float) -> Pose:
        """The pose at time t, clamped to [0, time]."""
    def sample_many(self, dt: float) -> FloatArray:
        """Poses every dt from start to end (both included), shape (k, 3)."""
    def commands(self, dt: float) -> dict[str, Optional[npt.NDArray[np.generic]]]:
        """Velocity commands every dt and at every switch, ending with a stop:
        arrays t, duration (k,), segment (k,) int64, twist (k, 3) = (vx, vy,
        omega) in base_link, wheel_speeds (k, 3) m/s, wheel_rates (k, 3) rad/s
        or None, switch_times (n - 1,)."""

class GridSpec:
    """The grid of a table."""

    @property
    def extent(self) -> float: ...
    @property
    def xy_cells(self) -> int: ...
    @property
    def theta_cells(self) -> int: ...
    @property
    def node_count(self) -> int: ...
    @property
    def cell_size(self) -> float: ...
    @property
    def heading_step(self) -> float: ...

class Table:
    """A synthesis table: interpolated costs, an admissible lower bound and a
    seeded exact solve."""

    @staticmethod
    def embedded() -> Table:
        """The default table embedded in the package."""
    @staticmethod
    def load(path: Union[str, os.PathLike[str]]) -> Table:
        """Load and validate a .omt table file (TableError on failure)."""
    @overload
    def cost(self, goals: PoseLike, starts: Optional[PoseLike] = None) -> float: ...
    @overload
    def cost(self, goals: PosesLike, starts: Optional[Union[PoseLike, PosesLike]] = None) -> FloatArray: ...
    @overload
    def cost(self, goals: PoseLike, starts: PosesLike) -> FloatArray: ...
    @overload
    def lower_bound(self, goals: PoseLike, starts: Optional[PoseLike] = None) -> float: ...
    @overload
    def lower_bound(self, goals: PosesLike, starts: Optional[Union[PoseLike, PosesLike]] = None) -> FloatArray: ...
    @overload
    def lower_bound(self, goals: PoseLike, starts: PosesLike) -> FloatArray: ...
    def solve(self, goal: PoseLike, start: Optional[PoseLike] = None) -> Trajectory:
        """The exact optimal trajectory, seeded from the table."""
    def family_at(self, goal: PoseLike, start: Optional[PoseLike] = None) -> Optional[str]:
        """The family stored at the nearest node, or None outside the extent."""
    def covers(self, goal: PoseLike, start: Optional[PoseLike] = None) -> bool:
        """True when cost() interpolates this query."""
    @property
    def extent(self) -> float: ...
    @property
    def spec(self) -> GridSpec: ...
    @property
    def inner_spec(self) -> Optional[GridSpec]: ...
    @property
    def path(self) -> Optional[str]: ...
    @property
    def backend(self) -> str: ...

class Robot:
    """A physical robot: wheel_distance (m), rim_speed (m/s); its base_link
    frame (forward: radians from wheel 1's ray to base_link +x) and wheel_radius (m)."""

    def __init__(
        self, wheel_distance: float, rim_speed: float, *, forward: float = 0.0, wheel_radius: Optional[float] = None
    ) -> None: ...
    @property
    def wheel_distance(self) -> float: ...
    @property
    def rim_speed(self) -> float: ...
    @property
    def time_scale(self) -> float: ...
    @property
    def forward(self) -> float: ...
    @property
    def wheel_radius(self) -> Optional[float]: ...
    def solve(self, goal: PoseLike, start: Optional[PoseLike] = None) -> Trajectory: ...
    def solve_base(self, goal: PoseLike, start: Optional[PoseLike] = None) -> Trajectory:
        """solve() between base_link poses (x, y, yaw of base_link's +x axis)."""
    @overload
    def solve_batch(self, goals: PosesLike, starts: Optional[Union[PoseLike, PosesLike]] = None) -> list[Trajectory]: ...
    @overload
    def solve_batch(
        self, goals: PosesLike, starts: Optional[Union[PoseLike, PosesLike]] = None, *, times: bool
    ) -> Union[list[Trajectory], FloatArray]: ...
    @overload
    def cost(self, goals: PoseLike, starts: Optional[PoseLike] = None, table: Optional[Table] = None) -> float: ...
    @overload
    def cost(
        self, goals: PosesLike, starts: Optional[Union[PoseLike, PosesLike]] = None, table: Optional[Table] = None
    ) -> FloatArray: ...
    @overload
    def lower_bound(self, goals: PoseLike, starts: Optional[PoseLike] = None, table: Optional[Table] = None) -> float: ...
    @overload
    def lower_bound(
        self, goals: PosesLike, starts: Optional[Union[PoseLike, PosesLike]] = None, table: Optional[Table] = None
    ) -> FloatArray: ...
    @overload
    def to_model(self, poses: PoseLike) -> Pose: ...
    @overload
    def to_model(self, poses: PosesLike) -> FloatArray: ...
    @overload
    def from_model(self, poses: PoseLike) -> Pose: ...
    @overload
    def from_model(self, poses: PosesLike) -> FloatArray: ...

class Layout:
    """A wheel layout: wheel i bounds |m_i . (ux, uy, omega)| <= 1."""
    @staticmethod
    def kiwi() -> Layout: ...
    @staticmethod
    def xdrive() -> Layout: ...
    @staticmethod
    def mecanum(a: float, b: float) -> Layout: ...
    @staticmethod
    def omni(degrees: Sequence[float]) -> Layout: ...
    @staticmethod
    def rows(rows: Sequence[Tuple[float, float, float]]) -> Layout: ...
    @property
    def wheels(self) -> int: ...
    @property
    def matrix(self) -> list[Tuple[float, float, float]]: ...
    @property
    def vertices(self) -> list[Tuple[float, float, float]]: ...
    @property
    def max_spin(self) -> float: ...
    @property
    def max_speed(self) -> float: ...
    @property
    def is_kiwi(self) -> bool: ...

def solve(goal: PoseLike, start: Optional[PoseLike] = None, *, layout: Optional[Layout] = None) -> Trajectory:
    """The globally time-optimal trajectory from start (default: the origin) to goal."""

@overload
def solve_batch(
    goals: PosesLike, starts: Optional[Union[PoseLike, PosesLike]] = None, *, layout: Optional[Layout] = None
) -> list[Trajectory]: ...
@overload
def solve_batch(
    goals: PosesLike,
    starts: Optional[Union[PoseLike, PosesLike]] = None,
    *,
    times: bool,
    layout: Optional[Layout] = None,
) -> Union[list[Trajectory], FloatArray]: ...
def compare(
    layouts: Sequence[Layout],
    goals: Optional[PosesLike] = None,
    starts: Optional[Union[PoseLike, PosesLike]] = None,
    *,
    radius: float = 3.0,
    samples: int = 1000,
    heading: Optional[float] = None,
    seed: int = 1,
    normalise: str = "footprint",
    footprint: float = 1.0,
) -> dict[str, object]:
    """Exact optimal times of every layout on every pair (times: (layouts, pairs) array) and their summary."""
def first_order_time(goal: PoseLike) -> float:
    """The closed-form time of the linearised problem."""
def gpu_adapter() -> Optional[str]:
    """The GPU adapter build_table(backend="gpu") would use, or None."""
def build_table(
    path: Union[str, os.PathLike[str]],
    extent: float,
    xy_cells: int,
    theta_cells: int,
    backend: str = "auto",
    progress: Union[bool, Callable[[int, int], object], None] = None,
    inner: Union[str, Tuple[float, int, int], None] = "auto",
) -> Table:
    """Build a table exactly, write it atomically to path and return it."""
