"""One full physics run of pick_place, and the proof that the grasp is physical."""

from __future__ import annotations

import json
from pathlib import Path

import py_trees
import pytest
from conftest import DATA
from py_trees.common import Status

from arms_bt.executive.execute import Executor
from arms_bt.executive.worlds import PhysicalWorld
from arms_bt.manipulation.behaviours import implementation
from arms_bt.observe.report import comparable
from arms_bt.reasons import Reason
from arms_bt.session import Request, Session, final_check

TASK = Path(__file__).resolve().parents[1] / "tasks" / "pick_place.task"
TABLE_TOP = 0.70  # [m]


def test_pick_place_runs_in_physics():
    session = Session(Request(TASK, None, seed=0, noise=0.003), "run")
    session.run()
    r = session.report
    assert r.status == "success"
    assert [b["behaviour"] for b in r.behaviours] == ["power_grasp", "place"]
    assert r.behaviours[0]["arm"] == r.behaviours[1]["arm"]
    (check,) = r.final_check
    assert check["ok"] and check["reason"] is None and check["surface"] == "tray"
    x, y, z = check["position"]
    assert abs(x - 0.66) < 0.085 and abs(y) < 0.085 and z < TABLE_TOP + 0.04


def test_opening_the_fingers_mid_carry_drops_the_block():
    session = Session(Request(TASK, None, seed=0, noise=0.0), "run")
    root, plan = session.verify()
    executor = Executor(session.ctx, plan, PhysicalWorld(session.sim, session.estimator))
    tree = py_trees.trees.BehaviourTree(root)
    tree.setup(executor=executor)
    place = next(n for n in root.iterate() if n.name == "place(block, tray)")
    carrying = 0
    while carrying < 6:  # six ticks (0.6 s) into the carry towards the tray
        tree.tick()
        assert root.status == Status.RUNNING
        if place.children[3].status == Status.RUNNING:
            carrying += 1
    sim = session.sim
    arm = plan.steps[place.node_id].arm
    lifted = sim.object_pose("block")[2, 3]
    assert lifted > TABLE_TOP + 0.1
    assert session.estimator.estimate().holder_of("block") == arm
    grasp, step = implementation("power_grasp"), next(s for s in plan.steps.values() if s.behaviour == "power_grasp")
    assert grasp.success(sim, step.call, step.member, step.after).ok
    sim.data.ctrl[sim.scene.arms[arm].grip_ctrl] = 0.05  # open
    sim.run(1.0)
    assert sim.object_pose("block")[2, 3] < TABLE_TOP + 0.05
    assert session.estimator.estimate().holder_of("block") is None
    outcome = grasp.success(sim, step.call, step.member, step.after)
    assert not outcome.ok and outcome.rejection.reason is Reason.NOT_GRASPED


def test_a_place_that_never_ran_fails_the_final_check():
    session = Session(Request(TASK, None, seed=0, noise=0.0), "run")
    root, plan = session.verify()
    executor = Executor(session.ctx, plan, PhysicalWorld(session.sim, session.estimator))  # never ticked
    (check,) = final_check(executor)
    assert check.node == "pick_place/linked/place(block, tray)"
    assert not check.outcome.ok and check.outcome.rejection.reason is Reason.NEVER_RAN


@pytest.mark.parametrize("seed", [4])
def test_same_seed_same_choices_and_outcome(seed):
    reports = []
    for _ in range(2):
        s = Session(Request(TASK, None, seed=seed, noise=0.003), "run")
        s.run()
        reports.append(comparable(json.loads(s.report.to_json())))
    assert reports[0] == reports[1]
    assert reports[0]["status"] == "success"


def test_unreachable_preferred_route_falls_to_the_next(tmp_path):
    source = '''scene "tabletop"
task t {
    choose {
        route right_hand { linked { beh power_grasp(block) arm right
                                    beh place(block, tray) } }
        route left_hand { linked { beh power_grasp(block) arm left
                                   beh place(block, tray) } }
    }
}
'''
    task = tmp_path / "routes.task"
    task.write_text(source)
    # left_block.xml seeds the block at y 0.66-0.68: only the left arm reaches it
    session = Session(Request(task, None, seed=8, noise=0.003, scene=DATA / "scenes" / "left_block.xml"), "run")
    session.run()
    r = session.report
    assert r.status == "success"
    assert r.routes == {"t/choose": "route left_hand"}
    assert [b["arm"] for b in r.behaviours] == ["left", "left"]
    assert any(f["node"] == "t/choose/route right_hand/linked/power_grasp(block) arm right" for f in r.route_failures)
    skipped = [e for e in r.events if e["node"].startswith("t/choose/route right_hand") and "FAILURE" in e["message"]]
    assert skipped and "not on the route that verification chose" in skipped[0]["message"]
    assert r.final_check[0]["ok"]


def test_a_block_pushed_after_verification_is_replanned_from_w_est():
    session = Session(Request(TASK, None, seed=0, noise=0.003), "run")
    root, plan = session.verify()
    sim = session.sim
    block = sim.scene.objects["block"]
    sim.data.qpos[block.qpos_adr : block.qpos_adr + 2] += (-0.05, 0.04)  # someone pushed it 6 cm
    sim.run(0.3)
    executor = Executor(session.ctx, plan, PhysicalWorld(sim, session.estimator))
    from arms_bt.executive.execute import tick_to_end

    assert tick_to_end(root, executor).value == "SUCCESS"
    replans = [e.message for e in executor.events if e.message.startswith("re-planning")]
    assert replans and "2 remaining member(s) of pick_place/linked" in replans[0] and "drifted" in replans[0]
    from arms_bt.manipulation.behaviours.place import on_surface

    sim.hold()
    sim.run(0.5)
    assert on_surface(sim, "block", "tray").ok
