"""What the grasps of the library share: a hand pose relative to the object, close, lift.

A grasp candidate is T_object_site; its contact pose is the object's pose
composed with it, its pre-pose ``approach`` metres back along the site's z,
its after-pose ``lift`` metres up. The end-condition is the grasp state Gr
(this hand holds the object at the offset it closed at), read in physics
from both finger pads touching the object.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from arms_bt.lazy import lazy_module
from arms_bt.manipulation.behaviour import Behaviour, Member, Outcome, Poses, lift
from arms_bt.reasons import Reason

if TYPE_CHECKING:
    from arms_bt.manipulation import sets
    from arms_bt.manipulation.sets import Candidate
    from arms_bt.physics.sim import Simulation
    from arms_bt.scene import model
    from arms_bt.scene.model import SceneModel
    from arms_bt.world import pose, state
    from arms_bt.world.state import WorldState
else:
    sets = lazy_module("arms_bt.manipulation.sets")
    model = lazy_module("arms_bt.scene.model")
    pose = lazy_module("arms_bt.world.pose")
    state = lazy_module("arms_bt.world.state")

__all__ = ["GraspBehaviour"]


class GraspBehaviour(Behaviour):
    """A one-hand grasp from an offline set of T_object_site candidates, then a lift."""

    def candidates(self, scene: SceneModel, world: WorldState, objects: tuple[str, ...]) -> tuple[Candidate, ...]:
        return sets.load_set(objects[0], self.name).candidates

    def grip_at_contact(self, member: Member, objects: tuple[str, ...]) -> float:
        """The candidate's own grip travel where its set gives one (a gentle pinch), else fully closed."""
        c = next(c for c in sets.load_set(objects[0], self.name).candidates if c.id == member.candidate)
        return model.GRIP_CLOSED if c.grip is None else c.grip

    def poses(self, scene: SceneModel, world: WorldState, arm: str, objects: tuple[str, ...], c: Candidate) -> Poses:
        contact = world.objects[objects[0]] @ c.T
        return Poses(contact @ pose.translation(0.0, 0.0, -c.approach), contact, lift(contact, c.lift))

    def effect(self, scene: SceneModel, world: WorldState, member: Member, objects: tuple[str, ...]) -> WorldState:
        obj = objects[0]
        T_site_object = pose.inv(member.poses.contact) @ world.objects[obj]
        w = world.with_grasp(state.Grasp(member.arm, obj, T_site_object))
        return w.with_object(obj, member.poses.after @ T_site_object)

    def success(self, sim: Simulation, arm: str, objects: tuple[str, ...]) -> Outcome:
        obj = objects[0]
        if sim.holds(arm, obj):
            return Outcome(True, f"{arm} hand holds {obj}")
        return Outcome.failed(Reason.NOT_GRASPED, f"{arm} hand does not hold {obj} after {self.name}", obj)
