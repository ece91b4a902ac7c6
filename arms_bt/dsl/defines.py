"""What the checker needs to know about the defines of a program, computed without recursion.

The call graph, the calls that recurse (directly or through other defines),
the role of each parameter (it stands for an object, an arm, or is passed on
unused), the number of levels each define adds when it is expanded and the
number of nodes it expands to (counted bottom-up, never by expanding).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal

from arms_bt.dsl.ast import Beh, Call, Define, Span, Task, walk
from arms_bt.manipulation import behaviours

__all__ = ["MAX_EXPANDED_NODES", "Conflict", "DefineInfo", "Role", "analyse_defines", "calls_in", "expanded_size",
           "largest_chain"]

Role = Literal["object", "arm"]

MAX_EXPANDED_NODES = 100_000
"""The most statements a task may have once every call is expanded (error E044 beyond)."""

_SIZE_CAP = 10**18  # sizes saturate here: a hostile file may double forty or four thousand times


@dataclass(frozen=True)
class Conflict:
    """A parameter used as an object at ``first`` and as an arm at ``second`` (or the other way)."""

    define: str
    param: str
    first: Span
    first_role: Role
    second: Span


@dataclass
class DefineInfo:
    roles: dict[str, dict[str, tuple[Role, Span]]] = field(default_factory=dict)
    """For each define, each parameter's role and where it was first used so."""
    recursive: dict[int, list[str]] = field(default_factory=dict)
    """For each recursive call (by ``id``), the cycle of define names it closes."""
    heights: dict[str, int] = field(default_factory=dict)
    """Levels of nesting that expanding each define adds (its body counts as one)."""
    conflicts: list[Conflict] = field(default_factory=list)
    sizes: dict[str, int] = field(default_factory=dict)
    """Statements each define's body expands to (a call inside counts as one, plus its define's size);
    saturates at 10**18."""
    uses: dict[str, dict[str, list[tuple[str, str]]]] = field(default_factory=dict)
    """For each define, each parameter's (role, behaviour) of every ``beh`` it reaches, here or through the
    defines it calls (recursive calls left out), without repeats."""


def calls_in(owner: Task | Define) -> list[tuple[Call, int]]:
    """Every call under ``owner`` with its depth."""
    return [(s, d) for s, d in walk(owner) if isinstance(s, Call)]


def _reach(graph: Mapping[str, set[str]], start: str) -> dict[str, str | None]:
    """Breadth-first parents of every define reachable from ``start`` (itself excluded unless on a cycle)."""
    parents: dict[str, str | None] = {}
    queue = deque([start])
    while queue:
        node = queue.popleft()
        for nxt in sorted(graph.get(node, ())):
            if nxt not in parents:
                parents[nxt] = node
                queue.append(nxt)
    return parents


def _path(parents: Mapping[str, str | None], start: str, goal: str) -> list[str]:
    path = [goal]
    while path[-1] != start:
        parent = parents.get(path[-1])
        if parent is None:
            break
        path.append(parent)
    return list(reversed(path))


def _direct_uses(define: Define, params: set[str]) -> list[tuple[str, Role, Span]]:
    uses: list[tuple[str, Role, Span]] = []
    for stmt, _ in walk(define):
        if not isinstance(stmt, Beh):
            continue
        uses += [(o.text, "object", o.span) for o in stmt.objects if o.text in params]
        if stmt.arm is not None and stmt.arm.text in params:
            uses.append((stmt.arm.text, "arm", stmt.arm.span))
        spec = behaviours.REGISTRY.get(stmt.behaviour.text)
        for option in stmt.options:
            own = spec.option(option.key.text) if spec else None
            if own is not None and own.kind == "arm" and option.value in params:
                uses.append((str(option.value), "arm", option.span))
    return sorted(uses, key=lambda u: u[2].start)


def analyse_defines(defines: Mapping[str, Define]) -> DefineInfo:
    """Recursion, parameter roles and expansion heights of ``defines`` (the first of each name)."""
    info = DefineInfo()
    calls = {name: calls_in(d) for name, d in defines.items()}
    graph = {name: {c.name.text for c, _ in cs if c.name.text in defines} for name, cs in calls.items()}
    reach = {name: _reach(graph, name) for name in defines}
    for name, cs in calls.items():
        for call, _ in cs:
            callee = call.name.text
            if callee == name:
                info.recursive[id(call)] = [name, name]
            elif callee in defines and name in reach[callee]:
                info.recursive[id(call)] = [name, *_path(reach[callee], callee, name)]

    for name, d in defines.items():
        params = {p.text for p in d.params}
        roles: dict[str, tuple[Role, Span]] = {}
        for used, role, span in _direct_uses(d, params):
            _use(info, name, roles, used, role, span)
        info.roles[name] = roles
    for _ in range(len(defines) + 1):
        changed = False
        for name, d in defines.items():
            params = {p.text for p in d.params}
            for call, _ in calls[name]:
                target = defines.get(call.name.text)
                if target is None or id(call) in info.recursive:
                    continue
                for arg, formal in zip(call.args, target.params, strict=False):
                    wanted = info.roles[target.name.text].get(formal.text)
                    if arg.text in params and wanted is not None:
                        changed |= _use(info, name, info.roles[name], arg.text, wanted[0], arg.span)
        if not changed:
            break

    order = _callees_first(graph, info, calls)
    for name in order:
        height = 1
        for stmt, depth in walk(defines[name]):
            extra = 0
            if isinstance(stmt, Call) and id(stmt) not in info.recursive:
                extra = info.heights.get(stmt.name.text, 0)
            height = max(height, depth + extra)
        info.heights[name] = height
    for name in order:
        info.sizes[name] = expanded_size(defines[name], info)
        info.uses[name] = _reached_uses(defines[name], info, defines)
    return info


def expanded_size(owner: Task | Define, info: DefineInfo) -> int:
    """Statements under ``owner`` once every call is expanded (recursive and unknown calls count as one)."""
    total = 0
    for stmt, _ in walk(owner):
        total += 1
        if isinstance(stmt, Call) and id(stmt) not in info.recursive:
            total += info.sizes.get(stmt.name.text, 0)
    return min(total, _SIZE_CAP)


def largest_chain(call: Call, info: DefineInfo, defines: Mapping[str, Define]) -> list[str]:
    """The defines from ``call``'s inwards, each time into the call that expands to the most (for messages)."""
    chain = [call.name.text]
    while len(chain) <= len(defines):
        define = defines.get(chain[-1])
        calls = [c for c, _ in calls_in(define)] if define is not None else []
        calls = [c for c in calls if id(c) not in info.recursive and c.name.text in info.sizes]
        if not calls:
            break
        chain.append(max(calls, key=lambda c: info.sizes[c.name.text]).name.text)
    return chain


def _reached_uses(
    define: Define, info: DefineInfo, defines: Mapping[str, Define]
) -> dict[str, list[tuple[str, str]]]:
    out: dict[str, dict[tuple[str, str], None]] = {p.text: {} for p in define.params}
    for stmt, _ in walk(define):
        if isinstance(stmt, Beh):
            spec = behaviours.REGISTRY.get(stmt.behaviour.text)
            for obj, role in zip(stmt.objects, spec.roles if spec else (), strict=False):
                if obj.text in out:
                    out[obj.text][(role, stmt.behaviour.text)] = None
        elif isinstance(stmt, Call) and id(stmt) not in info.recursive and stmt.name.text in info.uses:
            inner = defines[stmt.name.text]
            inner_uses = info.uses[stmt.name.text]
            for arg, formal in zip(stmt.args, inner.params, strict=False):
                if arg.text in out:
                    out[arg.text].update(dict.fromkeys(inner_uses.get(formal.text, [])))
    return {p: list(u) for p, u in out.items()}


def _use(
    info: DefineInfo, define: str, roles: dict[str, tuple[Role, Span]], param: str, role: Role, span: Span
) -> bool:
    known = roles.get(param)
    if known is None:
        roles[param] = (role, span)
        return True
    if known[0] != role and not any(c.define == define and c.param == param for c in info.conflicts):
        info.conflicts.append(Conflict(define, param, known[1], known[0], span))
    return False


def _callees_first(
    graph: Mapping[str, set[str]], info: DefineInfo, calls: Mapping[str, list[tuple[Call, int]]]
) -> list[str]:
    """Defines ordered so that each comes after every define it calls (recursive calls ignored)."""
    edges = {
        name: {c.name.text for c, _ in cs if c.name.text in graph and id(c) not in info.recursive}
        for name, cs in calls.items()
    }
    waiting = {name: len(callees) for name, callees in edges.items()}
    callers: dict[str, list[str]] = {name: [] for name in edges}
    for name, callees in edges.items():
        for callee in callees:
            callers[callee].append(name)
    ready = deque(sorted(n for n, count in waiting.items() if count == 0))
    order: list[str] = []
    while ready:
        node = ready.popleft()
        order.append(node)
        for caller in callers[node]:
            waiting[caller] -= 1
            if waiting[caller] == 0:
                ready.append(caller)
    return order + sorted(set(edges) - set(order))
