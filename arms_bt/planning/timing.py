"""Time-optimal timing of joint paths with toppra under velocity and acceleration limits.

toppra's package imports matplotlib.pyplot (0.4 s) for its plotting helpers,
which arms-bt never calls: while toppra is imported, ``matplotlib`` and
``matplotlib.pyplot`` are stand-ins that import the real modules on first
use of any of their attributes, and they leave sys.modules right after.
"""

from __future__ import annotations

import functools
import importlib
import sys
import types
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from arms_bt.errors import ArmsBtError


class _Deferred(types.ModuleType):
    """A module that imports the real one on first use of a missing attribute."""

    def __getattr__(self, attr: str) -> Any:
        if attr.startswith("__"):
            raise AttributeError(attr)
        for name in (self.__name__, self.__name__.partition(".")[0]):
            if isinstance(sys.modules.get(name), _Deferred):
                del sys.modules[name]
        return getattr(importlib.import_module(self.__name__), attr)


def _import_toppra() -> tuple[types.ModuleType, types.ModuleType, types.ModuleType]:
    stand_ins = {}
    if "matplotlib" not in sys.modules:
        stand_ins = {"matplotlib": _Deferred("matplotlib"), "matplotlib.pyplot": _Deferred("matplotlib.pyplot")}
        stand_ins["matplotlib"].pyplot = stand_ins["matplotlib.pyplot"]  # type: ignore[attr-defined]
        sys.modules.update(stand_ins)
    try:
        import toppra
        import toppra.algorithm
        import toppra.constraint
    finally:
        for name, module in stand_ins.items():
            if sys.modules.get(name) is module:
                del sys.modules[name]
    return toppra, toppra.algorithm, toppra.constraint


ta, algo, constraint = _import_toppra()

VELOCITY_LIMIT = 1.2  # [rad/s] every arm joint
ACCELERATION_LIMIT = 2.5  # [rad/s^2]
DENSIFY = 0.05  # [rad] waypoint spacing before the spline, so it hugs the checked polyline

ta.setup_logging("WARNING")


class TimingError(ArmsBtError):
    """toppra found no feasible timing for a path."""


@dataclass(frozen=True)
class Trajectory:
    """Joint positions sampled on a uniform clock."""

    dt: float  # [s]
    q: NDArray[np.float64]  # shape (N, 7)

    @property
    def duration(self) -> float:
        return self.dt * (len(self.q) - 1)


def densify(path: NDArray[np.float64], step: float = DENSIFY) -> NDArray[np.float64]:
    out = [path[0]]
    for a, b in zip(path[:-1], path[1:]):
        n = max(1, int(np.ceil(np.max(np.abs(b - a)) / step)))
        out.extend(a + (b - a) * (i / n) for i in range(1, n + 1))
    return np.array(out)


@functools.lru_cache(maxsize=16)
def _limits(dof: int, vmax: float, amax: float) -> tuple[Any, Any]:
    """toppra's joint velocity and acceleration constraints, built once per limits (they keep no state of a path;
    building them formats their limits into text, a millisecond per path)."""
    vlim = np.column_stack([-np.full(dof, vmax), np.full(dof, vmax)])
    alim = np.column_stack([-np.full(dof, amax), np.full(dof, amax)])
    return constraint.JointVelocityConstraint(vlim), constraint.JointAccelerationConstraint(alim)


def time_path(
    path: NDArray[np.float64], dt: float, vmax: float = VELOCITY_LIMIT, amax: float = ACCELERATION_LIMIT
) -> Trajectory:
    """Time a waypoint path (N, 7) and sample it every dt seconds."""
    path = np.asarray(path, dtype=float)
    if len(path) < 2 or np.max(np.abs(path[-1] - path[0])) < 1e-9 and len(path) == 2:
        return Trajectory(dt, path[:1].copy())
    dense = densify(path)
    seg = np.linalg.norm(np.diff(dense, axis=0), axis=1)
    keep = np.concatenate([[True], seg > 1e-9])
    dense = dense[keep]
    if len(dense) < 2:
        return Trajectory(dt, path[:1].copy())
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(dense, axis=0), axis=1))])
    # s is arc length, not normalised to [0, 1]: for a path of a milliradian, ds/dt would be ~1000 times the
    # joint speed and toppra's LPs ill-conditioned ("not controllable": no timing for a re-grasp's 1.3 mrad move)
    spline = ta.SplineInterpolator(s, dense)
    inst = algo.TOPPRA(list(_limits(dense.shape[1], vmax, amax)), spline, parametrizer="ParametrizeConstAccel")
    traj = inst.compute_trajectory()
    if traj is None:
        raise TimingError("toppra found no timing for the path")
    n = max(2, int(np.ceil(traj.duration / dt)) + 1)
    t = np.linspace(0.0, traj.duration, n)
    q = traj(t)
    q[0], q[-1] = dense[0], dense[-1]
    return Trajectory(traj.duration / (n - 1), q)


ANCHOR_TIME = 0.5  # [s] over which a trajectory's start offset from the measured state is blended out


def reanchored(traj: Trajectory, q_start: NDArray[np.float64], over: float = ANCHOR_TIME) -> Trajectory:
    """The trajectory starting at q_start: the offset from its first sample fades out over ``over`` seconds.

    The fade is a half cosine (no velocity step where it begins or ends): an offset d adds at most
    d * pi / (2 * over) of speed and d * pi^2 / (2 * over^2) of acceleration, about 0.2 rad/s^2 for the
    0.01 rad a settled arm may be off. The rest of the trajectory (and its timing) is the planned one.
    """
    offset = np.asarray(q_start, dtype=float) - traj.q[0]
    span = min(over, traj.duration) if traj.duration > 0 else traj.dt
    t = np.minimum(np.arange(len(traj.q)) * traj.dt / span, 1.0)
    w = (0.5 * (1.0 + np.cos(np.pi * t)))[:, None]
    return Trajectory(traj.dt, traj.q + w * offset)
