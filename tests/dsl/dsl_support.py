"""Shared helpers for the task-language tests."""

from __future__ import annotations

from pathlib import Path

from arms_bt.dsl import CheckResult, check_source

DATA = Path(__file__).resolve().parent / "data"
TASK_PATH = DATA / "example.task"
"""A task file path whose nearest ``models/scenes/`` is the test scenes folder."""

HEAD = 'scene "tabletop"\n'


def check(source: str) -> CheckResult:
    return check_source(source, TASK_PATH)


def codes(source: str) -> list[tuple[str, int, int]]:
    """(code, line, column) of every diagnostic of ``source``, in order."""
    return [(d.code, d.span.line, d.span.column) for d in check(source).diagnostics]
