"""A node's timeout is spent as work: the same outcome, and the same count, on an idle machine and a loaded one."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from conftest import ROOT

from arms_bt.commands.cli import main
from arms_bt.planning.budget import WORK_PER_SECOND, Budget

SOURCE = '''scene "tabletop"
task t {
    linked {
        beh power_grasp(block) with timeout=TIMEOUT
        beh place(block, tray)
    }
}
'''


def _task(tmp_path: Path, timeout: str) -> Path:
    f = tmp_path / f"t_{timeout}.task"
    f.write_text(SOURCE.replace("TIMEOUT", timeout))
    return f


def _verify(task: Path, report: Path, seed: int = 0) -> tuple[int, dict]:
    code = main(["verify", str(task), "--seed", str(seed), "--report", str(report)])
    return code, json.loads(report.read_text())


def _verify_under_load(task: Path, report: Path, others: int = 2) -> tuple[int, dict]:
    """_verify with ``others`` verifications running beside it (a loaded machine)."""
    cmd = [sys.executable, "-m", "arms_bt", "verify", str(ROOT / "tasks" / "regrasp.task"), "--seed", "8"]
    load = [subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) for _ in range(others)]
    try:
        return _verify(task, report)
    finally:
        for p in load:
            p.wait(timeout=120)


def test_budget_converts_timeout_to_work() -> None:
    b = Budget.for_timeout(0.5)
    assert b.units == 0.5 * WORK_PER_SECOND and not b.exhausted
    b.spend(checks=b.units - 1, ik_iterations=1)
    assert b.exhausted and b.left == 0 and "checks" in b.describe()


def test_one_millisecond_fails_the_node_with_the_same_count_under_load(tmp_path: Path) -> None:
    task = _task(tmp_path, "1ms")
    code, idle = _verify(task, tmp_path / "idle.json")
    assert code == 1
    failure = idle["failure"]
    assert failure["node"] == "t/linked/power_grasp(block)" and failure["reason"] == "budget exhausted"
    assert failure["message"].startswith("budget exhausted (") and "of 20 work units" in failure["message"]
    assert failure["tried"] == sum(failure["counts"].values()) >= 1
    code, loaded = _verify_under_load(task, tmp_path / "loaded.json")
    assert code == 1 and loaded["failure"] == failure


def test_a_binding_budget_gives_the_same_report_under_load(tmp_path: Path) -> None:
    task = _task(tmp_path, "5ms")  # 100 units: the budget runs out in the middle of the set's IK
    _, idle = _verify(task, tmp_path / "idle.json")
    assert idle["failure"]["reason"] == "budget exhausted" and idle["failure"]["tried"] > 1
    _, loaded = _verify_under_load(task, tmp_path / "loaded.json")
    strip = ("timings",)
    for r in (idle, loaded):
        for b in r["behaviours"]:
            b.pop("planning_time")
    assert {k: v for k, v in idle.items() if k not in strip} == {k: v for k, v in loaded.items() if k not in strip}
    for f in idle["route_failures"]:
        assert f["tried"] == sum(f["counts"].values())
