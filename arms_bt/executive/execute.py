"""Execution: tick the compiled tree in MuJoCo, following the verified plan.

Before each beh the estimator gives W_est; when it drifted from the W_model
that verification predicted there by more than the node's tolerance (or the
grasp state differs, or the beh is retried after a failure), the beh is
re-verified from W_est with a fresh manipulation set and plan (with the rest
of its linked group). Alternatives that verification did not choose fail at
once, without moving, unless the chosen route failed during execution: then
the Selector's next routes are tried from where the world now is, each beh
re-verified from W_est as it comes. The atomic tasks themselves live in
executive/atomic.py; the leaves call them with this executor's world.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import py_trees
from py_trees.common import Status

from arms_bt.executive.context import PlanningContext
from arms_bt.executive.plan import BehStep, Failure, Plan
from arms_bt.executive.tree import BehSeq, ChooseNode, LinkedSeq, node_path
from arms_bt.executive.verify import Verifier, unwrap
from arms_bt.executive.worlds import PhysicalWorld
from arms_bt.manipulation.behaviour import Outcome
from arms_bt.reasons import Reason
from arms_bt.world.state import WorldState, drift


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
    ran: list[str] = field(default_factory=list)  # beh nodes whose behaviour ran to its end, in order
    outcomes: dict[str, Outcome] = field(default_factory=dict)  # the last outcome of each beh that ran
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
        if step is None and not self._on_route(beh):
            return False, Reason.OFF_ROUTE.value
        w_est = self.world.estimate()
        why = None
        if step is None:
            why = "falling back to this route"
            self.plan.routes.update(_routes_above(beh))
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
            self.failure = verifier.blame(0)
            self._fall_back(beh)
            return False, f"{Reason.REPLAN_FAILED.value}: {self.failure.message if self.failure else 'no plan'}"
        _, steps, routes = solution
        self.steps.update({s.node: s for s in steps})
        self.plan.routes.update(dict(routes))
        return True, f"re-planned: {why}"

    def _on_route(self, beh: BehSeq) -> bool:
        """False inside an alternative that verification did not choose (unless the chosen one failed since)."""
        return all(choose in self.fallback or self.plan.routes.get(choose) in (None, route)
                   for choose, route in _routes_above(beh).items())

    def _fall_back(self, beh: BehSeq) -> None:
        """A beh failed during execution: every enclosing choose may now try its other routes from W_est."""
        self.fallback.update(_routes_above(beh))

    def step(self, beh: BehSeq) -> BehStep:
        return self.steps[beh.node_id]

    def conclude(self, beh: BehSeq, outcome: Outcome) -> None:
        """MOVE FOR BEHAVIOR ended with ``outcome`` (read from physics)."""
        self.ran.append(beh.node_id)
        self.outcomes[beh.node_id] = outcome
        if not outcome.ok:
            reason = outcome.rejection.reason if outcome.rejection else Reason.NOT_GRASPED
            self.failure = Failure(beh.node_id, reason, outcome.message)
            self._fall_back(beh)
        self.log(beh.node_id, outcome.message)

    def on_executed_route(self, node: str) -> bool:
        """Whether the beh ``node`` lies on the routes that execution took (or would take) at every choose."""
        for choose, route in self.plan.routes.items():
            if node.startswith(choose + "/") and not (node.startswith(f"{choose}/{route}/") or node == f"{choose}/{route}"):
                return False
        return True

    def hold(self) -> None:
        self.world.sim.hold()


def _routes_above(beh: BehSeq) -> dict[str, str]:
    """The route that holds beh at every enclosing choose: {choose id: route name}."""
    out = {}
    node: py_trees.behaviour.Behaviour = beh
    while node.parent is not None:
        parent = node.parent
        if isinstance(parent, ChooseNode):
            out[parent.node_id] = unwrap(node).name
        node = parent
    return out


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

    try:
        for _ in range(max_ticks):
            tree.tick(post_tick_handler=record)
            if root.status in (Status.SUCCESS, Status.FAILURE):
                break
    except BaseException:  # an interrupt (SIGINT, SIGTERM) or a bug: stop the tree, then let it through
        stop_tree(root, executor)
        raise
    return root.status


def stop_tree(root: py_trees.behaviour.Behaviour, executor: Executor) -> None:
    """Terminate every node that is running, once each (py_trees' stop), hold the arms, log what was stopped."""
    running = [node_path(n) for n in root.iterate() if n.status == Status.RUNNING]
    executor.hold()
    root.stop(Status.INVALID)
    executor.hold()
    for node_id in running:
        executor.log(node_id, "INVALID: interrupted while running")
