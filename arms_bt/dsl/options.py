"""Checking ``with KEY=VALUE`` values against their :class:`OptionSpec` kind and units."""

from __future__ import annotations

from dataclasses import dataclass

from arms_bt.dsl.ast import DURATION_UNITS, LENGTH_UNITS, Option
from arms_bt.manipulation.behaviours import NODE_OPTIONS, OptionSpec

__all__ = ["MAXIMA", "Problem", "check_value", "node_option"]

MAXIMA: dict[str, float] = {
    "max_candidates": 100_000,  # no shipped set has more than a few hundred members
    "retry": 100,
    "timeout": 3600.0,  # [s] one hour of planning for one node
    "tolerance": 1.0,  # [m] a drift of a metre is no longer a drift
}
"""The largest value of each numeric option (durations in seconds, lengths in metres); E035 beyond.

Kept here, by option key, until :class:`OptionSpec` has a ``maximum`` of its own."""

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


def _shown(spec: OptionSpec, bound: float) -> str:
    if spec.kind == "duration":
        return f"{bound * 1e3:g}ms" if bound < 1 else f"{bound:g}s"
    if spec.kind == "length":
        return f"{bound:g}m"
    return f"{bound:,.0f}" if float(bound).is_integer() else f"{bound:g}"


def _raw(option: Option) -> str:
    return option.raw if len(option.raw) <= 40 else f"{option.raw[:20]}...{option.raw[-8:]}"


def _minimum(option: Option, spec: OptionSpec, value: float) -> Problem | None:
    """E035 when ``value`` is below the spec's minimum or above the option's entry in :data:`MAXIMA`."""
    if spec.minimum is not None and value < spec.minimum:
        return Problem("E035", f"`{spec.key}` must be at least {_shown(spec, spec.minimum)}, got `{_raw(option)}`")
    maximum = MAXIMA.get(spec.key)
    if maximum is not None and value > maximum:
        return Problem("E035", f"`{spec.key}` must be at most {_shown(spec, maximum)}, got `{_raw(option)}`")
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
    try:
        normalized = option.normalized
        assert isinstance(normalized, (int, float))
        value = float(normalized)
    except OverflowError:  # a whole number of hundreds of digits times a unit's factor
        value = float("inf")
    return _minimum(option, spec, value)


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
