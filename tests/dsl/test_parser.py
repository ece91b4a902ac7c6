"""Parsing: source -> AST shape, spans, keywords, values."""

from __future__ import annotations

import pytest

from arms_bt.dsl import ast as a
from arms_bt.dsl import parse, parse_source
from arms_bt.errors import InputError


def shape(node: object) -> object:
    """A compact, comparable picture of an AST node."""
    if isinstance(node, a.Name):
        return node.text
    if isinstance(node, a.Option):
        return f"{node.key.text}={node.raw}"
    if isinstance(node, a.Estimate):
        return ("estimate", *map(shape, node.options))
    if isinstance(node, a.Beh):
        arm = node.arm.text if node.arm else None
        return ("beh", node.behaviour.text, tuple(map(shape, node.objects)), arm, tuple(map(shape, node.options)))
    if isinstance(node, a.Call):
        return ("call", node.name.text, tuple(map(shape, node.args)), tuple(map(shape, node.options)))
    if isinstance(node, a.Route):
        return ("route", node.name.text, tuple(map(shape, node.body)), tuple(map(shape, node.options)))
    if isinstance(node, (a.Seq, a.Linked, a.Choose)):
        kind = type(node).__name__.lower()
        return (kind, tuple(map(shape, a.children(node))), tuple(map(shape, node.options)))
    raise AssertionError(node)


def body(source: str) -> tuple[object, ...]:
    program = parse('scene "s"\ntask t {\n' + source + "\n}\n")
    return tuple(map(shape, program.tasks[0].body))


SHAPES = [
    ("estimate", (("estimate",),)),
    ("estimate with timeout=1s", (("estimate", "timeout=1s"),)),
    ("beh power_grasp(block)", (("beh", "power_grasp", ("block",), None, ()),)),
    ("beh place(block, tray) arm left", (("beh", "place", ("block", "tray"), "left", ()),)),
    ("beh place(block,tray)arm left with timeout=500ms,retry=2",
     (("beh", "place", ("block", "tray"), "left", ("timeout=500ms", "retry=2")),)),
    ("beh handover(block) arm left with to=right", (("beh", "handover", ("block",), "left", ("to=right",)),)),
    ("beh a()", (("beh", "a", (), None, ()),)),
    ("seq { estimate } with tolerance=1cm", (("seq", (("estimate",),), ("tolerance=1cm",)),)),
    ("linked { beh a(x) beh b(x) }",
     (("linked", (("beh", "a", ("x",), None, ()), ("beh", "b", ("x",), None, ())), ()),)),
    ("choose { route r { estimate } with retry=1 estimate } with max_candidates=5",
     (("choose", (("route", "r", (("estimate",),), ("retry=1",)), ("estimate",)), ("max_candidates=5",)),)),
    ("take(block, right) with retry=0", (("call", "take", ("block", "right"), ("retry=0",)),)),
    ("f()", (("call", "f", (), ()),)),
    ("estimate estimate", (("estimate",), ("estimate",))),
    ("with_right(seq2, arm_x)", (("call", "with_right", ("seq2", "arm_x"), ()),)),
    ("beh taskish(scene_1) arm routeX", (("beh", "taskish", ("scene_1",), "routeX", ()),)),
    ("estimate # a comment { } (\n estimate", (("estimate",), ("estimate",))),
    ("seq{seq{seq{estimate}}}", (("seq", (("seq", (("seq", (("estimate",),), ()),), ()),), ()),)),
]


@pytest.mark.parametrize(("source", "expected"), SHAPES)
def test_shapes(source: str, expected: tuple[object, ...]) -> None:
    assert body(source) == expected


def test_program_parts() -> None:
    program = parse('# c\nscene "tabletop"\ndefine f(x, y) { estimate }\ntask b { f(x, y) }\ntask a { estimate }\n')
    assert program.scene is not None and program.scene.text == "tabletop"
    assert [t.name.text for t in program.tasks] == ["b", "a"]
    assert [(d.name.text, [p.text for p in d.params]) for d in program.defines] == [("f", ["x", "y"])]
    assert program.task("a") is program.tasks[1] and program.define("f") is program.defines[0]
    assert program.task("zzz") is None


def test_spans_are_one_based_character_columns() -> None:
    source = 'scene "tabletop"\ntask pick {\n    beh power_grasp(blöck) arm right with timeout=5s\n}\n'
    program = parse_source(source).program
    assert program is not None and program.scene is not None
    assert program.scene.span == a.Span(1, 7, 1, 17, 6, 16)
    beh = program.tasks[0].body[0]
    assert isinstance(beh, a.Beh)
    assert (beh.span.line, beh.span.column) == (3, 5)
    assert source[beh.span.start:beh.span.end] == "beh power_grasp(blöck) arm right with timeout=5s"
    assert program.tasks[0].span.start == source.index("task")
    assert program.tasks[0].span.end == len(source) - 1


def test_name_spans() -> None:
    source = 'scene "s"\ntask t {\n  beh place(block, tray) arm left\n}\n'
    beh = parse(source).tasks[0].body[0]
    assert isinstance(beh, a.Beh)
    assert [(n.text, n.span.line, n.span.column, n.span.end_column) for n in beh.objects] == [
        ("block", 3, 13, 18), ("tray", 3, 20, 24)]
    assert beh.arm is not None and (beh.arm.span.column, beh.arm.span.end_column) == (30, 34)


@pytest.mark.parametrize(
    ("raw", "value", "unit", "normalized"),
    [
        ("5", 5, None, 5),
        ("0.5", 0.5, None, 0.5),
        ("5s", 5, "s", 5.0),
        ("500ms", 500, "ms", 0.5),
        ("0.5s", 0.5, "s", 0.5),
        ("1cm", 1, "cm", 0.01),
        ("5mm", 5, "mm", 0.005),
        ("0.01m", 0.01, "m", 0.01),
        ("-1", -1, None, -1),
        ("right", "right", None, "right"),
        ("true", "true", None, True),
        ("3kg", 3, "kg", 3),
    ],
)
def test_option_values(raw: str, value: object, unit: str | None, normalized: object) -> None:
    beh = parse(f'scene "s"\ntask t {{ beh a(x) with k={raw} }}\n').tasks[0].body[0]
    assert isinstance(beh, a.Beh)
    option = beh.options[0]
    assert (option.key.text, option.raw, option.value, option.unit) == ("k", raw, value, unit)
    if isinstance(normalized, float):
        assert option.normalized == pytest.approx(normalized)
    else:
        assert option.normalized == normalized


@pytest.mark.parametrize("keyword", sorted(a.KEYWORDS))
def test_keywords_are_reserved_as_names(keyword: str) -> None:
    result = parse_source(f'scene "s"\ntask {keyword} {{ estimate }}\n')
    assert [(d.code, d.span.line, d.span.column) for d in result.diagnostics] == [("E001", 2, 6)]
    assert "keyword" in result.diagnostics[0].message


@pytest.mark.parametrize("keyword", sorted(a.KEYWORDS))
def test_keywords_are_whole_words_only(keyword: str) -> None:
    program = parse(f'scene "s"\ntask {keyword}2 {{ {keyword}_x({keyword}_y) }}\n')
    call = program.tasks[0].body[0]
    assert isinstance(call, a.Call) and call.name.text == f"{keyword}_x"


def test_parse_raises_input_error_with_diagnostics() -> None:
    with pytest.raises(InputError) as info:
        parse('scene "s"\ntask t { beh }\n', "f.task")
    assert info.value.diagnostics and info.value.diagnostics[0].code == "E001"
    assert str(info.value).startswith("f.task:2:14:")


def test_recovered_program_keeps_later_items() -> None:
    result = parse_source('scene "s"\ntask t { beh a(x y) }\ntask u { estimate }\n')
    assert not result.ok
    assert result.program is not None and [t.name.text for t in result.program.tasks] == ["t", "u"]
    beh = result.program.tasks[0].body[0]
    assert isinstance(beh, a.Beh) and [o.text for o in beh.objects] == ["x", "y"]


def test_walk_is_iterative_and_in_order() -> None:
    program = parse('scene "s"\ntask t { seq { estimate linked { beh a(x) } } estimate }\n')
    kinds = [(type(s).__name__, d) for s, d in a.walk(program.tasks[0])]
    assert kinds == [("Seq", 1), ("Estimate", 2), ("Linked", 2), ("Beh", 3), ("Estimate", 1)]


def test_a_clean_file_parses_to_the_same_program_as_the_recovering_parser() -> None:
    """A file without syntax errors takes lark's fast loop (inline transformer, spans from the rules' own tokens);
    the recovering parse of the same text (lark's tree, then the transformer) must give the same AST, spans and all.
    """
    from pathlib import Path

    from arms_bt.dsl.diagnostics import LineIndex
    from arms_bt.dsl.parser import _parse_clean, _Recovering, _ToAst

    root = Path(__file__).resolve().parents[2]
    sources = [p.read_text() for p in sorted((root / "tasks").glob("*.task"))]
    sources.append('task t { estimate\n beh f() seq { } with a=1, b=x\n choose { route r { g(a, b) with c=2cm } } }\n')
    for source in sources:
        fast = _parse_clean(source)
        slow = _ToAst().transform(_Recovering(source, "x", LineIndex(source)).run())
        assert fast is not None and fast == slow
    assert _parse_clean("task t { beh f( }") is None
