"""Phases of a motion that moves two arms, or that one hand takes only once the other holds.

``BothArmsMotion`` follows a path of two arms at once (the two-arm planner's
14-DOF path, timed by toppra as one): on W_model both arms end at its end;
in MuJoCo both arms' position servos take each sample together.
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
from arms_bt.planning.timing import Trajectory

if TYPE_CHECKING:
    from arms_bt.executive.worlds import ModelWorld, PhysicalWorld

__all__ = ["BothArmsMotion", "ReleaseWhenHeld"]


@dataclass(frozen=True)
class BothArmsMotion:
    """Follow a timed path of two arms together: columns 0-6 drive ``arm``, 7-13 drive ``other``."""

    arm: str
    other: str
    timed: Trajectory  # q shape (M, 14)
    watch: Watch = Watch(touches=None)  # two hands meeting at one object: the monitor watches MuJoCo's warnings

    def simulate(self, world: ModelWorld) -> None:
        end = self.timed.q[-1]
        world.set_arm(self.arm, end[:7])
        world.set_arm(self.other, end[7:])

    def execute(self, world: PhysicalWorld) -> Iterator[None]:
        from arms_bt.executive.worlds import CONTROL_PERIOD, SETTLE_MAX, SETTLE_TOL, STEPS_PER_TICK

        sim, traj = world.sim, self.timed
        d = sim.data
        ctrl = np.concatenate([sim.scene.arms[self.arm].ctrl_adr, sim.scene.arms[self.other].ctrl_adr])
        qadr = np.concatenate([sim.scene.arms[self.arm].qpos_adr, sim.scene.arms[self.other].qpos_adr])
        every = max(1, int(round(CONTROL_PERIOD / traj.dt)))
        stride = max(1, int(round(every * traj.dt / sim.model.opt.timestep)))
        per_tick = max(1, STEPS_PER_TICK // stride)
        for k, q in enumerate(traj.q[::every]):
            d.ctrl[ctrl] = q
            sim.step(stride)
            if k % per_tick == per_tick - 1:
                yield
        d.ctrl[ctrl] = traj.q[-1]
        t_end = sim.time + SETTLE_MAX
        while sim.time < t_end and np.max(np.abs(d.qpos[qadr] - traj.q[-1])) > SETTLE_TOL:
            sim.step(10)
        yield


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

    def simulate(self, world: ModelWorld) -> None:
        for phase in self._phases():
            phase.simulate(world)

    def execute(self, world: PhysicalWorld) -> Iterator[None]:
        world.sim.forward()
        if not world.sim.holds(self.receiver, self.obj):
            yield  # the receiver did not take hold: the giver keeps the object
            return
        for phase in self._phases():
            yield from phase.execute(world)
