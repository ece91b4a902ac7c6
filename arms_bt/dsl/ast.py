"""The syntax tree of a ``.task`` file: frozen dataclasses that keep their spans.

Every node carries a :class:`Span`: 1-based line and column counted in
characters, the end exclusive, plus the character offsets into the source.
Nodes may nest deeply (the checker reports nesting beyond the documented
limit); code that walks arbitrary trees should use :func:`walk`, which is
iterative, rather than recursion, repr or equality on whole trees.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

__all__ = [
    "DURATION_UNITS",
    "KEYWORDS",
    "LENGTH_UNITS",
    "Beh",
    "Block",
    "Call",
    "Choose",
    "Define",
    "Estimate",
    "Expanded",
    "Linked",
    "Name",
    "Option",
    "Program",
    "Route",
    "Seq",
    "Span",
    "Stmt",
    "Task",
    "children",
    "walk",
]

KEYWORDS: frozenset[str] = frozenset(
    ["scene", "task", "define", "estimate", "beh", "arm", "seq", "linked", "choose", "route", "with"]
)

DURATION_UNITS: dict[str, float] = {"s": 1.0, "ms": 1e-3}
"""Duration units and their size in seconds."""

LENGTH_UNITS: dict[str, float] = {"m": 1.0, "cm": 1e-2, "mm": 1e-3}
"""Length units and their size in metres."""


@dataclass(frozen=True)
class Span:
    """Where a node lies in its source: 1-based, in characters, end exclusive."""

    line: int
    column: int
    end_line: int
    end_column: int
    start: int
    end: int

    def cover(self, other: Span) -> Span:
        """The smallest span holding both ``self`` and ``other``."""
        first = self if self.start <= other.start else other
        last = self if self.end >= other.end else other
        return Span(first.line, first.column, last.end_line, last.end_column, first.start, last.end)


@dataclass(frozen=True)
class Name:
    """An identifier as written (``text`` is empty for one the parser had to invent)."""

    text: str
    span: Span


@dataclass(frozen=True)
class Option:
    """``KEY=VALUE`` in a ``with`` clause.

    ``value`` is an ``int`` or ``float`` for a number (with or without a
    unit), a ``str`` for an identifier; ``unit`` is the suffix of a number
    (``"ms"`` in ``500ms``) or ``None``.
    """

    key: Name
    raw: str
    value: int | float | str
    unit: str | None
    span: Span

    @property
    def normalized(self) -> int | float | str | bool:
        """The value in base units: durations in seconds [s], lengths in metres [m].

        ``true``/``false`` become booleans; other values are returned as written.
        """
        if isinstance(self.value, str):
            return {"true": True, "false": False}.get(self.value, self.value)
        if self.unit in DURATION_UNITS:
            return self.value * DURATION_UNITS[self.unit]
        if self.unit in LENGTH_UNITS:
            return self.value * LENGTH_UNITS[self.unit]
        return self.value


@dataclass(frozen=True)
class Estimate:
    """``estimate``: ESTIMATE WORLD STATE."""

    span: Span
    options: tuple[Option, ...] = ()


@dataclass(frozen=True)
class Beh:
    """``beh BEHAVIOUR(PRIMARY[, SECONDARY]) [arm ARM] [with ...]``: EXECUTE BEH SEQ."""

    behaviour: Name
    objects: tuple[Name, ...]
    arm: Name | None
    options: tuple[Option, ...]
    span: Span


@dataclass(frozen=True)
class Seq:
    """``seq { ... }``: members in order, each a commitment point."""

    body: tuple[Stmt, ...]
    options: tuple[Option, ...]
    span: Span


@dataclass(frozen=True)
class Linked:
    """``linked { ... }``: EXECUTE LINKED SEQ, members searched jointly."""

    body: tuple[Stmt, ...]
    options: tuple[Option, ...]
    span: Span


@dataclass(frozen=True)
class Route:
    """``route NAME { ... }``: a named sequence, an alternative of a ``choose``."""

    name: Name
    body: tuple[Stmt, ...]
    options: tuple[Option, ...]
    span: Span


@dataclass(frozen=True)
class Choose:
    """``choose { ... }``: alternatives, most preferred first."""

    alternatives: tuple[Stmt, ...]
    options: tuple[Option, ...]
    span: Span


@dataclass(frozen=True)
class Call:
    """``NAME(ARG, ...)``: a call of a ``define``."""

    name: Name
    args: tuple[Name, ...]
    options: tuple[Option, ...]
    span: Span


@dataclass(frozen=True)
class Expanded:
    """A call after expansion: the define's body with the arguments substituted.

    ``label`` is the call as written, after substitution (``take(block, right)``).
    """

    label: str
    body: tuple[Stmt, ...]
    options: tuple[Option, ...]
    span: Span


Stmt = Estimate | Beh | Seq | Linked | Choose | Route | Call | Expanded
Block = Seq | Linked | Choose | Route | Expanded


@dataclass(frozen=True)
class Task:
    """``task NAME { ... }``: a runnable task; its body is an implicit ``seq``."""

    name: Name
    body: tuple[Stmt, ...]
    span: Span


@dataclass(frozen=True)
class Define:
    """``define NAME(PARAM, ...) { ... }``: a compound task called by name."""

    name: Name
    params: tuple[Name, ...]
    body: tuple[Stmt, ...]
    span: Span


@dataclass(frozen=True)
class Program:
    """A whole file. ``scene`` is the first ``scene`` line's string, without quotes."""

    path: Path
    source: str
    scene: Name | None
    tasks: tuple[Task, ...]
    defines: tuple[Define, ...]
    scenes: tuple[Name, ...] = field(default=(), repr=False)
    """Every ``scene`` line, in order (the checker reports more than one)."""

    def task(self, name: str) -> Task | None:
        return next((t for t in self.tasks if t.name.text == name), None)

    def define(self, name: str) -> Define | None:
        return next((d for d in self.defines if d.name.text == name), None)


def children(node: object) -> tuple[Stmt, ...]:
    """The statements directly inside ``node`` (a task, define or statement)."""
    if isinstance(node, Choose):
        return node.alternatives
    body = getattr(node, "body", ())
    return body if isinstance(body, tuple) else ()


def walk(node: object) -> Iterator[tuple[Stmt, int]]:
    """Every statement under ``node`` in source order with its depth (1 = directly inside).

    Iterative, so it works on trees of any depth.
    """
    stack: list[tuple[Stmt, int]] = [(c, 1) for c in reversed(children(node))]
    while stack:
        stmt, depth = stack.pop()
        yield stmt, depth
        stack.extend((c, depth + 1) for c in reversed(children(stmt)))
