"""Write an OMPL benchmark log of arms-bt's planning queries, for ompl_benchmark_statistics.py and Planner Arena.

One log per query set: the experiment is the set, each planner's runs are
its queries (run i is query i), so Planner Arena's distributions are over
the queries, as the printed figures are. The log is written by hand in
OMPL's format because ``ompl.tools.Benchmark`` clears a planner before each
run, and one of the planners here is a PRM that keeps its roadmap from
query to query (``clearQuery`` only). Every planner gets the same space,
the batched checker as motion validator, and the same work and time limits;
RRT* and PRM stop at their first solution (an infinite cost threshold).
"""

from __future__ import annotations

import math
import platform
import time
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from arms_bt.planning.joint_planner import RESOLUTION, JointPlanner
from arms_bt.planning.validity import EdgeValidator, state_validity

PLANNERS: dict[str, Callable[[ob.SpaceInformation], ob.Planner]] = {
    "geometric_RRTConnect": og.RRTConnect,
    "geometric_RRTstar": og.RRTstar,
    "geometric_LBKPIECE1": og.LBKPIECE1,
    "geometric_KPIECE1": og.KPIECE1,
    "geometric_PRM_reused_roadmap": og.PRM,
}
ROADMAP_CHECKS = 200_000  # work spent once on the PRM's roadmap, before its first query
PROPERTIES = ("time REAL", "solved BOOLEAN", "checks INTEGER", "solution_length REAL")


def _setup(checker, lower, upper, counter):  # type: ignore[no-untyped-def]
    dim = len(lower)
    space = ob.RealVectorStateSpace(dim)
    bounds = ob.RealVectorBounds(dim)
    for i in range(dim):
        bounds.setLow(i, float(lower[i]))
        bounds.setHigh(i, float(upper[i]))
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(state_validity(checker.valid, dim, counter))
    si.setStateValidityCheckingResolution(RESOLUTION / space.getMaximumExtent())
    edges = EdgeValidator(si, checker, dim, RESOLUTION, counter)
    si.setMotionValidator(edges)
    si.setup()
    return space, si, edges


def _runs(name, make, checker, lower, upper, queries, max_checks, timeout):  # type: ignore[no-untyped-def]
    counter = [0]
    space, si, edges = _setup(checker, lower, upper, counter)
    planner = make(si)
    reuse = name.endswith("reused_roadmap")
    rows = []
    for k, (a, b) in enumerate(queries):
        pdef = ob.ProblemDefinition(si)
        start, goal = space.allocState(), space.allocState()
        for i in range(len(lower)):
            start[i], goal[i] = float(a[i]), float(b[i])
        pdef.setStartAndGoalStates(start, goal)
        objective = ob.PathLengthOptimizationObjective(si)
        objective.setCostThreshold(ob.Cost(math.inf))  # the first solution satisfies it
        pdef.setOptimizationObjective(objective)
        if reuse and k > 0:
            planner.clearQuery()  # keeps the roadmap
        else:
            planner.clear()
        planner.setProblemDefinition(pdef)
        planner.setup()
        if reuse and k == 0:
            # The roadmap of the static scene, grown once in this thread (PRM's solve grows it in a second thread,
            # which competes with this one for Python's lock at every check).
            planner.growRoadmapPtc(ob.PlannerTerminationCondition(lambda: counter[0] >= ROADMAP_CHECKS))
        counter[0] = 0
        t0 = time.perf_counter()
        deadline = t0 + timeout
        if reuse:  # a C++-side time limit: no Python call in the condition that PRM's second thread evaluates
            planner.solve(timeout)
        else:
            planner.solve(ob.PlannerTerminationCondition(lambda d=deadline: counter[0] >= max_checks or time.perf_counter() > d))
        elapsed = time.perf_counter() - t0
        solved = pdef.hasExactSolution()
        length = pdef.getSolutionPath().length() if solved else math.nan
        rows.append((elapsed, int(solved), counter[0], length))
    return rows


def write_log(path: Path, experiment: str, checker, lower: np.ndarray, upper: np.ndarray,  # type: ignore[no-untyped-def]
              queries: list[tuple[np.ndarray, np.ndarray]], max_checks: int, timeout: float, seed: int) -> dict[str, list[tuple]]:
    """Run every planner on the queries and write the log; returns the runs by planner."""
    t0 = time.perf_counter()
    results = {name: _runs(name, make, checker, lower, upper, queries, max_checks, timeout) for name, make in PLANNERS.items()}
    total = time.perf_counter() - t0
    out = [
        "OMPL version 2.0.1",
        f"Experiment {experiment}",
        "0 experiment properties",
        f"Running on {platform.node() or 'localhost'}",
        f"Starting at {datetime.now(UTC).strftime('%Y-%m-%d %H:%M:%S')}",
        "<<<|",
        f"arms-bt {experiment}: {len(queries)} queries between random valid configurations of one arm;",
        f"checks every {RESOLUTION} rad by the batched checker (EdgeValidator); run i is query i;",
        f"limits: {max_checks} checks or {timeout} s per query (PRM: {timeout} s); RRT* and PRM stop at their first solution;",
        f"PRM grows its roadmap once, {ROADMAP_CHECKS} checks before the first query (not in its times), and keeps it.",
        f"arms-bt's own JointPlanner (RRTConnect, then LBKPIECE1 after {JointPlanner.__name__}'s share) is in the printed figures.",
        "|>>>",
        "<<<|",
        f"{platform.processor() or platform.machine()}",
        "|>>>",
        f"{seed} is the random seed",
        f"{timeout} seconds per run",
        "10000 MB per run",
        f"{len(queries)} runs per planner",
        f"{total:.3f} seconds spent to collect the data",
        "0 enum types",
        f"{len(results)} planners",
    ]
    for name, rows in results.items():
        out += [name, "0 common properties", f"{len(PROPERTIES)} properties for each run", *PROPERTIES, f"{len(rows)} runs"]
        out += ["; ".join(f"{v:.6g}" if isinstance(v, float) else str(v) for v in row) + "; " for row in rows]
        out.append(".")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(out) + "\n")
    return results
