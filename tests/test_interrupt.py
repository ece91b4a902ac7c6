"""Interrupting a compiled tree at any tick leaves no node RUNNING and terminates each running node exactly once."""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from types import SimpleNamespace
from unittest import mock

import py_trees
from hypothesis import event, given, settings
from hypothesis import strategies as st
from py_trees.common import Status

from arms_bt.dsl.checker import check_file
from arms_bt.dsl.load import load_task
from arms_bt.executive import leaves
from arms_bt.executive.execute import stop_tree
from arms_bt.executive.tree import compile_task
from arms_bt.manipulation.behaviour import Outcome
from arms_bt.reasons import Reason

TASKS = sorted((Path(__file__).resolve().parents[1] / "tasks").glob("*.task"))
TREES = {f"{p.name}:{t.name.text}": load_task(p, t.name.text)[1]  # every task of every file, expanded
         for p in TASKS for t in check_file(p).program.tasks}


class _Script:
    """An executor whose atomic motions take a drawn number of ticks and end as drawn (no physics)."""

    def __init__(self, draws: st.DataObject) -> None:
        self.draw, self.held = draws.draw, 0
        self.step = lambda beh: SimpleNamespace(member=SimpleNamespace(id="c"), arm="right",
                                                path=SimpleNamespace(q=[0, 0], duration=1.0))

    def motion(self, *_: object):
        ticks = self.draw(st.integers(0, 3))
        ok = self.draw(st.booleans()) or self.draw(st.booleans())  # three in four succeed
        for _ in range(ticks):
            yield
        return Outcome(True, "done") if ok else Outcome.failed(Reason.NOT_GRASPED, "scripted failure")

    estimate_only = prepare = motion

    def hold(self) -> None:
        self.held += 1

    def log(self, *_: object) -> None: ...

    def motion_failed(self, *_: object) -> None: ...

    def conclude(self, *_: object) -> None: ...

    def node_event(self, *_: object) -> None: ...

    def reentry(self, *_: object) -> None:
        return None


@settings(max_examples=240, deadline=None)
@given(name=st.sampled_from(sorted(TREES)), at=st.integers(0, 40), draws=st.data())
def test_an_interrupt_at_any_tick_terminates_each_running_node_once(name, at, draws):
    script = _Script(draws)
    root = compile_task(TREES[name])
    with mock.patch.object(leaves.MoveArmUsingPlan, "start", lambda self, ex: ex.motion()), \
         mock.patch.object(leaves.MoveForBehavior, "start", lambda self, ex: ex.motion()):
        tree = py_trees.trees.BehaviourTree(root)
        tree.setup(executor=script)
        for _ in range(at):
            tree.tick()
            if root.status != Status.RUNNING:
                break
        nodes = list(root.iterate())
        running = {id(n) for n in nodes if n.status == Status.RUNNING}
        event("interrupted while running" if running else "interrupted after the end")
        calls: Counter[int] = Counter()
        for n in nodes:
            n.terminate = (lambda node: lambda status: (calls.update([id(node)]), type(node).terminate(node, status)))(n)
        stop_tree(root, script)  # what an interrupt (SIGINT, SIGTERM) does to a ticking tree
    assert all(n.status == Status.INVALID for n in nodes)
    assert all(calls[i] == 1 for i in running), "a running node was not terminated exactly once"
    assert script.held >= 1
