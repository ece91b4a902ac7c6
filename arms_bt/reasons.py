"""Why a candidate, a node or an action failed: typed reasons, counted.

A :class:`Rejection` is a :class:`Reason` with an optional detail (what the
hand collided with, say); verification counts rejections per node in a
``Counter[Rejection]`` and reports them as text only at the edge
(``str(rejection)``: "in collision with table"). No module parses these
strings back.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from enum import Enum

__all__ = ["Reason", "Rejection", "as_text_counts"]


class Reason(Enum):
    # verification: what became of one candidate of a manipulation set
    NO_IK = "no IK"
    IN_COLLISION = "in collision"
    NO_PATH = "no collision-free path"
    BUDGET = "budget exhausted"
    NOT_HELD = "object not held by this arm"
    LINKED = "linked (L)"
    NOT_UPRIGHT = "not resting as its manipulation set assumes"
    BAD_OPTION = "an option the node cannot use"
    LATER_MEMBER_FAILED = "planned, but a later linked member failed from it"
    PLANNED = "planned"
    # verification: what became of a node
    EMPTY_SET = "empty manipulation set"
    UNSUPPORTED = "not supported yet"
    WALL_GUARD = "wall-clock guard fired"
    # execution: what the world showed after an action
    NOT_GRASPED = "not grasped"
    STILL_HELD = "still held"
    NOT_SUPPORTED = "not on the surface"
    NOT_AT_REST = "still moving"
    OFF_TARGET = "not where the behaviour should have left it"
    TOUCHED = "touched by a hand"
    NEVER_RAN = "never ran"
    NOT_ENGAGED = "tool not engaged"
    NOT_REMOVED = "not removed"
    REPLAN_FAILED = "re-planning failed"
    # execution: what the monitor saw while a motion ran, or what the safety check refused before it
    LOST_GRASP = "lost grasp"
    SLIPPED = "slipped in the hand"
    SOCKET_OFF = "socket off the nut"
    UNPLANNED_CONTACT = "unplanned contact"
    TRACKING = "tracking error"
    UNSTABLE = "physics unstable"
    UNSAFE = "unsafe trajectory"
    OFF_ROUTE = "not on the route that verification chose"


@dataclass(frozen=True)
class Rejection:
    """A reason with what it concerns: ``Rejection(Reason.IN_COLLISION, "table")``."""

    reason: Reason
    detail: str = ""

    def __str__(self) -> str:
        if not self.detail:
            return self.reason.value
        if self.reason is Reason.IN_COLLISION:
            return f"{self.reason.value} with {self.detail}"
        if self.reason is Reason.LINKED:
            return f"{self.detail} (L)"  # "nut: on bolt (L)"
        if self.reason is Reason.LOST_GRASP:
            return f"{self.reason.value} of {self.detail}"
        if self.reason in (Reason.UNPLANNED_CONTACT, Reason.TRACKING, Reason.UNSTABLE, Reason.UNSAFE):
            return f"{self.reason.value}: {self.detail}"
        return f"{self.reason.value} ({self.detail})"


def as_text_counts(counts: Counter[Rejection]) -> dict[str, int]:
    """Counts keyed by their text, most frequent first (ties by text), for reports."""
    merged: Counter[str] = Counter()
    for rejection, n in counts.items():
        merged[str(rejection)] += n
    return dict(sorted(merged.items(), key=lambda kv: (-kv[1], kv[0])))
