"""Expected motions and end-conditions of the behaviours (the part that moves).

A behaviour's motion is the same on W_model and on W_est: from the pre-pose
that PLAN ARM TO POSE reached, reach the contact pose, work the fingers, then
move to the after-pose (lift after a grasp, retreat after a place). Its
end-conditions say how the world changes; on W_est they are read back from
the simulation by the estimator, never assumed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from arms_bt.errors import Unsupported
from arms_bt.manipulation.behaviours import REGISTRY
from arms_bt.manipulation.sets import Candidate, load_set
from arms_bt.scene.model import GRIP_CLOSED, GRIP_OPEN, SceneModel
from arms_bt.world.pose import Mat4, inv, translation
from arms_bt.world.state import Grasp, WorldState


@dataclass(frozen=True)
class Poses:
    """Site poses of one candidate in the world: where the motion passes."""

    pre: Mat4  # T_world_site the planned path ends at
    contact: Mat4  # where the fingers close or open
    after: Mat4  # lifted or retreated


class Motion(Protocol):
    grip_at_contact: float  # finger travel [m] commanded at the contact pose
    rank_by_motion: bool  # rank the set by joint distance (else by the offline rank)

    def candidates(self, scene: SceneModel, world: WorldState, objects: tuple[str, ...]) -> tuple[Candidate, ...]: ...

    def poses(self, scene: SceneModel, world: WorldState, arm: str, objects: tuple[str, ...], c: Candidate) -> Poses: ...

    def end(self, world: WorldState, arm: str, objects: tuple[str, ...], poses: Poses, q_after: np.ndarray) -> WorldState: ...


class GraspMotion:
    grip_at_contact = GRIP_CLOSED
    rank_by_motion = True

    def __init__(self, behaviour: str) -> None:
        self.behaviour = behaviour

    def candidates(self, scene: SceneModel, world: WorldState, objects: tuple[str, ...]) -> tuple[Candidate, ...]:
        return load_set(objects[0], self.behaviour).candidates

    def poses(self, scene: SceneModel, world: WorldState, arm: str, objects: tuple[str, ...], c: Candidate) -> Poses:
        contact = world.objects[objects[0]] @ c.T
        return Poses(contact @ translation(0, 0, -c.approach), contact, translation(0, 0, c.lift) @ contact)

    def end(self, world: WorldState, arm: str, objects: tuple[str, ...], poses: Poses, q_after: np.ndarray) -> WorldState:
        obj = objects[0]
        T_site_object = inv(poses.contact) @ world.objects[obj]
        w = world.with_grasp(Grasp(arm, obj, T_site_object)).with_arm(arm, q_after)
        return w.with_object(obj, poses.after @ T_site_object).with_gripper(arm, GRIP_CLOSED)


class PlaceMotion:
    grip_at_contact = GRIP_OPEN
    rank_by_motion = False

    def candidates(self, scene: SceneModel, world: WorldState, objects: tuple[str, ...]) -> tuple[Candidate, ...]:
        obj, surface = objects
        if surface not in scene.surfaces:
            raise Unsupported(f"{surface!r} has no surface to place on (the scene defines a site {surface}_surface for those that do)")
        return load_set(obj, "place", surface).candidates

    def poses(self, scene: SceneModel, world: WorldState, arm: str, objects: tuple[str, ...], c: Candidate) -> Poses:
        obj, surface = objects
        grasp = world.grasp_of(arm)
        assert grasp is not None and grasp.object == obj
        T_world_object = world.objects[surface] @ scene.surfaces[surface] @ c.T
        contact = T_world_object @ inv(grasp.T_site_object)
        return Poses(translation(0, 0, c.approach) @ contact, contact, contact @ translation(0, 0, -c.lift))

    def end(self, world: WorldState, arm: str, objects: tuple[str, ...], poses: Poses, q_after: np.ndarray) -> WorldState:
        obj = objects[0]
        grasp = world.grasp_of(arm)
        assert grasp is not None
        placed = poses.contact @ grasp.T_site_object
        return world.without_grasp(arm).with_object(obj, placed).with_arm(arm, q_after).with_gripper(arm, GRIP_OPEN)


def motion_of(behaviour: str) -> Motion:
    """The motion of a registered behaviour; raises Unsupported for one not implemented yet."""
    spec = REGISTRY[behaviour]
    if spec.kind == "grasp" and behaviour == "power_grasp":
        return GraspMotion(behaviour)
    if spec.kind == "place":
        return PlaceMotion()
    raise Unsupported(f"behaviour {behaviour!r} is in the language but has no motion yet (implemented: power_grasp, place)")
