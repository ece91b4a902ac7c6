"""The idle arm out of the way: moved to its rest pose only when it blocks the arm that acts.

A beh plans one arm; the other arm is part of the world where it last
stopped (an arm that just placed something stays above it after its
retreat). Where some candidates of the beh's manipulation set were rejected
for touching the other arm, and that arm holds nothing and is not at its rest
pose already, the other arm's path to its rest pose is planned (OMPL, the
acting arm still) and the set is generated again in the world where it rests:
at once when no candidate survived, else once the survivors are exhausted
(each failed to plan, or a later linked member failed from it), and then only
for the candidates that the arm blocked. Each member found so carries the idle arm's move
(``Member.idle``): PLAN ARM TO POSE plans in the world after it, MOVE ARM
USING PLAN performs it first (simulated on W_model, tracked in MuJoCo), so
verification predicts, and execution does, the same. An idle arm that does
not block stays where it is.

The rest pose is the scene's ``<numeric name="arms_bt:rest:ARM" data="7 joint values"/>``
where declared, else the scene's home pose.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from arms_bt.executive.plan import ManipulationSetResult
from arms_bt.manipulation.behaviour import IdleMove, Member
from arms_bt.manipulation.phases import CONTROL_DT
from arms_bt.planning.budget import Budget
from arms_bt.planning.context import PlanningContext, moved
from arms_bt.planning.timing import TimingError, time_path
from arms_bt.reasons import Reason
from arms_bt.world.state import WorldState

__all__ = ["after_idle_move", "blocked_by_idle_arm", "blocking_arm", "clear_idle_arm", "only", "rest_pose", "with_idle_move"]

AT_REST = 1e-3  # [rad] an arm this close to its rest pose is at rest


def rest_pose(ctx: PlanningContext, arm: str) -> NDArray[np.float64]:
    """The arm's declared rest pose (arms_bt:rest:ARM), else the scene's home pose, shape (7,)."""
    m = ctx.scene.model
    name = f"arms_bt:rest:{arm}"
    for i in range(m.nnumeric):
        if m.numeric(i).name == name:
            return np.array(m.numeric(i).data, dtype=float)
    return np.asarray(ctx.scene.home, dtype=float)


def blocked_by_idle_arm(ctx: PlanningContext, world: WorldState, arm: str,
                        result: ManipulationSetResult) -> tuple[str, frozenset[str]] | None:
    """The other arm and the candidates rejected for touching it, where moving it to its rest pose could help (it
    holds nothing and is not at rest already); None if no candidate was blocked so."""
    for other in ctx.scene.arms:
        if other == arm or world.grasp_of(other) is not None:
            continue
        if float(np.max(np.abs(world.arms[other] - rest_pose(ctx, other)))) <= AT_REST:
            continue
        ids = frozenset(t.candidate for t in result.rejected
                        if t.outcome.reason is Reason.IN_COLLISION and f"the {other} arm" in t.outcome.detail)
        if ids:
            return other, ids
    return None


def blocking_arm(ctx: PlanningContext, world: WorldState, arm: str, result: ManipulationSetResult) -> str | None:
    """The other arm, if the set came out empty with candidates rejected for touching it and moving it could help."""
    found = None if result.members else blocked_by_idle_arm(ctx, world, arm, result)
    return found[0] if found is not None else None


def only(result: ManipulationSetResult, ids: frozenset[str]) -> ManipulationSetResult:
    """The part of a set that concerns the candidates ``ids``: their members, their rejections and counts."""
    rejected = tuple(t for t in result.rejected if t.candidate in ids)
    return replace(result, members=tuple(m for m in result.members if m.id in ids), rejected=rejected,
                   counts=Counter(t.outcome for t in rejected), left_out=0)


def clear_idle_arm(ctx: PlanningContext, world: WorldState, idle: str, budget: Budget) -> tuple[WorldState, IdleMove] | None:
    """The world with ``idle`` at its rest pose and the move that takes it there, or None if no path does."""
    rest = rest_pose(ctx, idle)
    checker = ctx.checker(world, idle)
    result = ctx.planner[idle].plan(checker.valid, world.arms[idle], rest, max_checks=budget.left, timeout=budget.wall_left)
    budget.spend(checks=result.checks, rrt_queries=1)
    if not result.solved:
        return None
    try:
        timed = time_path(result.path, CONTROL_DT)
    except TimingError:
        return None
    return moved(ctx, world, idle, rest), IdleMove(idle, result.path, timed)


def with_idle_move(result: ManipulationSetResult, move: IdleMove) -> ManipulationSetResult:
    return replace(result, members=tuple(replace(m, idle=move) for m in result.members))


def after_idle_move(ctx: PlanningContext, world: WorldState, member: Member) -> WorldState:
    """The world in which the member's arm is planned: with the idle arm moved away first, if it is."""
    move = member.idle
    if move is None:
        return world
    assert isinstance(move, IdleMove)
    return moved(ctx, world, move.arm, move.waypoints[-1])
