"""One use of a behaviour at a beh node: what it acts on, with which arm, and its own options.

Every part of a :class:`~arms_bt.manipulation.behaviour.Behaviour` receives the :class:`Call` of the node it
serves, so that an option a behaviour declares in its spec (``with to=right``, ``with distance=10cm``) reaches
it. This module imports nothing heavy: ``arms-bt check`` loads it.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Call"]


@dataclass(frozen=True)
class Call:
    """``beh NAME(objects) arm ARM with options``, as the behaviour sees it.

    ``objects``: the primary, then the secondary where the behaviour takes one. ``arm``: the arm that performs
    it (of a two-hand behaviour, the master); for a beh without ``arm``, the arm the search is trying.
    ``options``: the node's options that the behaviour's spec declares, as (key, value) pairs sorted by key,
    each value in SI units as the language normalised it: a length in metres, a duration in seconds, an arm's
    name as text, a number as a float or an int.
    """

    objects: tuple[str, ...]
    arm: str
    options: tuple[tuple[str, object], ...] = ()

    @property
    def primary(self) -> str:
        return self.objects[0]

    def option(self, key: str, default: object = None) -> object:
        """The option's value, or ``default`` where the node does not give it."""
        return dict(self.options).get(key, default)

    def number(self, key: str, default: float) -> float:
        """A numeric option (a length [m], a duration [s], a number) as a float, or ``default``."""
        value = self.option(key, default)
        assert isinstance(value, int | float), f"option {key!r} is not a number: {value!r}"
        return float(value)
