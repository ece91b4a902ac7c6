"""place(OBJECT, SURFACE): put the held object on a surface and let go, then retreat.

A candidate is T_surface_object, an object pose in the frame of the site
``SURFACE_surface``; the hand's contact pose follows from the grasp offset
that Gr records. The end-condition, read from physics, is that the object
rests on that surface: touching one of the surface's own geoms, its frame's
origin above the surface and inside the surface's bounds, at rest, and
touched by no hand. The same test is the final check of a run.

When Gr has both hands on the object (after ``bimanual_grasp``), the place is
done with both: ``beh place(bar, stand)`` needs no arm (it runs with the first
holder as master, or with ``arm ARM`` as master); the closed-chain carry,
the lowering, both hands opening and both retreating are in
``arms_bt/manipulation/two_hand_place.py``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from arms_bt.errors import Unsupported
from arms_bt.lazy import lazy_module
from arms_bt.manipulation.behaviour import Behaviour, Member, Outcome, Poses, held_by, lift
from arms_bt.manipulation.spec import BehaviourSpec
from arms_bt.reasons import Reason, Rejection

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

    from arms_bt.manipulation import bimanual, phases, sets, two_hand_place
    from arms_bt.manipulation.sets import Candidate
    from arms_bt.physics.sim import Simulation
    from arms_bt.planning.budget import Budget
    from arms_bt.planning.context import PlanningContext
    from arms_bt.scene.model import SceneModel
    from arms_bt.world import pose
    from arms_bt.world.state import WorldState
else:
    two_hand_place = lazy_module("arms_bt.manipulation.two_hand_place")
    bimanual = lazy_module("arms_bt.manipulation.bimanual")
    sets = lazy_module("arms_bt.manipulation.sets")
    pose = lazy_module("arms_bt.world.pose")

SPEC = BehaviourSpec("place", 2, 2, None, roles=("movable", "surface"),
                     doc="put the held primary on the secondary (a surface) and let go")

AT_REST_SPEED = 0.01  # [m/s]


class Place(Behaviour):
    spec = SPEC
    rank_by_motion = False  # the offline rank: the middle of the surface first
    lasting = True
    closes_hand = False

    def precondition(self, world: WorldState, arm: str, objects: tuple[str, ...]) -> Rejection | None:
        return held_by(world, arm, objects[0])

    def candidates(self, scene: SceneModel, world: WorldState, objects: tuple[str, ...]) -> tuple[Candidate, ...]:
        obj, surface = objects
        if surface not in scene.surfaces:
            raise Unsupported(f"{surface!r} has no surface to place on (the scene defines a site {surface}_surface for those that do)")
        return sets.load_set(obj, self.name, surface).candidates

    def poses(self, scene: SceneModel, world: WorldState, arm: str, objects: tuple[str, ...], c: Candidate) -> Poses:
        obj, surface = objects
        grasp = world.grasp_of(arm)
        assert grasp is not None and grasp.object == obj  # the precondition
        T_world_object = world.objects[surface] @ scene.surfaces[surface] @ c.T
        contact = T_world_object @ pose.inv(grasp.T_site_object)
        return Poses(lift(contact, c.approach), contact, contact @ pose.translation(0.0, 0.0, -c.lift))

    def plans_approach(self, world: WorldState, objects: tuple[str, ...]) -> bool:
        return len(world.holders_of(objects[0])) < 2  # both hands holding it: the carry moves both (two_hand_place)

    def resolve(self, ctx: PlanningContext, world: WorldState, member: Member, objects: tuple[str, ...],
                budget: Budget) -> Member | Rejection:
        if len(world.holders_of(objects[0])) < 2:
            return member
        return two_hand_place.resolve_carry(ctx, world, member, objects, budget)

    def arm_paths(self, member: Member) -> dict[str, NDArray[np.float64]]:
        return bimanual.arm_paths(member) if getattr(member, "slave", "") else {}

    def motion(self, member: Member, objects: tuple[str, ...]) -> tuple[phases.Phase, ...]:
        if getattr(member, "slave", ""):
            return two_hand_place.carry_motion(member, objects)
        return super().motion(member, objects)

    def effect(self, scene: SceneModel, world: WorldState, member: Member, objects: tuple[str, ...]) -> WorldState:
        if getattr(member, "slave", ""):
            return two_hand_place.carry_effect(scene, world, member, objects)
        grasp = world.grasp_of(member.arm)
        assert grasp is not None
        placed = member.poses.contact @ grasp.T_site_object
        return world.without_grasp(member.arm).with_object(objects[0], placed)

    def success(self, sim: Simulation, arm: str, objects: tuple[str, ...]) -> Outcome:
        return on_surface(sim, *objects)


def on_surface(sim: Simulation, obj: str, surface: str) -> Outcome:
    """Whether ``obj`` rests on ``surface``, read from MuJoCo (contacts, pose, velocity)."""
    sim.forward()
    scene = sim.scene
    p = sim.object_pose(obj)[:3, 3]
    lo, hi = sim.aabb(surface)
    top = (sim.object_pose(surface) @ scene.surfaces[surface])[2, 3] if surface in scene.surfaces else lo[2]
    geoms = scene.objects[obj].geoms
    hands = frozenset().union(*(a.geoms for a in scene.arms.values()))
    details: dict[str, object] = {"position": [round(float(v), 4) for v in p], "surface": surface}
    if sim.touching(geoms, hands):
        return Outcome.failed(Reason.TOUCHED, f"{obj} on {surface}: touched by a hand", obj, **details)
    if not sim.touching(geoms, scene.objects[surface].geoms):
        return Outcome.failed(Reason.NOT_SUPPORTED, f"{obj} on {surface}: not touching {surface}", obj, **details)
    if not (lo[0] < p[0] < hi[0] and lo[1] < p[1] < hi[1] and p[2] > top):
        return Outcome.failed(Reason.NOT_SUPPORTED, f"{obj} on {surface}: outside its bounds", obj, **details)
    speed = sim.object_speed(obj)
    if speed >= AT_REST_SPEED:
        return Outcome.failed(Reason.NOT_AT_REST, f"{obj} on {surface}: still moving ({speed:.3f} m/s)", obj, **details)
    return Outcome(True, f"{obj} rests on {surface}", None, details)


BEHAVIOUR = Place
