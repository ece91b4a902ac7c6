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
