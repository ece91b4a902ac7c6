"""Source -> diagnostics (code, line, column), and how they are printed."""

from __future__ import annotations

import json

import pytest
from dsl_support import HEAD, TASK_PATH, check, codes

from arms_bt.dsl import CODES, format_diagnostic, to_json
from arms_bt.manipulation.behaviours import REGISTRY

T = HEAD + "task pick {\n"

TABLE: list[tuple[str, str, list[tuple[str, int, int]]]] = [
    ("clean", T + "    beh power_grasp(block) arm right\n    beh place(block, tray) arm right\n}\n", []),
    ("missing paren", T + "    beh power_grasp(block arm right\n}\n", [("E001", 3, 27)]),
    ("missing comma", T + "    beh place(block tray)\n}\n", [("E001", 3, 21)]),
    ("two syntax errors", T + "    beh place(block tray)\n    beh power_grasp(block arm left\n}\n",
     [("E001", 3, 21), ("E001", 4, 27)]),
    ("syntax then semantic", T + "    beh place(block tray)\n    beh powr_grasp(blok)\n}\n",
     [("E001", 3, 21), ("E013", 4, 9), ("E011", 4, 20)]),
    ("unclosed task", T + "    beh power_grasp(block)\n", [("E002", 2, 11)]),
    ("unclosed seq by layout", T + "    seq {\n        beh power_grasp(block)\n\n    beh place(block, tray)\n}\n",
     [("E002", 3, 9)]),
    ("stray brace", T + "    estimate\n}\n}\n", [("E003", 5, 1)]),
    ("stray brace then typo", T + "    estimate\n}\n}\ntaks u { estimate }\n", [("E003", 5, 1), ("E001", 6, 1)]),
    ("unit after a space", T + "    beh power_grasp(block) with timeout=5 s\n}\n", [("E001", 3, 41)]),  # one mistake, one error
    ("arm after with", HEAD + "task t { beh power_grasp(block) with timeout=5s arm right }\n", [("E001", 2, 49)]),
    ("semicolon", HEAD + "task t { estimate; estimate }\n", [("E001", 2, 18)]),
    ("unterminated string", HEAD + 'task t { beh power_grasp("block) }\n', [("E001", 2, 26)]),
    ("keyword typo", HEAD + "taks t { estimate }\n", [("E001", 2, 1)]),
    ("beh typo", HEAD + "task t { bhe power_grasp(block) }\n", [("E001", 2, 14)]),
    ("define without parens", HEAD + "define f { estimate }\ntask t { estimate }\n", [("E001", 2, 10)]),
    ("keyword as name", HEAD + "task seq { estimate }\n", [("E001", 2, 6)]),
    ("bad character", HEAD + "task t { estimate @@ estimate }\n", [("E001", 2, 19)]),
    ("unknown behaviour", HEAD + "task t { beh powr_grasp(block) }\n", [("E013", 2, 14)]),
    ("define used as behaviour", HEAD + "task t { beh f(block) }\ndefine f(x) { estimate }\n", [("E013", 2, 14)]),
    ("unknown object", HEAD + "task t { beh power_grasp(blok) }\n", [("E011", 2, 26)]),
    ("arm as object", HEAD + "task t { beh power_grasp(left) }\n", [("E011", 2, 26)]),
    ("unknown arm", HEAD + "task t { beh power_grasp(block) arm rihgt }\n", [("E012", 2, 37)]),
    ("object as arm", HEAD + "task t { beh power_grasp(block) arm tray }\n", [("E012", 2, 37)]),
    ("too few objects", HEAD + "task t { beh place(block) }\n", [("E014", 2, 14)]),
    ("too many objects", HEAD + "task t { beh power_grasp(block, tray) }\n", [("E014", 2, 14)]),
    ("no objects", HEAD + "task t { beh power_grasp() }\n", [("E014", 2, 14)]),
    ("no arm is fine", HEAD + "task t { beh power_grasp(block) beh place(block, tray) }\n", []),
    ("unknown scene", 'scene "nowhere"\ntask t { estimate }\n', [("E010", 1, 7)]),
    ("scene without declaration", 'scene "undeclared"\ntask t { estimate }\n', [("E016", 1, 7)]),
    ("scene by path", 'scene "models/scenes/tabletop.xml"\ntask t { beh power_grasp(block) }\n', []),
    ("scene from an include", 'scene "impact_nut"\ntask t { beh tool_use_grasp(impact) arm right }\n', []),
    ("no scene", "task t { estimate }\n", [("E004", 1, 1)]),
    ("two scenes", HEAD + HEAD + "task t { estimate }\n", [("E005", 2, 7)]),
    ("scene after task", "task t { estimate }\n" + HEAD, [("E006", 2, 7)]),
    ("no task", HEAD + "define f(x) { beh power_grasp(x) }\n", [("W001", 1, 1)]),
    ("unknown define", HEAD + "task t { tkae(block) }\ndefine take(x) { beh power_grasp(x) }\n", [("E020", 2, 10)]),
    ("behaviour called", HEAD + "task t { power_grasp(block) }\n", [("E020", 2, 10)]),
    ("arity", HEAD + "task t { take(block) }\ndefine take(x, h) { beh power_grasp(x) arm h }\n", [("E021", 2, 10)]),
    ("recursion", HEAD + "task t { f(block) }\ndefine f(x) { g(x) }\ndefine g(y) { f(y) }\n",
     [("E022", 3, 15), ("E022", 4, 15)]),
    ("self recursion", HEAD + "task t { f(block) }\ndefine f(x) { f(x) }\n", [("E022", 3, 15)]),
    ("duplicate task", HEAD + "task t { estimate }\ntask t { estimate }\n", [("E023", 3, 6)]),
    ("duplicate define", HEAD + "task t { estimate }\ndefine f() { estimate }\ndefine f() { estimate }\n",
     [("E023", 4, 8)]),
    ("parameter shadows", HEAD + "task t { f(block) }\ndefine f(table) { beh power_grasp(table) }\n",
     [("E024", 3, 10)]),
    ("parameter as object and arm", HEAD + "task t { f(block) }\ndefine f(x) { beh power_grasp(x) arm x }\n",
     [("E025", 3, 38)]),
    ("duplicate parameter", HEAD + "task t { f(block, tray) }\ndefine f(x, x) { beh power_grasp(x) }\n",
     [("E026", 3, 13)]),
    ("argument of the wrong role", HEAD + "task t { f(left, block) }\ndefine f(x, h) { beh power_grasp(x) arm h }\n",
     [("E011", 2, 12), ("E012", 2, 18)]),
    ("role through a call", HEAD + "task t { f(left) }\ndefine f(y) { g(y) }\ndefine g(x) { beh power_grasp(x) }\n",
     [("E011", 2, 12)]),
    ("parameters stand for objects and arms",
     HEAD + "task t { f(block, right) }\ndefine f(x, hand) { beh place(x, table) arm hand with retry=1 }\n", []),
    ("unknown call argument", HEAD + "task t { f(blok) }\ndefine f(x) { estimate }\n", [("E011", 2, 12)]),
    ("place on what is no surface", HEAD + "task t { beh place(block, block) }\n", [("E018", 2, 27)]),
    ("remove_nut with neither tool nor nut", HEAD + "task t { beh remove_nut(block, tray) }\n", [("E018", 2, 25), ("E018", 2, 32)]),
    ("grasp of a fixed surface", HEAD + "task t { beh power_grasp(table) }\n", [("E018", 2, 26)]),
    ("role through two calls", HEAD + "task t { f(block, block) }\ndefine f(x, s) { g(x, s) }\n"
     "define g(o, on) { beh place(o, on) }\n", [("E018", 2, 19)]),
    ("unknown option", HEAD + "task t { beh power_grasp(block) with timout=5s }\n", [("E030", 2, 38)]),
    ("behaviour option elsewhere", HEAD + "task t { seq { estimate } with to=left }\n", [("E030", 2, 32)]),
    ("bad value kind", HEAD + "task t { estimate with retry=fast }\n", [("E031", 2, 24)]),
    ("fraction for int", HEAD + "task t { estimate with max_candidates=2.5 }\n", [("E031", 2, 24)]),
    ("bare number for duration", HEAD + "task t { estimate with timeout=5 }\n", [("E032", 2, 24)]),
    ("length unit for duration", HEAD + "task t { estimate with timeout=5cm }\n", [("E032", 2, 24)]),
    ("unknown unit", HEAD + "task t { estimate with tolerance=5in }\n", [("E032", 2, 24)]),
    ("unit on an int", HEAD + "task t { estimate with retry=2s }\n", [("E032", 2, 24)]),
    ("good units", HEAD + "task t { estimate with timeout=500ms, tolerance=5mm }\n", []),
    ("duplicate option", HEAD + "task t { estimate with retry=1, retry=2 }\n", [("E033", 2, 33)]),
    ("handover needs to", HEAD + "task t { beh handover(block) arm left }\n", [("E034", 2, 14)]),
    ("handover to", HEAD + "task t { beh handover(block) arm left with to=right }\n", []),
    ("handover to unknown arm", HEAD + "task t { beh handover(block) arm left with to=rigth }\n", [("E012", 2, 44)]),
    ("handover to itself", HEAD + "task t { beh handover(block) arm left with to=left }\n", [("E017", 2, 44)]),
    ("out of range", HEAD + "task t { estimate with max_candidates=0, retry=-1, timeout=0s }\n",
     [("E035", 2, 24), ("E035", 2, 42), ("E035", 2, 52)]),
    ("length unit after a space", HEAD + "task t {\n    estimate with tolerance=1 cm\n    estimate\n}\n",
     [("E001", 3, 29)]),
    ("space before the unit, then another option", HEAD + "task t { estimate with timeout=5 s, retry=2 }\n",
     [("E001", 2, 32)]),
    ("space before the unit at the end of a task", HEAD + "task t { estimate with tolerance=5 mm }\n", [("E001", 2, 34)]),
    ("at the maxima", HEAD + "task t { estimate with retry=100, max_candidates=100000, timeout=3600s, tolerance=1m }\n",
     []),
    ("above the maxima", HEAD + "task t { estimate with retry=101, max_candidates=100001, timeout=3601s, tolerance=101cm }\n",
     [("E035", 2, 24), ("E035", 2, 35), ("E035", 2, 58), ("E035", 2, 73)]),
    ("a huge retry", HEAD + "task t { estimate with retry=99999999999999999999 }\n", [("E035", 2, 24)]),
    ("a number of 5,000 digits", HEAD + f"task t {{ estimate with retry={'9' * 5000}, tolerance={'9' * 5000}cm }}\n",
     [("E035", 2, 24), ("E035", 2, 5032)]),
    ("a huge decimal", HEAD + f"task t {{ estimate with timeout={'9' * 400}.5ms }}\n", [("E035", 2, 24)]),
    ("bad values do not hide later errors", HEAD + "task t { estimate with retry=x\n beh powr_grasp(block) }\n",
     [("E031", 2, 24), ("E013", 3, 6)]),
    ("empty blocks", HEAD + "task t { seq { } choose { } }\ntask u { }\n",
     [("E040", 2, 10), ("E040", 2, 18), ("E040", 3, 1)]),
    ("route outside choose", HEAD + "task t { route r { estimate } }\n", [("E042", 2, 16)]),
    ("duplicate route", HEAD + "task t { choose { route r { estimate } route r { estimate } } }\n", [("E043", 2, 46)]),
    ("routes and alternatives", HEAD + "task t { choose { route a { estimate } beh power_grasp(block) } }\n", []),
]


@pytest.mark.parametrize(("source", "expected"), [(s, e) for _, s, e in TABLE], ids=[n for n, _, _ in TABLE])
def test_diagnostics_table(source: str, expected: list[tuple[str, int, int]]) -> None:
    assert codes(source) == expected


def test_every_code_in_the_table_is_documented() -> None:
    used = {code for _, _, expected in TABLE for code, _, _ in expected}
    assert used <= set(CODES)


def test_pick_and_place_errors_are_printed_with_line_and_caret() -> None:
    source = HEAD + "task pick {\n    beh powr_grasp(block) arm right\n    beh place(blok, tray) arm rigth\n}\n"
    result = check(source)
    printed = [format_diagnostic(d, source) for d in result.diagnostics]
    assert printed[0] == (
        f"{TASK_PATH}:3:9: error[E013]: unknown behaviour `powr_grasp`; the behaviours are {', '.join(sorted(REGISTRY))}\n"
        "    beh powr_grasp(block) arm right\n"
        "        ^^^^^^^^^^\n"
        "hint: did you mean `power_grasp`?"
    )
    assert printed[1].splitlines()[1:] == [
        "    beh place(blok, tray) arm rigth", "              ^^^^", "hint: did you mean `block`?"]
    assert printed[2].splitlines()[1:] == [
        "    beh place(blok, tray) arm rigth", "                              ^^^^^", "hint: did you mean `right`?"]


def test_caret_under_a_tab_indented_line() -> None:
    source = HEAD + "task t {\n\tbeh powr_grasp(block)\n}\n"
    lines = format_diagnostic(check(source).diagnostics[0], source).splitlines()
    assert lines[1:3] == ["\tbeh powr_grasp(block)", "\t    ^^^^^^^^^^"]


def test_caret_at_end_of_file() -> None:
    source = HEAD + "task t { beh power_grasp(block) with retry="
    diags = check(source).diagnostics
    assert [(d.code, d.span.line, d.span.column) for d in diags] == [("E002", 2, 8), ("E001", 2, 44)]
    assert format_diagnostic(diags[1], source).splitlines()[2] == " " * 43 + "^"


def test_to_json_keys() -> None:
    d = check(HEAD + "task t { beh power_grasp(blok) }\n").diagnostics[0]
    data = to_json(d)
    assert list(data) == ["path", "line", "column", "end_line", "end_column", "severity", "code", "message", "hint"]
    assert (data["line"], data["column"], data["end_line"], data["end_column"]) == (2, 26, 2, 30)
    assert json.loads(json.dumps(data)) == data


def test_unclosed_brace_names_its_line() -> None:
    d = check(HEAD + "task t {\n    seq {\n        estimate\n    estimate\n}\n").diagnostics[0]
    assert d.code == "E002" and "line 3" in d.message and "seq" in d.message


def test_one_mistake_one_error_with_its_hint() -> None:
    [d] = check(HEAD + "task t {\n    estimate with tolerance=1 cm\n}\n").diagnostics
    assert (d.code, d.span.column, d.span.end_column) == ("E001", 29, 33)  # `1 cm`
    assert d.message == "a space between `1` and its unit `cm`: a unit is part of the value"
    assert d.hint == "write `1cm`, without a space"


def test_maxima_are_stated() -> None:
    [d] = check(HEAD + "task t { estimate with retry=99999999999999999999 }\n").diagnostics
    assert d.message == "`retry` must be at most 100, got `99999999999999999999`"
    [d] = check(HEAD + "task t { estimate with timeout=2h }\n").diagnostics
    assert d.code == "E032"
    [d] = check(HEAD + "task t { estimate with timeout=7200s }\n").diagnostics
    assert d.message == "`timeout` must be at most 3600s, got `7200s`"
    [d] = check(HEAD + f"task t {{ estimate with max_candidates={'9' * 5000} }}\n").diagnostics
    assert d.message == "`max_candidates` must be at most 100,000, got `99999999999999999999...99999999`"


def test_hints() -> None:
    def hint(source: str) -> str | None:
        return check(HEAD + source).diagnostics[0].hint

    assert hint("task t { beh powr_grasp(block) }") == "did you mean `power_grasp`?"
    assert hint("task t { power_grasp(block) }") == "`power_grasp` is a behaviour: write `beh power_grasp(...)`"
    assert hint("task t { beh f(block) }\ndefine f(x) { estimate }") == (
        "`f` is a define: call it without `beh`, as `f(...)`")
    assert hint("task t { estimate with timout=1s }") == "did you mean `timeout`?"
    assert hint("task seq { estimate }") == "`seq` is a keyword and cannot be used as a name"
    assert hint("taks t { estimate }") == "did you mean `task`?"
    assert hint("task t { estimate with timeout=5 s }") == "write `5s`, without a space"


def test_warnings_do_not_fail() -> None:
    result = check(HEAD + "define f(x) { beh power_grasp(x) }\n")
    assert result.ok and [d.severity for d in result.diagnostics] == ["warning"]
