"""Brace matching on the raw text: unclosed ``{`` (E002), stray ``}`` (E003), depth (E041).

This runs before parsing and never recurses, so a file nested a thousand
levels deep, or one whose braces do not balance, still gets located
diagnostics that name the line where a block was opened. When a ``}`` that
starts its line is indented less than the line that opened the innermost
block, but exactly like an enclosing block's line, the blocks in between are
taken to be the unclosed ones (the usual way a brace goes missing).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from arms_bt.dsl.diagnostics import Diagnostic, LineIndex

__all__ = ["MAX_DEPTH", "BraceScan", "scan_braces"]

MAX_DEPTH = 64
"""The deepest nesting of blocks allowed; a task's or define's own body is level 1."""

_TOKENS = re.compile(r'#[^\n]*|"[^"\n]*"|[{}]')
_OPENER = re.compile(r"((?:task|route|define)\s+[A-Za-z_][A-Za-z0-9_]*|seq|linked|choose)\b[^{}#]*$")


@dataclass(frozen=True)
class BraceScan:
    diagnostics: tuple[Diagnostic, ...]
    unclosed: tuple[int, ...]
    """Offsets of every ``{`` reported as unclosed."""
    stray: tuple[int, ...]
    """Offsets of every ``}`` reported as unmatched."""


def _indent(index: LineIndex, offset: int) -> tuple[int, bool]:
    """The indentation of the line holding ``offset``, and whether only blanks precede it."""
    line, column = index.position(offset)
    text = index.line_text(line)
    stripped = len(text) - len(text.lstrip(" \t"))
    return stripped, column - 1 == stripped


def _what(index: LineIndex, offset: int) -> str:
    line, column = index.position(offset)
    before = index.line_text(line)[: column - 1]
    match = _OPENER.search(before)
    if not match:
        return "`{`"
    words = match.group(1).split()
    return f"`{' '.join(words)} {{`"


def _unclosed_count(source: str) -> int:
    depth = 0
    for match in _TOKENS.finditer(source):
        if match.group() == "{":
            depth += 1
        elif match.group() == "}":
            depth = max(depth - 1, 0)
    return depth


def scan_braces(source: str, path: str, index: LineIndex | None = None) -> BraceScan:
    """Match the braces of ``source`` (comments and strings skipped, as the lexer does).

    The layout is only consulted when some ``{`` is left open at the end, and
    only to choose which blocks those are: a file whose braces balance gets
    no brace diagnostics.
    """
    index = index or LineIndex(source)
    budget = _unclosed_count(source)
    stack: list[int] = []
    diags: list[Diagnostic] = []
    unclosed: list[int] = []
    stray: list[int] = []
    deep_from: int | None = None

    def report_unclosed(opener: int, hint: str) -> None:
        line, _ = index.position(opener)
        diags.append(
            Diagnostic(
                path, index.span(opener, opener + 1), "error", "E002",
                f"unclosed {_what(index, opener)} opened on line {line}", hint,
            )
        )
        unclosed.append(opener)

    for match in _TOKENS.finditer(source):
        offset = match.start()
        text = match.group()
        if text == "{":
            stack.append(offset)
            if len(stack) > MAX_DEPTH and deep_from is None:
                deep_from = len(stack)
                diags.append(
                    Diagnostic(
                        path, index.span(offset, offset + 1), "error", "E041",
                        f"nesting too deep: this block is at level {len(stack)}, the limit is {MAX_DEPTH}",
                        "move the inner part into a `define` and call it (calls count towards the limit too)",
                    )
                )
        elif text == "}":
            indent, first = _indent(index, offset)
            if budget and stack and first and _indent(index, stack[-1])[0] > indent:
                match_at = next(
                    (j for j in range(len(stack) - 1, -1, -1) if _indent(index, stack[j])[0] == indent),
                    None,
                )
                if match_at is not None and len(stack) - match_at - 1 <= budget:
                    budget -= len(stack) - match_at - 1
                    line, _ = index.position(offset)
                    for opener in stack[match_at + 1:]:
                        report_unclosed(
                            opener,
                            f"the `}}` on line {line} lines up with line {index.position(stack[match_at])[0]}; "
                            "close this block before it",
                        )
                    del stack[match_at + 1:]
            if stack:
                stack.pop()
                if deep_from is not None and len(stack) < deep_from:
                    deep_from = None
            else:
                stray.append(offset)
                diags.append(
                    Diagnostic(
                        path, index.span(offset, offset + 1), "error", "E003",
                        "unmatched `}`: no block is open here", "remove it, or add the `{` it should close",
                    )
                )
    for opener in stack:
        report_unclosed(opener, "add a `}` to close it")
    return BraceScan(tuple(diags), tuple(unclosed), tuple(stray))
