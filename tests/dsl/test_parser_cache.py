"""lark's analysis of the grammar is kept in the cache folder and gives the same parser as building it."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from arms_bt.dsl import parser as dsl_parser

TASKS = sorted((Path(__file__).resolve().parents[2] / "tasks").glob("*.task"))


@pytest.fixture
def fresh_parser(monkeypatch: pytest.MonkeyPatch) -> Iterator[pytest.MonkeyPatch]:
    """get_parser() rebuilt under the test's cache folder, and rebuilt again afterwards for the other tests."""
    dsl_parser.get_parser.cache_clear()
    yield monkeypatch
    monkeypatch.undo()
    dsl_parser.get_parser.cache_clear()


def test_a_parser_loaded_from_the_cache_parses_every_task_as_a_built_one(fresh_parser: pytest.MonkeyPatch, tmp_path: Path) -> None:
    fresh_parser.setenv("ARMS_BT_CACHE", str(tmp_path / "cache"))
    built = dsl_parser.get_parser()
    cache_file = dsl_parser.parser_cache_file()
    assert cache_file.is_file() and list(cache_file.parent.iterdir()) == [cache_file]  # no temporary file left behind
    dsl_parser.get_parser.cache_clear()
    loaded = dsl_parser.get_parser()
    assert loaded is not built
    assert TASKS
    for path in TASKS:
        source = path.read_text(encoding="utf-8")
        assert loaded.parse(source) == built.parse(source), path.name


def test_a_cache_folder_that_cannot_be_made_still_gives_a_parser(fresh_parser: pytest.MonkeyPatch, tmp_path: Path) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    fresh_parser.setenv("ARMS_BT_CACHE", str(blocker / "cache"))
    result = dsl_parser.parse_source("task t { }", "t.task")
    assert not result.diagnostics
    assert not (blocker / "cache").exists()
