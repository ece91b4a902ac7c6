"""Inverse kinematics of one arm's tool-centre site with mink.

The whole scene model is kept (so FK matches physics exactly); every degree of
freedom that is not the arm's is frozen with mink's DofFreezingTask used as a
hard constraint, which mink solves as if those DOFs were deleted.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import mink
import mujoco
import numpy as np
from numpy.typing import NDArray

from arms_bt.scene.model import ArmInfo, SceneModel
from arms_bt.world.pose import Mat4, angle_between

POSITION_TOL = 1e-3  # [m]
ORIENTATION_TOL = 1e-2  # [rad]


@dataclass(frozen=True)
class IKResult:
    success: bool
    q: NDArray[np.float64]  # arm joints [rad], shape (7,)
    position_error: float  # [m]
    orientation_error: float  # [rad]
    iterations: int
    restarts: int
    work: int = 0  # QP iterations of every attempt together (what a planning budget spends)


class ArmIK:
    """Solves T_world_site -> arm joint values for one arm."""

    def __init__(self, scene: SceneModel, arm: str, max_iterations: int = 40) -> None:
        self.scene = scene
        self.arm: ArmInfo = scene.arms[arm]
        m = scene.model
        self._config = mink.Configuration(m)
        self._task = mink.FrameTask(
            f"{arm}/grasp", "site", position_cost=1.0, orientation_cost=0.5, lm_damping=1e-3
        )
        frozen = sorted(set(range(m.nv)) - {int(i) for i in self.arm.dof_adr})
        self._freeze = mink.DofFreezingTask(m, frozen)
        self._limits = [mink.ConfigurationLimit(m)]
        self._data = mujoco.MjData(m)
        self.max_iterations = max_iterations

    def fk(self, q_arm: NDArray[np.float64], qpos: NDArray[np.float64] | None = None) -> Mat4:
        """T_world_site for arm joints q_arm (7,), other joints from qpos."""
        d = self._data
        d.qpos[:] = self.scene.model.qpos0 if qpos is None else qpos
        d.qpos[self.arm.qpos_adr] = q_arm
        mujoco.mj_kinematics(self.scene.model, d)
        T = np.eye(4)
        T[:3, :3] = d.site_xmat[self.arm.site_id].reshape(3, 3)
        T[:3, 3] = d.site_xpos[self.arm.site_id]
        return T

    def solve(
        self,
        T_world_site: Mat4,
        q_start: NDArray[np.float64],
        qpos: NDArray[np.float64] | None = None,
        restarts: int = 0,
        rng: np.random.Generator | None = None,
    ) -> IKResult:
        """Newton-style steps of mink's QP from q_start, then from random restarts.

        qpos gives the rest of the scene (other arm, objects); the arm's joints
        in it are ignored. Restarts draw uniformly within the joint limits from
        rng (seeded by the caller for repeatability).
        """
        base = np.array(self.scene.model.qpos0 if qpos is None else qpos, dtype=float)
        target = mink.SE3.from_matrix(T_world_site)
        self._task.set_target(target)
        best: IKResult | None = None
        work = 0
        starts = [np.asarray(q_start, dtype=float)]
        if restarts and rng is None:
            rng = np.random.default_rng(0)
        for attempt in range(restarts + 1):
            if attempt > 0:
                assert rng is not None
                starts.append(rng.uniform(self.arm.lower, self.arm.upper))
            result = self._descend(base, starts[attempt], T_world_site, attempt)
            work += result.iterations
            if result.success:
                return replace(result, work=work)
            if best is None or result.position_error < best.position_error:
                best = result
        assert best is not None
        return replace(best, work=work)

    def _descend(self, base: NDArray[np.float64], q0: NDArray[np.float64], T: Mat4, attempt: int) -> IKResult:
        # Every joint into the range mink's limit enforces: a frozen one just past it (fingers opened onto their
        # stop read 0.050002 m from physics, whose limits are soft; a spring-loaded trigger) would make every
        # QP step infeasible.
        limit = self._limits[0]
        q = np.clip(base, limit.lower, limit.upper)
        q[self.arm.qpos_adr] = np.clip(q0, self.arm.lower, self.arm.upper)
        cfg = self._config
        cfg.update(q)
        pos_err = rot_err = np.inf
        iterations = 0
        for iterations in range(1, self.max_iterations + 1):  # noqa: B007 - the count is reported
            try:
                v = mink.solve_ik(
                    cfg, [self._task], dt=1.0, solver="daqp", damping=1e-3,
                    limits=self._limits, constraints=[self._freeze],
                )
            except mink.NoSolutionFound:
                break
            cfg.integrate_inplace(v, 1.0)
            T_now = self._site_pose(cfg)
            pos_err = float(np.linalg.norm(T_now[:3, 3] - T[:3, 3]))
            rot_err = angle_between(T_now, T)
            if pos_err < POSITION_TOL and rot_err < ORIENTATION_TOL:
                break
        q_arm = cfg.q[self.arm.qpos_adr].copy()
        ok = pos_err < POSITION_TOL and rot_err < ORIENTATION_TOL
        ok = ok and bool(np.all(q_arm >= self.arm.lower - 1e-6) and np.all(q_arm <= self.arm.upper + 1e-6))
        return IKResult(ok, q_arm, pos_err, rot_err, iterations, attempt)

    def _site_pose(self, cfg: mink.Configuration) -> Mat4:
        d = cfg.data
        T = np.eye(4)
        T[:3, :3] = d.site_xmat[self.arm.site_id].reshape(3, 3)
        T[:3, 3] = d.site_xpos[self.arm.site_id]
        return T
