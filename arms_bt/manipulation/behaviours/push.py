"""push(OBJECT, SURFACE) with distance=LENGTH: slide the object along the surface with the closed hand; no grasp.

A candidate is T_object_site: the tool site behind one of the object's side faces, the hand pointing down
with its fingers closed and one finger's outer face against the object (site y, the fingers' closing axis, is
the push direction: the face's inward normal), its fingertips a few millimetres above the surface. One pad
pushes: the pads are never on two sides of the object, so touch never reads it as held. The expected motion: close the empty
hand at the pre-pose above; come down behind the face; push along site x by ``distance`` plus the gap to
the face (through PUSH_STEPS poses, so that the joint-space legs stay on the straight line); back off
BACK_OFF; lift clear. The object's swept path is collision-checked with the object riding on the hand
(the surface left out), so a push into another object is refused in verification.

On W_model the end-condition is the object moved by ``distance`` along the push, Gr unchanged (the hand holds
nothing). In physics it is read from MuJoCo against that prediction: the object not in the hand, on the
surface, and within PUSH_TOLERANCE of where W_model has it.

The set is made from the object's geometry by :func:`generate` (a box the hand spans: one candidate per vertical
face).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from arms_bt.manipulation.behaviour import Behaviour, Member, Outcome, Poses, free_to_move, held_by_none, lift
from arms_bt.manipulation.parts import model, phases, pose, sets, state
from arms_bt.manipulation.spec import BehaviourSpec, OptionSpec
from arms_bt.reasons import Reason, Rejection

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

    from arms_bt.manipulation.call import Call
    from arms_bt.manipulation.set_geometry import SetSource
    from arms_bt.manipulation.sets import Candidate
    from arms_bt.physics.sim import Simulation
    from arms_bt.planning.budget import Budget
    from arms_bt.planning.context import PlanningContext
    from arms_bt.scene.model import SceneModel
    from arms_bt.world.pose import Mat4
    from arms_bt.world.state import WorldState

SPEC = BehaviourSpec(
    "push", 2, 2, None, roles=("movable", "surface"),
    options=(OptionSpec("distance", "length", "how far to slide the object along the surface", minimum=0.005, required=True),),
    doc="slide the primary along the secondary (a surface) by `distance`, pushing a side face with the closed hand; never grasped",
)

PUSH_STEPS = 4  # poses along the push (IK solved for each): joint-space legs between them stay near the straight line
BACK_OFF = 0.01  # [m] the hand draws back this far along the push before it lifts (lifting at the face drags it)
SETTLE_SHORT = 0.006  # [m] the push is commanded this much past its end, as remove_nut's seat is past the face (PRESS):
# the position servos push through a joint error (kp x error is the force that slides the block), and the leg counts
# as finished within SETTLE_TOL; measured (seed 0, 3 mm): the push leg ended 0.0098 rad behind, the hand 8 mm short
PUSH_TOLERANCE = 0.01  # [m] the object ends within this of where W_model has it
UPRIGHT = 0.94  # cos(20 deg): an object tilted further than this from resting on its base is not pushed
# the set's geometry (generate): the closed fingers, the leading one's outer face 12 mm ahead of the site along y
PAD_HALF_WIDTH = 0.012  # [m] the leading finger's outer face, closed, from the site along y (wam_arm.xml: pads 12 mm thick)
GAP = 0.005  # [m] the leading finger stops this far short of the face before the push
TIP_CLEARANCE = 0.008  # [m] fingertips above the surface
APPROACH = 0.10  # [m] the pre-pose above the contact pose
LIFT = 0.10  # [m]


class Push(Behaviour):
    spec = SPEC
    closes_hand = False  # nothing is grasped: the hand closes empty before the approach and stays closed

    def precondition(self, world: WorldState, call: Call) -> Rejection | None:
        held = free_to_move(world, call.primary) or held_by_none(world, call.primary)
        if held is not None:
            return held
        up = float(world.objects[call.primary][2, 2])  # the object's z against the world's: the set assumes it upright
        if up < UPRIGHT:
            return Rejection(Reason.NOT_UPRIGHT, f"{call.primary} tilted {_degrees(up):.0f} deg")
        return None

    def candidates(self, scene: SceneModel, world: WorldState, call: Call) -> tuple[Candidate, ...]:
        return sets.load_set(call.primary, self.name, frame="T_object_site").candidates

    def poses(self, scene: SceneModel, world: WorldState, call: Call, c: Candidate) -> Poses:
        contact = world.objects[call.primary] @ c.T
        d = direction(contact)
        reach = GAP + call.number("distance", 0.0) + SETTLE_SHORT  # the gap to the face first, then the object moves
        along = [_moved(contact, d, reach * (k + 1) / PUSH_STEPS) for k in range(PUSH_STEPS)]
        backed = _moved(along[-1], d, -BACK_OFF)
        return Poses(lift(contact, c.approach), contact, lift(backed, c.lift), (*along, backed))

    def resolve(self, ctx: PlanningContext, world: WorldState, call: Call, member: Member, budget: Budget) -> Member | Rejection:
        """The object's swept path, riding on the hand from the contact pose to the end of the push, free of
        everything but the surface it slides on (and the hand pushing it)."""
        from arms_bt.planning.explain import collision_partner

        obj, surface = call.objects
        T_site_object = pose.inv(member.poses.contact) @ world.objects[obj]
        riding = world.with_grasp(state.Grasp(call.arm, obj, T_site_object))  # for this check only: W_model's Gr stays
        checker = ctx.checker(riding, call.arm, ignore=frozenset({surface}), margin=0.0)
        legs = (member.q_contact, *member.q_via[:PUSH_STEPS])
        path = [q for a, b in zip(legs[:-1], legs[1:]) for q in phases.straight(a, b)]
        bad = next((q for q in path if not checker.valid(q)), None)
        budget.spend(checks=checker.checks)
        if bad is not None:
            partner = collision_partner(ctx.scene, call.arm, ctx.qpos(riding), bad, (obj, T_site_object), 0.0, frozenset({surface}))
            return Rejection(Reason.IN_COLLISION, f"{obj} pushed into {partner or 'something'}")
        return member

    def motion(self, call: Call, member: Member) -> tuple[phases.Phase, ...]:
        arm, touches = member.arm, self.touches(call)
        return (
            phases.HandAction(arm, "grip", model.GRIP_CLOSED, 0.3, phases.Watch(touches=frozenset())),
            phases.ArmMotion.between(arm, member.q_pre, member.q_contact, touches=touches),
            phases.ArmMotion.between(arm, member.q_contact, *member.q_via[:PUSH_STEPS], touches=touches),
            phases.ArmMotion.between(arm, member.q_via[PUSH_STEPS - 1], *member.q_via[PUSH_STEPS:], member.q_after, touches=touches),
        )

    def effect(self, scene: SceneModel, world: WorldState, call: Call, member: Member) -> WorldState:
        obj = call.primary
        d = direction(member.poses.contact) * call.number("distance", 0.0)
        return world.with_object(obj, pose.translation(*d) @ world.objects[obj])

    def success(self, sim: Simulation, call: Call, member: Member, predicted: WorldState) -> Outcome:
        import numpy as np

        obj, surface = call.objects
        sim.forward()
        distance, d = call.number("distance", 0.0), direction(member.poses.contact)
        p, target = sim.object_pose(obj)[:3, 3], predicted.objects[obj][:3, 3]
        moved = float((p - (target - d * distance)) @ d)
        off = float(np.linalg.norm((p - target)[:2]))
        details: dict[str, object] = {"position": [round(float(v), 4) for v in p], "moved": round(moved, 4),
                                      "target": [round(float(v), 4) for v in target]}
        if sim.holds(call.arm, obj):
            return Outcome.failed(Reason.STILL_HELD, f"{call.arm} hand holds {obj}: a push never grasps", obj, **details)
        if not sim.touching(sim.scene.objects[obj].geoms, sim.scene.objects[surface].geoms):
            return Outcome.failed(Reason.NOT_SUPPORTED, f"{obj} is not on {surface} after the push", obj, **details)
        if off > PUSH_TOLERANCE:
            return Outcome.failed(Reason.OFF_TARGET, f"{obj} moved {moved * 1000:.0f} mm of {distance * 1000:.0f} mm, "
                                  f"{off * 1000:.0f} mm from where the push should leave it", obj, **details)
        return Outcome(True, f"{obj} pushed {moved * 1000:.0f} mm along {surface}", None, details)


def direction(T_world_site: Mat4) -> NDArray[np.float64]:
    """The push direction: the site's y (the closing axis), level (a unit vector in the world's xy plane)."""
    import numpy as np

    d = np.array(T_world_site[:3, 1], dtype=float)
    d[2] = 0.0
    return d / max(float(np.linalg.norm(d)), 1e-9)


def _degrees(cos: float) -> float:
    import math

    return math.degrees(math.acos(max(-1.0, min(1.0, cos))))


def _moved(T: Mat4, d: NDArray[np.float64], s: float) -> Mat4:
    return pose.translation(*(d * s)) @ T


def generate(source: SetSource, obj: str) -> dict[str, Any] | None:
    """The push set of ``obj`` from its geometry: for a box resting on a face, one candidate behind each vertical
    face, pushing through the centre (the hand down, the leading finger's outer face square to it). None for other
    shapes. The leading finger starts GAP short of the face: the push covers that before the object moves."""
    import numpy as np

    from arms_bt.manipulation import set_geometry as g

    half = g.hand_box(source, obj)
    if half is None:
        return None
    height = -half[2] + TIP_CLEARANCE + g.PAD_REACH  # the site above the centre: fingertips TIP_CLEARANCE above the support
    out = []
    for k in range(4):
        yaw = k * np.pi / 2
        d = np.array([np.cos(yaw), np.sin(yaw), 0.0])  # the push direction, in the object's frame
        z = np.array([0.0, 0.0, -1.0])
        rot = np.column_stack([np.cross(d, z), d, z])
        behind = float(np.abs(d[:2]) @ half[:2]) + PAD_HALF_WIDTH + GAP
        out.append({"id": f"push_{k * 90}", "rank": k, "T": g.transform(rot, -d * behind + np.array([0.0, 0.0, height])),
                    "approach": APPROACH, "lift": LIFT})
    return {**g.header(obj, SPEC.name, __name__), "candidates": out}


BEHAVIOUR = Push
