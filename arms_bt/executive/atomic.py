"""The planner's atomic tasks on a world state: GENERATE MANIPULATION SET and PLAN ARM TO POSE.

Both are pure functions of (context, world): verification calls them on
W_model, re-planning during execution calls them on W_est.
"""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass

import numpy as np

from arms_bt.executive.context import PlanningContext
from arms_bt.executive.plan import IN_COLLISION, NO_IK, NO_PATH, NOT_HELD, ManipulationSetResult, Member, Tried
from arms_bt.manipulation.behaviours import REGISTRY
from arms_bt.manipulation.motions import motion_of
from arms_bt.planning.joint_planner import DEFAULT_MAX_CHECKS
from arms_bt.planning.timing import Trajectory, time_path
from arms_bt.world.state import WorldState

MAX_JUMP = 0.9  # [rad] largest joint change allowed along a short Cartesian motion (else the IK flipped)
IK_RESTARTS = 4
CONTROL_DT = 0.002  # [s] trajectories are sampled at the physics step
BEHAVIOUR_SPEED = 0.5  # [rad/s] joint speed limit of the behaviour's own (contact) motions


def generate_manipulation_set(
    ctx: PlanningContext, world: WorldState, behaviour: str, objects: tuple[str, ...], arm: str,
    max_candidates: int | None = None,
) -> ManipulationSetResult:
    """M for (behaviour, objects, arm): candidates with IK at pre, contact and after poses, collision-free."""
    motion = motion_of(behaviour)
    ik = ctx.ik[arm]
    qpos = ctx.qpos(world)
    q_now = world.arms[arm]
    counts: Counter[str] = Counter()
    members = []
    rejected: list[Tried] = []
    held = world.grasp_of(arm)
    if REGISTRY[behaviour].kind == "place" and (held is None or held.object != objects[0]):
        counts[NOT_HELD] += 1
        return ManipulationSetResult((), counts)
    free = ctx.checker(world, arm)
    touching = ctx.checker(world, arm, ignore=frozenset(objects), margin=0.0)
    candidates = motion.candidates(ctx.scene, world, objects)
    if max_candidates is not None:
        candidates = candidates[:max_candidates]
    for c in candidates:
        poses = motion.poses(ctx.scene, world, arm, objects, c)
        pre = ik.solve(poses.pre, q_now, qpos, restarts=IK_RESTARTS, rng=ctx.rng)
        if not pre.success:
            counts[NO_IK] += 1
            rejected.append(Tried(c.id, arm, poses.pre, NO_IK))
            continue
        contact = ik.solve(poses.contact, pre.q, qpos)
        after = ik.solve(poses.after, contact.q, qpos) if contact.success else contact
        if not (contact.success and after.success) or _jump(pre.q, contact.q) > MAX_JUMP or _jump(contact.q, after.q) > MAX_JUMP:
            counts[NO_IK] += 1
            rejected.append(Tried(c.id, arm, poses.pre, NO_IK))
            continue
        if not free.valid(pre.q) or not all(touching.valid(q) for q in _between(pre.q, contact.q, after.q)):
            counts[IN_COLLISION] += 1
            rejected.append(Tried(c.id, arm, poses.pre, IN_COLLISION))
            continue
        cost = float(np.linalg.norm(pre.q - q_now))
        members.append(Member(c.id, c.rank, arm, poses, pre.q, contact.q, after.q, cost))
    key = (lambda m: (m.cost, m.rank)) if motion.rank_by_motion else (lambda m: (m.rank, m.cost))
    return ManipulationSetResult(tuple(sorted(members, key=key)), counts, tuple(rejected))


def _jump(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)))


def _between(*qs: np.ndarray, steps: int = 4) -> list[np.ndarray]:
    out = [qs[0]]
    for a, b in zip(qs[:-1], qs[1:]):
        out.extend(a + (b - a) * (i / steps) for i in range(1, steps + 1))
    return out


@dataclass(frozen=True)
class ArmPlanResult:
    waypoints: np.ndarray | None  # shape (N, 7)
    trajectory: Trajectory | None
    planning_time: float  # [s]
    reason: str  # "" on success


def plan_arm_to_pose(
    ctx: PlanningContext, world: WorldState, member: Member, timeout: float, max_checks: int = DEFAULT_MAX_CHECKS
) -> ArmPlanResult:
    """OMPL RRTConnect from the arm's values in world to member.q_pre, then toppra timing."""
    t0 = time.perf_counter()
    arm = member.arm
    checker = ctx.checker(world, arm)
    result = ctx.planner[arm].plan(checker.valid, world.arms[arm], member.q_pre, max_checks=max_checks, timeout=timeout)
    if not result.solved:
        reason = NO_PATH if "budget" in result.reason else f"{IN_COLLISION} ({result.reason})"
        return ArmPlanResult(None, None, time.perf_counter() - t0, reason)
    return ArmPlanResult(result.path, time_path(result.path, CONTROL_DT), time.perf_counter() - t0, "")


def behaviour_trajectories(member: Member) -> tuple[Trajectory, Trajectory]:
    """The behaviour's own motions: pre -> contact and contact -> after, slow and joint-interpolated."""
    approach = time_path(np.array([member.q_pre, member.q_contact]), CONTROL_DT, vmax=BEHAVIOUR_SPEED, amax=1.0)
    leave = time_path(np.array([member.q_contact, member.q_after]), CONTROL_DT, vmax=BEHAVIOUR_SPEED, amax=1.0)
    return approach, leave
