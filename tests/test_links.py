"""L in every precondition: an object linked to a fixed one (the nut on its bolt) is not grasped, pushed or placed
until a behaviour breaks the link, and verification says so, naming L."""

from __future__ import annotations

from conftest import DATA, TASKS, run_task

from arms_bt.outcomes import RunPhase, RunStatus

TASK = DATA / "nut_before_remove_nut.task"  # a pinch-first and a place-first route, neither removing the nut


def test_a_nut_on_its_bolt_is_refused_on_every_route_naming_L():
    session = run_task(TASK, 0, command="verify")
    r = session.report
    assert r.status is RunStatus.FAILURE
    outcomes = {o["route"]: o for o in r.route_outcomes}
    assert set(outcomes) == {"route pinch_first", "route place_first"}
    for o in outcomes.values():
        assert o["status"] == "failed"
        assert o["failure"]["counts"] == {"nut: on bolt (L)": o["failure"]["tried"]} and o["failure"]["tried"] > 0


def test_its_run_moves_no_arm():
    session = run_task(TASK, 0)
    r = session.report
    assert r.status is RunStatus.FAILURE and r.phase is RunPhase.VERIFICATION  # never reached execution
    assert r.events == [] and "execute" not in r.timings


def test_after_remove_nut_the_nut_may_be_pinched():
    """remove_and_stow pinches the nut once remove_nut has broken the link in W_model: verification plans it."""
    session = run_task(TASKS / "remove_and_stow.task", 0, command="verify")
    assert session.report.status is RunStatus.SUCCESS
    assert [b["behaviour"] for b in session.report.behaviours][-2:] == ["pinch_grasp", "place"]
