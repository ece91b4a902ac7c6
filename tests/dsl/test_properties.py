"""Property tests: whatever the input, a result with located diagnostics and never another exception."""

from __future__ import annotations

import os

from dsl_support import TASK_PATH, picture
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.lark import from_lark

from arms_bt.dsl import Name, Program, check_source, expand_task, format_program, parse_source, walk
from arms_bt.dsl.parser import get_parser

SETTINGS = settings(
    max_examples=int(os.environ.get("ARMS_BT_DSL_EXAMPLES", "150")),
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)

NAMES = ["block", "tray", "table", "left", "right", "power_grasp", "place", "handover", "take", "x", "hand",
         "timeout", "retry", "tolerance", "max_candidates", "to", "seq2", "with_right", "blok"]
KEYWORDS = ["scene", "task", "define", "estimate", "beh", "arm", "seq", "linked", "choose", "route", "with"]


def _spaced(strategy: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
    return strategy.map(lambda s: f" {s} ")


TOKENS = {
    **{k.upper(): st.just(f" {k} ") for k in KEYWORDS},
    "NAME": _spaced(st.sampled_from(NAMES)),
    "NUMBER": _spaced(st.sampled_from(["0", "1", "2", "5s", "500ms", "0.5s", "1cm", "5mm", "0.01m", "-1", "3kg"])),
    "STRING": _spaced(st.sampled_from(['"tabletop"', '"nowhere"', '"models/scenes/tabletop.xml"', '""'])),
    "COMMENT": st.just(" # note\n"),
}

PROGRAMS = from_lark(get_parser(), explicit=TOKENS)
RAW_PROGRAMS = from_lark(get_parser())


def assert_located(source: str, diagnostics: tuple) -> None:  # type: ignore[type-arg]
    lines = source.split("\n")
    for d in diagnostics:
        s = d.span
        assert 1 <= s.line <= len(lines) and 1 <= s.end_line <= len(lines), d
        assert 1 <= s.column <= len(lines[s.line - 1]) + 1, d
        assert 0 <= s.start <= s.end <= len(source), d
        assert (s.line, s.column) <= (s.end_line, s.end_column), d
        assert d.code and d.message and d.severity in ("error", "warning")


@SETTINGS
@given(PROGRAMS)
def test_generated_programs_parse_and_check(source: str) -> None:
    parsed = parse_source(source, TASK_PATH)
    assert not [d for d in parsed.diagnostics if d.code in ("E001", "E002", "E003")], parsed.diagnostics
    result = check_source(source, TASK_PATH)
    assert_located(source, result.diagnostics)
    if result.ok and result.program is not None:
        for task in result.program.tasks:
            expand_task(result.program, task.name.text)


@SETTINGS
@given(PROGRAMS)
def test_formatting_generated_programs_is_stable(source: str) -> None:
    parsed = parse_source(source, TASK_PATH)
    if parsed.ok:
        formatted = format_program(source)
        assert format_program(formatted) == formatted
        assert parse_source(formatted, TASK_PATH).ok
        assert picture(formatted) == picture(source)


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


@SETTINGS
@given(PROGRAMS)
def test_name_spans_slice_the_source(source: str) -> None:
    program = parse_source(source, TASK_PATH).program
    assert program is not None
    for name in _names(program):
        written = source[name.span.start:name.span.end]
        assert written.strip('"') == name.text, (written, name)


@SETTINGS
@given(RAW_PROGRAMS)
def test_raw_grammar_strings_give_located_diagnostics(source: str) -> None:
    assert_located(source, check_source(source, TASK_PATH).diagnostics)


@SETTINGS
@given(st.lists(st.sampled_from([*"{}()=,#\"\n \tabsk5.é;", " beh ", " task t ", " seq ", " with "]), max_size=60)
       .map("".join))
def test_arbitrary_text_gives_located_diagnostics(source: str) -> None:
    source = 'scene "tabletop"\n' + source
    assert_located(source, check_source(source, TASK_PATH).diagnostics)


@SETTINGS
@given(PROGRAMS, st.integers(min_value=0, max_value=10_000), st.sampled_from(["", "{", "}", "(", ")", ",", "=", "beh"]))
def test_mutated_programs_give_located_diagnostics(source: str, where: int, insert: str) -> None:
    at = where % (len(source) + 1)
    mutated = source[:at] + insert + source[at + 1:]
    assert_located(mutated, check_source(mutated, TASK_PATH).diagnostics)
