"""Checking ``with KEY=VALUE`` values against their :class:`OptionSpec` kind and units."""

from __future__ import annotations

from dataclasses import dataclass

from arms_bt.dsl.ast import DURATION_UNITS, LENGTH_UNITS, Option
from arms_bt.manipulation.behaviours import NODE_OPTIONS, OptionSpec

__all__ = ["Problem", "check_value", "node_option"]

_UNIT_KIND = {**{u: "duration" for u in DURATION_UNITS}, **{u: "length" for u in LENGTH_UNITS}}
_EXAMPLE = {"duration": "`5s` or `500ms`", "length": "`1cm`, `5mm` or `0.01m`"}
_UNITS = {"duration": "s or ms", "length": "m, cm or mm"}


@dataclass(frozen=True)
class Problem:
    """What is wrong with one value: a diagnostic code, a message and a hint."""

    code: str
    message: str
    hint: str | None = None


def node_option(key: str) -> OptionSpec | None:
    """The spec of an option that every node accepts."""
    return next((o for o in NODE_OPTIONS if o.key == key), None)


def _number(option: Option, spec: OptionSpec, whole: bool) -> Problem | None:
    key, raw = spec.key, option.raw
    if isinstance(option.value, str):
        word = "whole number" if whole else "number"
        return Problem("E031", f"`{key}` takes a {word}, not `{raw}`", f"for example `{key}=2`")
    if option.unit is not None:
        return Problem("E032", f"`{key}` takes a plain number, without a unit: `{raw}`",
                       f"write `{key}={raw[: len(raw) - len(option.unit)]}`")
    if whole and not isinstance(option.value, int):
        return Problem("E031", f"`{key}` takes a whole number, not `{raw}`")
    return _minimum(option, spec, option.value)


def _minimum(option: Option, spec: OptionSpec, value: float) -> Problem | None:
    if spec.minimum is not None and value < spec.minimum:
        shown = f"{spec.minimum:g}"
        if spec.kind == "duration":
            shown = f"{spec.minimum * 1e3:g}ms" if spec.minimum < 1 else f"{spec.minimum:g}s"
        elif spec.kind == "length":
            shown = f"{spec.minimum:g}m"
        return Problem("E035", f"`{spec.key}` must be at least {shown}, got `{option.raw}`")
    return None


def _quantity(option: Option, spec: OptionSpec) -> Problem | None:
    key, raw, kind = spec.key, option.raw, spec.kind
    if isinstance(option.value, str):
        return Problem("E031", f"`{key}` takes a {kind} like {_EXAMPLE[kind]}, not `{raw}`")
    if option.unit is None:
        return Problem("E032", f"`{key}` needs a unit ({_UNITS[kind]}): a bare number is ambiguous",
                       f"for example {_EXAMPLE[kind]}")
    unit_kind = _UNIT_KIND.get(option.unit)
    if unit_kind is None:
        return Problem("E032", f"unknown unit `{option.unit}` in `{raw}`; `{key}` takes {_UNITS[kind]}",
                       f"for example {_EXAMPLE[kind]}")
    if unit_kind != kind:
        return Problem("E032", f"`{option.unit}` is a {unit_kind} unit, but `{key}` takes a {kind} ({_UNITS[kind]})",
                       f"for example {_EXAMPLE[kind]}")
    normalized = option.normalized
    assert isinstance(normalized, (int, float))
    return _minimum(option, spec, float(normalized))


def check_value(option: Option, spec: OptionSpec) -> Problem | None:
    """What is wrong with ``option``'s value for ``spec``, or ``None``.

    Values of kind ``arm`` are only checked for form here (an identifier);
    whether the arm exists is the checker's business.
    """
    if not option.raw:
        return None
    kind = spec.kind
    if kind == "int":
        return _number(option, spec, whole=True)
    if kind == "float":
        return _number(option, spec, whole=False)
    if kind in ("duration", "length"):
        return _quantity(option, spec)
    if kind == "bool":
        if option.value in ("true", "false"):
            return None
        return Problem("E031", f"`{spec.key}` takes `true` or `false`, not `{option.raw}`")
    if kind == "arm" and not isinstance(option.value, str):
        return Problem("E031", f"`{spec.key}` takes an arm, not `{option.raw}`", "for example `to=right`")
    return None
