"""Property tests: whatever the input, a result with located diagnostics and never another exception.

CI runs ``ARMS_BT_DSL_EXAMPLES`` (default 2,000) programs generated from the
grammar, each checked as generated and again with names of the right role
(see ``fuzz_support.sanitize``; those compile, render to dot and tick), and
as many mutated copies of the files in ``tasks/`` (shared among them); the
smaller property tests run a twentieth of that each (at least 100). A longer
run: ``ARMS_BT_DSL_EXAMPLES=20000 python -m pytest tests/dsl/test_properties.py``.
``--hypothesis-show-statistics`` shows how many cases compiled.
"""

from __future__ import annotations

import math

import pytest
from fuzz_support import (
    EXAMPLES,
    MUTATIONS,
    PROGRAMS,
    RAW_PROGRAMS,
    TASK_PATH,
    TASKS,
    assert_located,
    chunks,
    mutate,
    run_case,
    sanitize,
)
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from arms_bt.dsl import Name, Program, check_source, format_bytes, walk


def _settings(examples: int) -> settings:
    return settings(max_examples=examples, deadline=None, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


SECONDARY = max(100, EXAMPLES // 20)
PER_FILE = math.ceil(EXAMPLES / max(len(TASKS), 1))


def _names(program: Program) -> list[Name]:
    names: list[Name] = [*program.scenes]
    for owner in (*program.tasks, *program.defines):
        names.append(owner.name)
        names += getattr(owner, "params", ())
        for stmt, _ in walk(owner):
            for field in ("name", "behaviour", "arm"):
                value = getattr(stmt, field, None)
                if isinstance(value, Name):
                    names.append(value)
            names += getattr(stmt, "objects", ()) + getattr(stmt, "args", ())
            names += [o.key for o in getattr(stmt, "options", ())]
    return names


SYNTAX = ("E001", "E002", "E003", "E041", "E050")
"""Codes that stop the formatter (the parser's and the brace scan's)."""


def _formatting_is_stable(source: str | bytes, path=TASK_PATH) -> bool:  # type: ignore[no-untyped-def]
    """Formats, or refuses with located syntax errors; formatted, it is stable (format_bytes itself checks
    that meaning and comments are kept); whether it formatted."""
    data = source.encode("utf-8") if isinstance(source, str) else source
    result = format_bytes(data, path)
    if result.formatted is None:
        assert result.diagnostics and all(d.code in SYNTAX for d in result.diagnostics), result.diagnostics
        assert_located(result.source, result.diagnostics)
        return False
    assert result.stable, "fmt(fmt(x)) != fmt(x)"
    return True


@_settings(EXAMPLES)
@given(PROGRAMS)
@pytest.mark.slow
def test_generated_programs(source: str) -> None:
    """The grammar's own strings: no syntax error, names' spans slice the source, stable formatting; checked as
    generated they give located diagnostics (or compile); with names of the right role they compile, render, tick."""
    result = run_case(source, kind="generated")
    assert not [d for d in result.diagnostics if d.code in ("E001", "E002", "E003")], result.diagnostics
    assert result.program is not None
    for name in _names(result.program):
        assert source[name.span.start:name.span.end].strip('"') == name.text, name
    _formatting_is_stable(source)
    event(f"as generated: {'ok' if result.ok else 'diagnosed'}")
    result = run_case(sanitize(source, result.program), kind="generated, names by role")
    assert result.ok, [(d.code, d.message) for d in result.diagnostics]
    event(f"names by role: {len(result.program.tasks) if result.program else 0} task(s) compiled, rendered, ticked")


@pytest.mark.parametrize("path", TASKS, ids=lambda p: p.name)
@_settings(PER_FILE)
@given(mutations=MUTATIONS)
def test_mutated_task_files(path, mutations) -> None:  # type: ignore[no-untyped-def]
    """Tokens dropped, duplicated, swapped, the text truncated, bytes inserted: located diagnostics, or (when the
    file is still valid) it compiles, renders and ticks; what still parses formats stably with comments kept."""
    data = mutate(chunks(path), mutations)
    result = run_case(data, path, kind="mutated")
    event("mutated: ok" if result.ok else f"mutated: {result.errors[0].code}")
    if not any(d.code in SYNTAX for d in result.diagnostics):  # (with syntax errors fmt refuses, as the unit tests show)
        assert _formatting_is_stable(data, path)


@_settings(SECONDARY)
@given(RAW_PROGRAMS)
def test_raw_grammar_strings_give_located_diagnostics(source: str) -> None:
    assert_located(source, check_source(source, TASK_PATH).diagnostics)


@_settings(SECONDARY)
@given(st.lists(st.sampled_from([*"{}()=,#\"\n \tabsk5.é;", " beh ", " task t ", " seq ", " with "]), max_size=60)
       .map("".join))
def test_arbitrary_text_gives_located_diagnostics(source: str) -> None:
    source = 'scene "tabletop"\n' + source
    assert_located(source, check_source(source, TASK_PATH).diagnostics)


@_settings(SECONDARY)
@given(PROGRAMS, st.integers(min_value=0, max_value=10_000), st.sampled_from(["", "{", "}", "(", ")", ",", "=", "beh"]))
def test_mutated_programs_give_located_diagnostics(source: str, where: int, insert: str) -> None:
    at = where % (len(source) + 1)
    mutated = source[:at] + insert + source[at + 1:]
    assert_located(mutated, check_source(mutated, TASK_PATH).diagnostics)


def test_every_task_file_is_fuzzed() -> None:
    assert TASKS and PER_FILE * len(TASKS) >= EXAMPLES
