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

from typing import TYPE_CHECKING

import mujoco
import numpy as np

from arms_bt.scene.model import SceneModel

if TYPE_CHECKING:
    from arms_bt.execution.sim import Simulation

__all__ = ["PayloadCompensation"]


class PayloadCompensation:
    def __init__(self, scene: SceneModel) -> None:
        m = scene.model
        self.scene = scene
        self._root = {name: int(m.body_rootid[o.body_id]) for name, o in scene.objects.items() if o.qpos_adr is not None}
        self._gravity = m.opt.gravity.copy()
        self._jac = np.zeros((3, m.nv))
        self.held: dict[str, str] = {}  # arm -> the object it compensates for now
        self._cleared: set[str] = set()  # arms whose applied forces this controller has set to zero since they last held

    def __call__(self, sim: Simulation) -> None:
        model, data = sim.model, sim.data
        held = dict(sim.held())  # arm -> object (the first it holds)
        if not held and not self.held and len(self._cleared) == len(self.scene.arms):
            return  # no hand holds anything, and every arm's forces are zero already
        for arm, info in self.scene.arms.items():
            dofs = info.dof_adr
            name = held.get(arm)
            if name is None:
                if self.held.pop(arm, None) is not None or arm not in self._cleared:
                    data.qfrc_applied[dofs] = 0.0  # written once when the hand lets go, not before every slice
                    self._cleared.add(arm)
                continue
            self._cleared.discard(arm)
            root = self._root[name]
            # the hand's Jacobian at the object's centre of mass: the object is carried by the hand, not jointed to it
            hand = int(model.site_bodyid[info.site_id])
            mujoco.mj_jac(model, data, self._jac, None, data.subtree_com[root], hand)
            weight = -model.body_subtreemass[root] * self._gravity  # the force that holds it up [N]
            data.qfrc_applied[dofs] = self._jac[:, dofs].T @ weight
            self.held[arm] = name
