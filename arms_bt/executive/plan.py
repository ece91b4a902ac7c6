"""The values that verification produces and execution follows."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # annotations only: compiling and rendering a tree must not load physics or toppra
    import numpy as np
    from numpy.typing import NDArray

    from arms_bt.manipulation.motions import Poses
    from arms_bt.planning.timing import Trajectory
    from arms_bt.world.state import WorldState

NO_IK = "no IK"
IN_COLLISION = "in collision"
NO_PATH = "no path within budget"
EMPTY_SET = "empty manipulation set"
NOT_HELD = "object not held by this arm"
PLANNED = "planned"


@dataclass(frozen=True)
class Member:
    """One entry m of a manipulation set M, resolved for an arm in a world."""

    candidate: str
    rank: int
    arm: str
    poses: Poses
    q_pre: NDArray[np.float64]  # shape (7,)
    q_contact: NDArray[np.float64]
    q_after: NDArray[np.float64]
    cost: float  # [rad] joint distance of q_pre from the arm's current values


@dataclass(frozen=True)
class Tried:
    """A candidate that verification looked at, and what became of it."""

    candidate: str
    arm: str
    T_world_pre: NDArray[np.float64]  # the pre-pose of the tool site, (4, 4)
    outcome: str  # NO_IK, IN_COLLISION, NO_PATH or PLANNED (a path was found; the plan's step says which was kept)


@dataclass(frozen=True)
class ManipulationSetResult:
    members: tuple[Member, ...]
    counts: Counter[str]  # candidates rejected per reason
    rejected: tuple[Tried, ...] = ()


@dataclass(frozen=True)
class NodeOptions:
    """Options that reach a node (nearer ones override)."""

    max_candidates: int | None = None
    timeout: float = 2.0  # [s] planning budget (outer wall-clock guard)
    retry: int = 1
    tolerance: float = 0.01  # [m]
    extra: tuple[tuple[str, object], ...] = ()


@dataclass(frozen=True)
class BehStep:
    """The verified choice at one beh node."""

    node: str  # the node's path in the tree, e.g. "pick_place/linked/power_grasp(block)"
    behaviour: str
    objects: tuple[str, ...]
    member: Member
    waypoints: NDArray[np.float64]  # PLAN ARM TO POSE: OMPL's simplified path, shape (N, 7)
    path: Trajectory  # the same path timed by toppra
    planning_time: float  # [s] generation and planning of this node
    before: WorldState  # predicted W_model before the node
    after: WorldState  # predicted W_model after it

    @property
    def arm(self) -> str:
        return self.member.arm


@dataclass(frozen=True)
class Failure:
    node: str
    reason: str
    counts: dict[str, int]


@dataclass
class Plan:
    """Choices of one verification: a step per beh node and a route per choose."""

    steps: dict[str, BehStep] = field(default_factory=dict)
    routes: dict[str, str] = field(default_factory=dict)
    failures: list[Failure] = field(default_factory=list)  # per node that failed last, in search order
    tried: dict[str, list[Tried]] = field(default_factory=dict)  # per beh node, every candidate looked at
    final: WorldState | None = None
