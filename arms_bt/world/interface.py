"""The one interface that both worlds implement, so that an atomic task is written once.

:class:`~arms_bt.executive.worlds.ModelWorld` (W_model) simulates: a phase
ends exactly where it was sent and a behaviour's end-conditions are its
predicted effect. :class:`~arms_bt.executive.worlds.PhysicalWorld` (W_est)
steps MuJoCo and reads the end-conditions back from physics.
"""

from __future__ import annotations

from collections.abc import Generator
from typing import TYPE_CHECKING, Protocol

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

    from arms_bt.manipulation.behaviour import Behaviour, Member, Outcome
    from arms_bt.manipulation.phases import Phase
    from arms_bt.world.state import WorldState

__all__ = ["World"]


class World(Protocol):
    def estimate(self) -> WorldState:
        """ESTIMATE WORLD STATE."""
        ...

    def joint_values(self, arm: str) -> NDArray[np.float64]:
        """The arm's joint values now [rad], shape (7,)."""
        ...

    def perform(self, phase: Phase) -> Generator[None, None, Outcome | None]:
        """Apply one phase of a motion: one ``next()`` per slice of physics (none on W_model).

        Returns None when the phase ran to its end, else the Outcome that stopped it (the monitor's reading).
        """
        ...

    def conclude(self, behaviour: Behaviour, member: Member, objects: tuple[str, ...]) -> Outcome:
        """The behaviour's end-conditions after its motion: predicted on W_model, read from physics on W_est."""
        ...
