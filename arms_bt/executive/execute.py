"""Execution: tick the compiled tree in MuJoCo, following the verified plan.

Before each beh the estimator gives W_est; when it drifted from the W_model
that verification predicted there by more than the node's tolerance (or the
grasp state differs, or the beh is retried after a failure), the beh is
re-verified from W_est with a fresh manipulation set and plan. Alternatives
that verification did not choose fail at once, without moving, unless the
chosen route failed during execution: then the Selector's next routes are
tried from where the world now is, each beh re-verified from W_est as it
comes (one at a time: a fallback route's linked members are not searched
jointly yet).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

import numpy as np
import py_trees
from py_trees.common import Status

from arms_bt.executive.atomic import CONTROL_DT
from arms_bt.executive.context import PlanningContext
from arms_bt.executive.plan import BehStep, Failure, Plan
from arms_bt.executive.tree import BehSeq, ChooseNode, LinkedSeq, node_path
from arms_bt.executive.verify import Verifier, unwrap
from arms_bt.executive.worlds import PhysicalWorld
from arms_bt.manipulation.behaviours import REGISTRY
from arms_bt.planning.timing import time_path
from arms_bt.world.state import WorldState, drift

START_TOL = 0.05  # [rad] an arm this far from a path's start gets a fresh plan


@dataclass
class Event:
    time: float  # [s] simulation time
    node: str
    message: str


@dataclass
class Executor:
    ctx: PlanningContext
    plan: Plan
    world: PhysicalWorld
    steps: dict[str, BehStep] = field(default_factory=dict)
    events: list[Event] = field(default_factory=list)
    failure: Failure | None = None
    attempted: set[str] = field(default_factory=set)
    fallback: set[str] = field(default_factory=set)  # chooses whose verified route failed during execution
    on_event: Callable[[float, str, str], None] | None = None  # (sim time, node, message), e.g. a recorder

    def __post_init__(self) -> None:
        self.steps = dict(self.plan.steps)

    def log(self, node: str, message: str) -> None:
        self.events.append(Event(self.world.sim.time, node, message))
        if self.on_event is not None:
            self.on_event(self.world.sim.time, node, message)

    def estimate(self) -> WorldState:
        return self.world.estimate()

    def prepare(self, beh: BehSeq) -> tuple[bool, str]:
        """ESTIMATE WORLD STATE of a beh: re-plan it if W_est drifted from the prediction."""
        step = self.steps.get(beh.node_id)
        if step is None and not self._on_verified_route(beh):
            return False, "not on the route that verification chose"
        w_est = self.world.estimate()
        why = None
        if step is None:
            why = "falling back to this route"
        elif beh.node_id in self.attempted:
            why = "retry after a failure"
        else:
            d = drift(step.before, w_est, beh.objects)
            if d.exceeds(beh.options.tolerance):
                why = f"W_est drifted {d.position * 1000:.1f} mm from W_model" if not d.grasps_differ else "grasp state differs"
        self.attempted.add(beh.node_id)
        if why is None:
            return True, "W_est within tolerance"
        verifier = Verifier(self.ctx)
        linked, index = _linked_member(beh)
        if linked is not None:
            members = linked.children[index:]
            self.log(beh.node_id, f"re-planning the {len(members)} remaining member(s) of {linked.node_id}: {why}")
            solution = next(verifier.solve_linked(members, w_est), None)
        else:
            self.log(beh.node_id, f"re-planning: {why}")
            solution = next(verifier.solve(beh, w_est), None)
        if solution is None:
            self.failure = verifier.failures.get(beh.node_id) or next(reversed(verifier.failures.values()), None)
            self._fall_back(beh)
            return False, f"re-planning failed: {self.failure.reason if self.failure else 'no plan'}"
        _, steps, routes = solution
        self.steps.update({s.node: s for s in steps})
        self.plan.routes.update(dict(routes))
        return True, f"re-planned: {why}"

    def _on_verified_route(self, beh: BehSeq) -> bool:
        """False inside an alternative that verification did not choose (unless the chosen one failed since)."""
        node: py_trees.behaviour.Behaviour = beh
        while node.parent is not None:
            parent = node.parent
            if isinstance(parent, ChooseNode) and parent.node_id not in self.fallback:
                chosen = self.plan.routes.get(parent.node_id)
                if chosen is not None and unwrap(node).name != chosen:
                    return False
            node = parent
        return True

    def _fall_back(self, beh: BehSeq) -> None:
        """A beh failed during execution: every enclosing choose may now try its other routes from W_est."""
        node = beh.parent
        while node is not None:
            if isinstance(node, ChooseNode):
                self.fallback.add(node.node_id)
            node = node.parent

    def step(self, beh: BehSeq) -> BehStep:
        return self.steps[beh.node_id]

    def move_along_plan(self, beh: BehSeq) -> Iterator[None]:
        step = self.steps[beh.node_id]
        q_now = self.world.sim.data.qpos[self.ctx.scene.arms[step.arm].qpos_adr].copy()
        traj = step.path
        if np.max(np.abs(q_now - traj.q[0])) > 1e-4:
            traj = time_path(np.vstack([q_now, step.waypoints[1:]]), CONTROL_DT)
        return self.world.move_arm(step.arm, traj)

    def behave(self, beh: BehSeq) -> Iterator[None]:
        step = self.steps[beh.node_id]
        return self.world.behave(step.behaviour, step.objects, step.member)

    def check_end_conditions(self, beh: BehSeq) -> tuple[bool, str]:
        step = self.steps[beh.node_id]
        w = self.world.estimate()
        obj = step.objects[0]
        holder = w.holder_of(obj)
        if REGISTRY[step.behaviour].kind == "grasp":
            ok = holder == step.arm
            message = f"{step.arm} hand holds {obj}" if ok else f"{step.arm} hand does not hold {obj} after {step.behaviour}"
        else:
            ok = holder is None
            message = f"{obj} released" if ok else f"{obj} still held by the {holder} hand"
        if not ok:
            self.failure = Failure(beh.node_id, message, {})
            self._fall_back(beh)
        self.log(beh.node_id, message)
        return ok, message

    def hold(self) -> None:
        self.world.sim.hold()


def _linked_member(beh: BehSeq) -> tuple[LinkedSeq | None, int]:
    """The linked group that holds beh as a direct member (through a Retry decorator), and beh's index there."""
    node: py_trees.behaviour.Behaviour = beh
    if isinstance(node.parent, py_trees.decorators.Decorator):
        node = node.parent
    parent = node.parent
    if isinstance(parent, LinkedSeq):
        return parent, parent.children.index(node)
    return None, 0


def tick_to_end(root: py_trees.behaviour.Behaviour, executor: Executor, max_ticks: int = 100_000) -> Status:
    """Tick until the root finishes; status changes go to the executor's event log."""
    tree = py_trees.trees.BehaviourTree(root)
    tree.setup(executor=executor)
    last: dict[str, Status] = {}

    def record(t: py_trees.trees.BehaviourTree) -> None:
        for node in t.root.iterate():
            node_id = node_path(node)
            if last.get(node_id) != node.status:
                last[node_id] = node.status
                if node.status != Status.INVALID:
                    executor.log(node_id, f"{node.status.value}" + (f": {node.feedback_message}" if node.feedback_message else ""))

    for _ in range(max_ticks):
        tree.tick(post_tick_handler=record)
        if root.status in (Status.SUCCESS, Status.FAILURE):
            break
    return root.status


