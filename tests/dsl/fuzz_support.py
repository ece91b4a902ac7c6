"""Fuzzing the task language: programs generated from the grammar, mutated copies of tasks/, and what each must do.

Used by ``test_properties.py`` and by ``tools/bench_dsl.py`` (which imports
this file by path), so that the benchmark measures exactly what CI runs.

- :data:`PROGRAMS`: ``hypothesis.extra.lark.from_lark`` on the project's own
  grammar, with terminals drawn from a small vocabulary so that names often
  exist in the tabletop scene.
- :func:`sanitize`: gives every name of a generated program a name of the
  right role (behaviours with their object count, scene objects, arms,
  distinct task/define/route names, calls of later defines only, valid
  options), so that a good share of generated programs passes the checker and
  goes on to expansion, compilation, rendering and ticking.
- :func:`mutate`: a copy of a file's bytes with tokens dropped, duplicated or
  swapped, the text truncated, or random bytes inserted.
- :func:`run_case`: the property: check it; with errors, every diagnostic is
  located; without, every task expands, compiles to a py_trees tree, renders
  to dot and ticks in plain py_trees (failing, since no executor is set up).
"""

from __future__ import annotations

import functools
import os
import re
import time
from dataclasses import dataclass
from pathlib import Path

import py_trees
from conftest import ROOT
from hypothesis import strategies as st
from hypothesis.extra.lark import from_lark

from arms_bt.dsl import ast as a
from arms_bt.dsl import check_bytes, check_source, expand_task, parse_source, walk
from arms_bt.dsl.checker import CheckResult
from arms_bt.dsl.parser import get_parser
from arms_bt.executive.tree import compile_task
from arms_bt.observe.render import to_dot

TASKS = sorted((ROOT / "tasks").glob("*.task"))
DATA = Path(__file__).resolve().parent / "data"
TASK_PATH = DATA / "example.task"

EXAMPLES = int(os.environ.get("ARMS_BT_DSL_EXAMPLES", "2000"))
"""Generated cases and mutated cases that the property tests run (each); ``ARMS_BT_DSL_EXAMPLES`` overrides."""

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
"""Programs of the grammar, with a vocabulary of tabletop names, keywords, numbers with units, comments."""

RAW_PROGRAMS = from_lark(get_parser())
"""Programs of the grammar with lark's own random terminals."""


def assert_located(source: str, diagnostics: tuple) -> None:  # type: ignore[type-arg]
    """Every diagnostic points into ``source``: lines and columns 1-based, in range, start before end."""
    lines = source.split("\n")
    for d in diagnostics:
        s = d.span
        assert 1 <= s.line <= len(lines) and 1 <= s.end_line <= len(lines), d
        assert 1 <= s.column <= len(lines[s.line - 1]) + 1, d
        assert 0 <= s.start <= s.end <= len(source), d
        assert (s.line, s.column) <= (s.end_line, s.end_column), d
        assert d.code and d.message and d.severity in ("error", "warning"), d
        assert d.path, d


# --- generated programs with names of the right role ------------------------------------------------------------

_GRASPS = ("power_grasp",)  # tabletop has no tool (tool_use_grasp, remove_nut) and no pinch_grasp set for the block (E060)
_TWO = ("place",)
_MOVABLE = ("block",)
_SURFACES = ("tray", "table")
_ARMS = ("left", "right")
_OPTIONS = ("timeout=500ms", "retry=1", "tolerance=1cm", "max_candidates=3")


def sanitize(source: str, program: a.Program | None = None) -> str:
    """``source`` (which must parse) made mostly valid, keeping its structure and comments.

    One ``scene "tabletop"`` line first; every name replaced by one of its
    role; an empty block gets an ``estimate``; a ``route`` outside a
    ``choose`` becomes a ``seq``; a ``beh`` with neither one nor two objects
    becomes ``beh power_grasp(block)``; each ``with`` list gets up to four
    valid, distinct options. Calls go to a define of the same arity written
    later in the file (so there is no recursion); a call without one becomes
    ``estimate``. Define parameters are ``p0, p1, ...`` and stand for
    movable objects (calls pass ``block``); each object plays its role
    (the primary is movable, a place's secondary a surface). The choices are a function of the program alone (counters, no
    randomness), so a hypothesis example stays reproducible.
    """
    program = program or parse_source(source).program
    assert program is not None
    edits: list[tuple[int, int, str]] = []
    n = 0

    def pick(choices: tuple[str, ...]) -> str:
        nonlocal n
        n += 1
        return choices[n % len(choices)]

    def name(node: a.Name, text: str) -> None:
        edits.append((node.span.start, node.span.end, text))

    def options(opts: tuple[a.Option, ...]) -> None:
        if opts:
            fresh = ", ".join(_OPTIONS[(i + n) % len(_OPTIONS)] for i in range(min(len(opts), len(_OPTIONS))))
            edits.append((opts[0].span.start, opts[-1].span.end, fresh))

    def filled(node: object) -> None:
        if not a.children(node):
            brace = source.index("{", node.span.start)  # type: ignore[attr-defined]
            edits.append((brace + 1, brace + 1, " estimate "))

    for scene in program.scenes:
        edits.append((source.rindex("scene", 0, scene.span.start), scene.span.end, ""))
    defines = sorted(program.defines, key=lambda d: d.span.start)
    arity = [len(d.params) for d in defines]
    for i, d in enumerate(defines):
        name(d.name, f"d{i}")
        for j, p in enumerate(d.params):
            name(p, f"p{j}")
        filled(d)
    for i, t in enumerate(program.tasks):
        name(t.name, f"t{i}")
        filled(t)
    routes = 0
    owners: list[tuple[a.Task | a.Define, int]] = [(t, -1) for t in program.tasks] + [(d, i) for i, d in enumerate(defines)]
    for owner, index in owners:
        movable = _MOVABLE + tuple(f"p{j}" for j in range(len(getattr(owner, "params", ()))))
        skip_until = -1
        parents: dict[int, object] = {id(c): owner for c in owner.body}
        for stmt, _ in walk(owner):
            for c in a.children(stmt):
                parents[id(c)] = stmt
            if stmt.span.start < skip_until:
                continue
            if isinstance(stmt, a.Beh):
                count = len(stmt.objects)
                if count not in (1, 2):
                    edits.append((stmt.span.start, stmt.span.end, "beh power_grasp(block)"))
                    skip_until = stmt.span.end
                    continue
                name(stmt.behaviour, pick(_GRASPS if count == 1 else _TWO))
                for o, role in zip(stmt.objects, (movable, _SURFACES), strict=False):
                    name(o, pick(role))
                if stmt.arm is not None:
                    name(stmt.arm, pick(_ARMS))
            elif isinstance(stmt, a.Call):
                callee = next((k for k in range(index + 1, len(defines)) if arity[k] == len(stmt.args)), None)
                if callee is None:
                    edits.append((stmt.span.start, stmt.span.end, "estimate"))
                    skip_until = stmt.span.end
                    continue
                name(stmt.name, f"d{callee}")
                for arg in stmt.args:
                    name(arg, _MOVABLE[0])
            elif isinstance(stmt, a.Route):
                if isinstance(parents.get(id(stmt)), a.Choose):
                    routes += 1
                    name(stmt.name, f"r{routes}")
                else:
                    edits.append((stmt.span.start, stmt.name.span.end, "seq"))
            if not isinstance(stmt, a.Estimate | a.Beh | a.Call):
                filled(stmt)
            options(getattr(stmt, "options", ()))
    out = source
    for start, end, text in sorted(edits, reverse=True):
        out = out[:start] + text + out[end:]
    return 'scene "tabletop"\n' + out


# --- mutated files -------------------------------------------------------------------------------------------------

_INTERESTING = st.sampled_from(["{", "}", "(", ")", ",", "=", "#", '"', "\n", " ", "beh", "seq {", "with", "5", "ms",
                                "é", "\t", "\x00", ";", "\ufeff"]).map(lambda s: s.encode("utf-8"))
_POS = st.integers(min_value=0, max_value=1 << 20)
MUTATION = st.one_of(
    st.tuples(st.just("drop"), _POS, _POS),
    st.tuples(st.just("duplicate"), _POS, _POS),
    st.tuples(st.just("swap"), _POS, _POS),
    st.tuples(st.just("truncate"), _POS, _POS),
    st.tuples(st.just("insert"), _POS, st.one_of(st.binary(min_size=1, max_size=6), _INTERESTING)),
)
MUTATIONS = st.lists(MUTATION, min_size=1, max_size=4)
"""One to four mutations, applied in turn: ``(kind, where, what)``."""


_TOKEN = re.compile(rb'#[^\n]*|"[^"\n]*"|[+-]?(?:\d+(?:\.\d*)?|\.\d+)[A-Za-z0-9_]*|[A-Za-z_][A-Za-z0-9_]*|[ \t\r\n]+|.', re.S)


def tokens(data: bytes) -> list[tuple[bytes, bool]]:
    """Bytes as the lexer's tokens (whitespace runs and comments included; any other byte alone), each with
    whether it is code (not whitespace)."""
    return [(m.group(), not m.group().isspace()) for m in _TOKEN.finditer(data)]


@functools.cache
def chunks(path: Path) -> tuple[tuple[bytes, bool], ...]:
    """The tokens of a file, read once."""
    return tuple(tokens(path.read_bytes()))


def mutate(original: tuple[tuple[bytes, bool], ...], mutations: list[tuple[str, int, object]]) -> bytes:
    """The bytes of the tokens ``original`` after ``mutations``; drop, duplicate and swap act on code tokens
    (not whitespace)."""
    parts = list(original)
    for kind, where, what in mutations:
        code = [i for i, (_, is_code) in enumerate(parts) if is_code]
        if kind in ("drop", "duplicate", "swap") and code:
            i = code[where % len(code)]
            if kind == "drop":
                del parts[i]
            elif kind == "duplicate":
                parts.insert(i, parts[i])
            else:  # a near neighbour half the time, anywhere the other half
                assert isinstance(what, int)
                k = code.index(i)
                j = code[(k + 1 + what // 2 % 4) % len(code)] if what % 2 else code[what // 2 % len(code)]
                parts[i], parts[j] = parts[j], parts[i]
        elif kind in ("truncate", "insert"):
            data = b"".join(p for p, _ in parts)
            at = where % (len(data) + 1)
            if kind == "truncate":
                parts = tokens(data[:at])
            else:
                assert isinstance(what, bytes)
                parts = tokens(data[:at]) + [(what, True)] + tokens(data[at:])
    return b"".join(p for p, _ in parts)


# --- the property -----------------------------------------------------------------------------------------------------


@dataclass
class Counts:
    """What the cases did: checked clean and compiled (``compiled``), or stopped with located errors (``diagnosed``)."""

    compiled: int = 0
    diagnosed: int = 0
    trees: int = 0


COUNTS: dict[str, Counts] = {}
MAX_CHECK_SECONDS = 2.0  # [s] per checked case


def run_case(source: str | bytes, path: Path = TASK_PATH, kind: str = "", heavy: bool = True) -> CheckResult:
    """Check ``source``; errors must be located; a clean file's every task must compile, render and tick.

    ``heavy=False`` stops after compiling (no dot text, no tick).
    """
    started = time.perf_counter()
    result = check_bytes(source, path) if isinstance(source, bytes) else check_source(source, path)
    took = time.perf_counter() - started
    # a guard against a check that grows without bound on some input (defines doubling per level, say), not a
    # timing: a generated file checks in milliseconds, so even a loaded machine stays far below it
    assert took < MAX_CHECK_SECONDS, f"check took {took:.1f} s"
    counts = COUNTS.setdefault(kind, Counts())
    assert_located(result.source, result.diagnostics)
    if not result.ok:
        assert result.errors, "a file that is not ok must have an error"
        counts.diagnosed += 1
        return result
    assert result.program is not None
    counts.compiled += 1
    for task in result.program.tasks:
        root = compile_task(expand_task(result.program, task.name.text))
        counts.trees += 1
        if heavy:
            assert to_dot(root).startswith("digraph")
            tick_to_failure(root)
    return result


def tick_to_failure(root: py_trees.behaviour.Behaviour, limit: int = 1000) -> int:
    """Tick ``root`` in plain py_trees until it fails, as it must without an executor; the number of ticks."""
    tree = py_trees.trees.BehaviourTree(root)
    tree.setup()
    for ticks in range(1, limit + 1):
        tree.tick()
        assert root.status in (py_trees.common.Status.FAILURE, py_trees.common.Status.RUNNING), root.status
        if root.status == py_trees.common.Status.FAILURE:
            return ticks
    raise AssertionError(f"still running after {limit} ticks")
