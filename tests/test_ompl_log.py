"""The benchmark's OMPL log is read by the ompl wheel's own ompl_benchmark_statistics (as Planner Arena needs)."""

from __future__ import annotations

import sqlite3

import numpy as np
from tools_support import load_tool


def test_ompl_log_of_three_queries_parses_into_a_benchmark_database(scene, tmp_path):
    ompl_log = load_tool("ompl_log")
    from ompl.tools import readBenchmarkLog

    from arms_bt.planning.collision import ArmCollisionChecker

    qpos = scene.model.qpos0.copy()
    for a in scene.arms.values():
        qpos[a.qpos_adr] = scene.home
    arm = scene.arms["left"]
    checker = ArmCollisionChecker(scene, "left", qpos, margin=0.0)
    rng = np.random.default_rng(9)
    queries = []
    while len(queries) < 3:
        a, b = rng.uniform(arm.lower, arm.upper, (2, 7))
        if checker.valid(a) and checker.valid(b):
            queries.append((a, b))
    log = tmp_path / "three.log"
    results = ompl_log.write_log(log, "three", checker, arm.lower, arm.upper, queries, 20_000, 1.0, seed=9)
    db = tmp_path / "three.db"
    readBenchmarkLog(str(db), [str(log)], False)
    with sqlite3.connect(db) as c:
        planners = {name for (name,) in c.execute("SELECT name FROM plannerConfigs")}
        runs = c.execute("SELECT COUNT(*), SUM(solved) FROM runs").fetchone()
    assert planners == set(ompl_log.PLANNERS)
    assert runs[0] == 3 * len(ompl_log.PLANNERS)
    assert runs[1] == sum(r[1] for rows in results.values() for r in rows) > 0
