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
