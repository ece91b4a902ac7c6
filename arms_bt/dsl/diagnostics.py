"""Located diagnostics: what ``arms-bt check`` prints, and their stable codes."""

from __future__ import annotations

import bisect
import difflib
import functools
import re
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any, Literal

from arms_bt.dsl.ast import Span

__all__ = [
    "CODES",
    "Diagnostic",
    "LineIndex",
    "Severity",
    "did_you_mean",
    "format_diagnostic",
    "sort_diagnostics",
    "to_json",
]

Severity = Literal["error", "warning"]

CODES: dict[str, str] = {
    "E001": "syntax error",
    "E002": "unclosed `{`",
    "E003": "unmatched `}`",
    "E004": "no `scene` line",
    "E005": "more than one `scene` line",
    "E006": "`scene` line after a task or define",
    "E010": "unknown scene",
    "E011": "unknown object",
    "E012": "unknown arm",
    "E013": "unknown behaviour",
    "E014": "wrong number of objects for a behaviour",
    "E015": "arm not allowed for the behaviour",
    "E016": "invalid scene declaration",
    "E017": "handover to the arm that gives",
    "E018": "an object that cannot play its role in the behaviour (the scene's roles)",
    "E019": "a two-handed behaviour in a scene with fewer arms",
    "E020": "unknown define",
    "E021": "wrong number of arguments in a call",
    "E022": "recursive define",
    "E023": "duplicate task or define",
    "E024": "parameter shadows an object or arm",
    "E025": "parameter used both as an object and as an arm",
    "E026": "duplicate parameter",
    "E030": "unknown option",
    "E031": "option value of the wrong kind",
    "E032": "missing or wrong unit",
    "E033": "option given twice",
    "E034": "missing required option",
    "E035": "option value out of range",
    "E040": "empty block",
    "E041": "nesting too deep",
    "E042": "`route` outside `choose`",
    "E043": "duplicate route name",
    "E044": "a task that would expand to too many statements",
    "E050": "file is not UTF-8",
    "E060": "no manipulation set for the behaviour on these objects",
    "W001": "file has no task",
}
"""Every diagnostic code with a short title; ``dsl/README.md`` documents each one."""


@dataclass(frozen=True)
class Diagnostic:
    """One finding about a source file, located by a :class:`Span`."""

    path: str
    span: Span
    severity: Severity
    code: str
    message: str
    hint: str | None = None


def to_json(d: Diagnostic) -> dict[str, Any]:
    """A JSON-ready dict: path, line, column, end_line, end_column, severity, code, message, hint."""
    return {
        "path": d.path,
        "line": d.span.line,
        "column": d.span.column,
        "end_line": d.span.end_line,
        "end_column": d.span.end_column,
        "severity": d.severity,
        "code": d.code,
        "message": d.message,
        "hint": d.hint,
    }


# control characters (tab aside), C1 controls, line/paragraph separators, bidirectional overrides, U+FFFD
_UNSAFE = re.compile("[\x00-\x08\x0a-\x1f\x7f-\x9f\u2028\u2029\u200e\u200f\u202a-\u202e\u2066-\u2069\ufeff\ufffd]")


def escaped(text: str) -> str:
    """``text`` safe for a terminal: every control or invisible-direction character as ``\\xNN`` or ``\\uNNNN``."""
    return _UNSAFE.sub(lambda m: m.group().encode("unicode_escape").decode("ascii"), text)


@functools.lru_cache(maxsize=4)
def _lines(source: str) -> list[str]:
    return source.split("\n")


def format_diagnostic(d: Diagnostic, source: str) -> str:
    """``path:line:col: error[CODE]: message``, the source line, a caret line, a hint; control characters escaped."""
    head = escaped(f"{d.path}:{d.span.line}:{d.span.column}: {d.severity}[{d.code}]: {d.message}")
    lines = _lines(source)
    out = [head]
    if 1 <= d.span.line <= len(lines):
        text = lines[d.span.line - 1].rstrip("\r")
        start = min(max(d.span.column - 1, 0), len(text))
        end = d.span.end_column - 1 if d.span.end_line == d.span.line else len(text)
        end = max(min(end, len(text)), start + 1)
        pad = "".join("\t" if c == "\t" else " " * len(escaped(c)) for c in text[:start])
        out.append(escaped(text))
        out.append(pad + "^" * max(len(escaped(text[start:end])), 1))
    if d.hint:
        out.append(escaped(f"hint: {d.hint}"))
    return "\n".join(out)


def did_you_mean(word: str, choices: Iterable[str]) -> str | None:
    """``did you mean `x`?`` for the closest of ``choices``, or ``None``."""
    if not word:
        return None
    close = difflib.get_close_matches(word, sorted(set(choices)), n=1, cutoff=0.6)
    return f"did you mean `{close[0]}`?" if close else None


def sort_diagnostics(diagnostics: Iterable[Diagnostic]) -> tuple[Diagnostic, ...]:
    """In source order, without repeats of the same code at the same place."""
    seen: set[tuple[str, int, int, str]] = set()
    out: list[Diagnostic] = []
    for d in sorted(diagnostics, key=lambda d: (d.span.start, d.span.end, d.code)):
        key = (d.path, d.span.start, d.span.end, d.code)
        if key not in seen:
            seen.add(key)
            out.append(d)
    return tuple(out)


class LineIndex:
    """Turns character offsets of one source into 1-based lines and columns."""

    def __init__(self, source: str) -> None:
        self.source = source
        starts, find = [0], source.find
        i = find("\n")
        while i >= 0:  # str.find, not a Python loop over every character: a 5 MB file costs milliseconds
            starts.append(i + 1)
            i = find("\n", i + 1)
        self._starts = starts

    def position(self, offset: int) -> tuple[int, int]:
        offset = min(max(offset, 0), len(self.source))
        line = bisect.bisect_right(self._starts, offset)
        return line, offset - self._starts[line - 1] + 1

    def span(self, start: int, end: int | None = None) -> Span:
        end = start if end is None else end
        line, column = self.position(start)
        end_line, end_column = self.position(end)
        return Span(line, column, end_line, end_column, start, end)

    def line_text(self, line: int) -> str:
        start = self._starts[line - 1]
        stop = self.source.find("\n", start)
        return self.source[start:] if stop < 0 else self.source[start:stop]
