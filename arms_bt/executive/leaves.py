"""The five atomic tasks as py_trees leaves.

Lifecycle as py_trees intends: nothing but a name in ``__init__`` (so a tree
renders offline), the executor (world, plan, planning context) through
``setup(executor=...)``, per-goal state in ``initialise()``, a non-blocking
``update()`` that advances a motion by one slice of physics, and
``terminate()`` that holds the arm when pre-empted. A leaf inside a beh reads
its parent's behaviour, objects and options.
"""

from __future__ import annotations

from collections.abc import Generator, Iterator
from typing import TYPE_CHECKING, Any, Protocol, cast

import py_trees
from py_trees.common import Status

from arms_bt.executive.node import Identified
from arms_bt.lazy import lazy_module
from arms_bt.manipulation.behaviours import implementation

if TYPE_CHECKING:
    from arms_bt.executive import atomic
    from arms_bt.executive.plan import BehStep
    from arms_bt.executive.tree import BehSeq
    from arms_bt.executive.worlds import PhysicalWorld
    from arms_bt.manipulation.behaviour import Outcome
else:  # compiling and rendering a tree loads no physics: the atomic tasks load when a leaf first runs
    atomic = lazy_module("arms_bt.executive.atomic")


class Executor(Protocol):
    """What a leaf asks of the executor that ticks it (arms_bt/executive/execute.py), named here so that the
    leaves need not import it: the verified plan's step of a beh, the world it acts in, and what to record."""

    world: PhysicalWorld

    def step(self, beh: BehSeq) -> BehStep: ...

    def estimate_only(self) -> Generator[None, None, Outcome]: ...

    def prepare(self, beh: BehSeq) -> Generator[None, None, Outcome]: ...

    def motion_failed(self, beh: BehSeq, outcome: Outcome) -> None: ...

    def conclude(self, beh: BehSeq, outcome: Outcome) -> None: ...

    def hold(self) -> None: ...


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


class GenerateManipulationSet(AtomicTask):
    """Reports the member that verification (or a re-plan from W_est) chose from the manipulation set."""

    def update(self) -> Status:
        step = self._ex().step(self.beh)
        self.feedback_message = f"chose {step.member.id} for the {step.arm} arm"
        return Status.SUCCESS


class PlanArmToPose(AtomicTask):
    """Reports the verified joint-space path to the member's pre-pose."""

    def update(self) -> Status:
        step = self._ex().step(self.beh)
        self.feedback_message = ("the arm stays: the behaviour's own motion moves both arms" if atomic.stays(step.path)
                                 else f"{len(step.path.q)} samples, {step.path.duration:.2f} s")
        return Status.SUCCESS


class _Motion(AtomicTask):
    """A leaf that drives one atomic motion (a generator of physics slices that returns its Outcome)."""

    _motion: Generator[None, None, Outcome] | None = None

    def start(self, ex: Executor) -> Generator[None, None, Outcome]:
        raise NotImplementedError

    def initialise(self) -> None:
        super().initialise()
        self._motion = self.start(self._ex())

    def update(self) -> Status:
        assert self._motion is not None
        try:
            next(self._motion)
        except StopIteration as done:
            outcome: Outcome = done.value
            self.finished(self._ex(), outcome)
            self.feedback_message = outcome.message
            return Status.SUCCESS if outcome.ok else Status.FAILURE
        return Status.RUNNING

    def finished(self, ex: Executor, outcome: Outcome) -> None:
        """What the executor records of the outcome: a stopped motion fails its beh."""
        if not outcome.ok:
            ex.motion_failed(self.beh, outcome)

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self.executor is not None:
            self.executor.hold()
        self._motion = None
        super().terminate(new_status)


class EstimateWorldState(_Motion):
    """W_est from the estimator; inside a beh, re-plans the beh when W_est drifted from W_model.

    After a failure it first recovers (the hand opened and lifted clear, the objects left to come to
    rest), which takes physics slices like a motion.
    """

    def start(self, ex: Executor) -> Generator[None, None, Outcome]:
        if not hasattr(self.parent, "behaviour"):
            return ex.estimate_only()
        return ex.prepare(self.beh)

    def finished(self, ex: Executor, outcome: Outcome) -> None:
        """prepare() records what it decided."""


class MoveArmUsingPlan(_Motion):
    def start(self, ex: Executor) -> Generator[None, None, Outcome]:
        step = ex.step(self.beh)
        grasp = step.before.grasp_of(step.arm)  # what verification predicts this hand holds on the way
        return atomic.move_arm_using_plan(ex.world, step.arm, step.path,
                                          keeps=(grasp.object,) if grasp else (), idle=step.member.idle)


class MoveForBehavior(_Motion):
    def start(self, ex: Executor) -> Generator[None, None, Outcome]:
        step = ex.step(self.beh)
        return atomic.move_for_behavior(ex.world, implementation(step.behaviour), step.call, step.member, step.after)

    def finished(self, ex: Executor, outcome: Outcome) -> None:
        ex.conclude(self.beh, outcome)
