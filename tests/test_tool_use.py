"""The ARM-S tool-use task in physics: both routes of remove_nut, a re-grasp forced by construction, and no route at all."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from conftest import ROOT, run_task

from arms_bt.commands.cli import main
from arms_bt.errors import TaskFailed
from arms_bt.manipulation.behaviours import implementation
from arms_bt.manipulation.call import Call
from arms_bt.reasons import Reason
from arms_bt.session import Request, Session

TASK = ROOT / "tasks" / "remove_nut.task"
SCENE = ROOT / "models" / "scenes" / "impact_nut.xml"
DIRECT_SEED = 3  # the driver stands upright where the right hand reaches its handle and, holding it, the nut
REGRASP_SEED = 0  # the driver lies on its side: the tool-use grasp would put the hand into the table


def _removed(session: Session) -> dict:
    (check,) = [c for c in session.report.final_check if c["behaviour"] == "remove_nut"]
    assert check["ok"] and check["past_tip"] >= 0.005, check
    return check


def test_the_direct_route_takes_the_nut_off_in_physics():
    session = run_task(TASK, DIRECT_SEED)
    r = session.report
    assert r.status == "success" and r.routes == {"remove_nut/choose": "route direct"}
    assert [b["behaviour"] for b in r.behaviours] == ["tool_use_grasp", "remove_nut"]
    assert [(o["route"], o["status"]) for o in r.route_outcomes] == [("route direct", "chosen"), ("route regrasp", "not tried")]
    assert r.behaviours[0]["predicted"]["links"] == [["nut", "bolt"]] and r.behaviours[1]["predicted"]["links"] == []
    _removed(session)
    sim = session.sim
    assert sim.links() == () and sim.mechanisms.threads["nut"].released  # L read back from MuJoCo: the nut is off
    assert not sim.touching(sim.scene.objects["nut"].geoms, sim.scene.objects["bolt"].geoms)


def test_the_regrasp_route_stands_the_driver_up_first(tmp_path):
    session = run_task(TASK, REGRASP_SEED)
    r = session.report
    assert r.status == "success" and r.routes == {"remove_nut/choose": "route regrasp"}
    assert [b["behaviour"] for b in r.behaviours] == ["power_grasp", "place", "tool_use_grasp", "remove_nut"]
    direct = r.route_outcomes[0]
    assert direct["route"] == "route direct" and direct["status"] == "failed"
    failure = direct["failure"]
    assert failure["node"].endswith("tool_use_grasp(impact) arm right")
    assert failure["tried"] == sum(failure["counts"].values()) > 0
    _removed(session)


def _variant(tmp_path: Path, name: str, edit) -> Path:
    """A copy of impact_nut changed by ``edit``, in a models/scenes/ of its own, and remove_nut.task pointing at it."""
    scenes = tmp_path / "models" / "scenes"
    scenes.mkdir(parents=True)
    (tmp_path / "models" / "robot").symlink_to(ROOT / "models" / "robot")
    (scenes / f"{name}.xml").write_text(edit(SCENE.read_text()))
    task = tmp_path / "remove_nut.task"
    task.write_text(TASK.read_text().replace('scene "impact_nut"', f'scene "{name}"'))
    return task


def _trigger_down(xml: str) -> str:
    xml = re.sub(r'<numeric name="arms_bt:pose_class:impact:(upright|left_side|right_side)"[^>]*/>', "", xml)
    return re.sub(r'<text name="arms_bt:pose_classes:impact" data="[^"]*"/>',
                  '<text name="arms_bt:pose_classes:impact" data="trigger_down"/>', xml)


@pytest.mark.slow
def test_a_driver_lying_trigger_down_is_stood_up_before_use(tmp_path):
    task = _variant(tmp_path, "impact_trigger_down", _trigger_down)
    session = run_task(task, 1)
    r = session.report
    assert session.sim.pose_classes == {"impact": "trigger_down"}
    assert r.status == "success" and r.routes == {"remove_nut/choose": "route regrasp"}
    failure = r.route_outcomes[0]["failure"]
    assert failure["node"].endswith("tool_use_grasp(impact) arm right") and failure["tried"] == 2
    assert all(k.startswith(("no IK", "in collision with")) for k in failure["counts"])
    _removed(session)


def _far_fixture(xml: str) -> str:
    """The fixture, the bolt's nut and the catch 0.8 m further out than the table: beyond both arms."""
    for body in ("fixture", "catch", "nut/carrier"):
        xml = re.sub(rf'(<body name="{re.escape(body)}" pos=")([0-9.]+)', lambda m: f"{m.group(1)}{float(m.group(2)) + 0.8:.4f}", xml)
    return xml


def test_no_route_works_when_the_fixture_is_out_of_reach(tmp_path, capsys):
    task = _variant(tmp_path, "impact_far_fixture", _far_fixture)
    source = task.read_text()
    last = source.rindex("            }")  # the re-grasp route's linked group: fewer candidates keep its exhaustive search short
    task.write_text(source[:last] + "            } with max_candidates=3" + source[last + len("            }"):])
    report = tmp_path / "r.json"
    assert main(["verify", str(task), "--seed", str(DIRECT_SEED), "--report", str(report)]) == 1
    r = json.loads(report.read_text())
    assert r["status"] == "failure" and [o["status"] for o in r["route_outcomes"]] == ["failed", "failed"]
    for o in r["route_outcomes"]:
        f = o["failure"]
        assert f["node"].endswith("remove_nut(impact, nut) arm right"), f
        assert f["tried"] == sum(f["counts"].values()) > 0 and all(k.startswith(("no IK", "in collision")) for k in f["counts"])
    err = capsys.readouterr().err
    assert "route direct: failed at" in err and "route regrasp: failed at" in err


def test_remove_nuts_success_test_fails_while_the_nut_is_on_its_thread(scene_impact):
    from arms_bt.physics.sim import Simulation

    sim = Simulation(scene_impact, DIRECT_SEED)
    # these end-conditions read neither the member nor the prediction
    outcome = implementation("remove_nut").success(sim, Call(("impact", "nut"), "right"), None, None)
    assert not outcome.ok and outcome.rejection.reason is Reason.NOT_REMOVED
    grasp = implementation("tool_use_grasp").success(sim, Call(("impact",), "right"), None, None)  # the hand is open, far from the handle
    assert not grasp.ok and grasp.rejection.reason is Reason.NOT_GRASPED


@pytest.fixture(scope="module")
def scene_impact():
    from arms_bt.scene.model import SceneModel

    return SceneModel(SCENE)


def test_a_task_that_cannot_hold_the_tool_fails_remove_nut_for_its_reason(tmp_path):
    task = tmp_path / "t.task"
    task.write_text(f'scene "{SCENE}"\ntask t {{\n    beh remove_nut(impact, nut) arm right\n}}\n'.replace(f'"{SCENE}"', '"impact_nut"'))
    session = Session(Request(task, None, seed=DIRECT_SEED), "verify")
    with pytest.raises(TaskFailed, match="remove_nut"):
        session.verify()
    f = session.report.failure
    assert f["counts"] == {"object not held by this arm": f["tried"]} and f["tried"] > 0


@pytest.mark.slow
def test_remove_and_stow_pinches_the_freed_nut_into_the_tray():
    session = run_task(ROOT / "tasks" / "remove_and_stow.task", 0)
    r = session.report
    assert r.status == "success"
    assert [b["behaviour"] for b in r.behaviours][-3:] == ["place", "pinch_grasp", "place"]
    assert r.behaviours[-2]["arm"] == r.behaviours[-1]["arm"] == "left"
    checks = {c["node"].rsplit("/", 1)[-1]: c for c in r.final_check}
    assert checks["place(nut, tray) arm left"]["ok"] and checks["place(nut, tray) arm left"]["surface"] == "tray"
    sim = session.sim
    assert sim.touching(sim.scene.objects["nut"].geoms, sim.scene.objects["tray"].geoms)  # read from contacts
    pinch = implementation("pinch_grasp").success(sim, Call(("nut",), "left"), None, None)  # let go: the pinch's own test now fails
    assert not pinch.ok and pinch.rejection.reason is Reason.NOT_GRASPED


def test_at_ten_millimetres_of_noise_the_seat_corrections_keep_the_socket_on_the_nut():
    """Seed 13 at 10 mm: each estimate of the driver in the hand puts the socket a few mm off, more than its lateral
    play; the seat is corrected from W_est every 0.5 s by half the way to each new solution (an average of the
    estimates), so the socket stays on the nut and turns it off, at the latest on the retry (jumping to each estimate
    left it on its thread both times)."""
    session = Session(Request(TASK, None, seed=13, noise=0.01), "run")
    session.run()
    r = session.report
    assert r.status == "success" and r.routes == {"remove_nut/choose": "route regrasp"}
    _removed(session)
