"""Kinematic verification: a depth-first search of the compiled tree on W_model.

Preferred children first; each node is simulated on its parent's output;
on failure the search backtracks to the nearest parent with an unexplored
child or an unfinished iteration. A ``seq`` (and a task body, route or call)
commits to the first solution of each member; a ``linked`` group re-enters
earlier members for their next choice; a ``choose`` tries its alternatives in
order. The search runs over the tree's structure, outside ticking, and
records its choices in a Plan that execution then follows.
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Iterator

import numpy as np
import py_trees

from arms_bt.errors import Unsupported
from arms_bt.executive.atomic import generate_manipulation_set, plan_arm_to_pose
from arms_bt.executive.context import PlanningContext
from arms_bt.executive.plan import EMPTY_SET, IN_COLLISION, NO_PATH, PLANNED, BehStep, Failure, Plan, Tried
from arms_bt.executive.tree import BehSeq, ChooseNode, LinkedSeq
from arms_bt.executive.worlds import ModelWorld
from arms_bt.manipulation.behaviours import REGISTRY
from arms_bt.world.state import WorldState

Solution = tuple[WorldState, tuple[BehStep, ...], tuple[tuple[str, str], ...]]


def unwrap(node: py_trees.behaviour.Behaviour) -> py_trees.behaviour.Behaviour:
    return node.decorated if isinstance(node, py_trees.decorators.Decorator) else node


class Verifier:
    def __init__(self, ctx: PlanningContext) -> None:
        self.ctx = ctx
        self.failures: dict[str, Failure] = {}
        self.tried: dict[str, list[Tried]] = {}

    def verify(self, root: py_trees.behaviour.Behaviour, world: WorldState) -> Plan:
        plan = Plan()
        solution = next(self.solve(root, world), None)
        plan.failures = list(self.failures.values())
        plan.tried = self.tried
        if solution is not None:
            final, steps, routes = solution
            plan.steps = {s.node: s for s in steps}
            plan.routes = dict(routes)
            plan.final = final
        return plan

    def solve(self, node: py_trees.behaviour.Behaviour, world: WorldState) -> Iterator[Solution]:
        """Every solution of the subtree at node from world, preferred first."""
        node = unwrap(node)
        if isinstance(node, BehSeq):
            yield from self._beh(node, world)
        elif isinstance(node, ChooseNode):
            for child in node.children:
                for w, route_steps, route_choices in self.solve(child, world):
                    yield w, route_steps, ((node.node_id, unwrap(child).name),) + route_choices
        elif isinstance(node, LinkedSeq):
            yield from self.solve_linked(node.children, world)
        elif isinstance(node, py_trees.composites.Sequence):
            steps: tuple[BehStep, ...] = ()
            routes: tuple[tuple[str, str], ...] = ()
            for child in node.children:
                first = next(self.solve(child, world), None)
                if first is None:
                    return
                world, more_steps, more_routes = first
                steps, routes = steps + more_steps, routes + more_routes
            yield world, steps, routes
        else:  # ESTIMATE WORLD STATE: W_model is observed perfectly
            yield world, (), ()

    def solve_linked(self, members: list, world: WorldState) -> Iterator[Solution]:
        """Joint solutions of linked members: each choice of the first, then the rest from the world it leaves."""
        if not members:
            yield world, (), ()
            return
        for w, steps, routes in self.solve(members[0], world):
            for w2, steps2, routes2 in self.solve_linked(members[1:], w):
                yield w2, steps + steps2, routes + routes2

    def arms_for(self, beh: BehSeq, world: WorldState) -> list[str]:
        if beh.arm is not None:
            return [beh.arm]  # a place by another arm than the holder finds nothing: the search backtracks
        holder = world.holder_of(beh.objects[0])
        if holder is not None:
            return [holder]
        allowed = REGISTRY[beh.behaviour].arms or tuple(self.ctx.scene.arms)
        target = world.objects[beh.objects[0]][:3, 3]
        return sorted(allowed, key=lambda a: float(np.linalg.norm(self.ctx.scene.arm_base(a) - target)))

    def beh_steps(self, beh: BehSeq, world: WorldState) -> Iterator[tuple[BehStep, WorldState]]:
        """EXECUTE BEH SEQ on W_model: every (member, path) that works, in rank order."""
        counts: Counter[str] = Counter()
        opts = beh.options
        for arm in self.arms_for(beh, world):
            t0 = time.perf_counter()
            try:
                result = generate_manipulation_set(self.ctx, world, beh.behaviour, beh.objects, arm, opts.max_candidates)
            except Unsupported as exc:
                self._fail(beh, str(exc), counts)
                return
            counts.update(result.counts)
            tried = self.tried.setdefault(beh.node_id, [])
            tried.extend(result.rejected)
            for member in result.members:
                planned = plan_arm_to_pose(self.ctx, world, member, timeout=opts.timeout)
                if planned.trajectory is None or planned.waypoints is None:
                    reason = NO_PATH if planned.reason == NO_PATH else IN_COLLISION
                    counts[reason] += 1
                    tried.append(Tried(member.candidate, arm, member.poses.pre, reason))
                    continue
                tried.append(Tried(member.candidate, arm, member.poses.pre, PLANNED))
                model = ModelWorld(self.ctx, world)
                for _ in model.move_arm(arm, planned.trajectory):
                    pass
                for _ in model.behave(beh.behaviour, beh.objects, member):
                    pass
                step = BehStep(beh.node_id, beh.behaviour, beh.objects, member, planned.waypoints,
                               planned.trajectory, time.perf_counter() - t0, world, model.world)
                yield step, model.world
                t0 = time.perf_counter()
        total = sum(counts.values())
        if counts.get(NO_PATH):
            reason = f"no collision-free path within the timeout for {counts[NO_PATH]} of {total} candidates"
        else:
            reason = f"{EMPTY_SET}: all {total} candidates rejected"
        self._fail(beh, reason, counts)

    def _fail(self, beh: BehSeq, reason: str, counts: Counter[str]) -> None:
        self.failures.pop(beh.node_id, None)  # re-inserted: the last node to fail comes last
        self.failures[beh.node_id] = Failure(beh.node_id, reason, dict(sorted(counts.items())))

    def _beh(self, beh: BehSeq, world: WorldState) -> Iterator[Solution]:
        for step, after in self.beh_steps(beh, world):
            yield after, (step,), ()
