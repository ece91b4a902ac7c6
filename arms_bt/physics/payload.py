"""The arm controllers' payload compensation: gravity feed-forward for what a hand holds.

The arms are position-controlled with gravity compensation of their own
links (``gravcomp`` in the MJCF); a held object's weight is not in it, and
a 0.8 kg impact driver held at arm's length makes the hand sag by about a
centimetre, more than a socket's seat allows. Industrial arms take a payload
setting for this; here the controller reads what each hand holds from touch
(Simulation.held: both finger pads on the object, as the estimator reads Gr) and adds the
joint torques J^T (m g) that hold that object's weight up, at its centre of
mass, to the arm's joints through ``qfrc_applied``. It runs before each
slice of physics (Simulation.controllers); nothing else writes those joints'
applied forces.
"""

from __future__ import annotations

from typing import Protocol

import mujoco
import numpy as np

from arms_bt.scene.model import SceneModel, as_slice

__all__ = ["PayloadCompensation"]


class Simulation(Protocol):
    """What the controller reads of the simulation (arms_bt/physics/sim.py runs it; named here, not imported,
    so that sim.py may import this module)."""

    model: mujoco.MjModel
    data: mujoco.MjData

    def held(self) -> tuple[tuple[str, str], ...]: ...


class PayloadCompensation:
    def __init__(self, scene: SceneModel) -> None:
        m = scene.model
        self.scene = scene
        self._root = {name: int(m.body_rootid[o.body_id]) for name, o in scene.objects.items() if o.qpos_adr is not None}
        self._gravity = m.opt.gravity.copy()
        self._jac = np.zeros((3, m.nv))
        self._dofs = {arm: as_slice(info.dof_adr) for arm, info in scene.arms.items()}  # a slice reads without a copy
        self._hand = {arm: int(m.site_bodyid[info.site_id]) for arm, info in scene.arms.items()}
        self._weight = {name: -m.body_subtreemass[root] * self._gravity for name, root in self._root.items()}
        self.held: dict[str, str] = {}  # arm -> the object it compensates for now
        self._cleared: set[str] = set()  # arms whose applied forces this controller has set to zero since they last held
        self._reading: tuple[tuple[str, str], ...] | None = None  # the tactile reading that the plan below was made for
        # the plan, a row per compensating hand: (object's root body, hand's body), weight [N], the arm's dofs
        self._plan = (np.zeros((0, 2), dtype=np.int64), np.zeros((0, 3)), np.zeros((0, 0), dtype=np.int64))

    def __call__(self, sim: Simulation) -> None:
        self._follow(sim)
        model, data = sim.model, sim.data
        for (root, hand), weight, dofs in zip(*self._plan):
            # the hand's Jacobian at the object's centre of mass: the object is carried by the hand, not jointed to it
            mujoco.mj_jac(model, data, self._jac, None, data.subtree_com[root], hand)
            # the weight [N] held up (the Jacobian's columns copied out as before, so that the product rounds the same)
            data.qfrc_applied[dofs] = self._jac[:, dofs].T @ weight

    def _follow(self, sim: Simulation) -> None:
        reading = sim.held()
        if reading is not self._reading:  # what the hands hold changed (or was read afresh): which arms compensate what
            self._replan(sim, reading)

    def plan_arrays(self, sim: Simulation) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The plan for what the hands hold now, for the compiled servo (servo_kernel.servo's pay_i, pay_w, pay_adr)."""
        self._follow(sim)
        return self._plan

    def _replan(self, sim: Simulation, reading: tuple[tuple[str, str], ...]) -> None:
        held = dict(reading)  # arm -> object
        self._reading, plan = reading, []
        for arm in self.scene.arms:
            dofs = self._dofs[arm]
            name = held.get(arm)
            if name is None:
                if self.held.pop(arm, None) is not None or arm not in self._cleared:
                    sim.data.qfrc_applied[dofs] = 0.0  # written once when the hand lets go, not before every slice
                    self._cleared.add(arm)
                continue
            self._cleared.discard(arm)
            self.held[arm] = name
            plan.append(((self._root[name], self._hand[arm]), self._weight[name], self.scene.arms[arm].dof_adr))
        self._plan = (np.array([p[0] for p in plan], dtype=np.int64).reshape(-1, 2), np.array([p[1] for p in plan]).reshape(-1, 3),
                      np.array([p[2] for p in plan], dtype=np.int64).reshape(len(plan), -1) if plan else np.zeros((0, 0), dtype=np.int64))
