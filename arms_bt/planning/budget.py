"""A node's planning budget, spent as work so that it binds the same way on any machine.

``timeout=DURATION`` on a node is converted at WORK_PER_SECOND into work
units: one unit is one validity check (a state checked for collision) or one
IK iteration (one QP step of mink). GENERATE MANIPULATION SET and PLAN ARM TO
POSE of the node spend from one budget, all its candidates and arms
together. The conversion rate is about what one core of the development
machine does per second, so a timeout means roughly what it says there, but
the outcome never depends on the machine's load. Wall time is only an outer
guard (GUARD_FACTOR times the timeout, at least GUARD_MIN): when it fires,
the node's failure says so, since that result is no longer deterministic.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

__all__ = ["GUARD_FACTOR", "GUARD_MIN", "WORK_PER_SECOND", "Budget"]

WORK_PER_SECOND = 20_000  # work units (validity checks or IK iterations) per second of timeout
GUARD_FACTOR = 10.0
GUARD_MIN = 2.0  # [s]


@dataclass
class Budget:
    """Work left to one node's planning, and the wall-clock guard behind it."""

    units: int
    guard: float  # [s] wall time allowed
    checks: int = 0
    ik_iterations: int = 0
    ik_solves: int = 0  # counted for figures, not spent
    rrt_queries: int = 0
    started: float = field(default_factory=time.perf_counter)

    @classmethod
    def for_timeout(cls, timeout: float) -> Budget:
        return cls(max(1, int(round(timeout * WORK_PER_SECOND))), max(GUARD_MIN, GUARD_FACTOR * timeout))

    @property
    def spent(self) -> int:
        return self.checks + self.ik_iterations

    @property
    def left(self) -> int:
        return max(0, self.units - self.spent)

    @property
    def exhausted(self) -> bool:
        return self.spent >= self.units

    @property
    def wall_left(self) -> float:
        """[s] until the guard fires."""
        return max(0.0, self.started + self.guard - time.perf_counter())

    @property
    def guard_fired(self) -> bool:
        return self.wall_left <= 0.0

    def spend(self, checks: int = 0, ik_iterations: int = 0, ik_solves: int = 0, rrt_queries: int = 0) -> None:
        self.checks += checks
        self.ik_iterations += ik_iterations
        self.ik_solves += ik_solves
        self.rrt_queries += rrt_queries

    def tally(self) -> dict[str, int]:
        """What this budget paid for: validity checks, IK iterations and solves, RRT queries."""
        return {"checks": self.checks, "ik_iterations": self.ik_iterations, "ik_solves": self.ik_solves,
                "rrt_queries": self.rrt_queries}

    def describe(self) -> str:
        return f"{self.spent} of {self.units} work units: {self.checks} checks, {self.ik_iterations} IK iterations"
