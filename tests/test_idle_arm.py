"""The idle arm out of the way: moved to its rest pose when (and only when) it blocks the arm that acts, known to
verification (the predicted world) and done in physics."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT

from arms_bt.errors import TaskFailed
from arms_bt.executive import verify
from arms_bt.executive.idle_arm import rest_pose
from arms_bt.session import Request, Session

THROUGH_TABLE = ROOT / "tasks" / "through_table.task"
PICK_PLACE = ROOT / "tasks" / "pick_place.task"
GRASP_RIGHT = "through_table/linked/power_grasp(block) arm right"


def test_the_left_arm_parked_over_the_block_moves_to_its_rest_pose_and_the_right_hand_takes_the_block():
    session = Session(Request(THROUGH_TABLE, None, seed=0, noise=0.003), "run")
    _, plan = session.verify()
    steps = list(plan.steps.values())
    moved = [s for s in steps if s.member.idle is not None]
    assert [s.node for s in moved] == [GRASP_RIGHT]  # only where the left arm blocks
    idle = moved[0].member.idle
    assert idle.arm == "left" and np.allclose(idle.waypoints[-1], rest_pose(session.ctx, "left"))
    assert not np.allclose(moved[0].before.arms["left"], rest_pose(session.ctx, "left"))  # it was elsewhere
    assert np.allclose(moved[0].after.arms["left"], rest_pose(session.ctx, "left"))  # and verification knows it moved
    session = Session(Request(THROUGH_TABLE, None, seed=0, noise=0.003), "run")
    session.run()
    r = session.report
    assert r.status == "success", r.failure
    assert [b["node"] for b in r.behaviours if "idle_arm" in b] == [GRASP_RIGHT]
    (check,) = r.final_check
    assert check["ok"] and check["surface"] == "tray"


SEQ = """scene "tabletop"

task through_table {
    estimate
    seq {
        beh power_grasp(block) arm left
        beh place(block, table) arm left
        beh power_grasp(block) arm right
    }
}
"""


def test_without_the_move_the_parked_arm_blocks_the_grasp(tmp_path, monkeypatch):
    path = tmp_path / "through_table.task"
    path.write_text(SEQ)
    _, plan = Session(Request(path, None, seed=0, noise=0.003), "verify").verify()
    assert [s.member.idle is not None for s in plan.steps.values()] == [False, False, True]
    monkeypatch.setattr(verify, "blocking_arm", lambda *args: None)
    session = Session(Request(path, None, seed=0, noise=0.003), "verify")
    with pytest.raises(TaskFailed):
        session.verify()
    failure = session.report.failure
    assert failure["node"] == "through_table/seq/power_grasp(block) arm right"
    assert any("the left arm" in reason for reason in failure["counts"])


def test_an_idle_arm_that_does_not_block_stays_where_it_is():
    session = Session(Request(PICK_PLACE, None, seed=0, noise=0.003), "verify")
    _, plan = session.verify()
    assert plan.final is not None and all(s.member.idle is None for s in plan.steps.values())
    arm = next(iter(plan.steps.values())).arm
    idle = next(a for a in session.ctx.scene.arms if a != arm)
    assert all(np.allclose(s.after.arms[idle], s.before.arms[idle]) for s in plan.steps.values())


# The left arm as through_table's ``place(block, table) arm left`` leaves it: retreated above the block it put down
# at (0.45, 0) (joint values [rad], copied from that plan). A block put 10 cm nearer the torso and 16 cm to the right
# of there is in reach of the right hand from above, where the hand at two of its yaws (top_0, top_90) clears the
# parked hand and at the other two, a half turn on (top_180, top_270), hits it (the set's own checks say which).
PARKED_LEFT = np.array([-0.489419, 0.906775, -0.000892, 2.221199, 0.051196, 0.013608, -0.541185])
BLOCK_AT = (0.35, -0.16)
RIGHT_TAKES_IT = """scene "tabletop"

task right_takes_it {
    linked {
        beh power_grasp(block) arm right
        beh place(block, tray) arm right
    }
}
"""
GRASP_BLOCK = "right_takes_it/linked/power_grasp(block) arm right"
PLACE_TRAY = "right_takes_it/linked/place(block, tray) arm right"


def _parked_left_arm(tmp_path):
    """The tabletop world with the left arm parked beside the block, the task's tree, and the right hand's grasp set
    there: its survivors and the candidates that the left arm alone blocks (the real set, IK and collisions)."""
    from arms_bt.dsl.load import load_task
    from arms_bt.executive.atomic import generate_manipulation_set
    from arms_bt.manipulation.behaviours import implementation
    from arms_bt.manipulation.call import Call
    from arms_bt.physics.estimator import Estimator
    from arms_bt.physics.sim import Simulation
    from arms_bt.planning.budget import Budget
    from arms_bt.planning.context import PlanningContext
    from arms_bt.scene.model import SceneModel
    from arms_bt.world.pose import translation

    scene = SceneModel(ROOT / "models" / "scenes" / "tabletop.xml")
    world = Estimator(Simulation(scene, 0), 0.0, 0).estimate()
    world = world.with_arm("left", PARKED_LEFT).with_object("block", translation(*BLOCK_AT, world.objects["block"][2, 3]))
    path = tmp_path / "right_takes_it.task"
    path.write_text(RIGHT_TAKES_IT)
    _, task, _ = load_task(path, None)
    ctx = PlanningContext(scene, 0)
    first = generate_manipulation_set(ctx, world, implementation("power_grasp"), Call(("block",), "right", ()), Budget.for_timeout(2.0))
    survivors = frozenset(m.id for m in first.members)
    blocked = verify.blocked_by_idle_arm(ctx, world, "right", first)
    assert survivors and blocked is not None and blocked[0] == "left"  # (a) and (b): both kinds in one set
    assert not survivors & blocked[1]
    candidates = len(first.members) + len(first.rejected)
    return scene, world, task, survivors, blocked[1], candidates


def _refusing(ids):
    """plan_arm_to_pose, except that it finds no path to the members ``ids`` (everything else real)."""
    from arms_bt.executive.atomic import ArmPlanResult, plan_arm_to_pose
    from arms_bt.reasons import Reason, Rejection

    def plan(ctx, world, member, budget):
        if member.id in ids:
            return ArmPlanResult(None, None, 0.0, Rejection(Reason.NO_PATH, "refused by the test"))
        return plan_arm_to_pose(ctx, world, member, budget)

    return plan


def _verify(scene, world, task):
    from arms_bt.executive.tree import compile_task
    from arms_bt.planning.context import PlanningContext

    return verify.Verifier(PlanningContext(scene, 0)).verify(compile_task(task), world)


def test_once_the_survivors_are_spent_the_candidates_the_idle_arm_blocked_are_tried_with_it_at_rest(tmp_path, monkeypatch):
    """Survivors first, then the idle arm moved to rest for the candidates it alone blocked.

    The world is built, not seeded: the left arm parked beside the block, so that two of the right hand's top
    grasps survive and the other two touch the parked hand. The survivors are then refused a path
    (``plan_arm_to_pose`` patched, by candidate id): physics cannot simply make every survivor fail while a blocked
    candidate works, since the four top grasps differ only by the hand's yaw about the vertical, and every later
    member (the place sets put the block down at yaws 0 and 90 everywhere) can undo that; what tells them apart is
    the wrist at the edge of its reach, one or two candidates that IK's convergence decides. The rest is real: the
    set's IK and collisions, the idle arm's path to its rest pose, the retried set and the place after it."""
    from arms_bt.planning.context import PlanningContext
    from arms_bt.reasons import Reason

    scene, world, task, survivors, blocked, candidates = _parked_left_arm(tmp_path)
    monkeypatch.setattr(verify, "plan_arm_to_pose", _refusing(survivors))
    plan = _verify(scene, world, task)
    assert plan.final is not None, plan.failure
    grasp, place = plan.steps[GRASP_BLOCK], plan.steps[PLACE_TRAY]
    assert grasp.member.id in blocked  # (c): one of the blocked candidates, the idle arm moved first
    rest = rest_pose(PlanningContext(scene, 0), "left")
    idle = grasp.member.idle
    assert idle is not None and idle.arm == "left" and np.allclose(idle.waypoints[0], PARKED_LEFT)
    assert np.allclose(idle.waypoints[-1], rest)
    assert np.allclose(grasp.before.arms["left"], PARKED_LEFT) and np.allclose(grasp.after.arms["left"], rest)
    assert place.member.idle is None and np.allclose(place.before.arms["left"], rest)  # it stays at rest
    tried = plan.tried[GRASP_BLOCK]
    refused = [i for i, t in enumerate(tried) if t.outcome.detail == "refused by the test"]
    planned = [i for i, t in enumerate(tried) if t.outcome.reason is Reason.PLANNED]
    assert {tried[i].candidate for i in refused} == survivors  # each survivor was tried, and failed,
    assert planned == [len(tried) - 1] and max(refused) < planned[0]  # before the blocked one that planned


def test_when_nothing_works_after_the_move_each_candidate_counts_once_by_its_last_outcome(tmp_path, monkeypatch):
    """As above, with the retried candidates refused too: the grasp fails, and its counts hold each of the set's
    candidates once, the retried ones by their outcome after the move, none any more by the left arm."""
    from arms_bt.reasons import Reason, Rejection

    scene, world, task, survivors, blocked, candidates = _parked_left_arm(tmp_path)
    monkeypatch.setattr(verify, "plan_arm_to_pose", _refusing(survivors | blocked))
    plan = _verify(scene, world, task)
    failure = plan.failure
    assert failure is not None and failure.node == GRASP_BLOCK and failure.reason is Reason.NO_PATH
    assert failure.tried == candidates
    assert failure.counts[Rejection(Reason.NO_PATH, "refused by the test")] == len(survivors | blocked)
    assert not any("the left arm" in r.detail for r in failure.counts)
    assert any(f.node == GRASP_BLOCK for f in plan.failures)


def test_without_the_new_search_the_survivors_are_spent_and_the_grasp_fails(tmp_path, monkeypatch):
    """The failing twin: blocked_by_idle_arm finding nothing, the same verification fails at the grasp, its blocked
    candidates counted as touching the left arm, and no member moves the idle arm."""
    from arms_bt.reasons import Reason, Rejection

    scene, world, task, survivors, blocked, candidates = _parked_left_arm(tmp_path)
    monkeypatch.setattr(verify, "plan_arm_to_pose", _refusing(survivors))
    monkeypatch.setattr(verify, "blocked_by_idle_arm", lambda *args: None)
    plan = _verify(scene, world, task)
    assert plan.final is None and not plan.steps
    failure = plan.failure
    assert failure is not None and failure.node == GRASP_BLOCK and failure.tried == candidates
    assert failure.counts[Rejection(Reason.IN_COLLISION, "the left arm")] == len(blocked)
    assert failure.counts[Rejection(Reason.NO_PATH, "refused by the test")] == len(survivors)
