"""The world state that atomic tasks map to world states.

Both W_est (read from MuJoCo by the estimator) and W_model (propagated by
simulating atomic tasks) are ``WorldState`` values.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from arms_bt.world.pose import Mat4, angle_between, distance


@dataclass(frozen=True)
class Grasp:
    """Hand ``arm`` holds ``object`` with the tool-centre site at T_site_object from it."""

    arm: str
    object: str
    T_site_object: Mat4


@dataclass(frozen=True)
class WorldState:
    objects: dict[str, Mat4]  # T_world_object for every declared object
    arms: dict[str, NDArray[np.float64]]  # joint values [rad], shape (7,)
    grippers: dict[str, float]  # finger travel [m], 0 closed
    grasps: tuple[Grasp, ...] = ()  # Gr
    links: tuple[tuple[str, str], ...] = field(default_factory=tuple)  # L: (object, object it is linked to)

    def holder_of(self, obj: str) -> str | None:
        """The hand that holds ``obj`` (the first of Gr where two hands hold it), or None."""
        return next((g.arm for g in self.grasps if g.object == obj), None)

    def holders_of(self, obj: str) -> tuple[str, ...]:
        """Every hand that holds ``obj``, in Gr's order (two for an object carried with both hands)."""
        return tuple(g.arm for g in self.grasps if g.object == obj)

    def grasp_of(self, arm: str) -> Grasp | None:
        return next((g for g in self.grasps if g.arm == arm), None)

    def with_arm(self, arm: str, q: NDArray[np.float64]) -> WorldState:
        return replace(self, arms={**self.arms, arm: np.array(q, dtype=float)})

    def with_object(self, name: str, T: Mat4) -> WorldState:
        return replace(self, objects={**self.objects, name: np.array(T, dtype=float)})

    def with_grasp(self, grasp: Grasp, shared: bool = False) -> WorldState:
        """Gr with ``grasp``: its hand's former grasp dropped and, unless ``shared`` (a second hand on the same
        object, as when both hands carry it), every other hand's grasp of the same object too (a hand-over)."""
        kept = tuple(g for g in self.grasps if g.arm != grasp.arm and (shared or g.object != grasp.object))
        return replace(self, grasps=kept + (grasp,))

    def without_grasp(self, arm: str) -> WorldState:
        return replace(self, grasps=tuple(g for g in self.grasps if g.arm != arm))

    def without_link(self, obj: str) -> WorldState:
        """L without the links of ``obj`` (a nut taken off its bolt)."""
        return replace(self, links=tuple(link for link in self.links if obj not in link))

    def with_gripper(self, arm: str, travel: float) -> WorldState:
        return replace(self, grippers={**self.grippers, arm: float(travel)})


@dataclass(frozen=True)
class Drift:
    """How far an estimated world is from a predicted one."""

    position: float  # [m] largest object displacement
    orientation: float  # [rad] largest object rotation
    object: str | None  # the object that moved most
    grasps_differ: bool

    def exceeds(self, tolerance: float) -> bool:
        return self.grasps_differ or self.position > tolerance


def drift(predicted: WorldState, estimated: WorldState, objects: tuple[str, ...] | None = None) -> Drift:
    names = objects if objects is not None else tuple(predicted.objects)
    worst, worst_rot, which = 0.0, 0.0, None
    for name in names:
        d = distance(predicted.objects[name], estimated.objects[name])
        worst_rot = max(worst_rot, angle_between(predicted.objects[name], estimated.objects[name]))
        if d > worst:
            worst, which = d, name
    held_p = {(g.arm, g.object) for g in predicted.grasps}
    held_e = {(g.arm, g.object) for g in estimated.grasps}
    return Drift(worst, worst_rot, which, held_p != held_e)
