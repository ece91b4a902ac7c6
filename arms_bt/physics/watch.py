"""What the execution monitor watches while one phase of a motion runs: verification's prediction for that moment.

Phases (arms_bt/manipulation/phases.py) declare a :class:`Watch`; the monitor (monitor.py, beside this file)
reads it. It lives here, with its reader, so that physics never imports the behaviours' layer.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Watch"]


@dataclass(frozen=True)
class Watch:
    """What the execution monitor watches while a phase runs (verification's prediction for that moment).

    ``keeps``: objects that must stay in this arm's hand throughout (Gr read from the pads' contacts);
    ``contact_free``: the arm and what it holds may touch nothing else (a planned transit motion);
    ``touches``: otherwise, the movable objects this arm may touch (a behaviour's own objects: its
    motion touches them, and fixtures and surfaces, by design), and never the other arm; None: no
    contact is watched (a hand cleared after a failure, two hands meeting at one object); ``slip``: the
    kept objects must also stay where they sit in the hand (W_est's in-hand offset, against its value
    when the phase began: a tool that works only as it was grasped); ``also``: other arms whose hands
    must keep ``keeps`` too (both hands carrying one object). The arm's tracking of its trajectory and
    MuJoCo's own warnings are watched in every phase.
    """

    keeps: tuple[str, ...] = ()
    contact_free: bool = False
    touches: frozenset[str] | None = frozenset()
    slip: bool = False
    also: tuple[str, ...] = ()
