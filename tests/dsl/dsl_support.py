"""Shared helpers for the task-language tests."""

from __future__ import annotations

from pathlib import Path

from arms_bt.dsl import CheckResult, check_source, parse
from arms_bt.dsl.fmt import _Layout

DATA = Path(__file__).resolve().parent / "data"
TASK_PATH = DATA / "example.task"
"""A task file path whose nearest ``models/scenes/`` is the test scenes folder."""

HEAD = 'scene "tabletop"\n'


def check(source: str) -> CheckResult:
    return check_source(source, TASK_PATH)


def codes(source: str) -> list[tuple[str, int, int]]:
    """(code, line, column) of every diagnostic of ``source``, in order."""
    return [(d.code, d.span.line, d.span.column) for d in check(source).diagnostics]


def picture(source: str) -> list[str]:
    """The canonical lines of ``source`` without comments or blank lines: its meaning, as text."""
    program = parse(source)
    layout = _Layout(source)
    for item in sorted([*program.scenes, *program.tasks, *program.defines], key=lambda n: n.span.start):
        layout.item(item)
    return [ln.text for ln in layout.lines]
