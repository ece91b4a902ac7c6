"""push(block, table) with distance=10cm: the block slides by the option's distance and is never grasped; a push
that cannot slide the block fails on its own end-condition.

``push`` is one module (arms_bt/manipulation/behaviours/push.py) and its data (models/manipulation/block/push.json,
made by the module's ``generate``): nothing else in the code names it, and this test adds nothing to make it run.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import TASKS, run_task

from arms_bt.manipulation.behaviours import REGISTRY, implementation
from arms_bt.manipulation.behaviours.push import direction
from arms_bt.outcomes import RunPhase, RunStatus
from arms_bt.reasons import Reason
from arms_bt.session import Session

TASK = TASKS / "push.task"
NODE = "push/push(block, table)"


def _run(path: Path, *perturb: str) -> tuple[Session, dict]:
    """The run, and what an observer saw at every servo update: the block's start and whether any hand held it."""
    seen: dict = {"held": False}

    def on_phase(session: Session) -> None:
        if session.report.phase is RunPhase.EXECUTION:
            sim = session.sim
            seen["start"] = sim.object_pose("block")[:3, 3].copy()

            def watch(_data) -> None:
                seen["held"] |= any(sim.holds(arm, "block") for arm in sim.scene.arms)

            sim.observers.append(watch)

    return run_task(path, 0, *perturb, on_phase=on_phase), seen


def test_push_is_in_the_library_with_its_distance_option():
    spec = REGISTRY["push"]
    assert spec.roles == ("movable", "surface") and spec.option("distance").kind == "length"
    assert spec.option("distance").required
    assert implementation("push").spec is spec


def test_the_block_slides_along_the_table_by_the_distance_and_the_hand_never_grasps_it():
    session, seen = _run(TASK)
    r = session.report
    assert r.status is RunStatus.SUCCESS, r.failure
    step = session.executor.steps[NODE]
    d = direction(step.member.poses.contact)
    moved = session.sim.object_pose("block")[:3, 3] - seen["start"]
    assert abs(float(moved @ d) - 0.10) < 0.01, moved  # along the push, by the option's distance
    assert float(np.linalg.norm(moved - (moved @ d) * d)) < 0.01  # and not sideways
    assert not seen["held"]
    assert r.outcomes[NODE]["ok"] and r.outcomes[NODE]["message"].startswith("block pushed")


def test_a_push_that_cannot_slide_the_block_fails_on_its_own_end_condition(tmp_path):
    """After verification the block's friction is scaled 30 times: the hand tips it instead of sliding it, and the
    push's success, read against the W_model that verification predicted, says how far it got."""
    task = tmp_path / "stuck.task"
    task.write_text(TASK.read_text().replace("with distance=10cm", "with distance=10cm, retry=0"))
    session, _ = _run(task, "friction:block:30@start")
    r = session.report
    assert r.status is RunStatus.FAILURE
    assert r.failure["node"] == NODE and r.failure["reason"] == Reason.OFF_TARGET.value
    assert r.failure["message"].startswith("block moved") and "of 100 mm" in r.failure["message"]


@pytest.mark.parametrize("distance", ["10", "-1cm"])
def test_a_push_without_a_length_is_a_located_error(tmp_path, distance):
    from arms_bt.dsl.checker import check_file

    task = tmp_path / "bad.task"
    task.write_text(TASK.read_text().replace("distance=10cm", f"distance={distance}"))
    (d,) = check_file(task).diagnostics
    assert (d.span.line, d.code[0]) == (6, "E")


def test_when_the_retry_fails_too_the_one_line_failure_names_the_first_cause(capsys):
    """With its retry, the stuck push fails twice: first on its end-condition (the block tipped, not slid), then in
    the re-plan (a tipped block is no longer upright). The one-line failure names both, the first cause first seen."""
    from arms_bt.commands.cli import main

    assert main(["run", str(TASK), "--seed", "0", "--noise", "0.003", "--perturb", "friction:block:30@start"]) == 1
    line = capsys.readouterr().err.splitlines()[0]
    assert line.startswith(f"arms-bt: execution failed at {NODE}: ") and "; first: block moved" in line
