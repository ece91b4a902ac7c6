"""The phases a motion is made of, each applicable to either world.

A phase is one step of an expected motion: follow a joint trajectory, work
a hand actuator. ``simulate`` applies it to W_model (perfect control: the arm
ends where it was sent); ``execute`` runs it in MuJoCo as a generator that
advances physics one slice per ``next()`` (so that a py_trees leaf never
blocks). A behaviour with a controller of its own (follow a nut as it rises)
defines its phase in its own module; the worlds call ``phase.simulate`` and
``phase.execute`` and know no phase by name.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Protocol

import numpy as np
from numpy.typing import NDArray

from arms_bt import caches
from arms_bt.manipulation.world import Actuator
from arms_bt.physics.safety import START_BOUND
from arms_bt.physics.watch import Watch
from arms_bt.planning.timing import TimingError, Trajectory, reanchored, time_path

if TYPE_CHECKING:
    from arms_bt.manipulation.world import PhysicalWorld, PredictedWorld

__all__ = ["CONTROL_DT", "BEHAVIOUR_SPEED", "MAX_JUMP", "STRAIGHT_STEPS", "ArmMotion", "HandAction", "Phase", "Watch",
           "jump", "straight"]

CONTROL_DT = 0.002  # [s] trajectories are sampled at the physics step
BEHAVIOUR_SPEED = 0.5  # [rad/s] joint speed limit of a behaviour's own (contact) motions
BEHAVIOUR_ACCEL = 1.0  # [rad/s^2]
START_TOL = 1e-4  # [rad] a measured start further than this from a trajectory's first sample is re-anchored
MAX_JUMP = 0.9  # [rad] largest joint change allowed along a behaviour's short Cartesian motion (else the IK flipped)
STRAIGHT_STEPS = 9  # states checked along a straight joint leg of a behaviour's motion


_TIMINGS: dict[bytes, Trajectory] = {}  # a behaviour motion's waypoints -> its toppra timing (a pure function of them)
_TIMINGS_KEPT = 128  # the oldest is dropped beyond this many
caches.register(_TIMINGS.clear)


def behaviour_timing(waypoints: NDArray[np.float64]) -> Trajectory:
    """toppra's timing of a behaviour's own motion at BEHAVIOUR_SPEED, computed once per distinct path.

    Verification simulates each motion it plans (``ArmMotion.simulate``) and times it there; execution
    runs the same member's motion and finds its timing here instead of timing it again.
    """
    key = f"{waypoints.shape}".encode() + np.ascontiguousarray(waypoints, dtype=np.float64).tobytes()
    timed = _TIMINGS.get(key)
    if timed is None:
        timed = time_path(waypoints, CONTROL_DT, vmax=BEHAVIOUR_SPEED, amax=BEHAVIOUR_ACCEL)
        timed.q.setflags(write=False)  # shared by every motion of this path: nobody may write into it
        if len(_TIMINGS) >= _TIMINGS_KEPT:
            del _TIMINGS[next(iter(_TIMINGS))]
        _TIMINGS[key] = timed
    return timed



def jump(a: NDArray[np.float64], b: NDArray[np.float64]) -> float:
    """The largest joint change [rad] from a to b."""
    return float(np.max(np.abs(a - b)))


def straight(a: NDArray[np.float64], b: NDArray[np.float64], steps: int = STRAIGHT_STEPS) -> NDArray[np.float64]:
    """``steps`` joint states from a to b along the straight line, both ends included (what a leg's check tests)."""
    return np.array([a + (b - a) * t for t in np.linspace(0.0, 1.0, steps)])



class Phase(Protocol):
    @property
    def arm(self) -> str: ...

    @property
    def watch(self) -> Watch: ...

    def simulate(self, world: PredictedWorld) -> None: ...

    def execute(self, world: PhysicalWorld) -> Iterator[None]: ...


@dataclass(frozen=True)
class ArmMotion:
    """Follow a joint path of one arm (a held object moves with the hand).

    ``timed`` is the path's timing when it has one already (a planned path);
    otherwise it is timed by toppra at a behaviour's slow speed when W_model
    simulates it (which needs only its end), and execution of the same path
    reuses that timing (``behaviour_timing``).
    """

    arm: str
    waypoints: NDArray[np.float64]  # shape (N, 7)
    timed: Trajectory | None = None
    watch: Watch = Watch()

    @classmethod
    def between(cls, arm: str, *qs: NDArray[np.float64], keeps: tuple[str, ...] = (),
                touches: frozenset[str] | None = frozenset()) -> ArmMotion:
        """A slow joint-interpolated motion through the given joint values (a behaviour's own motion)."""
        return cls(arm, np.array(qs), watch=Watch(keeps, touches=touches))

    @cached_property
    def trajectory(self) -> Trajectory:
        if self.timed is not None:
            return self.timed
        return behaviour_timing(self.waypoints)

    def simulate(self, world: PredictedWorld) -> None:
        world.set_arm(self.arm, self.waypoints[-1])
        try:
            self.trajectory  # timed now, while verifying: execution reuses it  # noqa: B018
        except TimingError:
            pass  # W_model needs only the motion's end; execution meets the error, as it always did

    def execute(self, world: PhysicalWorld) -> Iterator[None]:
        """Track the trajectory from where the arm is.

        A start within START_BOUND of the measured joint state (a settle's few milliradians) is
        re-anchored there: the offset fades out over the first half second, the timing stays. Further
        off, a behaviour's own (untimed) motion is timed again from the arm (the phase before, a follow
        say, left it elsewhere); a planned path is left as it is, for the safety check to refuse.
        """
        q_now = world.joint_values(self.arm)
        off = float(np.max(np.abs(q_now - self.waypoints[0])))
        if off > START_BOUND and self.timed is None:
            moved = np.vstack([q_now, self.waypoints[1:]])
            return world.track(self.arm, time_path(moved, CONTROL_DT, vmax=BEHAVIOUR_SPEED, amax=BEHAVIOUR_ACCEL))
        if START_TOL < off <= START_BOUND:
            return world.track(self.arm, reanchored(self.trajectory, q_now))
        return world.track(self.arm, self.trajectory)


@dataclass(frozen=True)
class HandAction:
    """Command a hand actuator (the grip's finger travel [m], the trigger finger's travel [m]) and wait."""

    arm: str
    actuator: Actuator
    value: float
    duration: float = 0.5  # [s]
    watch: Watch = Watch()

    def simulate(self, world: PredictedWorld) -> None:
        world.set_hand(self.arm, self.actuator, self.value)

    def execute(self, world: PhysicalWorld) -> Iterator[None]:
        return world.hand(self.arm, self.actuator, self.value, self.duration)
