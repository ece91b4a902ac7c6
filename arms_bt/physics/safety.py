"""Safety before anything moves: a trajectory is checked in full before its first sample reaches an actuator.

``check_trajectory`` refuses a trajectory whose values are not all finite,
whose clock does not run forward, whose positions leave the joints' range,
whose velocities or accelerations exceed the limits it was timed under, whose
start is further than START_BOUND from the measured joint state, or (when a
collision test is given) whose samples collide with the world as it is now
estimated (every servo sample: 10 ms apart, under 0.012 rad at the speed limit). (A planned path whose start is within START_BOUND of the measured
state is re-anchored there before this check: MOVE ARM USING PLAN re-times it
from the measured state.)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from arms_bt.planning.timing import ACCELERATION_LIMIT, VELOCITY_LIMIT, Trajectory
from arms_bt.reasons import Reason, Rejection

__all__ = ["START_BOUND", "Limits", "check_trajectory"]

START_BOUND = 0.01  # [rad] furthest a trajectory's start may be from the measured joint state
SLACK = 1.05  # sampled velocities may exceed the timing's limit by this factor (sampling, not motion)
ACCEL_SLACK = 1.5  # toppra bounds accelerations at its grid points only: sampled ones reach 1.2x between them
LIMIT_SLACK = 0.005  # [rad] MuJoCo's joint limits are soft: a measured state pressed against one lies just past it


@dataclass(frozen=True)
class Limits:
    lower: NDArray[np.float64]  # [rad] shape (7,)
    upper: NDArray[np.float64]
    velocity: float = VELOCITY_LIMIT  # [rad/s] per joint
    acceleration: float = ACCELERATION_LIMIT  # [rad/s^2]


def check_trajectory(
    traj: Trajectory, limits: Limits, q_measured: NDArray[np.float64],
    first_invalid: Callable[[NDArray[np.float64]], int] | None = None,  # index of the first colliding row, or n
    every: int = 1,
) -> Rejection | None:
    """Why the trajectory must not be sent, or None.

    Velocities and accelerations are those of the samples the servos take (every ``every``-th): what
    reaches the actuators, not toppra's sampling between them.
    """
    q, dt = np.asarray(traj.q, dtype=float), float(traj.dt)

    def refuse(detail: str) -> Rejection:
        return Rejection(Reason.UNSAFE, detail)

    if q.ndim != 2 or q.shape[1] != len(limits.lower) or len(q) == 0:
        return refuse(f"shape {q.shape}, expected (N, {len(limits.lower)})")
    if not np.isfinite(q).all():
        return refuse("a sample is not finite")
    if not (np.isfinite(dt) and dt > 0):
        return refuse(f"its times do not increase (step {dt!r} s)")
    out = (q < limits.lower - LIMIT_SLACK) | (q > limits.upper + LIMIT_SLACK)
    if out.any():
        k, j = (int(v) for v in np.argwhere(out)[0])
        return refuse(f"joint {j + 1} at {q[k, j]:.3f} rad is outside [{limits.lower[j]:.3f}, {limits.upper[j]:.3f}]"
                      f" at t={k * dt:.3f} s")
    far = float(np.max(np.abs(np.asarray(q_measured, dtype=float) - q[0])))
    if far > START_BOUND:
        return refuse(f"starts {far:.3f} rad from the measured joint state (at most {START_BOUND} rad)")
    sent, step = np.vstack([q[::every], q[-1:]]), dt * every  # the servo samples (and the last, held at the end)
    if len(sent) > 1:
        v = np.diff(sent[:-1], axis=0) / step
        if len(v) and np.max(np.abs(v)) > limits.velocity * SLACK + 1e-9:
            k, j = (int(i) for i in np.unravel_index(int(np.argmax(np.abs(v))), v.shape))
            return refuse(f"joint {j + 1} at {abs(v[k, j]):.2f} rad/s exceeds {limits.velocity} rad/s at t={k * step:.3f} s")
    if len(sent) > 3:
        a = np.diff(sent[:-1], 2, axis=0) / step**2
        if np.max(np.abs(a)) > limits.acceleration * ACCEL_SLACK + 1e-9:
            k, j = (int(i) for i in np.unravel_index(int(np.argmax(np.abs(a))), a.shape))
            return refuse(f"joint {j + 1} at {abs(a[k, j]):.1f} rad/s^2 exceeds {limits.acceleration} rad/s^2"
                          f" at t={k * step:.3f} s")
    if first_invalid is not None:
        bad = first_invalid(sent)  # len(sent) when every sample is clear
        if bad < len(sent):
            return refuse(f"in collision with the estimated world at t={min(bad * step, (len(q) - 1) * dt):.3f} s")
    return None
