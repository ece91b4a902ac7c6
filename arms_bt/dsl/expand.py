"""Expansion of calls: a task with every call replaced by the called define's body.

Run it on a program that :func:`~arms_bt.dsl.checker.check_program` passed;
it still refuses recursion and over-deep nesting by raising, never by
overflowing the stack.
"""

from __future__ import annotations

from collections.abc import Mapping

from arms_bt.dsl import ast as a
from arms_bt.dsl.braces import MAX_DEPTH
from arms_bt.dsl.defines import MAX_EXPANDED_NODES, analyse_defines, expanded_size
from arms_bt.errors import InputError, InternalError

__all__ = ["effective_options", "expand_task", "task_names"]

_Env = Mapping[str, a.Name]


def task_names(program: a.Program) -> tuple[str, ...]:
    return tuple(t.name.text for t in program.tasks)


def expand_task(program: a.Program, task_name: str) -> a.Task:
    """The task ``task_name`` of ``program`` with every :class:`Call` replaced by an :class:`Expanded`.

    Parameters are replaced by the arguments' :class:`Name` values, which keep
    the spans where the arguments were written. Raises :class:`InputError`
    for an unknown task or define, :class:`InternalError` on recursion or
    nesting deeper than :data:`MAX_DEPTH` (which the checker rejects first), and :class:`InputError`,
    before expanding anything, for a task that would grow past :data:`MAX_EXPANDED_NODES` statements
    (the checker's E044).
    """
    task = program.task(task_name)
    if task is None:
        known = ", ".join(task_names(program)) or "none"
        raise InputError(f"{program.path}: no task `{task_name}`; the tasks are: {known}")
    defines: dict[str, a.Define] = {}
    for d in program.defines:
        defines.setdefault(d.name.text, d)
    owners: list[a.Task | a.Define] = [task, *defines.values()]
    for owner in owners:
        deepest = max((depth for _, depth in a.walk(owner)), default=0)
        if deepest > MAX_DEPTH:
            raise InternalError(f"{owner.name.text} nests {deepest} levels; the checker should have refused it")
    size = expanded_size(task, analyse_defines(defines))
    if size > MAX_EXPANDED_NODES:
        raise InputError(f"{program.path}: task `{task_name}` would expand to {size:,} statements; "
                         f"the limit is {MAX_EXPANDED_NODES:,} (see `arms-bt check`, E044)")
    body = _Expander(program, defines).body(task.body, {}, (), 1)
    return a.Task(task.name, body, task.span)


def effective_options(*levels: tuple[a.Option, ...]) -> dict[str, a.Option]:
    """The options in force at a node, given the ``with`` clauses from the outermost block inwards.

    A nearer clause overrides an outer one, key by key.
    """
    merged: dict[str, a.Option] = {}
    for options in levels:
        for option in options:
            merged[option.key.text] = option
    return merged


class _Expander:
    def __init__(self, program: a.Program, defines: Mapping[str, a.Define]) -> None:
        self.program = program
        self.defines = defines

    def body(self, stmts: tuple[a.Stmt, ...], env: _Env, stack: tuple[str, ...], depth: int) -> tuple[a.Stmt, ...]:
        if depth > MAX_DEPTH:
            raise InternalError(f"expansion of {' -> '.join(stack)} nests deeper than {MAX_DEPTH} levels")
        return tuple(self.stmt(s, env, stack, depth) for s in stmts)

    def stmt(self, stmt: a.Stmt, env: _Env, stack: tuple[str, ...], depth: int) -> a.Stmt:
        if isinstance(stmt, a.Beh):
            arm = env.get(stmt.arm.text, stmt.arm) if stmt.arm is not None else None
            objects = tuple(env.get(o.text, o) for o in stmt.objects)
            return a.Beh(stmt.behaviour, objects, arm, _options(stmt.options, env), stmt.span)
        if isinstance(stmt, a.Estimate):
            return a.Estimate(stmt.span, _options(stmt.options, env))
        if isinstance(stmt, (a.Seq, a.Linked)):
            return type(stmt)(self.body(stmt.body, env, stack, depth + 1), _options(stmt.options, env), stmt.span)
        if isinstance(stmt, a.Choose):
            alternatives = self.body(stmt.alternatives, env, stack, depth + 1)
            return a.Choose(alternatives, _options(stmt.options, env), stmt.span)
        if isinstance(stmt, a.Route):
            body = self.body(stmt.body, env, stack, depth + 1)
            return a.Route(stmt.name, body, _options(stmt.options, env), stmt.span)
        if isinstance(stmt, a.Expanded):
            return stmt
        return self.call(stmt, env, stack, depth)

    def call(self, call: a.Call, env: _Env, stack: tuple[str, ...], depth: int) -> a.Expanded:
        name = call.name.text
        define = self.defines.get(name)
        if define is None:
            raise InputError(f"{self.program.path}:{call.span.line}:{call.span.column}: unknown define `{name}`")
        if name in stack:
            raise InternalError(f"recursive define: {' -> '.join((*stack, name))}")
        if len(call.args) != len(define.params):
            raise InputError(
                f"{self.program.path}:{call.span.line}:{call.span.column}: `{name}` takes "
                f"{len(define.params)} arguments, got {len(call.args)}"
            )
        args = tuple(env.get(arg.text, arg) for arg in call.args)
        inner = {param.text: arg for param, arg in zip(define.params, args, strict=True)}
        label = f"{name}({', '.join(arg.text for arg in args)})"
        body = self.body(define.body, inner, (*stack, name), depth + 1)
        return a.Expanded(label, body, _options(call.options, env), call.span)


def _options(options: tuple[a.Option, ...], env: _Env) -> tuple[a.Option, ...]:
    """Options with parameter names in identifier values (``to=hand``) replaced by the arguments."""
    if not env:
        return options
    out = []
    for option in options:
        if isinstance(option.value, str) and option.value in env:
            text = env[option.value].text
            option = a.Option(option.key, text, text, None, option.span)
        out.append(option)
    return tuple(out)
