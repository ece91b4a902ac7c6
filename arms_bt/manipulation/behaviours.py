"""The behaviour library as the task language sees it: names, object counts, arms, options.

The checker reads only :data:`REGISTRY`, so a behaviour added here is
checked (object count, arms, its own options) without changing the checker.
The expected motions and end-conditions of each behaviour live beside this
module; this file must stay free of heavy imports (``arms-bt check`` loads it).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Literal

__all__ = ["NODE_OPTIONS", "REGISTRY", "BehaviourSpec", "OptionKind", "OptionSpec", "get"]

OptionKind = Literal["int", "duration", "length", "arm", "bool", "float"]


@dataclass(frozen=True)
class OptionSpec:
    """One ``with KEY=VALUE`` option.

    ``kind`` fixes the value's form: ``int`` and ``float`` are plain numbers,
    ``duration`` needs ``s`` or ``ms``, ``length`` needs ``m``, ``cm`` or
    ``mm``, ``arm`` is an arm of the scene, ``bool`` is ``true`` or ``false``.
    ``minimum`` bounds numbers from below (a duration is in seconds, a length
    in metres); ``required`` options must be given on every use.
    """

    key: str
    kind: OptionKind
    doc: str
    minimum: float | None = None
    required: bool = False


@dataclass(frozen=True)
class BehaviourSpec:
    """A behaviour of the library: ``beh NAME(PRIMARY[, SECONDARY])``.

    ``arms`` lists the arms that may perform it; ``None`` means any arm of the scene.
    """

    name: str
    min_objects: int
    max_objects: int
    arms: tuple[str, ...] | None
    kind: Literal["grasp", "place", "tool", "handover"]
    options: tuple[OptionSpec, ...] = ()
    doc: str = ""

    def option(self, key: str) -> OptionSpec | None:
        return next((o for o in self.options if o.key == key), None)


NODE_OPTIONS: tuple[OptionSpec, ...] = (
    OptionSpec("max_candidates", "int", "cap on the size of a manipulation set", minimum=1),
    OptionSpec("timeout", "duration", "planning budget of one node (wall-clock guard), at least 1 ms", minimum=1e-3),
    OptionSpec("retry", "int", "re-attempts at execution time after an unforeseen failure", minimum=0),
    OptionSpec("tolerance", "length", "drift of W_est from W_model allowed before re-planning", minimum=0.0),
)
"""Options that every node accepts (a block passes them down as defaults)."""


def _spec(*specs: BehaviourSpec) -> Mapping[str, BehaviourSpec]:
    return MappingProxyType({s.name: s for s in specs})


REGISTRY: Mapping[str, BehaviourSpec] = _spec(
    BehaviourSpec("power_grasp", 1, 1, None, "grasp", doc="whole-hand grasp of the primary object, then lift"),
    BehaviourSpec(
        "tool_use_grasp", 1, 1, None, "grasp",
        doc="grasp that leaves the tool's trigger under a finger and its working end free",
    ),
    BehaviourSpec("pinch_grasp", 1, 1, None, "grasp", doc="fingertip grasp of a small object"),
    BehaviourSpec("place", 2, 2, None, "place", doc="put the held primary on the secondary (a surface) and let go"),
    BehaviourSpec(
        "remove_nut", 2, 2, None, "tool",
        doc="bring the held tool (primary) onto the nut (secondary), press the trigger until the nut is off",
    ),
    BehaviourSpec(
        "handover", 1, 1, None, "handover",
        options=(OptionSpec("to", "arm", "the receiving arm", required=True),),
        doc="pass the held object from one hand to the other; both arms move",
    ),
)
"""Every behaviour of the library, by name."""


def get(name: str) -> BehaviourSpec:
    """The behaviour called ``name``; raises ``KeyError`` listing the known ones."""
    try:
        return REGISTRY[name]
    except KeyError:
        raise KeyError(f"unknown behaviour {name!r}; known: {', '.join(sorted(REGISTRY))}") from None
