"""Expansion of calls into the bodies of defines."""

from __future__ import annotations

import pytest
from dsl_support import HEAD, check

from arms_bt.dsl import ast as a
from arms_bt.dsl import effective_options, expand_task, parse, parse_source
from arms_bt.errors import InputError, InternalError

SOURCE = HEAD + """task pick {
    estimate
    move(block, tray, right) with retry=1
}
define move(thing, onto, hand) {
    take(thing, hand)
    beh place(thing, onto) arm hand with timeout=2s
}
define take(x, h) {
    choose {
        route direct { beh power_grasp(x) arm h }
        route other { beh handover(x) arm left with to=h }
    }
}
"""


def test_expansion_substitutes_and_labels() -> None:
    result = check(SOURCE)
    assert result.ok, result.diagnostics
    assert result.program is not None
    task = expand_task(result.program, "pick")
    estimate, move = task.body
    assert isinstance(estimate, a.Estimate)
    assert isinstance(move, a.Expanded) and move.label == "move(block, tray, right)"
    assert [o.raw for o in move.options] == ["1"] and move.span.line == 4
    take, place = move.body
    assert isinstance(take, a.Expanded) and take.label == "take(block, right)"
    assert isinstance(place, a.Beh)
    assert [o.text for o in place.objects] == ["block", "tray"]
    assert place.arm is not None and place.arm.text == "right"
    assert (place.objects[0].span.line, place.objects[0].span.column) == (4, 10)
    choose = take.body[0]
    assert isinstance(choose, a.Choose)
    direct, other = choose.alternatives
    assert isinstance(direct, a.Route) and isinstance(other, a.Route)
    grasp = direct.body[0]
    assert isinstance(grasp, a.Beh) and grasp.objects[0].text == "block" and grasp.arm is not None
    assert grasp.arm.text == "right"
    handover = other.body[0]
    assert isinstance(handover, a.Beh) and handover.options[0].value == "right"
    assert not any(isinstance(s, a.Call) for s, _ in a.walk(task))


def test_unknown_task() -> None:
    program = parse(SOURCE)
    with pytest.raises(InputError, match="the tasks are: pick"):
        expand_task(program, "pik")


def test_recursion_is_guarded() -> None:
    program = parse(HEAD + "task t { f(block) }\ndefine f(x) { g(x) }\ndefine g(x) { f(x) }\n")
    with pytest.raises(InternalError, match="f -> g -> f"):
        expand_task(program, "t")


def test_deep_program_is_refused_not_overflowed() -> None:
    program = parse_source(HEAD + "task t {" + "seq {" * 500 + "estimate" + "}" * 500 + "}\n").program
    assert program is not None
    with pytest.raises(InternalError):
        expand_task(program, "t")


def test_effective_options_nearer_wins() -> None:
    outer = parse(HEAD + "task t { estimate with retry=1, timeout=5s }").tasks[0].body[0]
    inner = parse(HEAD + "task t { estimate with retry=3 }").tasks[0].body[0]
    assert isinstance(outer, a.Estimate) and isinstance(inner, a.Estimate)
    merged = effective_options(outer.options, inner.options)
    assert {k: o.normalized for k, o in merged.items()} == {"retry": 3, "timeout": 5.0}
