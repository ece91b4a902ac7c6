"""The phase of a hand-over that one hand takes only once the other holds (two arms moving together along
one path is ``bimanual.TwoArmMove``).

``ReleaseWhenHeld`` opens the giving hand and moves it away only if the
receiving hand holds the object by touch (both its pads on it, read from
MuJoCo's contacts); otherwise the giving hand keeps it, and the behaviour's
end-condition reports the failed hand-over.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from arms_bt.manipulation.phases import ArmMotion, HandAction, Watch

if TYPE_CHECKING:
    from arms_bt.manipulation.world import PhysicalWorld, PredictedWorld

__all__ = ["ReleaseWhenHeld"]


@dataclass(frozen=True)
class ReleaseWhenHeld:
    """The giving hand (``arm``) opens to ``open_to`` and retreats along ``retreat`` once ``receiver`` holds ``obj``."""

    arm: str
    receiver: str
    obj: str
    open_to: float
    retreat: NDArray[np.float64]  # the giving arm's joint values, shape (N, 7), from the hand-over pose
    watch: Watch = Watch(touches=None)

    def _phases(self) -> tuple[HandAction, ArmMotion]:
        return HandAction(self.arm, "grip", self.open_to), ArmMotion.between(self.arm, *self.retreat)

    def simulate(self, world: PredictedWorld) -> None:
        for phase in self._phases():
            phase.simulate(world)

    def execute(self, world: PhysicalWorld) -> Iterator[None]:
        world.sim.forward()
        if not world.sim.holds(self.receiver, self.obj):
            yield  # the receiver did not take hold: the giver keeps the object
            return
        for phase in self._phases():
            yield from phase.execute(world)
