"""Deep nesting, long files, odd bytes: always a located result, never a crash."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from dsl_support import HEAD, TASK_PATH, check, codes

from arms_bt.dsl import MAX_DEPTH, check_file, check_source, format_diagnostic


def nested(levels: int, closes: int | None = None) -> str:
    closes = levels if closes is None else closes
    return HEAD + "task t {\n" + "seq {\n" * levels + "beh power_grasp(block)\n" + "}\n" * closes + "}\n"


def test_documented_limit_is_fine() -> None:
    assert MAX_DEPTH == 64
    assert codes(nested(MAX_DEPTH - 1)) == []


def test_one_level_more_is_a_located_error() -> None:
    assert codes(nested(MAX_DEPTH)) == [("E041", MAX_DEPTH + 2, 5)]


@pytest.mark.parametrize("levels", [1_000, 5_000])
def test_thousands_of_levels(levels: int) -> None:
    result = check(nested(levels))
    assert [(d.code, d.span.line) for d in result.diagnostics] == [("E041", MAX_DEPTH + 2)]


def test_deep_and_unclosed() -> None:
    result = check(nested(1_000, closes=990))
    assert {d.code for d in result.diagnostics} == {"E041", "E002"}
    assert all(d.span.line >= 1 for d in result.diagnostics)


def test_deep_choose_and_linked() -> None:
    source = HEAD + "task t {" + "choose { route r { linked {" * 400 + "estimate" + "} } }" * 400 + "}\n"
    assert [c for c, _, _ in codes(source)] == ["E041"]


def test_nesting_through_calls() -> None:
    inner = "define deep(x) {\n" + "seq {\n" * 40 + "beh power_grasp(x)\n" + "}\n" * 40 + "}\n"
    source = HEAD + "task t {\n" + "seq {\n" * 30 + "deep(block)\n" + "}\n" * 30 + "}\n" + inner
    assert codes(source) == [("E041", 33, 1)]


def test_ten_thousand_lines() -> None:
    body = "".join(f"    beh place(block, tray) arm right with timeout={i % 9 + 1}s\n" for i in range(10_000))
    source = HEAD + "task t {\n" + body + "}\n"
    started = time.perf_counter()
    result = check(source)
    assert result.ok
    assert time.perf_counter() - started < 10
    bad = source.replace("arm right with timeout=5s", "arm rigth with timeout=5", 1)
    assert [c for c, _, _ in codes(bad)] == ["E012", "E032"]


def test_ten_thousand_lines_of_errors_are_capped() -> None:
    source = HEAD + "task t {\n" + "    beh place(block tray\n" * 10_000 + "}\n"
    result = check(source)
    assert 1 <= len(result.diagnostics) <= 200 and not result.ok


def test_not_utf8(tmp_path: Path) -> None:
    path = tmp_path / "bad.task"
    path.write_bytes(b'scene "tabletop"\ntask t {\n    beh power_grasp(bl\xffock)\n}\n')
    result = check_file(path)
    assert [(d.code, d.span.line, d.span.column) for d in result.diagnostics] == [("E050", 3, 23)]
    text = format_diagnostic(result.diagnostics[0], result.source)
    assert text.splitlines()[2] == " " * 22 + "^"


def test_bom_and_crlf(tmp_path: Path) -> None:
    path = TASK_PATH.with_name("crlf.task")
    data = "\ufeff" + HEAD.replace("\n", "\r\n") + "task t {\r\n    beh power_grasp(blok)\r\n}\r\n"
    result = check_source(data.lstrip("\ufeff"), path)
    assert [(d.code, d.span.line, d.span.column) for d in result.diagnostics] == [("E011", 3, 21)]
    scenes = tmp_path / "models" / "scenes"
    scenes.mkdir(parents=True)
    (scenes / "tabletop.xml").write_bytes((TASK_PATH.parent / "models" / "scenes" / "tabletop.xml").read_bytes())
    file = tmp_path / "bom.task"
    file.write_bytes(data.encode("utf-8"))
    assert [(d.code, d.span.line, d.span.column) for d in check_file(file).diagnostics] == [("E011", 3, 21)]


def test_empty_and_blank_files() -> None:
    assert [c for c, _, _ in codes("")] == ["E004"]
    assert [c for c, _, _ in codes("\n\n   # nothing\n")] == ["E004"]


def test_nul_and_control_characters() -> None:
    result = check(HEAD + "task t {\x00 estimate estimate \x07}\n")
    assert [(d.code, d.span.line, d.span.column) for d in result.diagnostics] == [("E001", 2, 9), ("E001", 2, 29)]


# --- big and deep files all the way through: compile, render, tick ------------------------------------------------

# power_grasp twice over: tabletop's block has no pinch_grasp set (E060)
ONE_OBJECT = [f"beh {b}(block){arm}" for b in ("power_grasp", "power_grasp") for arm in ("", " arm left", " arm right")]
TWO_OBJECTS = [f"beh place(block, {s}){arm}" for s in ("tray", "table") for arm in ("", " arm left", " arm right")]
BEHS = ONE_OBJECT + TWO_OBJECTS


def ten_thousand_line_file(routes: int = 100, per_route: int = 30) -> str:
    """10,000 lines, 3,000 behs in one task: a choose of 100 routes, each a choose of 30 commented behs.

    Every alternative fails without an executor and none is retried, so one tick reaches every beh.
    """
    lines = ["task big {", "    choose {"]
    k = 0
    for r in range(routes):
        lines += [f"        route r{r} {{", "            choose {"]
        for _ in range(per_route):
            lines += [f"                # step {k}", f"                {BEHS[k % len(BEHS)]} with timeout={k % 9 + 1}s", ""]
            k += 1
        lines += ["            } with tolerance=1cm, retry=0", "        }"]
    lines += ["    } with max_candidates=4", "}"]
    head = [HEAD.rstrip("\n"), "# " + "-" * 70]
    return "\n".join(head + ["#"] * (10_000 - len(head) - len(lines)) + lines) + "\n"


def test_ten_thousand_lines_compile_render_and_tick(tmp_path: Path) -> None:
    import py_trees
    from fuzz_support import tick_to_failure

    from arms_bt.dsl import expand_task
    from arms_bt.executive.tree import BehSeq, compile_task
    from arms_bt.observe.render import render

    source = ten_thousand_line_file()
    assert source.count("\n") == 10_000
    result = check(source)
    assert result.ok and result.program is not None, result.diagnostics
    root = compile_task(expand_task(result.program, "big"))
    behs = [n for n in root.iterate() if isinstance(n, BehSeq)]
    assert len(behs) == 3_000
    last = behs[-1].options
    assert (last.timeout, last.tolerance, last.retry, last.max_candidates) == (2_999 % 9 + 1, 0.01, 0, 4)
    # py_trees' dot export takes time cubic in the number of same-named nodes (15,000 atomic leaves here), so
    # the picture of the whole tree is drawn collapsed; test_deepest_nesting_... draws every leaf of a deep one
    out = render(root, tmp_path / "big.dot", collapse=True).path
    text = out.read_text(encoding="utf-8")
    assert text.startswith("digraph") and text.count("arms_bt") == 0 and "step" not in text
    assert text.count("atomic tasks hidden") == 3_000
    assert tick_to_failure(root) == 1
    assert all(b.status == py_trees.common.Status.FAILURE for b in behs)
    assert all("no executor" in b.children[0].feedback_message for b in behs)


def deepest(levels: int = MAX_DEPTH) -> str:
    """A task nested exactly ``levels`` deep (its body is level 1): seq, linked, choose and route blocks, then a call."""
    cycle = [("seq {", "} with retry=1", 1), ("linked {", "}", 1), ("choose { route r {", "} }", 2)]
    opening, closing, depth, i = [], [], 1, 0
    while depth + cycle[i % 3][2] <= levels - 1:  # the call adds the last level
        open_, close, adds = cycle[i % 3]
        opening.append(open_)
        closing.append(close)
        depth, i = depth + adds, i + 1
    while depth < levels - 1:
        opening.append("seq {")
        closing.append("}")
        depth += 1
    return (HEAD + "task t {\n" + "\n".join(opening) + "\nleaf(block)\n" + "\n".join(reversed(closing)) + "\n}\n"
            + "define leaf(x) {\n    beh power_grasp(x) arm right with retry=1\n    beh place(x, tray)\n}\n")


def test_deepest_nesting_compiles_renders_every_node_and_ticks(tmp_path: Path) -> None:
    from fuzz_support import tick_to_failure

    from arms_bt.dsl import expand_task
    from arms_bt.executive.tree import compile_task
    from arms_bt.observe.render import dot_graph, render

    result = check(deepest())
    assert result.ok and result.program is not None, result.diagnostics
    assert [c for c, _, _ in codes(deepest(MAX_DEPTH + 1))] == ["E041"]
    root = compile_task(expand_task(result.program, "t"))
    depth, node = 0, root
    while node.children:
        node, depth = node.children[0], depth + 1
    assert depth > MAX_DEPTH  # the blocks, the call, the beh's retry decorator and its atomic leaf
    assert render(root, tmp_path / "deep.dot").path.read_text(encoding="utf-8").startswith("digraph")
    ids = [n.get("id") for n in dot_graph(root).get_nodes() if n.get("id")]
    assert len(ids) == len(list(root.iterate())) and sum(i.endswith("/MOVE FOR BEHAVIOR") for i in ids) == 2
    assert tick_to_failure(root) > 1  # each retry decorator runs its beh once more on the next tick


def test_commands_on_a_thousand_levels_are_located(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from arms_bt.commands.cli import main

    path = tmp_path / "deep.task"
    path.write_text(nested(1_000))
    for command in (["check", str(path)], ["render", str(path), "-o", str(tmp_path / "deep.dot")],
                    ["verify", str(path)], ["fmt", "--check", str(path)]):
        assert main(command) == 2, command
        err = capsys.readouterr().err
        assert f"{path}:{MAX_DEPTH + 2}:5: error[E041]" in err and "Traceback" not in err, (command, err)
    assert not (tmp_path / "deep.dot").exists()
