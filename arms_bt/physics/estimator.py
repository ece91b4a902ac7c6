"""ESTIMATE WORLD STATE on the real (simulated) world: W_est read from MuJoCo.

Movable objects' positions get Gaussian noise of ``noise`` metres per axis,
their orientations a rotation whose axis-angle vector has ``10 * noise``
radians per axis (fixed objects such as the table and the tray are known
from the scene model, and so is a movable object while an active weld
equality holds its root body, like a nut still on its thread); joint
values are read exactly (encoders); the grasp state Gr comes from contacts: a
hand holds an object when both of its finger pads touch it (two hands may hold
one object: Gr then has both, each with its own in-hand offset). An object at rest
on a surface is estimated with the tilt its support gives it (the noise turns
it about the vertical only), so that position noise does not become tilt, and
from RESTING_LOOKS looks averaged (a still object is seen in several frames:
``noise`` is the sigma of one look, so its estimate's sigma is half of it). A held object's
pose is its hand's pose composed with its in-hand offset, the mean of every
observation since the grasp closed (``observe`` runs after every slice of a
motion, ``estimate`` once more).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from arms_bt.physics.sim import Simulation
from arms_bt.world.pose import angle_between, distance, from_quat, inv, quat
from arms_bt.world.state import Grasp, WorldState

ORIENTATION_NOISE_PER_METRE = 10.0  # [rad per m of position noise]
SLIP_DISTANCE = 0.002  # [m] an in-hand sample this far from the mean (beyond noise) means the object moved in the hand
SLIP_ANGLE = 0.03  # [rad]
RESTING_SPEED = 0.01  # [m/s] an object slower than this, touching a surface, rests on it
IN_HAND_GAIN = 0.1  # weight of a new in-hand sample once the filter has ten
EQUIVALENT_LOOKS = 19  # an exponential average of gain 0.1 has the noise of a mean of 2 / gain - 1 looks
RESTING_LOOKS = 4  # looks averaged for an object at rest on a support (a still scene is seen over several frames)


class Estimator:
    def __init__(self, sim: Simulation, noise: float, seed: int) -> None:
        self.sim = sim
        self.noise = float(noise)
        self.rng = np.random.default_rng([seed, 7919])
        self._in_hand: dict[tuple[str, str], _InHand] = {}  # (hand, held object) -> its in-hand offset filter
        roles = sim.scene.declaration.roles
        self._support_geoms = frozenset().union(*(o.geoms for n, o in sim.scene.objects.items() if "surface" in roles.get(n, ())))
        m = sim.model
        weld = mujoco.mjtEq.mjEQ_WELD
        self._welds = {
            name: [e for e in range(m.neq) if m.eq_type[e] == weld and root in (m.eq_obj1id[e], m.eq_obj2id[e])]
            for name, obj in sim.scene.objects.items()
            for root in [int(m.body_rootid[obj.body_id])]
        }

    def _fixed_now(self, name: str) -> bool:
        return any(self.sim.data.eq_active[e] for e in self._welds[name])

    def _noisy(self, T: np.ndarray, resting: bool = False) -> np.ndarray:
        """T as estimated: one noisy look, or for an object resting on a support the mean of RESTING_LOOKS looks,
        with the support's tilt (noise about z only)."""
        if self.noise <= 0:
            return T
        out = T.copy()
        looks = RESTING_LOOKS if resting else 1
        # the mean of one look is that look (indexing it gives the same numbers, without a reduction)
        shift = self.rng.normal(0.0, self.noise, (looks, 3))
        out[:3, 3] += shift.mean(axis=0) if resting else shift[0]
        rotvec = self.rng.normal(0.0, ORIENTATION_NOISE_PER_METRE * self.noise, (looks, 3))
        rotvec = rotvec.mean(axis=0) if resting else rotvec[0]
        if resting:
            rotvec[:2] = 0.0
        angle = math.sqrt(float(rotvec.dot(rotvec)))  # as np.linalg.norm computes it
        if angle > 0:
            q = np.empty(4)
            mujoco.mju_axisAngle2Quat(q, rotvec / angle, angle)
            R = np.empty(9)
            mujoco.mju_quat2Mat(R, q)
            out[:3, :3] = R.reshape(3, 3) @ T[:3, :3]
        return out

    def _resting(self, name: str) -> bool:
        """At rest and touching a surface (a prior: its tilt is the support's, as the support's contact says)."""
        sim = self.sim
        return sim.object_speed(name) < RESTING_SPEED and bool(sim.touching(sim.scene.objects[name].geoms, self._support_geoms))

    def observe(self) -> None:
        """One look at the hands: every held object's offset from its hand, averaged since it was grasped.

        A held object moves with the hand until Gr changes, so its in-hand offset is filtered over
        the (noisy) observations since the grasp closed: their mean at first, then an exponential
        average with weight IN_HAND_GAIN, which follows an object that creeps in the hand while it
        divides the noise by about 4.4 (sqrt(2 / gain - 1)). A sample far from the filter's value (a slip) starts afresh.
        """
        held = self.sim.held()
        kept: dict[tuple[str, str], _InHand] = {}
        for arm, name in held:  # one filter per hand on the object (two hands carry one object: both are in Gr)
            sample = inv(self.sim.site_pose(arm)) @ self._noisy(self.sim.object_pose(name))
            acc = self._in_hand.get((arm, name))
            if acc is None or acc.jumped(sample, self.noise):
                acc = _InHand(arm)
            acc.add(sample)
            kept[(arm, name)] = acc
        self._in_hand = kept

    def in_hand(self, arm: str, name: str) -> tuple[np.ndarray, float] | None:
        """An object's filtered offset T_site_object in the arm's hand and that offset's sigma [m] per axis (the noise
        of one look over the square root of the looks it weighs: EQUIVALENT_LOOKS at most); None if not held there."""
        acc = self._in_hand.get((arm, name))
        if acc is None:
            return None
        return acc.mean(), self.noise / float(np.sqrt(min(acc.n, EQUIVALENT_LOOKS)))

    def estimate(self) -> WorldState:
        sim, scene = self.sim, self.sim.scene
        self.observe()
        objects = {}
        for name, obj_info in scene.objects.items():
            T = sim.object_pose(name)
            if obj_info.qpos_adr is not None and not self._fixed_now(name):
                T = self._noisy(T, resting=self._resting(name))
            objects[name] = T
        grasps = []
        for (arm, name), acc in sorted(self._in_hand.items(), reverse=True):  # an object two hands hold: the first arm's view
            offset = acc.mean()
            objects[name] = sim.site_pose(arm) @ offset
            grasps.append(Grasp(arm, name, offset))
        arms = {a: sim.data.qpos[info.qpos_adr].copy() for a, info in scene.arms.items()}
        grippers = {a: float(sim.data.qpos[info.finger_qpos_adr].mean()) for a, info in scene.arms.items()}
        return WorldState(objects, arms, grippers, tuple(sorted(grasps, key=lambda g: g.arm)), sim.links())


class _InHand:
    """The filtered offset T_site_object of a held object from its hand."""

    def __init__(self, arm: str) -> None:
        self.arm = arm
        self.n = 0
        self.position = np.zeros(3)
        self.quat = np.zeros(4)
        self._mean: np.ndarray | None = None  # mean() since the last add

    def add(self, T: np.ndarray) -> None:
        q = quat(T)
        if self.n and q @ self.quat < 0:  # the same rotation as -q: average on one side
            q = -q
        self.n += 1
        gain = max(1.0 / self.n, IN_HAND_GAIN)  # the plain mean until it weighs samples less than the gain
        self.position += gain * (T[:3, 3] - self.position)
        self.quat += gain * (q - self.quat)
        self._mean = None

    def mean(self) -> np.ndarray:
        if self._mean is None:
            self._mean = from_quat(self.position, self.quat / math.sqrt(float(self.quat.dot(self.quat))))  # np.linalg.norm's sum
        return self._mean.copy()

    def jumped(self, T: np.ndarray, noise: float) -> bool:
        """Whether a sample lies too far from the mean to be noise (the object moved in the hand)."""
        if not self.n:
            return False
        mean = self.mean()
        return distance(mean, T) > SLIP_DISTANCE + 6 * noise or angle_between(mean, T) > SLIP_ANGLE + 6 * ORIENTATION_NOISE_PER_METRE * noise
