"""Planning both arms at once (14 DOF): the paths never collide by MuJoCo's own check (arms, held objects, world),
the checker sees the arms and what they hold against each other, and a query it cannot solve says why."""

from __future__ import annotations

import numpy as np
import pytest

from arms_bt.planning.collision import Held
from arms_bt.planning.dual_planner import TwoArmPlanner, plan_in_turn
from arms_bt.planning.joint_planner import seed_planning
from arms_bt.planning.mujoco_reference import ArmsReference
from arms_bt.resources import models_dir
from arms_bt.scene.model import SceneModel

DENSE = 0.004  # [rad] largest joint step between states MuJoCo re-checks along a returned path
QUERIES = 200


@pytest.fixture(scope="module")
def handover():
    return SceneModel(models_dir() / "scenes" / "handover.xml")


@pytest.fixture(scope="module")
def planner(handover):
    return TwoArmPlanner(handover)


def _qpos(scene):
    q = scene.model.qpos0.copy()
    for a in scene.arms.values():
        q[a.qpos_adr] = scene.home
    return q


def _block_in_left_hand():
    T_site_object = np.eye(4)
    T_site_object[2, 3] = 0.03  # the block between the fingertips
    return {"left": Held("block", T_site_object)}


def _dense(path):
    out = [path[:1]]
    for a, b in zip(path[:-1], path[1:]):
        n = max(1, int(np.ceil(np.max(np.abs(b - a)) / DENSE)))
        out.append(a + (b - a) * (np.arange(1, n + 1) / n)[:, None])
    return np.concatenate(out)


def _queries(checker, planner, n, rng):
    out = []
    while len(out) < n:
        a, b = rng.uniform(planner.lower, planner.upper, (2, len(planner.lower)))
        if checker.valid(a) and checker.valid(b):
            out.append((a, b))
    return out


def _split(q):
    return {"left": q[:7], "right": q[7:]}


@pytest.mark.slow
def test_two_arm_paths_never_collide_by_mujocos_own_check(handover, planner):
    """200 seeded queries, half with the block in the left hand; every path re-checked every 0.004 rad by MuJoCo."""
    qpos = _qpos(handover)
    seed_planning(3)
    rng = np.random.default_rng(12)
    solved = 0
    for held in ({}, _block_in_left_hand()):
        checker = planner.checker(qpos, held)
        reference = ArmsReference(handover, qpos, planner.arms, held)
        for a, b in _queries(checker, planner, QUERIES // 2, rng):
            r = planner.plan(qpos, _split(a), _split(b), held, checker=checker)
            if not r.solved:
                continue
            solved += 1
            assert np.allclose(r.path[0], a) and np.allclose(r.path[-1], b)
            for q in _dense(r.path):
                hits = reference.penetrating(q)
                assert not hits, f"held={sorted(held)}: {hits}"
    assert solved >= QUERIES - 2


def test_checker_sees_the_arms_and_the_held_block_against_each_other(handover, planner):
    qpos = _qpos(handover)
    free, holding = planner.checker(qpos), planner.checker(qpos, _block_in_left_hand())
    rng = np.random.default_rng(5)
    states = rng.uniform(planner.lower, planner.upper, (400, 14))
    reference = ArmsReference(handover, qpos, planner.arms)
    reference_held = ArmsReference(handover, qpos, planner.arms, _block_in_left_hand())
    crossed = carried = 0
    for q in states:
        hits = reference.penetrating(q)
        if any(a.startswith("left/") and b.startswith("right/") or a.startswith("right/") and b.startswith("left/") for a, b, _ in hits):
            assert not free.valid(q)  # the arms through each other
            crossed += 1
        if any("block" in (a, b) for a, b, _ in reference_held.penetrating(q)):
            assert not holding.valid(q)  # the held block through the other arm, the torso or the table
            carried += 1
    assert crossed >= 10 and carried >= 10  # the sample does hold such states


def test_unsolvable_query_says_why(handover, planner):
    qpos = _qpos(handover)
    checker = planner.checker(qpos)
    rng = np.random.default_rng(1)
    valid = next(q for q in rng.uniform(planner.lower, planner.upper, (200, 14)) if checker.valid(q))
    crossed = next(q for q in rng.uniform(planner.lower, planner.upper, (2000, 14)) if not checker.valid(q))
    r = planner.plan(qpos, _split(valid), _split(crossed), checker=checker)
    assert not r.solved and r.reason == "goal in collision" and r.path.shape == (0, 14)


def test_both_arms_move_along_one_path_where_planning_in_turn_fails(handover, planner):
    """The left arm's goal lies across the right arm's start: in turn, the left arm is planned first and finds
    its goal blocked; together, both move at once."""
    qpos = _qpos(handover)
    checker = planner.checker(qpos)
    seed_planning(7)
    rng = np.random.default_rng(9)
    found = 0
    for a, b in _queries(checker, planner, 60, rng):
        start, goal = _split(a), _split(b)
        if plan_in_turn(handover, qpos, planner.arms, start, goal).solved:
            continue
        r = planner.plan(qpos, start, goal, checker=checker)
        assert r.solved, r.reason
        assert np.ptp(r.of("left"), axis=0).max() > 0 and np.ptp(r.of("right"), axis=0).max() > 0
        found += 1
    assert found >= 1
