"""handover: the left hand gives the block to the right hand in physics, the report shows the one-hand route
rejected with its counted reasons, the giver lets go only once the receiver holds, and the two hands' pads go on
different faces."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT

from arms_bt.errors import TaskFailed
from arms_bt.manipulation.behaviours import implementation
from arms_bt.manipulation.behaviours.handover import _receiver_grasps
from arms_bt.manipulation.call import Call
from arms_bt.manipulation.two_arm_phases import ReleaseWhenHeld
from arms_bt.physics.sim import Simulation
from arms_bt.reasons import Reason
from arms_bt.scene.model import SceneModel
from arms_bt.session import Request, Session
from arms_bt.world.pose import inv
from arms_bt.world.state import Grasp, WorldState

TASK = ROOT / "tasks" / "handover.task"
SCENE = ROOT / "models" / "scenes" / "handover.xml"
GIVE = Call(("block",), "left", (("to", "right"),))  # beh handover(block) arm left with to=right


@pytest.fixture(scope="module")
def handover_scene():
    return SceneModel(SCENE)


@pytest.mark.parametrize("seed", [0, 10])
@pytest.mark.slow
def test_the_block_passes_from_the_left_hand_to_the_right_and_into_the_tray(seed):
    session = Session(Request(TASK, None, seed=seed, noise=0.003), "run")
    session.run()
    r = session.report
    assert r.status == "success", r.failure
    assert r.routes == {"handover/choose": "route handover"}
    assert [(b["behaviour"], b["arm"]) for b in r.behaviours] == [("power_grasp", "left"), ("handover", "left"), ("place", "right")]
    assert r.behaviours[1]["predicted"]["grasps"] == [["right", "block"]]  # Gr moved to the receiving hand
    one_hand = next(o for o in r.route_outcomes if o["route"] == "route one_hand")
    assert one_hand["status"] == "failed"
    counts = one_hand["failure"]["counts"]
    assert one_hand["failure"]["node"].endswith("place(block, tray)") and sum(counts.values()) > 0
    assert all(reason.startswith("no IK") for reason in counts)  # the tray is beyond the reach of the hand that took it
    (check,) = r.final_check
    assert check["ok"] and check["surface"] == "tray"
    assert r.behaviours[1]["arms"] == ["left", "right"]  # the hand-over's own motion moves both arms


def test_the_recording_draws_both_arms_meeting_for_the_hand_over(tmp_path):
    import shutil
    import subprocess
    import sys

    rrd = tmp_path / "h.rrd"
    session = Session(Request(TASK, None, seed=0, noise=0.003, rerun=rrd), "verify")
    session.run()
    session.close()
    rerun = shutil.which("rerun") or str(Path(sys.executable).parent / "rerun")
    printed = subprocess.run([rerun, "rrd", "print", str(rrd)], capture_output=True, text=True)
    assert printed.returncode == 0, printed.stderr
    node = "/plan/handover/choose/route\\ handover/linked/handover\\(block\\)\\ arm\\ left"
    for arm in ("left", "right"):
        assert f"{node}/motion/{arm}" in printed.stdout, arm


def test_the_giver_keeps_the_block_when_the_receiver_does_not_hold_it(handover_scene):
    sim = Simulation(handover_scene, 0)
    left = handover_scene.arms["left"]
    grip_before = float(sim.data.ctrl[left.grip_ctrl])
    q_left = sim.data.qpos[left.qpos_adr].copy()
    phase = ReleaseWhenHeld("left", "right", "block", 0.05, np.array([q_left, q_left + 0.3]))

    class World:  # what the phase reads of a PhysicalWorld
        pass

    world = World()
    world.sim = sim  # type: ignore[attr-defined]
    steps = list(phase.execute(world))  # type: ignore[arg-type]
    assert len(steps) == 1 and sim.data.ctrl[left.grip_ctrl] == grip_before
    assert np.allclose(sim.data.ctrl[left.ctrl_adr], q_left)  # no retreat either
    outcome = implementation("handover").success(sim, GIVE, None, None)  # it reads neither the member nor the prediction
    assert not outcome.ok and outcome.rejection.reason is Reason.NOT_GRASPED


def test_receiving_grasps_put_the_pads_on_other_faces_than_the_givers(handover_scene):
    behaviour = implementation("handover")
    receiver = _receiver_grasps("block")
    from arms_bt.manipulation.sets import load_set

    for giver in load_set("block", "power_grasp").candidates[:4]:  # the top grasps
        T_site_object = inv(giver.T)
        world = WorldState(arms={a: handover_scene.home for a in handover_scene.arms}, grippers={a: 0.0 for a in handover_scene.arms},
                           objects={"block": np.eye(4)}, grasps=(Grasp("left", "block", T_site_object),))
        offered = behaviour.candidates(handover_scene, world, GIVE)
        assert 0 < len(offered) < len(load_set("block", "handover").candidates)
        for c in offered:
            assert abs(receiver[c.id][:3, 1] @ giver.T[:3, 1]) < 0.2  # closing directions square
    nobody = WorldState(arms={}, grippers={}, objects={"block": np.eye(4)})
    assert behaviour.precondition(nobody, GIVE).reason is Reason.NOT_HELD


def _handover_task(tmp_path: Path, line: str) -> Path:
    task = tmp_path / "give.task"
    task.write_text(f'scene "handover"\ntask t {{\n    beh power_grasp(block) arm left\n    {line}\n}}\n')
    return task


def test_the_to_option_names_the_receiving_arm_and_reaches_the_behaviour(tmp_path):
    """The receiver is the node's to=, not "the other arm": a beh without `arm` gives with the holder (left), and
    to=left names that same arm, so verification refuses every candidate for that reason."""
    given = Session(Request(_handover_task(tmp_path, "beh handover(block) with to=right"), None, seed=0), "verify")
    given.verify()
    (step,) = [b for b in given.report.behaviours if b["behaviour"] == "handover"]
    assert (step["arm"], step["arms"]) == ("left", ["left", "right"])
    assert given.report.behaviours[-1]["predicted"]["grasps"] == [["right", "block"]]
    to_itself = Session(Request(_handover_task(tmp_path, "beh handover(block) with to=left"), None, seed=0), "verify")
    with pytest.raises(TaskFailed):
        to_itself.verify()
    f = to_itself.report.failure
    assert f["node"] == "t/handover(block)" and f["counts"] == {"an option the node cannot use (to=left names the giving arm)": f["tried"]}


@pytest.mark.parametrize(("option", "code"), [("to=middle", "E012"), ("to=left", "E017")])
def test_a_receiver_that_is_no_other_arm_of_the_scene_is_a_located_error(tmp_path, option, code):
    from arms_bt.dsl.checker import check_file

    result = check_file(_handover_task(tmp_path, f"beh handover(block) arm left with {option}"))
    assert [(d.code, d.span.line, d.span.column) for d in result.diagnostics] == [(code, 4, 39)]
