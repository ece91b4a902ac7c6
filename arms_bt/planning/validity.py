"""OMPL adapters of the batched checker: a motion validator for edges, a state validity checker for single states.

``EdgeValidator`` checks the same states as OMPL's DiscreteMotionValidator
(the end state first, then the interior states j/n, j = 1..n-1, in bisection
order, n = ceil(distance / resolution)), but the whole edge in one call of
the compiled kernel. Each state checked counts one check in ``counter``, so
the planners' work budgets mean what they meant with one call per state.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import cache
from typing import Protocol

import numpy as np
from numpy.typing import NDArray
from ompl import base as ob


class BatchChecker(Protocol):
    def valid(self, q: NDArray[np.float64]) -> bool: ...

    def check_motion(self, qa: NDArray[np.float64], qb: NDArray[np.float64], ts: NDArray[np.float64]) -> tuple[bool, int]: ...

    def first_invalid(self, Q: NDArray[np.float64]) -> int: ...


@cache
def bisection_order(n: int) -> NDArray[np.float64]:
    """Interpolation parameters of an n-segment edge in DiscreteMotionValidator's order: 1, then interior by bisection."""
    ts = [1.0]
    queue = [(1, n - 1)] if n > 1 else []
    while queue:
        nxt = []
        for lo, hi in queue:
            mid = (lo + hi) // 2
            ts.append(mid / n)
            if lo < mid:
                nxt.append((lo, mid - 1))
            if mid < hi:
                nxt.append((mid + 1, hi))
        queue = nxt
    out = np.array(ts)
    out.flags.writeable = False
    return out


def batch_checker_of(valid: Callable[[NDArray[np.float64]], bool]) -> BatchChecker | None:
    """The batched checker behind a bound ``valid`` method, if it is one (ArmCollisionChecker.valid)."""
    owner = getattr(valid, "__self__", None)
    if owner is not None and hasattr(owner, "check_motion") and hasattr(owner, "first_invalid"):
        return owner  # type: ignore[no-any-return]
    return None


class EdgeValidator(ob.MotionValidator):
    """OMPL motion validator: one kernel call per edge."""

    def __init__(self, si: ob.SpaceInformation, checker: BatchChecker, dim: int, resolution: float, counter: list[int]) -> None:
        super().__init__(si)
        self._checker, self._dim, self._resolution, self._counter = checker, dim, resolution, counter
        self.edges = 0
        self.batch_sizes: list[int] = []  # states per edge, for the benchmark's median batch size

    def checkMotion(self, s1: ob.State, s2: ob.State, *rest: object) -> bool:  # noqa: N802 - OMPL's name
        dim = self._dim
        a = np.array(s1[0:dim])
        b = np.array(s2[0:dim])
        n = max(1, math.ceil(float(np.linalg.norm(b - a)) / self._resolution))
        ok, checked = self._checker.check_motion(a, b, bisection_order(n))
        self._counter[0] += checked
        self.edges += 1
        self.batch_sizes.append(n)
        return ok


def state_validity(checker: Callable[[NDArray[np.float64]], bool], dim: int, counter: list[int]) -> Callable[[ob.State], bool]:
    """OMPL state validity checker (a callable) for single states; each call counts one check."""
    buf = np.empty(dim)

    def check(state: ob.State) -> bool:
        counter[0] += 1
        buf[:] = state[0:dim]
        return bool(checker(buf))

    return check
