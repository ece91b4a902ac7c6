"""Free motion of two arms at once: one OMPL query in the joint space of both arms (14 DOF here).

The state is the arms' joint values side by side, in the order of ``arms``
(7 each); the validity check is the batched checker of both arms
(``collision.ArmsCollisionChecker``): each arm against itself, the arms
against each other, each held object against the other arm, the other held
object and the world. The planner is the one-arm ``JointPlanner`` on the
product box of the arms' joint limits (RRTConnect, LBKPIECE1 for what it does
not solve within its share, the same work budget and the same fine re-check
of the returned path), so both arms move along one path and never collide.

``plan_in_turn`` is the baseline the benchmark sets beside it: the arms
planned one after the other (the first with the second at its start, then
the second with the first at its goal), which is what arms-bt did before.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from arms_bt.planning.collision import PLANNING_MARGIN, ArmCollisionChecker, ArmsCollisionChecker, Held
from arms_bt.planning.joint_planner import DEFAULT_MAX_CHECKS, DEFAULT_TIMEOUT, JointPlanner
from arms_bt.scene.model import SceneModel

__all__ = ["TwoArmPath", "TwoArmPlanner", "plan_in_turn"]


@dataclass(frozen=True)
class TwoArmPath:
    """A path of both arms together: waypoints (N, 7 x arms), the joints of ``arms[k]`` in columns 7k..7k+6."""

    arms: tuple[str, ...]
    solved: bool
    path: NDArray[np.float64]  # empty (0, 14) when not solved
    planning_time: float  # [s]
    checks: int  # states checked by the planners
    reason: str  # "" when solved, else why not

    def of(self, arm: str) -> NDArray[np.float64]:
        """The waypoints of one arm, shape (N, 7)."""
        k = self.arms.index(arm)
        dof = self.path.shape[1] // len(self.arms)
        return self.path[:, k * dof:(k + 1) * dof]


class TwoArmPlanner:
    """Plans the arms ``arms`` of a scene together, the rest of the scene fixed at ``qpos``."""

    def __init__(self, scene: SceneModel, arms: Sequence[str] = ("left", "right")) -> None:
        self.scene, self.arms = scene, tuple(arms)
        infos = [scene.arms[a] for a in self.arms]
        self.lower = np.concatenate([i.lower for i in infos])
        self.upper = np.concatenate([i.upper for i in infos])
        self._planner = JointPlanner(self.lower, self.upper)

    def checker(self, qpos: NDArray[np.float64], held: Mapping[str, Held] | None = None,
                margin: float = PLANNING_MARGIN, ignore_objects: frozenset[str] = frozenset()) -> ArmsCollisionChecker:
        return ArmsCollisionChecker(self.scene, self.arms, qpos, held, margin, ignore_objects)

    def stack(self, q: Mapping[str, NDArray[np.float64]]) -> NDArray[np.float64]:
        """The joint values of each arm (7,) side by side (14,)."""
        return np.concatenate([np.asarray(q[a], float) for a in self.arms])

    def plan(
        self, qpos: NDArray[np.float64], q_start: Mapping[str, NDArray[np.float64]], q_goal: Mapping[str, NDArray[np.float64]],
        held: Mapping[str, Held] | None = None, checker: ArmsCollisionChecker | None = None,
        max_checks: int = DEFAULT_MAX_CHECKS, timeout: float = DEFAULT_TIMEOUT,
    ) -> TwoArmPath:
        """Both arms from q_start to q_goal (per arm) along one collision-free path, or the reason there is none."""
        checker = checker if checker is not None else self.checker(qpos, held)
        r = self._planner.plan(checker.valid, self.stack(q_start), self.stack(q_goal), max_checks, timeout)
        path = r.path if r.solved else np.empty((0, len(self.lower)))
        return TwoArmPath(self.arms, r.solved, path, r.planning_time, r.checks, r.reason)


def plan_in_turn(
    scene: SceneModel, qpos: NDArray[np.float64], arms: Sequence[str],
    q_start: Mapping[str, NDArray[np.float64]], q_goal: Mapping[str, NDArray[np.float64]],
    max_checks: int = DEFAULT_MAX_CHECKS, timeout: float = DEFAULT_TIMEOUT,
) -> TwoArmPath:
    """The baseline for free motion (nothing held): each arm planned alone in turn, the others still (at their goal
    once planned, else their start); max_checks is each arm's budget, timeout the whole query's."""
    t0 = time.perf_counter()
    now = np.array(qpos, float)
    for a in arms:
        now[scene.arms[a].qpos_adr] = q_start[a]
    pieces, checks = [], 0
    for a in arms:
        info = scene.arms[a]
        checker = ArmCollisionChecker(scene, a, now)
        r = JointPlanner(info.lower, info.upper).plan(checker.valid, np.asarray(q_start[a], float), np.asarray(q_goal[a], float),
                                                       max_checks, max(0.0, timeout - (time.perf_counter() - t0)))
        checks += r.checks
        if not r.solved:
            return TwoArmPath(tuple(arms), False, np.empty((0, 7 * len(arms))), time.perf_counter() - t0, checks, f"{a}: {r.reason}")
        pieces.append((a, r.path))
        now[info.qpos_adr] = q_goal[a]
    rows = []  # one arm moves at a time: the others wait at their start, then at their goal
    for k, (_, p) in enumerate(pieces):
        for q in p:
            row = [np.asarray(q_goal[b] if j < k else q_start[b], float) for j, b in enumerate(arms)]
            row[k] = q
            rows.append(np.concatenate(row))
    return TwoArmPath(tuple(arms), True, np.array(rows), time.perf_counter() - t0, checks, "")
