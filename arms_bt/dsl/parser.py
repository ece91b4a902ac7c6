"""Parsing ``.task`` source into a :class:`~arms_bt.dsl.ast.Program`, with located syntax errors.

The grammar is ``task.lark`` (LALR(1), lark's contextual lexer). A file
without syntax errors goes through lark's own parse loop with the AST
builder as its inline transformer (no tree is built). A file with errors is
parsed again by lark's interactive parser, so that after a syntax
error it can repair the token stream (insert, delete or replace one token,
whichever lets most of the following tokens through) and go on: every
syntax error of a file is reported, in source order, and the rest of the
file still yields a syntax tree for the checker. Both the parse and the
transformation to dataclasses are iterative, so depth never overflows the
Python stack.

lark's analysis of the grammar (about 50 ms) is done once per grammar, lark
and Python version and kept in the cache folder (``$ARMS_BT_CACHE``, else
``$XDG_CACHE_HOME/arms_bt``, else ``~/.cache/arms_bt``) through lark's own
``cache`` option; a process that cannot write there builds the parser itself.
"""

from __future__ import annotations

import contextlib
import functools
import gc
import hashlib
import os
import sys
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import lark
from lark import Lark, Token, Transformer_NonRecursive, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken
from lark.lexer import LexerThread
from lark.parsers.lalr_interactive_parser import InteractiveParser

from arms_bt import settings
from arms_bt.dsl import ast as a
from arms_bt.dsl import syntax
from arms_bt.dsl.braces import BraceScan, scan_braces
from arms_bt.dsl.diagnostics import Diagnostic, LineIndex, sort_diagnostics
from arms_bt.errors import InputError

__all__ = ["ParseResult", "get_parser", "lex_all", "parse", "parse_source"]

_LOOKAHEAD = 6
_QUIET_AFTER_ERROR = 3
_MAX_SYNTAX_ERRORS = 100
_MAX_RECOVERIES = 200  # repairs tried, reported or quiet: bounds the cost of a file of garbage (issue 11)


_GRAMMAR = Path(__file__).with_name("task.lark")
_OPTIONS: dict[str, Any] = {
    "parser": "lalr", "lexer": "contextual", "propagate_positions": False, "maybe_placeholders": True,
    "cache_grammar": True,  # the grammar itself too (hypothesis's from_lark in the tests reads it)
}


def parser_cache_file() -> Path:
    """Where lark's analysis of task.lark is kept: named by the grammar, lark's version and Python's."""
    tag = hashlib.sha256(_GRAMMAR.read_bytes() + f"{lark.__version__} {sys.version_info[:2]} {sorted(_OPTIONS.items())}".encode())
    return settings.cache_dir() / f"task-lark-{tag.hexdigest()[:16]}.cache"


@functools.lru_cache(maxsize=1)
def get_parser() -> Lark:
    """The one parser for ``task.lark``, building lark trees (the recovering parse, tests' generators)."""
    return _load()


@functools.lru_cache(maxsize=1)
def _ast_parser() -> Lark:
    """The same grammar with :class:`_ToAst` as lark's inline transformer: a clean file straight to the AST."""
    return _load(_ToAst())


def _load(transformer: Any = None) -> Lark:
    """``task.lark``'s parser: loaded from the cache file, or built and then written there.

    lark checks the file's hash of the grammar and options itself (and builds afresh when they differ);
    a new file is written under a name of this process and renamed, so that parallel processes never
    read half of one.
    """
    path = parser_cache_file()
    if path.is_file():
        return Lark.open(str(_GRAMMAR), cache=str(path), transformer=transformer, **_OPTIONS)
    tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        parser = Lark.open(str(_GRAMMAR), cache=str(tmp), transformer=transformer, **_OPTIONS)
        os.replace(tmp, path)
        return parser
    except OSError:  # a read-only or missing cache folder: no cache
        options = {k: v for k, v in _OPTIONS.items() if k != "cache_grammar"}
        return Lark.open(str(_GRAMMAR), transformer=transformer, **options)


@functools.lru_cache(maxsize=1)
def _full_lexer() -> Any:
    return get_parser()._build_lexer(dont_ignore=True)


def lex_all(source: str) -> Iterator[Token]:
    """Every token of ``source``, whitespace and comments included (``Lark.lex(dont_ignore=True)``, but with
    the lexer built once rather than on every call). Raises lark's ``UnexpectedCharacters`` on a bad character."""
    return LexerThread.from_text(_full_lexer(), source).lex(None)  # type: ignore[no-any-return]


def _span(item: Any) -> a.Span:
    """The span of a token."""
    return a.Span(item.line, item.column, item.end_line, item.end_column, item.start_pos, item.end_pos)


def _name(token: Token) -> a.Name:
    return a.Name(str(token), _span(token))


def _maybe_name(token: Token | None) -> a.Name | None:
    return None if token is None else _name(token)


def _split_number(raw: str) -> tuple[int | float, str | None]:
    end = 0
    while end < len(raw) and (raw[end].isdigit() or raw[end] in "+-."):
        end += 1
    number, unit = raw[:end], raw[end:] or None
    if "." in number:
        return float(number), unit  # inf when it has hundreds of digits: the checker's maximum catches it
    digits = number.lstrip("+-")
    if len(digits) > _MAX_DIGITS:  # int() refuses over 4,300 digits; any such number is past every maximum
        return (-1 if number.startswith("-") else 1) * 10**_MAX_DIGITS, unit
    return int(number), unit


_MAX_DIGITS = 4000


class _Block(NamedTuple):
    """A ``{ ... }`` block: its statements and its braces (for the span of the statement that holds it)."""

    stmts: tuple[a.Stmt, ...]
    close: Token


def _end(item: Any) -> tuple[int, int, int] | None:
    """Where a child of a rule ends (line, column, offset); ``None`` for an absent or empty one."""
    if item is None or item == ():
        return None
    if isinstance(item, Token):
        return item.end_line, item.end_column, item.end_pos  # type: ignore[return-value]  # always set by the lexer
    if isinstance(item, _Block):
        return _end(item.close)
    if isinstance(item, tuple):
        return _end(item[-1])
    span = item.span
    return span.end_line, span.end_column, span.end


def _cover(children: list[Any]) -> a.Span:
    """The span of a rule kept whole (``!`` in task.lark): from its first token, a keyword or a name, to the end of
    its last child present. Computed here rather than by lark's ``propagate_positions``, which was a quarter of a
    long file's parse."""
    first = children[0]
    end = next(e for e in map(_end, reversed(children)) if e is not None)
    return a.Span(first.line, first.column, end[0], end[1], first.start_pos, end[2])


class _ToAst(Transformer_NonRecursive):  # type: ignore[type-arg]
    """Parse tree to AST dataclasses, bottom-up and without recursion; also lark's inline transformer of a clean
    parse (:func:`_parse_clean`), which builds no tree at all.

    Each method takes a rule's children, as lark's inline transformer passes them (the rules marked ``!`` with their
    keywords and brackets). Tokens are not visited: the rules that hold them convert them.
    """

    __visit_tokens__ = False

    def _call_userfunc(self, tree: Tree[Token], new_children: list[Any] | None = None) -> Any:
        children = new_children if new_children is not None else tree.children
        f = getattr(self, tree.data, None)
        if f is None:
            return self.__default__(tree.data, children, tree.meta)
        return f(children)

    def names(self, children: list[Token]) -> tuple[a.Name, ...]:
        return tuple(map(_name, children))

    def option(self, children: list[Token]) -> a.Option:
        key, token = children
        raw, span = str(token), _span(key).cover(_span(token))
        if token.type == "NUMBER" and raw:
            value, unit = _split_number(raw)
            return a.Option(_name(key), raw, value, unit, span)
        return a.Option(_name(key), raw, raw, None, span)

    def options(self, children: list[a.Option]) -> tuple[a.Option, ...]:
        return tuple(children)

    def block(self, children: list[Any]) -> _Block:
        return _Block(tuple(children[1:-1]), children[-1])

    def estimate(self, children: list[Any]) -> a.Estimate:
        return a.Estimate(_cover(children), children[1] or ())

    def beh(self, children: list[Any]) -> a.Beh:
        _, name, _, objects, _, _, arm, options = children
        return a.Beh(_name(name), objects or (), _maybe_name(arm), options or (), _cover(children))

    def seq(self, children: list[Any]) -> a.Seq:
        return a.Seq(children[1].stmts, children[2] or (), _cover(children))

    def linked(self, children: list[Any]) -> a.Linked:
        return a.Linked(children[1].stmts, children[2] or (), _cover(children))

    def choose(self, children: list[Any]) -> a.Choose:
        return a.Choose(children[1].stmts, children[2] or (), _cover(children))

    def route(self, children: list[Any]) -> a.Route:
        return a.Route(_name(children[1]), children[2].stmts, children[3] or (), _cover(children))

    def call(self, children: list[Any]) -> a.Call:
        return a.Call(_name(children[0]), children[2] or (), children[4] or (), _cover(children))

    def task(self, children: list[Any]) -> a.Task:
        return a.Task(_name(children[1]), children[2].stmts, _cover(children))

    def define(self, children: list[Any]) -> a.Define:
        return a.Define(_name(children[1]), children[3] or (), children[5].stmts, _cover(children))

    def scene(self, children: list[Token]) -> a.Name:
        token = children[0]
        return a.Name(str(token)[1:-1], _span(token))

    def start(self, children: list[Any]) -> list[Any]:
        return list(children)


@dataclass(frozen=True)
class ParseResult:
    """A parse: the program (``None`` only if nothing could be salvaged) and its syntax diagnostics.

    ``repairs`` holds the offsets where the parser inserted or dropped tokens
    to recover; the checker skips shape checks on nodes that span one.
    """

    program: a.Program | None
    diagnostics: tuple[Diagnostic, ...]
    repairs: tuple[int, ...] = ()

    @property
    def ok(self) -> bool:
        return not any(d.severity == "error" for d in self.diagnostics)


def _program(items: Iterable[Any], source: str, path: Path) -> a.Program:
    items = list(items)
    scenes = tuple(i for i in items if isinstance(i, a.Name))
    return a.Program(
        path=path, source=source, scene=scenes[0] if scenes else None,
        tasks=tuple(i for i in items if isinstance(i, a.Task)),
        defines=tuple(i for i in items if isinstance(i, a.Define)),
        scenes=scenes,
    )


class _TooMany(Exception):
    """Raised to stop parsing once enough syntax errors have been reported."""


class _Recovering:
    """One parse with error recovery (see the module docstring)."""

    def __init__(self, source: str, path: str, index: LineIndex, stray: tuple[int, ...] = ()) -> None:
        self.source, self.path, self.index = source, path, index
        self.stray = frozenset(stray)
        self.diags: list[Diagnostic] = []
        self.repairs: list[int] = []
        self.count = 0
        self.recoveries = 0
        self.last_error = -_QUIET_AFTER_ERROR - 1
        self.last_score = 0
        self.last_yielded: int | None = None
        self.eof_wants_brace = False
        self.history: list[Token] = []
        end_line, end_column = index.position(len(source))
        self.eof = Token("$END", "", len(source), end_line, end_column, end_line, end_column, len(source))

    def _token(self, type_: str, at: Token) -> Token:
        value = {"RBRACE": "}", "LBRACE": "{", "RPAR": ")", "LPAR": "(", "COMMA": ",", "EQUAL": "="}.get(type_, "")
        pos = at.start_pos or 0
        return Token(type_, value, pos, at.line, at.column, at.line, at.column, pos)

    def _report(self, diag: Diagnostic) -> None:
        window = 1 if self.last_score >= _LOOKAHEAD else _QUIET_AFTER_ERROR
        quiet = self.count - self.last_error <= window
        self.last_error = self.count
        if quiet:
            return
        if len(self.diags) >= _MAX_SYNTAX_ERRORS:
            self.diags.append(Diagnostic(
                diag.path, diag.span, "error", "E001",
                f"too many syntax errors ({_MAX_SYNTAX_ERRORS}); the rest of the file is not checked",
            ))
            raise _TooMany
        self.diags.append(diag)

    @staticmethod
    def _fork(ip: InteractiveParser) -> InteractiveParser:
        """A copy of ``ip`` that can be fed without touching ``ip``'s trees.

        lark's LALR tree builder extends the children list of a left-recursive
        repetition in place, so each tree on the value stack gets its own list.
        """
        trial: InteractiveParser = ip.copy(deepcopy_values=False)  # type: ignore[no-untyped-call]
        stack = trial.parser_state.value_stack
        stack[:] = [Tree(v.data, list(v.children), v.meta) if isinstance(v, Tree) else v for v in stack]
        return trial

    @staticmethod
    def _skip(ip: InteractiveParser, count: int) -> bool:
        """Drop the next ``count`` tokens of ``ip``'s input; ``False`` if the input ends first."""
        for _ in range(count):
            try:
                next(iter(ip.lexer_thread.lex(ip.parser_state)))  # type: ignore[no-untyped-call]
            except (StopIteration, UnexpectedInput):
                return False
        return True

    def _score(self, ip: InteractiveParser, feed: list[Token], skip: int = 0) -> int:
        trial = self._fork(ip)
        if skip and not self._skip(trial, skip):
            return -1
        try:
            for token in feed:
                trial.feed_token(token)
        except UnexpectedInput:
            return -1
        passed = 0
        try:
            for _ in trial.iter_parse():
                if passed >= _LOOKAHEAD:
                    return passed
                passed += 1
            trial.feed_token(self.eof)
            return _LOOKAHEAD
        except UnexpectedInput:
            return passed - 1

    def _terminals(self, ip: InteractiveParser) -> list[str]:
        terminals = [t for t in ip.choices() if t.isupper() and t != "$END"]  # type: ignore[no-untyped-call]
        return sorted(terminals, key=lambda t: syntax.REPAIR_ORDER.get(t, 99))

    def _candidates(self, ip: InteractiveParser, token: Token) -> Iterator[tuple[list[Token], int]]:
        """Repairs ``(tokens to feed, tokens to skip)`` in order of preference.

        Insert one token, delete this one, delete it and the next, replace it,
        insert two.
        """
        terminals = self._terminals(ip)
        yield from (([self._token(t, token), token], 0) for t in terminals)
        yield [], 0
        yield [], 1
        yield from (([self._token(t, token)], 0) for t in terminals)
        for first in terminals:
            after = self._fork(ip)
            try:
                after.feed_token(self._token(first, token))
            except UnexpectedInput:
                continue
            for t in self._terminals(after):
                yield [self._token(first, token), self._token(t, token), token], 0

    def _too_many(self, at: Token | int) -> None:
        """Stop after ``_MAX_RECOVERIES`` repairs: the rest of the file is garbage as far as a parser can tell."""
        self.recoveries += 1
        if self.recoveries <= _MAX_RECOVERIES:
            return
        pos = at if isinstance(at, int) else (at.start_pos or 0)
        self.diags.append(Diagnostic(
            self.path, self.index.span(pos, min(pos + 1, len(self.source))), "error", "E001",
            f"too many syntax errors (parsing gave up after {_MAX_RECOVERIES} repairs); the rest of the file is not checked",
        ))
        raise _TooMany

    def _recover_token(self, ip: InteractiveParser, error: UnexpectedToken) -> None:
        token = error.token
        self._too_many(token)
        if token.start_pos != self.last_yielded:
            self.count += 1
            self.history = [*self.history[-7:], token]
        self.repairs.append(token.start_pos or 0)
        if token.start_pos in self.stray:
            self.count -= 1
            return
        self._report(syntax.describe_error(self, ip, token, error.expected))
        best: list[Token] = []
        best_score, best_skip = -1, 0
        for feed, skip in self._candidates(ip, token):
            score = self._score(ip, feed, skip)
            if score > best_score:
                best, best_score, best_skip = feed, score, skip
                if score >= _LOOKAHEAD:
                    break
        self.last_score = best_score
        if best_skip:
            self._skip(ip, best_skip)
        for t in best:
            ip.feed_token(t)

    def _recover_eof(self, ip: InteractiveParser, error: UnexpectedToken) -> Any:
        self.eof_wants_brace = "RBRACE" in syntax.acceptable(ip, error.expected)
        self._report(syntax.describe_error(self, ip, self.eof, error.expected))
        self.repairs.append(len(self.source))
        for _ in range(100_000):
            probe = self._fork(ip)
            try:
                return probe.feed_token(self.eof)
            except UnexpectedInput:
                pass
            choices = ip.choices()  # type: ignore[no-untyped-call]
            for t in sorted(choices, key=lambda t: syntax.EOF_ORDER.get(t, 99)):
                if not t.isupper() or t == "$END":
                    continue
                try:
                    self._fork(ip).feed_token(self._token(t, self.eof))
                except UnexpectedInput:
                    continue
                ip.feed_token(self._token(t, self.eof))
                break
            else:
                break
        return None

    def _recover_chars(self, ip: InteractiveParser, error: UnexpectedCharacters) -> None:
        pos = error.pos_in_stream or 0
        self._too_many(pos)
        last = self.diags[-1] if self.diags else None
        merge = last is not None and last.code == "E001" and last.span.end == pos
        if last is not None and merge and last.message.startswith("unexpected character"):
            self.diags[-1] = syntax.bad_characters(self, last.span.start, pos + 1)
        else:
            self._report(syntax.bad_characters(self, pos, pos + 1))
            self.last_score = _LOOKAHEAD
        self.repairs.append(pos)
        state = ip.lexer_thread.state
        assert state is not None
        state.line_ctr.feed(self.source[pos])

    def run(self) -> Any:
        ip = get_parser().parse_interactive(self.source)
        try:
            return self._run(ip)
        except _TooMany:
            return self._salvage(ip)

    def _run(self, ip: InteractiveParser) -> Any:
        while True:
            try:
                for token in ip.iter_parse():
                    self.count += 1
                    self.last_yielded = token.start_pos
                    self.history = [*self.history[-7:], token]
                return ip.feed_token(self.eof)
            except UnexpectedToken as error:
                if error.token.type == "$END":
                    return self._recover_eof(ip, error) or self._salvage(ip)
                self._recover_token(ip, error)
            except UnexpectedCharacters as error:
                self._recover_chars(ip, error)

    def _salvage(self, ip: InteractiveParser) -> Tree[Token]:
        items: list[Any] = []
        queue = list(ip.parser_state.value_stack)
        while queue:
            item = queue.pop(0)
            if isinstance(item, Tree) and item.data in ("scene", "task", "define"):
                items.append(item)
            elif isinstance(item, Tree) and str(item.data).startswith("__"):
                queue[:0] = item.children
        return Tree("start", items)


def parse_source(source: str, path: Path | str = "<string>") -> ParseResult:
    """Parse ``source``; never raises for bad input (the diagnostics say what is wrong)."""
    path = Path(path)
    shown = str(path)
    index = LineIndex(source)
    braces: BraceScan = scan_braces(source, shown, index)
    recovering = _Recovering(source, shown, index, braces.stray)
    with _no_cyclic_gc():
        items = _parse_clean(source) if not braces.diagnostics else None
        if items is None:
            tree = recovering.run()
            items = _ToAst().transform(tree) if tree is not None else []
    end = len(source) if recovering.eof_wants_brace else -1
    errors = [d for d in recovering.diags if not _explained(d, braces, end)]
    diags = sort_diagnostics([*braces.diagnostics, *errors])
    return ParseResult(_program(items, source, path), diags, tuple(recovering.repairs))


def _parse_clean(source: str) -> list[Any] | None:
    """The top-level items of a file without syntax errors, by lark's own parse loop and inline transformer (3x
    faster than feeding the interactive parser token by token and transforming its tree, which only recovery
    needs); ``None`` at the first error, for the recovering parse."""
    try:
        items: list[Any] = _ast_parser().parse(source)  # type: ignore[assignment]  # the transformer's start()
        return items
    except UnexpectedInput:
        return None


@contextlib.contextmanager
def _no_cyclic_gc() -> Iterator[None]:
    """Python's cycle collector off while the parse builds its (acyclic) trees: its full passes over the growing heap
    made a long file's parse grow faster than its length (10,000 lines: 1.7 s with it, 1.0 s without)."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def _explained(d: Diagnostic, braces: BraceScan, end: int) -> bool:
    """Whether a syntax error only restates a brace diagnostic."""
    if braces.unclosed and d.span.start == end:
        return True
    return d.span.start in braces.stray


def parse(source: str, path: Path | str = "<string>") -> a.Program:
    """Parse ``source``, raising :class:`InputError` (with the diagnostics) on any syntax error."""
    result = parse_source(source, path)
    errors = [d for d in result.diagnostics if d.severity == "error"]
    if errors or result.program is None:
        first = errors[0] if errors else None
        where = f"{first.path}:{first.span.line}:{first.span.column}: " if first else ""
        raise InputError(f"{where}{first.message if first else 'cannot parse'}", diagnostics=errors)
    return result.program

