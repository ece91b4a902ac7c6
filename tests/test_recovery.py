"""Execution that survives the world: the monitor, recovery as the language says, and perturbations."""

from __future__ import annotations

import pytest
from conftest import ROOT, run_task

from arms_bt.errors import InputError
from arms_bt.physics.perturb import Perturbation
from arms_bt.reasons import Reason
from arms_bt.session import Session

PICK_PLACE = ROOT / "tasks" / "pick_place.task"
CARRY = "place(block, tray)/MOVE ARM USING PLAN"
DROP = f"open:all@before={CARRY}+0.5"  # half a second into the carry towards the tray


def _events(session: Session, text: str) -> list[dict]:
    return [e for e in session.report.events if text in e["message"]]


def test_a_drop_mid_carry_is_noticed_at_once_and_the_block_grasped_again_where_it_landed():
    session = run_task(PICK_PLACE, 0, DROP)
    r = session.report
    (applied,) = r.perturbations
    lost = _events(session, "lost grasp of block at t=")[0]
    assert lost["node"].endswith("place(block, tray)") and lost["message"].startswith("lost grasp")
    # the fingers open over a few steps; the monitor reads Gr every 10 ms servo period
    assert 0.0 < lost["time"] - applied["time"] <= 0.05
    (recovery,) = r.recoveries
    assert recovery["at"].endswith("power_grasp(block)") and recovery["why"].startswith("lost grasp of block")
    assert r.status == "success"
    (check,) = r.final_check
    assert check["ok"] and check["surface"] == "tray"


def test_with_recovery_off_the_same_drop_fails_the_run_with_its_reason():
    session = run_task(PICK_PLACE, 0, DROP, recovery=False)
    r = session.report
    assert r.status == "failure" and not r.recoveries
    assert r.failure["reason"] == Reason.LOST_GRASP.value
    assert r.failure["message"].startswith("lost grasp of block at t=")


def test_with_the_monitor_off_the_drop_is_found_only_when_the_place_ends():
    session = run_task(PICK_PLACE, 0, DROP, monitor=False, recovery=False)
    r = session.report
    assert not _events(session, "lost grasp")
    assert r.status == "failure" and r.failure["node"].endswith("place(block, tray)")


def test_a_block_moved_after_verification_is_replanned_from_where_it_is():
    session = run_task(PICK_PLACE, 0, "move:block:0.03,0,0@start", "rotate:block:30@start")
    r = session.report
    assert r.status == "success"
    first = r.replans[0]
    assert first["node"].endswith("power_grasp(block)") and first["outcome"] == "planned"
    assert first["drift_mm"] > 20 and "drifted" in first["why"] and first["seconds"] > 0


def test_retry_two_succeeds_after_the_block_is_pushed_during_the_first_approach(tmp_path):
    task = tmp_path / "retry.task"
    task.write_text('scene "tabletop"\n\ntask pick_place {\n    estimate\n    linked {\n'
                    '        beh power_grasp(block) with retry=2\n        beh place(block, tray)\n    }\n}\n')
    session = run_task(task, 0, "move:block:0.06,0.0,0@before=power_grasp(block)/MOVE FOR BEHAVIOR+0.3")
    r = session.report
    failed = [e for e in r.events if e["node"].endswith("power_grasp(block)/MOVE FOR BEHAVIOR") and "FAILURE" in e["message"]]
    assert len(failed) == 1  # the first attempt closed on nothing
    assert _events(session, "retry after a failure")
    assert r.status == "success" and r.final_check[0]["ok"]


def test_a_perturbation_naming_no_node_or_object_is_refused_before_any_work():
    with pytest.raises(InputError, match="no node"):
        run_task(PICK_PLACE, 0, "open:right@before=no_such_node")
    with pytest.raises(InputError, match="not 'blok'"):
        run_task(PICK_PLACE, 0, "move:blok:0,0,0.1@start")


@pytest.mark.parametrize("text, message", [
    ("open:right", "expected KIND:ARGS@WHEN"),
    ("shake:right@start", "unknown kind"),
    ("move:block:0.1@start", "three numbers"),
    ("rotate:block:nan@start", "not a finite number"),
    ("open:right@soon", "WHEN is start"),
    ("friction:block:-1@t=1", "0 or more"),
])
def test_bad_perturbations_are_one_line_errors(text, message):
    with pytest.raises(ValueError, match=message):
        Perturbation.parse(text)


def test_perturbation_points_parse():
    p = Perturbation.parse("open:right@before=place(block, tray)/MOVE ARM USING PLAN+0.3")
    assert (p.point, p.node, p.delay) == ("before", "place(block, tray)/MOVE ARM USING PLAN", 0.3)
    assert Perturbation.parse("move:block:0.03,0,0@start+1").delay == 1.0
    assert Perturbation.parse("friction:right:0.1@t=2.5").point == "t"


def test_a_driver_slipping_in_the_hand_during_remove_nut_is_detected_and_explained():
    """Its friction scaled to 5% half a second into the turn, the driver leaves the hand. Where it slides out first
    or drops out depends on a millimetre of contact (so either first stop is right); what must hold on every
    machine: the monitor stops remove_nut within half a second, recovery goes back to the grasp that put the driver
    in the hand, and the run fails saying the grasp was lost or slipped."""
    slip = "friction:impact:0.05@before=remove_nut(impact, nut) arm right/MOVE FOR BEHAVIOR+0.5"
    session = run_task(ROOT / "tasks" / "remove_nut.task", 3, slip)
    r = session.report
    stops = [e for e in r.events if e["message"].startswith(("lost grasp of impact at t=", "slipped in the hand (impact"))]
    first = stops[0]
    assert first["node"].endswith("route direct/linked/remove_nut(impact, nut) arm right")
    assert 0.0 < first["time"] - r.perturbations[0]["time"] < 0.5
    assert r.recoveries and r.recoveries[0]["at"].endswith("route direct/linked/tool_use_grasp(impact) arm right")
    assert r.status == "failure" and r.failure["reason"] in (Reason.LOST_GRASP.value, Reason.SLIPPED.value,
                                                             Reason.REPLAN_FAILED.value, Reason.EMPTY_SET.value)


def test_ten_millimetres_of_noise_near_the_tray_still_picks_and_places():
    """Seed 4 puts the block by the tray: one 10 mm look put it into the tray's wall; four looks of it at rest do not."""
    session = run_task(PICK_PLACE, 4, noise=0.01)
    assert session.report.status == "success" and session.report.final_check[0]["ok"]


def test_a_socket_pushed_off_the_nut_mid_turn_stops_the_behaviour_and_says_so():
    """The driver is pushed 12 mm sideways while the socket turns the nut (it stays where it sits in the hand; a
    bigger push is a slip there): the socket watch (W_est's seat against the nut's axis, the float's compression)
    stops MOVE FOR BEHAVIOR with "socket off the nut" well before the trigger's 8 s deadline would have, and the
    failure names it."""
    behaviour = "remove_nut(impact, nut) arm right/MOVE FOR BEHAVIOR"
    session = run_task(ROOT / "tasks" / "remove_nut.task", 3, f"move:impact:0.012,0,0@before={behaviour}+2.0")
    r = session.report
    off = _events(session, "socket off the nut")
    assert off and off[-1]["node"].endswith("route direct/linked/" + behaviour), off
    assert not _events(session, "slipped in the hand") and not _events(session, "lost grasp")
    assert 0.0 < off[0]["time"] - r.perturbations[0]["time"] < 2.0
    assert r.status == "failure"


def test_a_driver_pushed_along_its_grip_mid_turn_is_a_slip_in_the_hand():
    """Pushed 25 mm along the pads (they still touch it: no lost grasp), the driver sits elsewhere in the hand:
    W_est's in-hand offset moves beyond the slip bound and the turn stops within a few looks, saying how far."""
    behaviour = "remove_nut(impact, nut) arm right/MOVE FOR BEHAVIOR"
    session = run_task(ROOT / "tasks" / "remove_nut.task", 3, f"move:impact:0.025,0,0@before={behaviour}+3.0")
    r = session.report
    slipped = _events(session, "slipped in the hand (impact moved")
    assert slipped and slipped[-1]["node"].endswith("route direct/linked/" + behaviour), slipped
    assert 0.0 < slipped[-1]["time"] - r.perturbations[0]["time"] < 0.2
    assert not _events(session, "lost grasp of impact")



REGRASP_TRANSIT = "route regrasp/linked/tool_use_grasp(impact) arm right/MOVE ARM USING PLAN"


def test_a_hand_stopped_beside_the_standing_driver_backs_out_before_the_new_approach():
    """The driver, standing where the regrasp route put it, is pushed 5 cm towards the hand 3.7 s into the 4.3 s transit
    to its handle: the transit ends with a finger on the driver and the monitor stops it; clearing backs the hand out
    along its approach axis and then lifts it, so the re-planned approach starts clear of the driver (lifting alone left
    it "in collision with impact at the start"). The perturbation makes the contact happen on any CPU (a seed's noise
    alone made it happen on one)."""
    session = run_task(ROOT / "tasks" / "remove_nut.task", 38, f"move:impact:-0.05,0,0@before={REGRASP_TRANSIT}+3.7")
    r = session.report
    stop = next(e for e in r.events if e["message"].startswith("unplanned contact: right/finger") and "with impact" in e["message"])
    assert stop["node"].endswith("route regrasp/linked/tool_use_grasp(impact) arm right")
    (cleared,) = _events(session, "recovering: opening the right hand, backing it out")
    assert cleared["time"] == stop["time"]
    retry = next(p for p in r.replans if p["time"] > stop["time"])
    assert retry["why"] == "retry after a failure" and retry["outcome"] == "planned"
    assert r.status == "success" and r.final_check[-1]["ok"]


def test_a_perturbation_during_the_final_settle_is_in_the_report():
    """The run's last half second (the arms held while the world comes to rest) is watched and reported too."""
    late = "move:block:0.002,0,0@after=pick_place/linked/place(block, tray)+0.2"
    session = run_task(PICK_PLACE, 0, late)
    r = session.report
    (applied,) = r.perturbations
    assert applied["perturbation"] == late and applied["time"] > max(e["time"] for e in r.events)
