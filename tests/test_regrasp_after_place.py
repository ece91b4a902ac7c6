"""Grasping again what was placed: three task files that place the block and take it again, run in physics.

Each seed here failed before two fixes: after a place the opened fingers read
0.050002 m from physics (past their 0.05 m stop; MuJoCo's limits are soft),
which made every IK step infeasible, so re-planning the re-grasp from W_est
found "no IK" for every candidate of both arms (kinematics/ik.py); and a
re-grasp whose pre-pose lay 1.3 mrad from where the place retreated to could
not be timed by toppra (planning/timing.py). Sweeps over many seeds are
``python tools/eval_tasks.py``, not tests.
"""

from __future__ import annotations

import pytest
from conftest import TASKS, run_task

TABLE_TOP = 0.70  # [m]
BLOCK_HALF = 0.025  # [m]
TRAY_XY, TRAY_HALF = (0.66, 0.0), 0.11  # [m] the tray's centre and half-width


def _run(name: str, seed: int):
    return run_task(TASKS / name, seed).report


def _back_on_the_table(report) -> None:
    """The last place ran, and the block rests on the table top outside the tray, untouched."""
    assert report.status == "success"
    assert [b["behaviour"] for b in report.behaviours] == ["power_grasp", "place", "power_grasp", "place"]
    assert [b["objects"][-1] for b in report.behaviours if b["behaviour"] == "place"] == ["tray", "table"]
    (check,) = report.final_check
    assert check["surface"] == "table" and check["ok"]
    x, y, z = check["position"]
    assert max(abs(x - TRAY_XY[0]), abs(y - TRAY_XY[1])) > TRAY_HALF + BLOCK_HALF  # not in (or on) the tray
    assert abs(z - (TABLE_TOP + BLOCK_HALF)) < 0.005  # lying flat on the table top


@pytest.mark.parametrize(
    ("name", "seed"),
    [
        ("tray_then_table.task", 7),  # before: no IK for all 16 candidates of the re-grasp (fingers past their stop)
        ("move_twice.task", 12),  # before: no IK for every candidate, then the left-hand route too
        ("linked_three.task", 7),  # before: no IK for every candidate of the linked group's re-grasp
    ],
)
def test_a_placed_block_is_grasped_again_and_put_back_on_the_table(name: str, seed: int):
    report = _run(name, seed)
    _back_on_the_table(report)
    assert not any("re-planning failed" in e["message"] for e in report.events)


def test_a_regrasp_move_of_a_milliradian_is_timed():
    report = _run("move_twice.task", 21)  # before: toppra found no timing, verification aborted
    _back_on_the_table(report)
    assert report.routes == {"move_twice/choose": "route right_hand"}


def test_a_seed_no_sweep_used_succeeds():
    _back_on_the_table(_run("linked_three.task", 123))
