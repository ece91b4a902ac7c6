"""Syntax errors in the language's own terms.

Where the parser stopped is named from a table of small malformed examples
(the idea of lark's ``UnexpectedInput.match_examples``): each example is
parsed once and the LALR state it fails in is labelled. Unlike
``match_examples``, only the state's number is compared, not the depth of
the parse stack, so a label also applies deep inside nested blocks.
"""

from __future__ import annotations

import functools
from typing import Any, Protocol

from lark import Lark, Token
from lark.exceptions import UnexpectedInput
from lark.parsers.lalr_interactive_parser import InteractiveParser

from arms_bt.dsl.ast import KEYWORDS
from arms_bt.dsl.diagnostics import Diagnostic, LineIndex, did_you_mean

__all__ = ["EOF_ORDER", "REPAIR_ORDER", "bad_characters", "describe_error"]

REPAIR_ORDER = {
    "RPAR": 0, "RBRACE": 1, "COMMA": 2, "LPAR": 3, "LBRACE": 4, "NAME": 5, "EQUAL": 6, "STRING": 7, "NUMBER": 8,
}
EOF_ORDER = {"RBRACE": 0, "RPAR": 1, "LBRACE": 2, "NAME": 3, "EQUAL": 4, "STRING": 5, "NUMBER": 6}

_PUNCT = {"LBRACE": "{", "RBRACE": "}", "LPAR": "(", "RPAR": ")", "COMMA": ",", "EQUAL": "="}
_STATEMENT = {"ESTIMATE", "BEH", "SEQ", "LINKED", "CHOOSE", "ROUTE", "NAME"}
_TOP = {"SCENE", "TASK", "DEFINE"}
_STATEMENT_WORDS = ["estimate", "beh", "seq", "linked", "choose", "route"]
_ORDER = [
    "STATEMENT", "TOP", "NAME", "NUMBER", "STRING", "LPAR", "RPAR", "LBRACE", "RBRACE", "COMMA", "EQUAL",
    "ARM", "WITH", "$END",
]

_EXAMPLES: dict[str, list[str]] = {
    " at the top level": ["foo", 'scene "s" foo', "task t { estimate } foo", "5"],
    " after `scene`": ["scene foo", "scene {"],
    " after `task`": ["task {", "task (", "task 5"],
    " after the task's name": ["task t estimate", "task t (", "task t ,"],
    " after `define`": ["define {", "define (", "define 5"],
    " after the define's name": ["define f {", "define f x"],
    " in the parameters of a define": ["define f(5", "define f({", "define f(x y", "define f(x,)"],
    " after the define's parameters": ["define f(x) estimate", "define f(x) x"],
    " in a block": ["task t { 5 }", "task t { ) }", "task t { estimate 5 }", "task t { estimate ) }"],
    " after `beh`": ["task t { beh ( }", "task t { beh 5 }", "task t { beh }"],
    " after the behaviour's name": ["task t { beh a x }", "task t { beh a { }", "task t { beh a }"],
    " in the objects of a `beh`": ["task t { beh a(5 }", "task t { beh a({ }"],
    " in a list of names": ["task t { beh a(x y) }", "task t { beh a(x,) }", "task t { beh a(x { }"],
    " after the objects of a `beh`": ["task t { beh a(x) 5 }", "task t { beh a(x) ( }"],
    " after `arm`": ["task t { beh a(x) arm }", "task t { beh a(x) arm 5 }", "task t { beh a(x) arm ( }"],
    " after `with`": ["task t { beh a(x) with }", "task t { beh a(x) with 5 }"],
    " in an option": ["task t { beh a(x) with k }", "task t { beh a(x) with k 5 }"],
    " after `=`": ["task t { beh a(x) with k= }", "task t { beh a(x) with k=( }"],
    " after `seq`": ["task t { seq beh }", "task t { seq }"],
    " after `linked`": ["task t { linked beh }", "task t { linked }"],
    " after `choose`": ["task t { choose beh }", "task t { choose }"],
    " after `route`": ["task t { choose { route { } } }", "task t { choose { route 5 } }"],
    " after the route's name": ["task t { choose { route r beh } }", "task t { choose { route r } }"],
    " in a call": ["task t { f x }", "task t { f { }", "task t { f }"],
    " in the arguments of a call": ["task t { f(5 }", "task t { f({ }"],
}


def state_key(state: Any) -> tuple[int, ...]:
    """The parser's context: its current state and the one below it on the stack."""
    return tuple(state.state_stack[-2:])


@functools.lru_cache(maxsize=1)
def _labels(parser: Lark) -> dict[tuple[int, ...], str]:
    labels: dict[tuple[int, ...], str] = {}
    clashes: set[tuple[int, ...]] = set()
    for label, examples in _EXAMPLES.items():
        for example in examples:
            try:
                parser.parse(example)
            except UnexpectedInput as error:
                state = getattr(error, "state", None)
                if state is None:
                    continue
                position = state_key(state)
                if labels.get(position, label) != label:
                    clashes.add(position)
                labels[position] = label
    return {k: v for k, v in labels.items() if k not in clashes}


class _Parse(Protocol):
    source: str
    path: str
    index: LineIndex
    history: list[Token]
    repairs: list[int]


def _got(token: Token) -> str:
    if token.type == "$END":
        return "end of file"
    if token.type in _PUNCT:
        return f"`{_PUNCT[token.type]}`"
    if token.type == "NAME":
        return f"name `{token}`"
    if token.type == "NUMBER":
        return f"number `{token}`"
    if token.type == "STRING":
        return f"string {token}"
    return f"keyword `{str(token) or token.type.lower()}`"


def _expected(types: set[str]) -> str:
    types = {t for t in types if t not in ("WS", "COMMENT")}
    if types >= _STATEMENT:
        types = (types - _STATEMENT) | {"STATEMENT"}
    if types >= _TOP:
        types = (types - _TOP) | {"TOP"}
    words = {
        "STATEMENT": "a statement", "TOP": "`task`, `define`, `scene`", "NAME": "a name",
        "NUMBER": "a number", "STRING": 'a quoted name like "tabletop"', "$END": "the end of the file",
        **{k: f"`{v}`" for k, v in _PUNCT.items()},
    }
    ranked = sorted(types, key=lambda t: (_ORDER.index(t) if t in _ORDER else 50, t))
    said = [words.get(t, f"`{t.lower()}`") for t in ranked]
    if not said:
        return "nothing more"
    return said[0] if len(said) == 1 else ", ".join(said[:-1]) + " or " + said[-1]


def acceptable(ip: InteractiveParser, fallback: set[str]) -> set[str]:
    """The terminals that ``ip`` can take next (``fallback`` if that cannot be worked out)."""
    try:
        names = {t for t in ip.accepts() if t.isupper()}  # type: ignore[no-untyped-call]
    except Exception:
        names = set()
    return names or set(fallback)


def describe_error(parse: _Parse, ip: InteractiveParser, token: Token, expected: set[str]) -> Diagnostic:
    """The E001 diagnostic for ``token`` arriving where the parser in ``ip`` cannot take it."""
    from arms_bt.dsl.parser import get_parser

    accepted = acceptable(ip, expected)
    where = _labels(get_parser()).get(state_key(ip.parser_state), "")
    history = parse.history
    start = token.start_pos or 0
    end = token.end_pos if token.end_pos is not None else start
    message = f"unexpected {_got(token)}{where}; expected {_expected(accepted)}"
    hint: str | None = None
    value = str(token)
    if token.type == "$END":
        start = end = len(parse.source)
    if token.type.lower() in KEYWORDS and "NAME" in accepted:
        hint = f"`{value}` is a keyword and cannot be used as a name"
    elif token.type == "NAME":
        hint = did_you_mean(value, [t.lower() for t in accepted if t.lower() in KEYWORDS])
        before = history[-2] if len(history) >= 2 else None
        if hint is None and before is not None and before.type == "NAME" and "LPAR" in accepted:
            close = did_you_mean(str(before), _STATEMENT_WORDS)
            hint = close and close.replace("?", f" instead of `{before}`?")
    if token.type == "ARM" and any(t.type == "WITH" for t in history[-6:]):
        hint = "write `arm ARM` before `with`"
    if len(history) >= 3 and [t.type for t in history[-3:-1]] == ["NUMBER", "NAME"] and "LPAR" in accepted:
        number, unit = history[-3], history[-2]
        if number.end_pos is not None and unit.start_pos is not None:
            start, end = number.start_pos or number.end_pos, unit.end_pos or unit.start_pos
            parse.repairs.append(unit.start_pos)  # the checker leaves the value (now without its unit) alone
            message = f"a space between `{number}` and its unit `{unit}`: a unit is part of the value"
            hint = f"write `{number}{unit}`, without a space"
    if token.type == "LBRACE" and "LPAR" in accepted and where == " after the define's name":
        hint = "a define lists its parameters in parentheses: `define NAME(PARAM, ...) {`"
    return Diagnostic(parse.path, parse.index.span(start, end), "error", "E001", message, hint)


def bad_characters(parse: _Parse, start: int, end: int) -> Diagnostic:
    """The E001 diagnostic for characters that no token of the language can start with."""
    text = parse.source[start:end]
    hint: str | None = None
    if text.startswith('"'):
        message = "unterminated string: a string must end with `\"` on the same line"
        end = parse.source.find("\n", start)
        end = len(parse.source) if end < 0 else end
    else:
        shown = text if len(text) <= 20 else text[:20] + "..."
        message = f"unexpected character{'s' if len(text) > 1 else ''} `{shown}`"
        if text.startswith(";"):
            hint = "statements are not ended with `;`: write each on its own line"
        elif any(ord(c) > 127 for c in text):
            hint = "names use only the letters a-z and A-Z, digits and `_`"
        elif text.startswith(("[", "]")):
            hint = "blocks use `{` and `}`; objects go in `(` and `)`"
        elif text.startswith(("//", "/")):
            hint = "comments start with `#`"
    return Diagnostic(parse.path, parse.index.span(start, end), "error", "E001", message, hint)

