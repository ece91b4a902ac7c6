"""ESTIMATE WORLD STATE on the real (simulated) world: W_est read from MuJoCo.

Movable objects' positions get Gaussian noise of ``noise`` metres per axis,
their orientations a rotation whose axis-angle vector has ``10 * noise``
radians per axis (fixed objects such as the table and the tray are known
from the scene model, and so is a movable object while an active weld
equality holds its root body, like a nut still on its thread); joint
values are read exactly (encoders); the grasp state Gr comes from contacts: a
hand holds an object when both of its finger pads touch it.
"""

from __future__ import annotations

import mujoco
import numpy as np

from arms_bt.execution.sim import Simulation
from arms_bt.world.pose import inv
from arms_bt.world.state import Grasp, WorldState

ORIENTATION_NOISE_PER_METRE = 10.0  # [rad per m of position noise]


class Estimator:
    def __init__(self, sim: Simulation, noise: float, seed: int) -> None:
        self.sim = sim
        self.noise = float(noise)
        self.rng = np.random.default_rng([seed, 7919])
        m = sim.model
        weld = mujoco.mjtEq.mjEQ_WELD
        self._welds = {
            name: [e for e in range(m.neq) if m.eq_type[e] == weld and root in (m.eq_obj1id[e], m.eq_obj2id[e])]
            for name, obj in sim.scene.objects.items()
            for root in [int(m.body_rootid[obj.body_id])]
        }

    def _fixed_now(self, name: str) -> bool:
        return any(self.sim.data.eq_active[e] for e in self._welds[name])

    def _noisy(self, T: np.ndarray) -> np.ndarray:
        if self.noise <= 0:
            return T
        out = T.copy()
        out[:3, 3] += self.rng.normal(0.0, self.noise, 3)
        rotvec = self.rng.normal(0.0, ORIENTATION_NOISE_PER_METRE * self.noise, 3)
        angle = float(np.linalg.norm(rotvec))
        if angle > 0:
            q = np.empty(4)
            mujoco.mju_axisAngle2Quat(q, rotvec / angle, angle)
            R = np.empty(9)
            mujoco.mju_quat2Mat(R, q)
            out[:3, :3] = R.reshape(3, 3) @ T[:3, :3]
        return out

    def estimate(self) -> WorldState:
        sim, scene = self.sim, self.sim.scene
        objects = {}
        for name, obj_info in scene.objects.items():
            T = sim.object_pose(name)
            objects[name] = self._noisy(T) if obj_info.qpos_adr is not None and not self._fixed_now(name) else T
        arms = {a: sim.data.qpos[info.qpos_adr].copy() for a, info in scene.arms.items()}
        grippers = {a: float(sim.data.qpos[info.finger_qpos_adr].mean()) for a, info in scene.arms.items()}
        grasps = []
        for a, info in scene.arms.items():
            for name, obj in scene.objects.items():
                if obj.qpos_adr is None:
                    continue
                if sim.touching(info.pad_geoms, obj.geoms) == info.pad_geoms:
                    grasps.append(Grasp(a, name, inv(sim.site_pose(a)) @ objects[name]))
        return WorldState(objects, arms, grippers, tuple(grasps), sim.links())
