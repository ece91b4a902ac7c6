"""The arm controllers' payload compensation: gravity feed-forward for what a hand holds.

The arms are position-controlled with gravity compensation of their own
links (``gravcomp`` in the MJCF); a held object's weight is not in it, and
a 0.8 kg impact driver held at arm's length makes the hand sag by about a
centimetre, more than a socket's seat allows. Industrial arms take a payload
setting for this; here the controller reads what each hand holds from touch
(both finger pads on the object, as the estimator reads Gr) and adds the
joint torques J^T (m g) that hold that object's weight up, at its centre of
mass, to the arm's joints through ``qfrc_applied``. It runs before each
slice of physics (Simulation.controllers); nothing else writes those joints'
applied forces.
"""

from __future__ import annotations

import mujoco
import numpy as np

from arms_bt.scene.model import SceneModel

__all__ = ["PayloadCompensation"]


class PayloadCompensation:
    def __init__(self, scene: SceneModel) -> None:
        m = scene.model
        self.scene = scene
        self._movable = [(name, int(m.body_rootid[o.body_id])) for name, o in scene.objects.items() if o.qpos_adr is not None]
        self._gravity = m.opt.gravity.copy()
        self._jac = np.zeros((3, m.nv))
        self.held: dict[str, str] = {}  # arm -> the object it compensates for now

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData, touching) -> None:  # noqa: ANN001 - Simulation.touching
        for arm, info in self.scene.arms.items():
            dofs = info.dof_adr
            data.qfrc_applied[dofs] = 0.0
            self.held.pop(arm, None)
            for name, root in self._movable:
                if touching(info.pad_geoms, self.scene.objects[name].geoms) != info.pad_geoms:
                    continue
                # the hand's Jacobian at the object's centre of mass: the object is carried by the hand, not jointed to it
                hand = int(model.site_bodyid[info.site_id])
                mujoco.mj_jac(model, data, self._jac, None, data.subtree_com[root], hand)
                weight = -model.body_subtreemass[root] * self._gravity  # the force that holds it up [N]
                data.qfrc_applied[dofs] = self._jac[:, dofs].T @ weight
                self.held[arm] = name
                break
