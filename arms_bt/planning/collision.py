"""Collision checking of one arm against the world with coal.

The shapes are MuJoCo's own collision primitives (boxes, capsules, spheres,
cylinders, the floor plane) turned into coal geometries, so coal and MuJoCo
check the same shapes, and the pairs checked are those MuJoCo would check
(same body, parent-child and contype/conaffinity filtering). Forward
kinematics is MuJoCo's ``mj_kinematics`` on a private MjData.
"""

from __future__ import annotations

from dataclasses import dataclass

import coal
import mujoco
import numpy as np
from numpy.typing import NDArray

from arms_bt.scene.model import SceneModel
from arms_bt.world.pose import Mat4

PLANNING_MARGIN = 0.005  # [m] clearance demanded while planning


@dataclass(frozen=True)
class Held:
    """An object carried by the planned arm: its geoms move with the site."""

    object: str
    T_site_object: Mat4


def coal_shape(model: mujoco.MjModel, g: int) -> coal.CollisionGeometry | None:
    t, s = int(model.geom_type[g]), model.geom_size[g]
    G = mujoco.mjtGeom
    if t == G.mjGEOM_BOX:
        return coal.Box(2 * s[0], 2 * s[1], 2 * s[2])
    if t == G.mjGEOM_CAPSULE:
        return coal.Capsule(s[0], 2 * s[1])
    if t == G.mjGEOM_SPHERE:
        return coal.Sphere(s[0])
    if t == G.mjGEOM_CYLINDER:
        return coal.Cylinder(s[0], 2 * s[1])
    if t == G.mjGEOM_PLANE:
        return coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0)
    return None


def mujoco_checks_pair(model: mujoco.MjModel, g1: int, g2: int) -> bool:
    """Whether MuJoCo's collision filter lets geoms g1 and g2 collide."""
    b1, b2 = int(model.geom_bodyid[g1]), int(model.geom_bodyid[g2])
    if b1 == b2:
        return False
    if not (model.geom_contype[g1] & model.geom_conaffinity[g2] or model.geom_contype[g2] & model.geom_conaffinity[g1]):
        return False
    w1, w2 = int(model.body_weldid[b1]), int(model.body_weldid[b2])
    if w1 == w2:
        return False
    p1, p2 = int(model.body_weldid[model.body_parentid[w1]]), int(model.body_weldid[model.body_parentid[w2]])
    if (p1 == w2 and w2 != 0) or (p2 == w1 and w1 != 0):
        return False
    sig = (min(b1, b2) << 16) | max(b1, b2)
    return sig not in {int(x) for x in model.exclude_signature}


def collidable_geoms(model: mujoco.MjModel) -> list[int]:
    return [g for g in range(model.ngeom) if model.geom_contype[g] or model.geom_conaffinity[g]]


class ArmCollisionChecker:
    """Is the arm collision-free at joint values q (7,), given the rest of the scene?

    The rest of the scene (the other arm, objects) is fixed at ``qpos`` for the
    checker's lifetime; build one per planning query.
    """

    def __init__(
        self, scene: SceneModel, arm: str, qpos: NDArray[np.float64],
        held: Held | None = None, margin: float = PLANNING_MARGIN,
        ignore_objects: frozenset[str] = frozenset(),
    ) -> None:
        m = scene.model
        self.scene, self.arm = scene, scene.arms[arm]
        self._data = mujoco.MjData(m)
        self._data.qpos[:] = qpos
        mujoco.mj_kinematics(m, self._data)
        self.held = held
        held_geoms = scene.objects[held.object].geoms if held else frozenset()
        ignored = set(held_geoms)
        for name in ignore_objects:
            ignored |= scene.objects[name].geoms
        moving = [g for g in collidable_geoms(m) if g in self.arm.geoms]
        static = [g for g in collidable_geoms(m) if g not in self.arm.geoms and g not in ignored]
        self._request = coal.CollisionRequest()
        self._request.security_margin = margin
        self._moving = [(g, coal.CollisionObject(coal_shape(m, g))) for g in moving]
        self._held: list[tuple[Mat4, coal.CollisionObject]] = []
        if held:
            body = scene.objects[held.object].body_id
            T_world_body = _geom_or_body_pose(self._data, body, is_body=True)
            for g in sorted(held_geoms):
                T_body_geom = np.linalg.inv(T_world_body) @ _geom_or_body_pose(self._data, g)
                self._held.append((held.T_site_object @ T_body_geom, coal.CollisionObject(coal_shape(m, g))))
        self._static = coal.DynamicAABBTreeCollisionManager()
        self._static_objects = []
        for g in static:
            shape = coal_shape(m, g)
            if shape is None:
                continue
            obj = coal.CollisionObject(shape)
            obj.setTransform(coal.Transform3s(self._data.geom_xmat[g].reshape(3, 3), self._data.geom_xpos[g]))
            obj.computeAABB()
            self._static_objects.append(obj)
        for obj in self._static_objects:
            self._static.registerObject(obj)
        self._static.setup()
        self._mover = coal.DynamicAABBTreeCollisionManager()
        movers = [o for _, o in self._moving] + [o for _, o in self._held]
        for obj in movers:
            self._mover.registerObject(obj)
        self._mover.setup()
        index = {g: i for i, (g, _) in enumerate(self._moving)}
        self._self_pairs = [
            (coal.ComputeCollision(self._moving[index[a]][1].collisionGeometry(), self._moving[index[b]][1].collisionGeometry()), index[a], index[b])
            for a in moving for b in moving if a < b and mujoco_checks_pair(m, a, b)
        ]
        hand = self.arm.hand_geoms
        for hi, (_, obj) in enumerate(self._held):
            for a in moving:
                if a not in hand:
                    self._self_pairs.append((coal.ComputeCollision(self._moving[index[a]][1].collisionGeometry(), obj.collisionGeometry()), index[a], len(self._moving) + hi))
        self.checks = 0

    def _place(self, q: NDArray[np.float64]) -> list[coal.Transform3s]:
        d, m = self._data, self.scene.model
        d.qpos[self.arm.qpos_adr] = q
        mujoco.mj_kinematics(m, d)
        transforms = []
        for g, obj in self._moving:
            tf = coal.Transform3s(d.geom_xmat[g].reshape(3, 3), d.geom_xpos[g])
            obj.setTransform(tf)
            obj.computeAABB()
            transforms.append(tf)
        if self._held:
            T_world_site = np.eye(4)
            T_world_site[:3, :3] = d.site_xmat[self.arm.site_id].reshape(3, 3)
            T_world_site[:3, 3] = d.site_xpos[self.arm.site_id]
            for T_site_geom, obj in self._held:
                T = T_world_site @ T_site_geom
                tf = coal.Transform3s(T[:3, :3], T[:3, 3])
                obj.setTransform(tf)
                obj.computeAABB()
                transforms.append(tf)
        self._mover.update()
        return transforms

    def valid(self, q: NDArray[np.float64]) -> bool:
        """True when the arm (and what it holds) touches nothing at q."""
        self.checks += 1
        transforms = self._place(q)
        result = coal.CollisionResult()
        for fn, i, j in self._self_pairs:
            result.clear()
            if fn(transforms[i], transforms[j], self._request, result):
                return False
        callback = coal.CollisionCallBackDefault()
        callback.data.request = self._request
        self._static.collide(self._mover, callback)
        return not callback.data.result.isCollision()


def _geom_or_body_pose(d: mujoco.MjData, i: int, is_body: bool = False) -> Mat4:
    T = np.eye(4)
    if is_body:
        T[:3, :3] = d.xmat[i].reshape(3, 3)
        T[:3, 3] = d.xpos[i]
    else:
        T[:3, :3] = d.geom_xmat[i].reshape(3, 3)
        T[:3, 3] = d.geom_xpos[i]
    return T
