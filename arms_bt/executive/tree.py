"""Compile a task (after define expansion) into a plain py_trees tree.

Task bodies, ``seq``, routes and define calls become Sequences; ``choose``
a Selector whose children keep the written order (the re-grasp routes);
``linked`` a LinkedSeq, the Sequence that verification searches jointly;
``beh`` the EXECUTE BEH SEQ subtree of atomic-task leaves (wrapped in a Retry
decorator when ``retry`` > 0). Every node gets a readable, unique ``node_id``.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import replace
from typing import Any

import py_trees
from py_trees.common import Status
from py_trees.composites import Composite

from arms_bt.dsl import ast as a
from arms_bt.executive import leaves
from arms_bt.executive.node import Identified, node_path
from arms_bt.executive.plan import NodeOptions
from arms_bt.manipulation.behaviours import get
from arms_bt.manipulation.call import Call

__all__ = ["BehRetry", "BehSeq", "ChooseNode", "LinkedSeq", "SeqNode", "TaskRoot", "compile_task", "node_path"]


class TaskRoot(Identified, py_trees.composites.Sequence):
    """A task's body: an implicit seq."""


class SeqNode(Identified, py_trees.composites.Sequence):
    """``seq``, a route, or a define call: members searched one after another (commitment)."""


class LinkedSeq(Identified, py_trees.composites.Sequence):
    """EXECUTE LINKED SEQ: members' choices searched jointly with backtracking.

    During execution, a member that fails having lost a fact that an earlier member established (the
    object dropped from the hand) does not fail the group: the executor names the member to re-enter
    at, and the group runs on from there (re-planned from W_est).
    """

    executor: Any = None

    def setup(self, **kwargs: Any) -> None:
        self.executor = kwargs.get("executor")

    def tick(self) -> Iterator[py_trees.behaviour.Behaviour]:
        for node in super().tick():
            if node is self and self.status == Status.FAILURE and self.executor is not None:
                index = self.executor.reentry(self)
                if index is not None:
                    for child in self.children[index:]:
                        if child.status != Status.INVALID:
                            child.stop(Status.INVALID)
                    self.current_child = self.children[index]
                    self.status = Status.RUNNING
            yield node


class ChooseNode(Identified, py_trees.composites.Selector):
    """Alternatives in order of preference."""


class BehSeq(Identified, py_trees.composites.Sequence):
    """EXECUTE BEH SEQ(behaviour, primary[, secondary]) [arm ARM]."""

    def __init__(self, name: str, behaviour: str, objects: tuple[str, ...], arm: str | None, options: NodeOptions) -> None:
        self.behaviour, self.objects, self.arm, self.options = behaviour, objects, arm, options
        own = {o.key for o in get(behaviour).options}
        self.own_options = tuple((k, v) for k, v in options.extra if k in own)  # the behaviour's own, as its Call holds them
        super().__init__(name, memory=True, children=[
            leaves.EstimateWorldState("ESTIMATE WORLD STATE"),
            leaves.GenerateManipulationSet("GENERATE MANIPULATION SET"),
            leaves.PlanArmToPose("PLAN ARM TO POSE"),
            leaves.MoveArmUsingPlan("MOVE ARM USING PLAN"),
            leaves.MoveForBehavior("MOVE FOR BEHAVIOR"),
        ])


    def call(self, arm: str) -> Call:
        """The behaviour's Call at this node, performed by ``arm``."""
        return Call(self.objects, arm, self.own_options)


class BehRetry(Identified, py_trees.decorators.Retry):
    """Re-attempts a beh at execution time (``retry`` option); its id is the beh's with " [retry]"."""


def apply_options(base: NodeOptions, options: tuple[a.Option, ...]) -> NodeOptions:
    out = base
    extra = dict(base.extra)
    for o in options:
        key, value = o.key.text, o.normalized
        if key == "max_candidates":
            out = replace(out, max_candidates=int(value))
        elif key == "timeout":
            out = replace(out, timeout=float(value))
        elif key == "retry":
            out = replace(out, retry=int(value))
        elif key == "tolerance":
            out = replace(out, tolerance=float(value))
        else:
            extra[key] = value
    return replace(out, extra=tuple(sorted(extra.items())))


def compile_task(task: a.Task) -> TaskRoot:
    """The py_trees tree of an expanded task (no Call nodes left)."""
    root = TaskRoot(task.name.text, memory=True)
    root.node_id = task.name.text
    # Iterative over an explicit stack: the checker bounds depth, but deep trees must not recurse.
    stack: list[tuple[Composite, tuple[a.Stmt, ...], NodeOptions]] = [(root, task.body, NodeOptions())]
    seen: dict[tuple[str, str], int] = {}  # (parent id, name) -> siblings of that name so far: "#2" for the second
    while stack:
        parent, body, opts = stack.pop()
        for stmt in body:
            node, inner, inner_opts = _node(stmt, opts)
            target = node.decorated if isinstance(node, BehRetry) else node
            assert isinstance(target, Identified) and isinstance(node, Identified)
            parent_id = node_path(parent)
            seen[(parent_id, target.name)] = count = seen.get((parent_id, target.name), 0) + 1
            target.node_id = f"{parent_id}/{target.name}" + (f"#{count}" if count > 1 else "")
            if node is not target:
                node.node_id = f"{target.node_id} [{node.name.split()[0]}]"
            parent.add_child(node)
            if inner:
                assert isinstance(target, Composite)
                stack.append((target, inner, inner_opts))
    return root


def _node(stmt: a.Stmt, opts: NodeOptions) -> tuple[py_trees.behaviour.Behaviour, tuple[a.Stmt, ...], NodeOptions]:
    """The node for one statement, the statements inside it, and the options they inherit."""
    if isinstance(stmt, a.Estimate):
        return leaves.EstimateWorldState("estimate"), (), opts
    if isinstance(stmt, a.Beh):
        o = apply_options(opts, stmt.options)
        objects = tuple(n.text for n in stmt.objects)
        arm = stmt.arm.text if stmt.arm else None
        name = f"{stmt.behaviour.text}({', '.join(objects)})" + (f" arm {arm}" if arm else "")
        beh = BehSeq(name, stmt.behaviour.text, objects, arm, o)
        if o.retry > 0:
            return BehRetry(f"retry {name}", beh, num_failures=o.retry + 1), (), o
        return beh, (), o
    o = apply_options(opts, stmt.options)
    if isinstance(stmt, a.Seq):
        return SeqNode("seq", memory=True), stmt.body, o
    if isinstance(stmt, a.Linked):
        return LinkedSeq("linked", memory=True), stmt.body, o
    if isinstance(stmt, a.Choose):
        return ChooseNode("choose", memory=True), stmt.alternatives, o
    if isinstance(stmt, a.Route):
        return SeqNode(f"route {stmt.name.text}", memory=True), stmt.body, o
    if isinstance(stmt, a.Expanded):
        return SeqNode(stmt.label, memory=True), stmt.body, o
    raise TypeError(f"cannot compile {type(stmt).__name__}: expand defines first")
