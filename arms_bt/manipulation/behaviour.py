"""The Behaviour base: everything that one behaviour of the library is, in one place.

A behaviour module (``arms_bt/manipulation/behaviours/NAME.py``) holds its ``SPEC`` (what the task language
checks: objects, roles, arms, its own options) and a subclass of :class:`Behaviour`. Every part receives the
node's :class:`~arms_bt.manipulation.call.Call` (its objects, the arm, the behaviour's own options in SI
units) and sees one world:

- ``precondition(world, call)``: what must hold before any candidate is tried (a place needs the object in
  this hand; nothing linked in L may be moved), on the world verification or a re-plan starts the node from
  (W_model, or W_est when re-planning);
- ``candidates(scene, world, call)``: its manipulation set, made offline from the object models
  (``models/manipulation/OBJECT/NAME.json``), possibly filtered by the world (which hand holds what);
- ``poses(scene, world, call, candidate)``: where a candidate puts the tool site, in that same world: the
  pre-pose that PLAN ARM TO POSE must reach, the contact pose, the poses the behaviour's own motion passes,
  and the after-pose (lifted, retreated);
- ``resolve(ctx, world, call, member, budget)``: what the member needs beyond its arm's IK and collision
  checks (a second arm's poses and paths); by default nothing;
- ``motion(call, member)``: the expected motion as phases (approach, hand actions, moves, retreat), which
  W_model simulates and MuJoCo executes alike. The default is approach, close (or open) the hand, leave;
  override it when the behaviour's hand does anything else (a trigger, a push, a second arm);
- ``effect(scene, world, call, member)``: the end-conditions on W_model (Gr, L, object poses), applied to the
  world the motion was simulated on;
- ``success(sim, call, member, predicted)``: the same end-conditions read from physics (contacts, poses,
  joint values), given the member that ran and the W_model that verification predicted after it (so that a
  relative end-condition, "moved 10 cm", can be read); it also serves the final check of a run.

Instances are shared: :func:`arms_bt.manipulation.behaviours.implementation` makes one per name per process,
so an instance may cache only what is a pure function of its inputs (a set read from disk), never state of a
run. Verification, execution, reports and pictures treat every behaviour alike: nothing outside
``arms_bt.manipulation`` switches on a behaviour's name. This module is imported by ``arms-bt check``: heavy
modules load on first use (arms_bt/manipulation/parts.py).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, ClassVar

from arms_bt.lazy import lazy_module
from arms_bt.reasons import Reason, Rejection

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

    from arms_bt.manipulation import phases
    from arms_bt.manipulation.call import Call
    from arms_bt.manipulation.sets import Candidate
    from arms_bt.manipulation.spec import BehaviourSpec
    from arms_bt.physics.sim import Simulation
    from arms_bt.planning.budget import Budget
    from arms_bt.planning.context import PlanningContext
    from arms_bt.planning.timing import Trajectory
    from arms_bt.scene import model
    from arms_bt.scene.model import SceneModel
    from arms_bt.world import pose
    from arms_bt.world.pose import Mat4
    from arms_bt.world.state import WorldState
else:  # not from parts.py: parts names the two-arm modules, which import this one (a ring the layers test refuses)
    model = lazy_module("arms_bt.scene.model")
    phases = lazy_module("arms_bt.manipulation.phases")
    pose = lazy_module("arms_bt.world.pose")

__all__ = ["Behaviour", "IdleMove", "Member", "Outcome", "Poses", "free_to_move", "held_by", "held_by_none", "lift"]


@dataclass(frozen=True)
class Poses:
    """Tool-site poses T_world_site of one candidate: where its motion passes."""

    pre: Mat4  # the planned path ends here
    contact: Mat4  # where the hand acts (fingers close or open, the socket seats)
    after: Mat4  # lifted or retreated
    via: tuple[Mat4, ...] = ()  # poses the behaviour's own motion passes between contact and after


@dataclass(frozen=True)
class IdleMove:
    """The idle arm's move out of the way, before the acting arm's planned path (arms_bt/executive/idle_arm.py)."""

    arm: str
    waypoints: NDArray[np.float64]  # shape (N, 7)
    trajectory: Trajectory


@dataclass(frozen=True)
class Member:
    """One entry m of a manipulation set M, resolved for an arm in a world: its candidate, the arm's poses and joint values."""

    candidate: Candidate
    arm: str
    poses: Poses
    q_pre: NDArray[np.float64]  # shape (7,)
    q_contact: NDArray[np.float64]
    q_after: NDArray[np.float64]
    cost: float  # [rad] joint distance of q_pre from the arm's current values
    q_via: tuple[NDArray[np.float64], ...] = ()  # one per Poses.via
    idle: IdleMove | None = None  # the other arm's move out of the way first, where it blocked this member

    @property
    def id(self) -> str:
        """The candidate's id in its set (what reports and recordings name)."""
        return self.candidate.id

    @property
    def rank(self) -> int:
        return self.candidate.rank


@dataclass(frozen=True)
class Outcome:
    """A behaviour's end-conditions as read from physics: ok, or the reason they do not hold."""

    ok: bool
    message: str
    rejection: Rejection | None = None
    details: dict[str, object] = field(default_factory=dict)  # measured values (positions, contacts) for reports

    @classmethod
    def failed(cls, reason: Reason, message: str, detail: str = "", **details: object) -> Outcome:
        return cls(False, message, Rejection(reason, detail), dict(details))


class Behaviour(ABC):
    """The base of every executable behaviour: the abstract parts each one must give, defaults for the rest."""

    spec: ClassVar[BehaviourSpec]
    rank_by_motion: ClassVar[bool] = True
    """Rank the set by the joint distance of its pre-poses from the arm (else by the offline rank)."""
    closes_hand: ClassVar[bool] = True
    """The hand closes at the contact pose (a grasp), else opens (a place)."""
    lasting: ClassVar[bool] = False
    """Its success is a state that must still hold at the end of a run (a place), checked again then."""

    @property
    def name(self) -> str:
        return self.spec.name

    def precondition(self, world: WorldState, call: Call) -> Rejection | None:
        """Why no candidate can work for ``call.arm`` in ``world``, or None."""
        return None

    @abstractmethod
    def candidates(self, scene: SceneModel, world: WorldState, call: Call) -> tuple[Candidate, ...]:
        raise NotImplementedError

    @abstractmethod
    def poses(self, scene: SceneModel, world: WorldState, call: Call, c: Candidate) -> Poses:
        raise NotImplementedError

    def resolve(self, ctx: PlanningContext, world: WorldState, call: Call, member: Member, budget: Budget) -> Member | Rejection:
        """A member whose arm's poses passed IK and collision checks, completed with what the behaviour needs
        beyond that arm (a second arm's poses and paths), or the reason it cannot be; by default as it is."""
        return member

    def plans_approach(self, world: WorldState, call: Call) -> bool:
        """PLAN ARM TO POSE brings the arm to the pre-pose (True); False for a motion of both arms that starts where
        the arms are (a two-hand grasp or carry): its ``resolve`` plans all of it, and the arm's planned path stays put."""
        return True

    def arm_paths(self, member: Member) -> dict[str, NDArray[np.float64]]:
        """Joint paths (N, 7) per arm that the behaviour's own motion follows beyond its arm's planned path (both
        arms' legs of a two-hand motion), for pictures; none by default."""
        return {}

    def touches(self, call: Call) -> frozenset[str]:
        """Objects that the behaviour's own motion may touch (left out of its collision checks)."""
        return frozenset(call.objects)

    def motion(self, call: Call, member: Member) -> tuple[phases.Phase, ...]:
        """The expected motion from the pre-pose: approach, hand action, leave.

        The monitor watches that a grasp keeps its object in the hand as it lifts, and that a place
        keeps it until it lets go.
        """
        obj, touches = (call.primary,), self.touches(call)
        return (
            phases.ArmMotion.between(member.arm, member.q_pre, member.q_contact, keeps=() if self.closes_hand else obj,
                                     touches=touches),
            phases.HandAction(member.arm, "grip", self.grip_at_contact(call, member), watch=phases.Watch(touches=touches)),
            phases.ArmMotion.between(member.arm, member.q_contact, *member.q_via, member.q_after,
                                     keeps=obj if self.closes_hand else (), touches=touches),
        )

    def grip_at_contact(self, call: Call, member: Member) -> float:
        """Finger travel [m] the hand is commanded to at the contact pose: closed for a grasp, open for a place."""
        return model.GRIP_CLOSED if self.closes_hand else model.GRIP_OPEN

    @abstractmethod
    def effect(self, scene: SceneModel, world: WorldState, call: Call, member: Member) -> WorldState:
        """W_model after the behaviour (its motion already simulated): Gr, L and object poses."""
        raise NotImplementedError

    @abstractmethod
    def success(self, sim: Simulation, call: Call, member: Member, predicted: WorldState) -> Outcome:
        """The end-conditions read from MuJoCo, after ``member``'s motion; ``predicted``: W_model after it."""
        raise NotImplementedError

    def lasting_key(self, call: Call) -> str:
        """The object whose state the behaviour leaves (the final check reads each object's last behaviour, if lasting)."""
        return call.primary


def held_by(world: WorldState, arm: str, obj: str) -> Rejection | None:
    """NOT_HELD unless ``arm`` holds ``obj`` in ``world`` (the precondition of place and of tool use)."""
    grasp = world.grasp_of(arm)
    if grasp is None or grasp.object != obj:
        return Rejection(Reason.NOT_HELD)
    return None


def free_to_move(world: WorldState, obj: str) -> Rejection | None:
    """LINKED while ``obj`` is linked (L) to another object (a nut on its bolt): nothing may grasp, push or lift it
    until a behaviour whose effect breaks the link has run. W_model's L in verification, W_est's (read from
    physics: the thread's state) when re-planning."""
    to = next((b for a, b in world.links if a == obj), None)
    return Rejection(Reason.LINKED, f"{obj}: on {to}") if to is not None else None


def held_by_none(world: WorldState, obj: str) -> Rejection | None:
    """STILL_HELD while a hand holds ``obj`` in ``world`` (the precondition of what takes it from where it lies)."""
    holder = world.holder_of(obj)
    return Rejection(Reason.STILL_HELD, f"{obj} is in the {holder} hand already") if holder is not None else None


def lift(T: Mat4, dz: float) -> Mat4:
    """T moved by dz [m] along world z."""
    return pose.translation(0.0, 0.0, dz) @ T
