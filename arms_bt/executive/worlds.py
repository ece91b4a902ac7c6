"""The two worlds an atomic task can be applied to.

``ModelWorld`` simulates (W_model: the behaviour's expected motion and
end-conditions, perfect control and observation); ``PhysicalWorld`` executes
in MuJoCo and observes through the estimator (W_est). The leaves of the tree
are the same for both: they are handed one of these.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from arms_bt.execution.estimator import Estimator
from arms_bt.execution.sim import Simulation
from arms_bt.executive.atomic import behaviour_trajectories
from arms_bt.executive.context import PlanningContext
from arms_bt.executive.plan import Member
from arms_bt.manipulation.motions import motion_of
from arms_bt.planning.timing import Trajectory
from arms_bt.world.state import WorldState

STEPS_PER_TICK = 50  # physics steps per tree tick while a motion runs (0.1 s)
SETTLE_TOL = 0.01  # [rad] tracking error at which a motion counts as finished
SETTLE_MAX = 0.6  # [s]
GRIP_TIME = 0.5  # [s] fingers close or open for this long


class ModelWorld:
    """W_model: motions end exactly where they were planned to."""

    def __init__(self, ctx: PlanningContext, world: WorldState) -> None:
        self.ctx, self.world = ctx, world

    def estimate(self) -> WorldState:
        return self.world

    def move_arm(self, arm: str, traj: Trajectory) -> Iterator[None]:
        self.world = moved(self.ctx, self.world, arm, traj.q[-1])
        yield from ()

    def behave(self, behaviour: str, objects: tuple[str, ...], member: Member) -> Iterator[None]:
        self.world = motion_of(behaviour).end(self.world, member.arm, objects, member.poses, member.q_after)
        yield from ()


def moved(ctx: PlanningContext, world: WorldState, arm: str, q: np.ndarray) -> WorldState:
    """The world after ``arm`` moved to q: a held object moves with the hand."""
    w = world.with_arm(arm, q)
    grasp = w.grasp_of(arm)
    if grasp is not None:
        w = w.with_object(grasp.object, ctx.site_pose(w, arm, q) @ grasp.T_site_object)
    return w


class PhysicalWorld:
    """W_est: motions are tracked by the arms' position actuators in MuJoCo physics.

    Motions are generators that advance the simulation by STEPS_PER_TICK steps
    per ``next()``, so that a py_trees leaf can run them without blocking.
    """

    def __init__(self, sim: Simulation, estimator: Estimator) -> None:
        self.sim, self.estimator = sim, estimator

    def estimate(self) -> WorldState:
        return self.estimator.estimate()

    def move_arm(self, arm: str, traj: Trajectory) -> Iterator[None]:
        info = self.sim.scene.arms[arm]
        d = self.sim.data
        stride = max(1, int(round(traj.dt / self.sim.model.opt.timestep)))
        for k, q in enumerate(traj.q):
            d.ctrl[info.ctrl_adr] = q
            self.sim.step(stride)
            if k % STEPS_PER_TICK == STEPS_PER_TICK - 1:
                yield
        t_end = self.sim.time + SETTLE_MAX
        while self.sim.time < t_end and np.max(np.abs(d.qpos[info.qpos_adr] - traj.q[-1])) > SETTLE_TOL:
            self.sim.step(10)
        yield

    def grip(self, arm: str, travel: float) -> Iterator[None]:
        self.sim.data.ctrl[self.sim.scene.arms[arm].grip_ctrl] = travel
        steps = int(GRIP_TIME / self.sim.model.opt.timestep)
        for _ in range(0, steps, STEPS_PER_TICK):
            self.sim.step(STEPS_PER_TICK)
            yield

    def behave(self, behaviour: str, objects: tuple[str, ...], member: Member) -> Iterator[None]:
        approach, leave = behaviour_trajectories(member)
        yield from self.move_arm(member.arm, approach)
        yield from self.grip(member.arm, motion_of(behaviour).grip_at_contact)
        yield from self.move_arm(member.arm, leave)
