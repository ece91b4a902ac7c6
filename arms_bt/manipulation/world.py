"""The worlds a behaviour acts on, as interfaces: what a phase and an atomic task may ask of either world.

The executive implements them (arms_bt/executive/worlds.py, where the atomic tasks' ``World`` adds
``perform`` and ``conclude``): ``ModelWorld`` is W_model (a phase ends
exactly where it was sent, a behaviour's end-conditions are its predicted effect) and ``PhysicalWorld`` is
W_est (MuJoCo steps, the monitor watches, the end-conditions are read back from physics). Behaviours and
phases name only these protocols, never the executive's classes, so that the layers point one way.

They live here, not in arms_bt/world/, because they speak of phases, behaviours and members: world/ holds
the state that every layer shares and may name none of them.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import TYPE_CHECKING, Literal, Protocol

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

    from arms_bt.physics.estimator import Estimator
    from arms_bt.physics.monitor import Monitor
    from arms_bt.physics.sim import Simulation
    from arms_bt.planning.context import PlanningContext
    from arms_bt.planning.timing import Trajectory
    from arms_bt.world.pose import Mat4
    from arms_bt.world.state import WorldState

__all__ = ["Actuator", "PhysicalWorld", "PredictedWorld", "WorldView"]

Actuator = Literal["grip", "trigger"]
"""A hand's actuators: the fingers' grip, and the trigger finger of this project's hand."""


class WorldView(Protocol):
    """What a phase reads of either world."""

    def estimate(self) -> WorldState:
        """ESTIMATE WORLD STATE."""
        ...

    def joint_values(self, arm: str) -> NDArray[np.float64]:
        """The arm's joint values now [rad], shape (7,)."""
        ...


class PredictedWorld(WorldView, Protocol):
    """W_model, as a phase's ``simulate`` sees it: perfect control, the state changed in place."""

    ctx: PlanningContext
    world: WorldState

    def set_arm(self, arm: str, q: NDArray[np.float64]) -> None:
        """The arm at q [rad], shape (7,); what its hand holds moves with it."""
        ...

    def set_hand(self, arm: str, actuator: Actuator, value: float) -> None:
        """The hand's actuator at value (finger travel [m], or the trigger's)."""
        ...


class PhysicalWorld(WorldView, Protocol):
    """W_est, as a phase's ``execute`` sees it: MuJoCo physics, its monitor and its estimator."""

    sim: Simulation
    estimator: Estimator
    monitor: Monitor
    ctx: PlanningContext | None

    def resolve(self, arm: str, targets: list[Mat4], q_seed: NDArray[np.float64]) -> list[NDArray[np.float64]] | None:
        """Joint values [rad] reaching each tool-site target in turn from q_seed, or None where IK fails."""
        ...

    def check(self, q_cmd: NDArray[np.float64] | None = None) -> None:
        """The monitor's look at physics now (raises MotionStopped when what it watches no longer holds)."""
        ...

    def track(self, arm: str, traj: Trajectory) -> Iterator[None]:
        """Follow a timed joint trajectory with the arm's servos, one ``next()`` per tick."""
        ...

    def hand(self, arm: str, actuator: Actuator, value: float, duration: float) -> Iterator[None]:
        """Ramp the hand's actuator to value over duration [s], one ``next()`` per tick."""
        ...
