"""Tree pictures: py_trees' dot export styled by node kind, collapse, report colours, and the no-Graphviz path."""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pydot
import pytest
from conftest import ROOT

from arms_bt.commands import render as render_command
from arms_bt.dsl.load import load_task
from arms_bt.errors import InputError
from arms_bt.executive.tree import BehSeq, compile_task
from arms_bt.observe.render import KINDS, OUTCOMES, dot_graph, render, to_dot

PICK_PLACE = ROOT / "tasks" / "pick_place.task"
ATOMIC = ["ESTIMATE WORLD STATE", "GENERATE MANIPULATION SET", "PLAN ARM TO POSE", "MOVE ARM USING PLAN", "MOVE FOR BEHAVIOR"]
ROUTES = '''scene "tabletop"
task t {
    choose {
        route left_first { linked { beh power_grasp(block) arm left
                                    beh place(block, tray) arm left } }
        route right_first { linked { beh power_grasp(block) arm right
                                     beh place(block, tray) arm right } }
    } with timeout=500ms
}
'''
LEFT_GRASP = "t/choose/route left_first/linked/power_grasp(block) arm left"
RIGHT_GRASP = "t/choose/route right_first/linked/power_grasp(block) arm right"
RIGHT_PLACE = "t/choose/route right_first/linked/place(block, tray) arm right"
needs_dot = pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz's dot is not installed")


def _root(path: Path, task: str | None = None):
    _, expanded, _ = load_task(path, task)
    return compile_task(expanded)


@pytest.fixture
def routes_file(tmp_path: Path) -> Path:
    path = tmp_path / "routes.task"  # scene "tabletop" is found among the shipped scenes
    path.write_text(ROUTES)
    return path


def _nodes(root, **kwargs) -> dict[str, pydot.Node]:
    """The picture's nodes by their ``id`` attribute (the tree's node_id)."""
    return {n.get("id"): n for n in dot_graph(root, **kwargs).get_nodes() if n.get("id")}


def _fill(node: pydot.Node) -> str:
    return node.get("fillcolor")


def test_pick_place_dot_is_accepted_by_graphviz(tmp_path: Path):
    out = tmp_path / "pick_place.dot"
    result = render(_root(PICK_PLACE), out)
    assert result.path == out and result.format == "dot" and result.note is None
    text = out.read_text()
    assert text.startswith("digraph") and "DejaVu Sans" in text and "times-roman" not in text
    assert "\u24c2" not in text  # py_trees' circled-M memory symbol, which Graphviz's default fonts draw as a box
    nodes = _nodes(_root(PICK_PLACE))
    assert {"pick_place", "pick_place/estimate", "pick_place/linked", "pick_place/linked/power_grasp(block)",
            "pick_place/linked/power_grasp(block) [retry]", "pick_place/linked/place(block, tray)",
            "pick_place/linked/power_grasp(block)/MOVE FOR BEHAVIOR"} <= set(nodes)
    if shutil.which("dot") is None:
        pytest.skip("Graphviz's dot is not installed: the dot text was not checked by Graphviz")
    done = subprocess.run(["dot", "-Tsvg", str(out)], capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    assert "Warning" not in done.stderr and "Error" not in done.stderr, done.stderr


def test_kinds_are_told_apart(routes_file: Path):
    define = 'define take(x, hand) {\n    beh power_grasp(x) arm hand\n}\n'
    source = ROUTES.replace("task t {", define + "task t {\n    estimate\n    seq { take(block, left) }")
    routes_file.write_text(source)
    nodes = _nodes(_root(routes_file))
    kinds = {
        "task": "t", "seq": "t/seq", "define": "t/seq/take(block, left)", "choose": "t/choose",
        "route": "t/choose/route left_first", "linked": "t/choose/route left_first/linked", "beh": LEFT_GRASP,
        "retry": f"{LEFT_GRASP} [retry]", "atomic": f"{LEFT_GRASP}/PLAN ARM TO POSE",
    }
    looks = set()
    for kind, node_id in kinds.items():
        shape, _, fill, _ = KINDS[kind]
        node = nodes[node_id]
        assert node.get("shape") == shape and _fill(node) == fill, kind
        looks.add((node.get("shape"), node.get("style"), _fill(node)))
    assert len(looks) == len(kinds)  # no two kinds look the same
    assert _fill(nodes["t/estimate"]) == KINDS["atomic"][2]


@needs_dot
def test_svg_holds_beh_and_route_names(routes_file: Path, tmp_path: Path):
    result = render(_root(routes_file), tmp_path / "routes.svg")
    assert result.format == "svg" and result.note is None and result.path.exists()
    svg = result.path.read_text()
    assert svg.lstrip().startswith("<?xml") and "<svg" in svg
    for text in ("power_grasp(block)", "place(block, tray)", "left_first", "right_first", "choose", "linked",
                 "arm left", "arm right", "timeout=500ms", "PLAN ARM TO POSE"):
        assert text in svg, text
    assert "retry=1" not in svg and "tolerance" not in svg  # default options stay off the labels


@needs_dot
def test_png(tmp_path: Path):
    result = render(_root(PICK_PLACE), tmp_path / "pick_place.png", collapse=True)
    assert result.format == "png" and result.path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_collapse_hides_the_atomic_leaves(routes_file: Path):
    root = _root(routes_file)
    full, collapsed = to_dot(root), to_dot(root, collapse=True)
    for name in ATOMIC:
        assert name in full and name not in collapsed
    assert set(_nodes(root)) - set(_nodes(root, collapse=True)) == {
        f"{b.node_id}/{leaf}" for b in root.iterate() if isinstance(b, BehSeq) for leaf in ATOMIC}
    assert "atomic tasks hidden" in collapsed
    # the tree itself is left as it was: its behs are no blackboxes, and a second full picture is the first
    assert all(b.blackbox_level.name == "NOT_A_BLACKBOX" for b in root.iterate() if isinstance(b, BehSeq))
    assert to_dot(root) == full


def test_report_colours_nodes_by_outcome(routes_file: Path):
    root = _root(routes_file)
    report = {
        "task": "t", "status": "success", "failure": None,
        "behaviours": [{"node": RIGHT_GRASP, "arm": "right", "candidate": "top_90"},
                       {"node": RIGHT_PLACE, "arm": "right", "candidate": "at_+0.000_+0.000_yaw0"}],
        "routes": {"t/choose": "route right_first"},
        "route_failures": [{"node": LEFT_GRASP, "reason": "empty manipulation set: all 16 candidates rejected",
                            "counts": {"no IK": 16}}],
        "events": [],
    }
    plain, coloured = _nodes(root), _nodes(root, report=report)
    assert _fill(plain[LEFT_GRASP]) == KINDS["beh"][2]
    assert _fill(coloured[LEFT_GRASP]) == OUTCOMES["failure"]
    assert "no IK: 16" in coloured[LEFT_GRASP].get("label")
    assert _fill(coloured["t/choose/route left_first"]) == OUTCOMES["failure"]
    assert _fill(coloured["t/choose/route right_first"]) == OUTCOMES["chosen"]
    assert _fill(coloured[RIGHT_GRASP]) == _fill(coloured["t"]) == _fill(coloured["t/choose"]) == OUTCOMES["success"]
    assert "candidate top_90" in coloured[RIGHT_GRASP].get("label")
    assert _fill(coloured[f"{RIGHT_GRASP}/PLAN ARM TO POSE"]) == "#ffffff"  # no outcome: white, grey text


def test_report_events_and_final_failure(routes_file: Path):
    root = _root(routes_file)
    grasp_leaf = f"{RIGHT_GRASP}/MOVE FOR BEHAVIOR"
    report = {
        "task": "t", "status": "failure", "routes": {"t/choose": "route right_first"},
        "behaviours": [{"node": RIGHT_GRASP, "arm": "right", "candidate": "top_90"},
                       {"node": RIGHT_PLACE, "arm": "right", "candidate": "c"}],
        "failure": {"node": RIGHT_GRASP, "reason": "right hand does not hold block after power_grasp", "counts": {}},
        "events": [{"time": 0.5, "node": grasp_leaf, "message": "RUNNING"},
                   {"time": 4.0, "node": grasp_leaf, "message": "FAILURE: right hand does not hold block"},
                   {"time": 4.0, "node": f"{RIGHT_GRASP}/ESTIMATE WORLD STATE", "message": "SUCCESS: W_est within tolerance"},
                   {"time": 9.9, "node": "t/nowhere", "message": "SUCCESS"}],
    }
    nodes = _nodes(root, report=report)
    assert _fill(nodes[grasp_leaf]) == OUTCOMES["failure"]
    assert _fill(nodes[f"{RIGHT_GRASP}/ESTIMATE WORLD STATE"]) == OUTCOMES["success"]
    assert _fill(nodes[RIGHT_GRASP]) == OUTCOMES["failure"] and "does not hold" in nodes[RIGHT_GRASP].get("label")
    assert _fill(nodes[RIGHT_PLACE]) == OUTCOMES["planned"]  # verified, never executed
    result = render(root, routes_file.with_suffix(".dot"), report=report)
    assert result.note == "1 report node(s) not in this tree: t/nowhere"


def test_without_graphviz_writes_the_dot_and_says_so(routes_file: Path, tmp_path: Path, monkeypatch):
    monkeypatch.setattr("arms_bt.observe.render.shutil.which", lambda name: None)
    for suffix in (".svg", ".png"):
        result = render(_root(routes_file), tmp_path / f"tree{suffix}")
        assert result.path == tmp_path / "tree.dot" and result.format == "dot"
        assert result.note == f"Graphviz's dot is not installed: wrote {tmp_path / 'tree.dot'} instead; apt-get install graphviz"
        assert not (tmp_path / f"tree{suffix}").exists()
        assert result.path.read_text().startswith("digraph")


def test_bad_suffix(tmp_path: Path):
    with pytest.raises(InputError, match="use .dot, .svg or .png"):
        render(_root(PICK_PLACE), tmp_path / "tree.pdf")


def _cli(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="arms-bt")
    render_command.add_parser(parser.add_subparsers(dest="command", required=True))
    return parser.parse_args(argv)


def test_command(routes_file: Path, tmp_path: Path, capsys):
    out = tmp_path / "t.dot"
    assert render_command.run(_cli(["render", str(routes_file), "-o", str(out), "--collapse"])) == 0
    assert "MOVE FOR BEHAVIOR" not in out.read_text() and f"wrote {out}" in capsys.readouterr().out
    report = tmp_path / "run.json"
    report.write_text(json.dumps({"task": "t", "status": "failure", "failure": {"node": LEFT_GRASP, "reason": "x", "counts": {}}}))
    assert render_command.run(_cli(["render", str(routes_file), "-o", str(out), "--report", str(report)])) == 0
    assert OUTCOMES["failure"] in out.read_text()


@pytest.mark.parametrize("content, message", [
    (None, "cannot read the report"),
    ("{not json", "not a JSON report"),
    ("[1, 2]", "not an object"),
    ('{"events": {}}', "'events' is not a JSON list"),
    ('{"task": "other"}', "the report is for task 'other', not 't'"),
])
def test_command_bad_report(routes_file: Path, tmp_path: Path, content, message):
    report = tmp_path / "run.json"
    if content is not None:
        report.write_text(content)
    with pytest.raises(InputError, match=message):
        render_command.run(_cli(["render", str(routes_file), "-o", str(tmp_path / "t.dot"), "--report", str(report)]))


def test_command_bad_output(routes_file: Path, tmp_path: Path):
    with pytest.raises(InputError, match="use .dot, .svg or .png"):
        render_command.run(_cli(["render", str(routes_file), "-o", str(tmp_path / "t.jpg")]))
    with pytest.raises(InputError, match="does not exist"):
        render_command.run(_cli(["render", str(routes_file), "-o", str(tmp_path / "missing" / "t.dot")]))


def _imported(code: str) -> set[str]:
    done = subprocess.run([sys.executable, "-c", code + "\nimport sys\nprint(' '.join(sorted({m.split('.')[0] for m in sys.modules})))"],
                          capture_output=True, text=True, check=True, cwd=ROOT)
    return set(done.stdout.split())


PHYSICS = {"mujoco", "ompl", "rerun"}
RENDER_A_TREE = f"""
from pathlib import Path
from arms_bt.dsl.load import load_task
from arms_bt.executive.tree import compile_task
from arms_bt.observe.render import to_dot
to_dot(compile_task(load_task(Path({str(PICK_PLACE)!r}), None)[1]), collapse=True)
"""


def test_render_modules_import_no_physics():
    assert not _imported("import arms_bt.observe.render, arms_bt.commands.render") & PHYSICS


@pytest.fixture(scope="module")
def rendering_imports() -> set[str]:
    return _imported(RENDER_A_TREE)


def test_rendering_a_tree_imports_no_planner_or_recorder(rendering_imports):
    assert not rendering_imports & {"ompl", "rerun"}


def test_rendering_a_tree_imports_no_mujoco(rendering_imports):
    assert "mujoco" not in rendering_imports
