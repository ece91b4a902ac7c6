"""The compiled tree: structure, names, option inheritance, and that py_trees ticks it."""

from __future__ import annotations

import py_trees
from conftest import ROOT

from arms_bt.dsl.checker import check_source
from arms_bt.dsl.expand import expand_task
from arms_bt.executive.tree import BehSeq, ChooseNode, LinkedSeq, TaskRoot, compile_task, node_path

ATOMIC = ["ESTIMATE WORLD STATE", "GENERATE MANIPULATION SET", "PLAN ARM TO POSE", "MOVE ARM USING PLAN", "MOVE FOR BEHAVIOR"]


def _tree(source: str, task: str = "t"):
    result = check_source(source, ROOT / "tasks" / "inline.task")
    assert result.ok, result.diagnostics
    return compile_task(expand_task(result.program, task))


def _shape(node):
    node = node.decorated if isinstance(node, py_trees.decorators.Decorator) else node
    if isinstance(node, BehSeq):
        assert [c.name for c in node.children] == ATOMIC
        return node.name
    if not node.children:
        return node.name
    return (type(node).__name__, node.name, [_shape(c) for c in node.children])


def test_pick_place_shape():
    source = (ROOT / "tasks" / "pick_place.task").read_text()
    root = _tree(source, "pick_place")
    assert isinstance(root, TaskRoot)
    assert _shape(root) == ("TaskRoot", "pick_place", ["estimate", ("LinkedSeq", "linked", ["power_grasp(block)", "place(block, tray)"])])


def test_choose_of_routes_keeps_written_order_and_ticks():
    source = '''scene "tabletop"
task t {
    choose {
        route left_first { linked { beh power_grasp(block) arm left
                                    beh place(block, tray) arm left } }
        route right_first { linked { beh power_grasp(block) arm right
                                     beh place(block, tray) arm right } }
    } with timeout=500ms
}
'''
    root = _tree(source)
    choose = root.children[0]
    assert isinstance(choose, ChooseNode) and isinstance(choose, py_trees.composites.Selector)
    assert [c.name for c in choose.children] == ["route left_first", "route right_first"]
    for route in choose.children:
        (linked,) = route.children
        assert isinstance(linked, LinkedSeq)
    behs = [n for n in root.iterate() if isinstance(n, BehSeq)]
    assert [b.arm for b in behs] == ["left", "left", "right", "right"]
    assert all(b.options.timeout == 0.5 for b in behs)
    nodes = list(root.iterate())
    assert len({node_path(n) for n in nodes}) == len(nodes)  # every node, leaves included, has its own id
    assert "route left_first" in py_trees.display.unicode_tree(root)
    # A plain py_trees tree: it ticks; without an executor every leaf fails, so after each beh's one retry
    # (the Retry decorator reports RUNNING in between) the selector has tried both routes in order.
    tree = py_trees.trees.BehaviourTree(root)
    tree.setup()
    statuses = []
    for _ in range(3):
        tree.tick()
        statuses.append((root.status.value, *(r.status.value for r in choose.children)))
    assert statuses[:2] == [("RUNNING", "RUNNING", "INVALID"), ("RUNNING", "FAILURE", "RUNNING")]  # left route, then right
    assert statuses[2][0] == statuses[2][2] == "FAILURE"


def test_nearer_options_override():
    source = '''scene "tabletop"
task t {
    seq {
        beh power_grasp(block) with tolerance=5mm
        beh place(block, tray)
    } with tolerance=2cm, retry=0
}
'''
    behs = [n for n in _tree(source).iterate() if isinstance(n, BehSeq)]
    assert [b.options.tolerance for b in behs] == [0.005, 0.02]
    assert all(b.options.retry == 0 for b in behs)


def test_define_call_is_named_after_the_call():
    source = '''scene "tabletop"
define take(x, hand) {
    beh power_grasp(x) arm hand
}
task t {
    take(block, right)
}
'''
    root = _tree(source)
    call = root.children[0]
    assert call.name == "take(block, right)"
    assert call.children[0].decorated.name == "power_grasp(block) arm right"


def test_plain_py_trees_ticks_the_tree_without_physics():
    root = _tree((ROOT / "tasks" / "pick_place.task").read_text(), "pick_place")
    tree = py_trees.trees.BehaviourTree(root)
    tree.setup()
    tree.tick()
    assert root.status == py_trees.common.Status.FAILURE
    first = root.children[0]
    assert first.status == py_trees.common.Status.FAILURE and "no executor" in first.feedback_message
