"""Every task file shipped in tasks/: checks clean, is formatted, and each task compiles, renders and ticks.

A few of them are verified too (verification loads physics: those tests are kept few).
"""

from __future__ import annotations

import json
from pathlib import Path

import py_trees
import pytest
from conftest import DATA, ROOT

from arms_bt.commands.cli import main
from arms_bt.dsl import check_file
from arms_bt.dsl.load import load_task
from arms_bt.executive.tree import BehSeq, ChooseNode, compile_task
from arms_bt.observe.render import render

TASK_FILES = sorted((ROOT / "tasks").glob("*.task"))
TASKS = [(path, task.name.text) for path in TASK_FILES for task in check_file(path).program.tasks]


def test_the_shipped_files_are_there():
    assert {"pick_place.task", "all_constructs.task", "regrasp.task"} <= {p.name for p in TASK_FILES}


@pytest.mark.parametrize("path", TASK_FILES, ids=lambda p: p.name)
def test_task_file_checks_clean_and_is_formatted(path: Path, capsys):
    assert main(["check", str(path)]) == 0
    assert capsys.readouterr().err.strip() == f"{path}: ok"  # not even a warning
    assert main(["fmt", "--check", str(path)]) == 0


@pytest.mark.parametrize(("path", "task"), TASKS, ids=[f"{p.name}:{t}" for p, t in TASKS])
def test_every_task_compiles_renders_and_ticks(path: Path, task: str, tmp_path: Path):
    _, expanded, _ = load_task(path, task)
    root = compile_task(expanded)
    assert root.name == task and any(isinstance(n, BehSeq) for n in root.iterate())
    for collapse in (False, True):
        out = render(root, tmp_path / f"{task}.dot", collapse=collapse)
        assert out.format == "dot" and out.note is None
        assert out.path.read_text(encoding="utf-8").startswith("digraph")
    tree = py_trees.trees.BehaviourTree(root)
    tree.setup()
    tree.tick()  # plain py_trees, no executor: the first atomic task fails, saying why
    assert root.status in (py_trees.common.Status.FAILURE, py_trees.common.Status.RUNNING)
    failed = [n for n in root.iterate() if not n.children and n.status == py_trees.common.Status.FAILURE]
    assert failed and "no executor" in failed[0].feedback_message


def test_all_constructs_uses_every_construct():
    text = (ROOT / "tasks" / "all_constructs.task").read_text(encoding="utf-8")
    program = check_file(ROOT / "tasks" / "all_constructs.task").program
    assert len(program.tasks) >= 2 and len(program.defines) >= 2
    for word in ("scene", "define", "task", "estimate", "beh", " arm ", "seq {", "linked {", "choose {", "route ",
                 " with ", "#", "()", "max_candidates=", "retry=", "ms", "s,", "cm", "mm", "0.01m"):
        assert word in text, word
    chooses = [n for t in program.tasks for n in compile_task(load_task(ROOT / "tasks" / "all_constructs.task",
                                                                         t.name.text)[1]).iterate()
               if isinstance(n, ChooseNode)]
    assert chooses and any(not c.name.startswith("route ") for ch in chooses for c in ch.children)  # a plain alternative


def test_render_without_task_lists_the_tasks(tmp_path: Path, capsys):
    out = tmp_path / "x.dot"
    assert main(["render", str(ROOT / "tasks" / "all_constructs.task"), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "holds 2 tasks" in err and "--task" in err and "tidy, shuffle" in err
    assert not out.exists()
    assert main(["render", str(ROOT / "tasks" / "all_constructs.task"), "--task", "shuffle", "-o", str(out)]) == 0
    assert out.read_text(encoding="utf-8").startswith("digraph")


def test_all_constructs_verifies(tmp_path: Path, capsys):
    report = tmp_path / "r.json"
    assert main(["verify", str(ROOT / "tasks" / "all_constructs.task"), "--task", "tidy", "--report", str(report)]) == 0
    r = json.loads(report.read_text())
    assert r["status"] == "success" and r["routes"] == {"tidy/choose": "route right_hand"}
    assert [b["behaviour"] for b in r["behaviours"]] == ["power_grasp", "place"]


LEFT_BLOCK = DATA / "scenes" / "left_block.xml"


def test_regrasp_falls_back_to_the_other_hand(tmp_path: Path, capsys):
    report = tmp_path / "r.json"
    # the block lies beyond the right hand's reach (left_block.xml seeds it at y 0.66-0.68), so both right-hand routes fail
    assert main(["verify", str(ROOT / "tasks" / "regrasp.task"), "--scene", str(LEFT_BLOCK), "--seed", "8",
                 "--report", str(report)]) == 0
    r = json.loads(report.read_text())
    assert r["routes"] == {"regrasp/choose": "route other_hand"}
    assert {b["arm"] for b in r["behaviours"]} == {"left"}
    assert {f["node"].split("/")[2] for f in r["route_failures"]} == {"route direct", "route regrasp"}
