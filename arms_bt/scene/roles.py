"""The roles a scene may give its objects: what kind of thing each named object is.

A scene declares them (``<text name="arms_bt:role:OBJECT" data="ROLE ..."/>``); each behaviour's spec says
which role each of its objects must play (``BehaviourSpec.roles``), and the checker matches the two.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

__all__ = ["ROLES"]

ROLES: Mapping[str, str] = MappingProxyType({
    "movable": "a movable object (a hand can pick it up)",
    "surface": "a surface to put things on (the scene has a site NAME_surface)",
    "tool": "a tool with a working end",
    "nut": "a nut on a bolt",
    "fixture": "a fixed fixture",
})
"""Each role's name and what it means."""
