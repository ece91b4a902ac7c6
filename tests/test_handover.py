"""handover: the left hand gives the block to the right hand in physics, the report shows the one-hand route
rejected with its counted reasons, the giver lets go only once the receiver holds, and the two hands' pads go on
different faces."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from arms_bt.manipulation.behaviours import implementation
from arms_bt.manipulation.behaviours.handover import _receiver_grasps
from arms_bt.manipulation.two_arm_phases import ReleaseWhenHeld
from arms_bt.physics.sim import Simulation
from arms_bt.reasons import Reason
from arms_bt.scene.model import SceneModel
from arms_bt.session import Request, Session
from arms_bt.world.pose import inv
from arms_bt.world.state import Grasp, WorldState

ROOT = Path(__file__).resolve().parents[1]
TASK = ROOT / "tasks" / "handover.task"
SCENE = ROOT / "models" / "scenes" / "handover.xml"


@pytest.fixture(scope="module")
def handover_scene():
    return SceneModel(SCENE)


@pytest.mark.parametrize("seed", [0, 10])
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
    outcome = implementation("handover").success(sim, "left", ("block",))
    assert not outcome.ok and outcome.rejection.reason is Reason.NOT_GRASPED


def test_receiving_grasps_put_the_pads_on_other_faces_than_the_givers(handover_scene):
    behaviour = implementation("handover")
    receiver = _receiver_grasps("block")
    from arms_bt.manipulation.sets import load_set

    for giver in load_set("block", "power_grasp").candidates[:4]:  # the top grasps
        T_site_object = inv(giver.T)
        world = WorldState(arms={a: handover_scene.home for a in handover_scene.arms}, grippers={a: 0.0 for a in handover_scene.arms},
                           objects={"block": np.eye(4)}, grasps=(Grasp("left", "block", T_site_object),))
        offered = behaviour.candidates(handover_scene, world, ("block",))
        assert 0 < len(offered) < len(load_set("block", "handover").candidates)
        for c in offered:
            assert abs(receiver[c.id][:3, 1] @ giver.T[:3, 1]) < 0.2  # closing directions square
    nobody = WorldState(arms={}, grippers={}, objects={"block": np.eye(4)})
    assert behaviour.precondition(nobody, "left", ("block",)).reason is Reason.NOT_HELD
