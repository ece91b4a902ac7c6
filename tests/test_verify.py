"""Verification's search: linked backtracks into earlier members, seq commits."""

from __future__ import annotations

from pathlib import Path

import pytest

from arms_bt.errors import TaskFailed
from arms_bt.reasons import Reason, Rejection
from arms_bt.session import Request, Session

SOURCE = '''scene "tabletop"
task t {
    BLOCK {
        beh power_grasp(block)
        beh place(block, tray) arm left
    }
}
'''


def _verify(tmp_path: Path, block: str) -> Session:
    f = tmp_path / f"{block}.task"
    f.write_text(SOURCE.replace("BLOCK", block))
    session = Session(Request(f, None, seed=0), "verify")  # seed 0: both arms reach, the right one is nearer
    return session


def test_linked_backtracks_from_the_place_into_the_grasp(tmp_path):
    session = _verify(tmp_path, "linked")
    _, plan = session.verify()
    grasp, place = plan.steps.values()
    assert grasp.arm == "left" and place.arm == "left"
    failed = {f.node: f for f in plan.failures}
    place = failed["t/linked/place(block, tray) arm left"]
    assert set(place.counts) == {Rejection(Reason.NOT_HELD)} and place.tried > 0  # every candidate: the left hand holds nothing
    tried_arms = [t.arm for t in plan.tried["t/linked/power_grasp(block)"]]
    assert tried_arms.index("right") < tried_arms.index("left")  # the right arm's grasp came first and was undone


def test_seq_commits_to_the_first_grasp(tmp_path):
    session = _verify(tmp_path, "seq")
    with pytest.raises(TaskFailed, match="place"):
        session.verify()
    assert session.report.behaviours == []
    assert session.report.failure["node"] == "t/seq/place(block, tray) arm left"


@pytest.mark.parametrize(
    ("statement", "reason"),
    [("beh bimanual_grasp(block)", "no manipulation set for bimanual_grasp(block)"),
     ("beh pinch_grasp(block)", "no manipulation set for pinch_grasp(block)")],
)
def test_what_cannot_be_done_yet_fails_its_node_and_falls_back(tmp_path, monkeypatch, statement, reason):
    """A set that check saw but verification cannot load (removed since, say) fails its node; the choose falls back."""
    _sets_said_to_exist(monkeypatch)
    f = tmp_path / "fallback.task"
    f.write_text(f'scene "tabletop"\ntask t {{\n    choose {{\n        {statement}\n'
                 '        linked { beh power_grasp(block)\n                 beh place(block, tray) }\n    }\n}\n')
    session = Session(Request(f, None, seed=0), "verify")
    _, plan = session.verify()
    assert plan.routes == {"t/choose": "linked"}
    assert any(reason in fail.message and fail.reason is Reason.UNSUPPORTED for fail in plan.failures)


@pytest.mark.slow
def test_a_linked_group_blames_the_member_that_really_failed(tmp_path):
    f = tmp_path / "three.task"
    f.write_text('scene "tabletop"\ntask t {\n    linked {\n        beh power_grasp(block)\n        beh place(block, tray)\n'
                 '        beh place(block, table)\n    }\n}\n')
    session = Session(Request(f, None, seed=0), "verify")
    with pytest.raises(TaskFailed, match=r"place\(block, table\)"):
        session.verify()
    failure = session.report.failure
    assert failure["node"] == "t/linked/place(block, table)"
    assert failure["counts"] == {"object not held by this arm": failure["tried"]} and failure["tried"] > 0
    grasp = next(r for r in session.report.route_failures if r["node"] == "t/linked/power_grasp(block)")
    assert grasp["reason"] == Reason.LATER_MEMBER_FAILED.value
    for r in session.report.route_failures:
        assert r["tried"] == sum(r["counts"].values())


def _sets_said_to_exist(monkeypatch) -> None:
    """The checker told that every set file exists: verification then meets the missing ones itself."""
    from arms_bt.dsl import sets_index

    monkeypatch.setattr(sets_index, "set_entry", lambda obj, behaviour, root=None: sets_index.SetEntry(
        sets_index.set_path(obj, behaviour), None))


def test_routes_report_why_each_earlier_route_was_not_taken_and_later_ones_not_tried(tmp_path, monkeypatch):
    _sets_said_to_exist(monkeypatch)  # route far's pinch of the block has no set: it fails in verification
    f = tmp_path / "routes.task"
    f.write_text('scene "tabletop"\ntask t {\n    choose {\n        route far { beh pinch_grasp(block) }\n'
                 '        route near { linked { beh power_grasp(block)\n beh place(block, tray) } }\n'
                 '        route spare { linked { beh power_grasp(block) arm left\n beh place(block, tray) } }\n    }\n}\n')
    session = Session(Request(f, None, seed=0), "verify")
    session.verify()
    outcomes = {o["route"]: o for o in session.report.route_outcomes}
    assert [o["route"] for o in session.report.route_outcomes] == ["route far", "route near", "route spare"]
    assert outcomes["route far"]["status"] == "failed"
    assert outcomes["route far"]["failure"]["node"] == "t/choose/route far/pinch_grasp(block)"
    assert outcomes["route near"]["status"] == "chosen" and outcomes["route spare"]["status"] == "not tried"
    certified = Session(Request(f, None, seed=0, all_routes=True), "verify")
    certified.verify()
    statuses = {o["route"]: o["status"] for o in certified.report.route_outcomes}
    assert statuses == {"route far": "failed", "route near": "chosen", "route spare": "feasible"}
    assert [{k: v for k, v in b.items() if k != "planning_time"} for b in certified.report.behaviours] == [
        {k: v for k, v in b.items() if k != "planning_time"} for b in session.report.behaviours]  # the plan itself is unchanged


def test_a_path_toppra_cannot_time_fails_its_candidate_not_the_run(tmp_path, monkeypatch):
    from arms_bt.executive import atomic
    from arms_bt.planning.timing import TimingError

    def untimable(*args, **kwargs):
        raise TimingError("toppra found no timing for the path")

    monkeypatch.setattr(atomic, "time_path", untimable)
    f = tmp_path / "t.task"
    f.write_text('scene "tabletop"\ntask t {\n    beh power_grasp(block) arm right\n}\n')
    session = Session(Request(f, None, seed=0), "verify")
    with pytest.raises(TaskFailed, match="power_grasp"):
        session.verify()
    counts = session.report.failure["counts"]
    assert counts.get("no collision-free path (toppra found no timing for the path)", 0) >= 1
