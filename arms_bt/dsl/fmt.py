"""``arms-bt fmt``: the canonical layout of a ``.task`` file, comments kept.

One statement per line, four spaces per level, options as ``with k=v, ...``
on the line of their statement or closing brace, one blank line between
top-level items, single blank lines inside blocks kept where the source had
them. Comments stay with the line they were on or before (a statement
written over several lines keeps its first comment at the end of its line;
the others follow it on lines of their own). Formatting is idempotent and
leaves the meaning of the file unchanged.

:func:`format_program` formats text; :func:`format_bytes` formats a file's
bytes as ``arms-bt fmt`` does (located E050/syntax diagnostics instead of an
exception, the file's line ending and byte-order mark kept, the result
checked against the source before it is returned).
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field
from pathlib import Path
from typing import cast

from arms_bt.dsl import ast as a
from arms_bt.dsl.checker import decode_source
from arms_bt.dsl.diagnostics import Diagnostic
from arms_bt.dsl.parser import lex_all, parse
from arms_bt.errors import InputError, InternalError

__all__ = ["FormatResult", "format_bytes", "format_program"]

_INDENT = "    "


@dataclass
class _Line:
    indent: int
    text: str
    origin: int
    closing: bool = False
    item: bool = False
    leading: list[tuple[int, str]] = field(default_factory=list)
    trailing: list[str] = field(default_factory=list)


def _with(options: tuple[a.Option, ...]) -> str:
    return " with " + ", ".join(f"{o.key.text}={o.raw}" for o in options) if options else ""


def _names(names: tuple[a.Name, ...]) -> str:
    return ", ".join(n.text for n in names)


def _simple(stmt: a.Stmt) -> str | None:
    if isinstance(stmt, a.Estimate):
        return "estimate" + _with(stmt.options)
    if isinstance(stmt, a.Beh):
        arm = f" arm {stmt.arm.text}" if stmt.arm is not None else ""
        return f"beh {stmt.behaviour.text}({_names(stmt.objects)}){arm}{_with(stmt.options)}"
    if isinstance(stmt, a.Call):
        return f"{stmt.name.text}({_names(stmt.args)}){_with(stmt.options)}"
    return None


def _header(node: object) -> str:
    if isinstance(node, a.Task):
        return f"task {node.name.text} {{"
    if isinstance(node, a.Define):
        return f"define {node.name.text}({_names(node.params)}) {{"
    if isinstance(node, a.Route):
        return f"route {node.name.text} {{"
    return f"{type(node).__name__.lower()} {{"


class _Layout:
    def __init__(self, source: str) -> None:
        self.source = source
        self.source_lines = source.split("\n")
        self.lines: list[_Line] = []
        self.comments: list[tuple[int, str, bool]] = []
        self.closers: dict[int, int] = {}
        self.openers: list[int] = []
        self._tokens()

    def _tokens(self) -> None:
        stack: list[int] = []
        last_code_line = 0
        for token in lex_all(self.source):
            if token.type == "WS":
                continue
            line = token.line or 0
            if token.type == "COMMENT":
                self.comments.append((line, str(token).rstrip(), last_code_line == line))
                continue
            last_code_line = token.end_line or line
            if token.type == "LBRACE":
                stack.append(token.start_pos or 0)
                self.openers.append(token.start_pos or 0)
            elif token.type == "RBRACE" and stack:
                self.closers[stack.pop()] = line

    def _close_line(self, node: a.Task | a.Define | a.Stmt) -> int:
        span = node.span
        i = bisect.bisect_left(self.openers, span.start)
        return self.closers.get(self.openers[i], span.end_line) if i < len(self.openers) else span.end_line

    def item(self, node: a.Task | a.Define | a.Name) -> None:
        if isinstance(node, a.Name):
            self.lines.append(_Line(0, f'scene "{node.text}"', node.span.line, item=True))
            return
        self.lines.append(_Line(0, _header(node), node.span.line, item=True))
        self._walk([(c, 1, False) for c in reversed(node.body)])
        self.lines.append(_Line(0, "}", self._close_line(node), closing=True))

    def _walk(self, work: list[tuple[object, int, bool]]) -> None:
        while work:
            node, depth, closing = work.pop()
            if closing:
                assert isinstance(node, _Line)
                self.lines.append(node)
                continue
            stmt = cast(a.Stmt, node)
            text = _simple(stmt)
            span = stmt.span
            if text is not None:
                self.lines.append(_Line(depth, text, span.line))
                continue
            self.lines.append(_Line(depth, _header(stmt), span.line))
            close = _Line(depth, "}" + _with(getattr(stmt, "options", ())), self._close_line(stmt), closing=True)
            work.append((close, depth, True))
            work.extend((c, depth + 1, False) for c in reversed(a.children(stmt)))

    def _blank_before(self, line: int) -> bool:
        return 2 <= line <= len(self.source_lines) and not self.source_lines[line - 2].strip()

    def render(self) -> str:
        origins = [ln.origin for ln in self.lines]
        tail: list[tuple[int, str]] = []
        for line, text, trailing in self.comments:
            if trailing and self.lines:
                i = max(bisect.bisect_right(origins, line) - 1, 0)
                if not self.lines[i].trailing:
                    self.lines[i].trailing.append(text)
                    continue
                # another comment inside a statement written over several lines: on its own line after the
                # statement, as a comment before the next line (line 0: never a blank line before it)
                i, line = i + 1, 0
            else:
                i = bisect.bisect_right(origins, line)
            (self.lines[i].leading if i < len(self.lines) else tail).append((line, text))
        out: list[str] = []
        previous = ""
        for ln in self.lines:
            indent = ln.indent + 1 if ln.closing else ln.indent
            entries = [(o, indent, t, False) for o, t in ln.leading]
            entries.append((ln.origin, ln.indent, ln.text, True))
            for n, (origin, level, text, code) in enumerate(entries):
                first_of_item = n == 0 and ln.item
                kept_blank = not previous.endswith("{") and self._blank_before(origin) and not (code and ln.closing)
                if out and (first_of_item or kept_blank):
                    out.append("")
                suffix = "".join(f"  {c}" for c in ln.trailing) if code else ""
                out.append(_INDENT * level + text + suffix)
                previous = text if code else previous
        for n, (origin, text) in enumerate(tail):
            if out and (n == 0 or self._blank_before(origin)):
                out.append("")
            out.append(text)
        return "\n".join(out).rstrip() + "\n" if out else ""


def _layout(source: str, path: Path | str) -> _Layout:
    try:
        program = parse(source, path)
    except InputError as exc:
        raise InputError(f"cannot format: {exc}", diagnostics=exc.diagnostics) from None
    layout = _Layout(source)
    items: list[a.Task | a.Define | a.Name] = [*program.scenes, *program.tasks, *program.defines]
    for node in sorted(items, key=lambda n: n.span.start):
        layout.item(node)
    return layout


def format_program(source: str, path: Path | str = "<string>") -> str:
    """``source`` in the canonical layout; raises :class:`InputError` if it has syntax errors."""
    return _layout(source, path).render()


@dataclass(frozen=True)
class FormatResult:
    """One file through the formatter (what ``arms-bt fmt`` does with it).

    ``formatted`` is ``None`` when the file cannot be formatted; then
    ``diagnostics`` says why (syntax errors, located in ``source``).
    ``data`` is what the file should hold: the formatted text with the
    file's own line ending (``\\r\\n`` if its first line ended so) and its
    byte-order mark, if it had one.
    """

    path: Path | str
    original: bytes
    source: str
    formatted: str | None
    diagnostics: tuple[Diagnostic, ...] = ()
    data: bytes = b""
    stable: bool = True
    """Whether formatting the result again changes nothing (always, unless the formatter has a bug)."""

    @property
    def changed(self) -> bool:
        return self.formatted is not None and self.data != self.original


def _comments(layout: _Layout) -> list[str]:
    return sorted(text for _, text, _ in layout.comments)


def format_bytes(data: bytes, path: Path | str = "<string>") -> FormatResult:
    """Format the raw bytes of a task file; never raises for bad input.

    As a guard against a formatter bug destroying a file, the result is
    parsed again and must have the same statements, names and options, and
    the same comments, as the source: otherwise :class:`InternalError`.
    """
    source, bad = decode_source(data, path)
    if bad is not None:
        return FormatResult(path, data, source, None, (bad,))
    try:
        layout = _layout(source, path)
    except InputError as exc:
        return FormatResult(path, data, source, None, exc.diagnostics)
    formatted = layout.render()
    try:
        again = _layout(formatted, path)
    except InputError as exc:
        raise InternalError(f"formatting {path} gave text that does not parse: {exc}") from None
    if [ln.text for ln in again.lines] != [ln.text for ln in layout.lines] or _comments(again) != _comments(layout):
        raise InternalError(f"formatting {path} would change its meaning or lose a comment; the file is left as it is")
    text = formatted
    first_end = source.find("\n")
    if first_end > 0 and source[first_end - 1] == "\r":
        text = text.replace("\n", "\r\n")
    bom = b"\xef\xbb\xbf" if data.startswith(b"\xef\xbb\xbf") else b""
    return FormatResult(path, data, source, formatted, (), bom + text.encode("utf-8"), again.render() == formatted)
