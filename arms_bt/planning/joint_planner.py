"""Joint-space planning of one arm with OMPL's RRTConnect (LBKPIECE1 for the queries it does not solve quickly).

When ``valid`` is the bound ``valid`` of a batched checker (ArmCollisionChecker),
OMPL checks each edge in one call of it (``validity.EdgeValidator``); any other
callable is called once per state. Either way a check is one state.

Planning is bounded by work first (a cap on validity checks, so that the same
query gives the same answer on any machine) and by wall time only as an outer
guard, as the task language's determinism rule asks. ``seed_planning``
re-seeds OMPL per session; the same sequence of queries then gives the same
paths.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache

import numpy as np
from numpy.typing import NDArray
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from arms_bt.planning.validity import EdgeValidator, batch_checker_of, state_validity

DEFAULT_MAX_CHECKS = 40_000
DEFAULT_TIMEOUT = 2.0  # [s] outer wall-clock guard
RESOLUTION = 0.05  # [rad] validity-check spacing while planning (about MoveIt's default share of the extent)
FINE_RESOLUTION = 0.01  # [rad] the final path is re-checked at this spacing before it is returned
RRT_CONNECT_CHECKS = 2_000  # RRTConnect's share of the budget; what it has not solved by then goes to LBKPIECE1

def seed_planning(seed: int) -> None:
    """Re-seed OMPL's seed generator: planners and samplers made after this draw from ``seed``.

    OMPL logs an error when it is re-seeded after its first random numbers
    (its RNG::setSeed still re-seeds the generator that later RNGs draw their
    seeds from, and each query here builds a new planner), so the log is
    silenced around the call. Every session calls this, so that its result
    does not depend on the sessions that ran before it in the same process.
    """
    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    ou.RNG.setSeed(int(seed) % (2**32 - 1) + 1)  # OMPL reserves 0 for "not seeded"; seeds are 32 bits
    ou.setLogLevel(ou.LogLevel.LOG_ERROR)


@dataclass(frozen=True)
class PathResult:
    solved: bool
    path: NDArray[np.float64]  # waypoints, shape (N, 7); empty when not solved
    planning_time: float  # [s]
    checks: int
    reason: str  # "" when solved, else why not


class JointPlanner:
    """RRTConnect in the box of an arm's joint limits with a given validity check."""

    def __init__(self, lower: NDArray[np.float64], upper: NDArray[np.float64]) -> None:
        self.lower, self.upper = np.asarray(lower, float), np.asarray(upper, float)
        self.dim = len(self.lower)

    def plan(
        self,
        valid: Callable[[NDArray[np.float64]], bool],
        q_start: NDArray[np.float64],
        q_goal: NDArray[np.float64],
        max_checks: int = DEFAULT_MAX_CHECKS,
        timeout: float = DEFAULT_TIMEOUT,
        simplify: bool = True,
    ) -> PathResult:
        """A collision-free path from q_start to q_goal, or the reason there is none.

        Planned with checks every RESOLUTION along motions; the result is then
        re-checked every FINE_RESOLUTION and, should it clip an obstacle between
        coarse checks, planned once more at the fine resolution. planning_time
        includes the re-check; checks counts the planners' checks.
        """
        t0 = time.perf_counter()
        first = self._plan(valid, q_start, q_goal, max_checks, timeout, simplify, RESOLUTION)
        if not first.solved or _path_valid(first.path, valid, FINE_RESOLUTION):
            return PathResult(first.solved, first.path, time.perf_counter() - t0, first.checks, first.reason)
        second = self._plan(valid, q_start, q_goal, max_checks, timeout, simplify, FINE_RESOLUTION)
        return PathResult(second.solved, second.path, time.perf_counter() - t0, first.checks + second.checks, second.reason)

    def _plan(
        self, valid: Callable[[NDArray[np.float64]], bool], q_start: NDArray[np.float64], q_goal: NDArray[np.float64],
        max_checks: int, timeout: float, simplify: bool, resolution: float,
    ) -> PathResult:
        t0 = time.perf_counter()
        counter = [0]
        check = state_validity(valid, self.dim, counter)
        batch = batch_checker_of(valid)
        if not valid(np.asarray(q_start, float)):
            return PathResult(False, np.empty((0, self.dim)), time.perf_counter() - t0, 1, "start in collision")
        if not valid(np.asarray(q_goal, float)):
            return PathResult(False, np.empty((0, self.dim)), time.perf_counter() - t0, 2, "goal in collision")
        space = ob.RealVectorStateSpace(self.dim)
        bounds = ob.RealVectorBounds(self.dim)
        for i in range(self.dim):
            bounds.setLow(i, float(self.lower[i]))
            bounds.setHigh(i, float(self.upper[i]))
        space.setBounds(bounds)
        ss = og.SimpleSetup(space)
        ss.setStateValidityChecker(check)
        si = ss.getSpaceInformation()
        si.setStateValidityCheckingResolution(resolution / space.getMaximumExtent())
        edges = EdgeValidator(si, batch, self.dim, resolution, counter) if batch is not None else None
        if edges is not None:  # whole edges in one call of the compiled checker (kept referenced while planning)
            si.setMotionValidator(edges)
        ss.setPlanner(og.RRTConnect(si))
        start, goal = space.allocState(), space.allocState()
        for i in range(self.dim):
            start[i] = float(q_start[i])
            goal[i] = float(q_goal[i])
        ss.setStartAndGoalStates(start, goal)
        deadline = t0 + timeout
        # Two query classes: most pairs RRTConnect connects within a few hundred checks; the rest lie in
        # narrow passages (the arm folded around the torso or reaching across it), where RRTConnect's
        # trees grow for 50k-400k checks, and where LBKPIECE1 (lazy edges, a grid over a projection
        # that drives expansion into the less explored cells) connects in a few thousand.
        first = min(max_checks, RRT_CONNECT_CHECKS)
        status = ss.solve(ob.PlannerTerminationCondition(lambda: counter[0] >= first or time.perf_counter() > deadline))
        if not ss.haveExactSolutionPath() and counter[0] < max_checks and time.perf_counter() <= deadline:
            ss.clear()
            ss.setPlanner(og.LBKPIECE1(si))
            status = ss.solve(ob.PlannerTerminationCondition(lambda: counter[0] >= max_checks or time.perf_counter() > deadline))
        if not ss.haveExactSolutionPath():
            why = "no path within budget" if counter[0] >= max_checks or time.perf_counter() > deadline else f"no path ({status})"
            return PathResult(False, np.empty((0, self.dim)), time.perf_counter() - t0, counter[0], why)
        path = ss.getSolutionPath()
        if simplify:
            # Vertex reduction only: full simplification costs ten times the
            # planning itself, and toppra smooths the timing afterwards anyway.
            og.PathSimplifier(si).reduceVertices(path, 0, 0, 0.33)
        waypoints = np.array([[s[i] for i in range(self.dim)] for s in path.getStates()])
        return PathResult(True, waypoints, time.perf_counter() - t0, counter[0], "")


def _path_valid(path: NDArray[np.float64], valid: Callable[[NDArray[np.float64]], bool], step: float) -> bool:
    batch = batch_checker_of(valid)
    for a, b in zip(path[:-1], path[1:]):
        n = max(1, int(np.ceil(np.max(np.abs(b - a)) / step)))
        if n < 2:
            continue
        if batch is not None:
            if not batch.check_motion(a, b, _interior(n))[0]:
                return False
        elif not all(valid(a + (b - a) * (i / n)) for i in range(1, n)):
            return False
    return True


@cache
def _interior(n: int) -> NDArray[np.float64]:
    return np.arange(1, n) / n
