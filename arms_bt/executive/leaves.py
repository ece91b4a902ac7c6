"""The five atomic tasks as py_trees leaves.

Lifecycle as py_trees intends: nothing but a name in ``__init__`` (so a tree
renders offline), the executor (world, plan, planning context) through
``setup(executor=...)``, per-goal state in ``initialise()``, a non-blocking
``update()`` that advances a motion by one slice of physics, and
``terminate()`` that holds the arm when pre-empted. A leaf inside a beh reads
its parent's behaviour, objects and options.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import TYPE_CHECKING, Any, cast

import py_trees
from py_trees.common import Status

from arms_bt.executive.node import Identified

if TYPE_CHECKING:
    from arms_bt.executive.execute import Executor
    from arms_bt.executive.tree import BehSeq


class AtomicTask(Identified, py_trees.behaviour.Behaviour):
    executor: Executor | None = None

    def setup(self, **kwargs: Any) -> None:
        self.executor = kwargs.get("executor")

    def tick(self) -> Iterator[py_trees.behaviour.Behaviour]:
        """Without an executor (a tree ticked by plain py_trees, say) every atomic task fails, saying why."""
        if self.executor is None:
            self.feedback_message = "no executor: setup(executor=...) was not called"
            self.status = Status.FAILURE
            yield self
            return
        yield from super().tick()

    def _ex(self) -> Executor:
        assert self.executor is not None
        return self.executor

    @property
    def beh(self) -> BehSeq:
        """The EXECUTE BEH SEQ this leaf belongs to."""
        assert self.parent is not None and hasattr(self.parent, "behaviour")
        return cast("BehSeq", self.parent)


class EstimateWorldState(AtomicTask):
    """W_est from the estimator; inside a beh, re-plans the beh when W_est drifted from W_model."""

    def update(self) -> Status:
        ex = self._ex()
        if not hasattr(self.parent, "behaviour"):
            ex.estimate()
            self.feedback_message = "estimated"
            return Status.SUCCESS
        ok, message = ex.prepare(self.beh)
        self.feedback_message = message
        return Status.SUCCESS if ok else Status.FAILURE


class GenerateManipulationSet(AtomicTask):
    def update(self) -> Status:
        step = self._ex().step(self.beh)
        self.feedback_message = f"chose {step.member.candidate} for the {step.arm} arm"
        return Status.SUCCESS


class PlanArmToPose(AtomicTask):
    def update(self) -> Status:
        step = self._ex().step(self.beh)
        self.feedback_message = f"{len(step.path.q)} samples, {step.path.duration:.2f} s"
        return Status.SUCCESS


class _Motion(AtomicTask):
    _motion: Iterator[None] | None = None

    def start(self, ex: Executor) -> Iterator[None]:
        raise NotImplementedError

    def initialise(self) -> None:
        self._motion = self.start(self._ex())

    def update(self) -> Status:
        assert self._motion is not None
        try:
            next(self._motion)
        except StopIteration:
            ok, message = self.finished(self._ex())
            self.feedback_message = message
            return Status.SUCCESS if ok else Status.FAILURE
        return Status.RUNNING

    def finished(self, ex: Executor) -> tuple[bool, str]:
        return True, "done"

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self.executor is not None:
            self.executor.hold()
        self._motion = None


class MoveArmUsingPlan(_Motion):
    def start(self, ex: Executor) -> Iterator[None]:
        return ex.move_along_plan(self.beh)


class MoveForBehavior(_Motion):
    def start(self, ex: Executor) -> Iterator[None]:
        return ex.behave(self.beh)

    def finished(self, ex: Executor) -> tuple[bool, str]:
        return ex.check_end_conditions(self.beh)
