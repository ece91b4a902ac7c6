"""Collision checking of one arm against the world with coal.

The shapes are MuJoCo's own collision primitives (boxes, capsules, spheres,
cylinders, the floor plane) turned into coal geometries, so coal and MuJoCo
check the same shapes, and the pairs checked are those MuJoCo would check
(same body, parent-child, contype/conaffinity and <exclude> filtering).
Forward kinematics is MuJoCo's ``mj_kinematics`` on a private MjData.

Broad phase: coal's broad-phase managers need each moving object's transform
and AABB pushed from Python on every check (three calls per geom), which cost
three quarters of a check here. Instead one vectorised NumPy pass over
MuJoCo's bounding spheres (``geom_rbound``) keeps only the pairs that can
touch; coal's narrow phase (precomputed ``ComputeCollision`` functors) then
decides those pairs exactly.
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


def _as_slice(index: NDArray[np.int64]) -> slice | NDArray[np.int64]:
    if len(index) and np.all(np.diff(index) == 1):
        return slice(int(index[0]), int(index[-1]) + 1)
    return index


def _pose(d: mujoco.MjData, i: int, body: bool = False) -> Mat4:
    T = np.eye(4)
    T[:3, :3] = (d.xmat if body else d.geom_xmat)[i].reshape(3, 3)
    T[:3, 3] = (d.xpos if body else d.geom_xpos)[i]
    return T


class ArmCollisionChecker:
    """Is the arm collision-free at joint values q (7,), given the rest of the scene?

    The rest of the scene (the other arm, objects) is fixed at ``qpos`` for the
    checker's lifetime; build one per planning query. ``ignore_objects`` are
    left out entirely (the object a grasp is about to touch, say).
    """

    def __init__(
        self, scene: SceneModel, arm: str, qpos: NDArray[np.float64],
        held: Held | None = None, margin: float = PLANNING_MARGIN,
        ignore_objects: frozenset[str] = frozenset(),
    ) -> None:
        m = scene.model
        self.scene, self.arm, self.margin = scene, scene.arms[arm], margin
        self._site = self.arm.site_id
        self._data = d = mujoco.MjData(m)
        d.qpos[:] = qpos
        mujoco.mj_kinematics(m, d)
        held_geoms = frozenset(collidable_geoms(m)) & scene.objects[held.object].geoms if held else frozenset()  # not visual-only geoms
        ignored = set(held_geoms).union(*(scene.objects[n].geoms for n in ignore_objects))
        self._arm_geoms = [g for g in collidable_geoms(m) if g in self.arm.geoms]
        static = [g for g in collidable_geoms(m) if g not in self.arm.geoms and g not in ignored and coal_shape(m, g) is not None]
        # Held geoms: fixed transforms from the tool site.
        self._held_T: list[Mat4] = []
        if held:
            T_world_body = _pose(d, scene.objects[held.object].body_id, body=True)
            self._held_T = [held.T_site_object @ np.linalg.inv(T_world_body) @ _pose(d, g) for g in sorted(held_geoms)]
        held_list = sorted(held_geoms)
        movers = self._arm_geoms + held_list  # index i < n_arm: an arm geom; else a held geom
        self._n_arm = len(self._arm_geoms)
        # ComputeCollision keeps raw pointers to the shapes: they must live as long as the checker.
        self._shapes = shapes = {g: coal_shape(m, g) for g in movers + static}
        hand = self.arm.hand_geoms
        n_mov, ns = len(movers), len(static)
        # One flat list of candidate pairs (a, b) over the point buffer [movers..., statics...].
        pairs = [(i, j) for i, a in enumerate(self._arm_geoms) for j, b in enumerate(self._arm_geoms)
                 if i < j and mujoco_checks_pair(m, a, b)]
        pairs += [(i, self._n_arm + k) for i, a in enumerate(self._arm_geoms) if a not in hand for k in range(len(held_list))]
        planes = {j for j, g in enumerate(static) if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE}
        pairs += [(i, n_mov + j) for i in range(n_mov) for j in range(ns) if j not in planes]
        plane_pairs = [(i, j) for i in range(n_mov) for j in sorted(planes)]
        rb = np.concatenate([[m.geom_rbound[g] for g in movers], [m.geom_rbound[g] for g in static]])
        self._buf = np.zeros((n_mov + ns, 3))
        self._buf[n_mov:] = d.geom_xpos[static].reshape(-1, 3)
        # Planes (the floor) by signed distance: mover i may touch plane p when n_p . c_i < offset_p + rbound_i + margin.
        plane_ids = sorted(planes)
        self._plane_normals = np.array([d.geom_xmat[static[j]].reshape(3, 3)[:, 2] for j in plane_ids]).reshape(-1, 3)
        offsets = np.array([d.geom_xpos[static[j]] @ n for j, n in zip(plane_ids, self._plane_normals)])
        self._plane_reach = offsets[None, :] + rb[:n_mov, None] + margin  # (mover, plane), row-major as plane_pairs
        geom_of = movers + static
        self._fns = [coal.ComputeCollision(shapes[geom_of[a]], shapes[geom_of[b]]) for a, b in pairs]
        self._plane_fns = [coal.ComputeCollision(shapes[movers[a]], shapes[static[j]]) for a, j in plane_pairs]
        self._plane_j = [n_mov + j for _, j in plane_pairs]
        self._plane_a = [a for a, _ in plane_pairs]
        # The pairs as a (mover, point) matrix: reach2 is the squared distance of their bounding spheres
        # (-1 where a pair is not checked), pair_index the pair's number in self._fns.
        self._reach2 = np.full((n_mov, n_mov + ns), -1.0)
        index = np.full((n_mov, n_mov + ns), -1, dtype=int)
        for k, (a, b) in enumerate(pairs):
            self._reach2[a, b] = (rb[a] + rb[b] + margin) ** 2
            index[a, b] = k
        self._pair_index = index
        # slices where the arm's joints and geoms are contiguous (they are for an attached arm), else index arrays
        self._qpos_slice = _as_slice(self.arm.qpos_adr)
        self._arm_rows = _as_slice(np.array(self._arm_geoms, dtype=int))
        self._sq = np.einsum("ij,ij->i", self._buf, self._buf)
        self._pair_list = pairs
        self._static_tf = {n_mov + j: coal.Transform3s(d.geom_xmat[g].reshape(3, 3), d.geom_xpos[g].copy()) for j, g in enumerate(static)}
        # One transform per mover, updated in place (five times cheaper than a new Transform3s) when first needed in a check.
        self._mover_tf = [coal.Transform3s() for _ in range(n_mov)]
        self._mover_stamp = [-1] * n_mov
        self._n_mov = n_mov
        self._request = coal.CollisionRequest()
        self._request.security_margin = margin
        self._result = coal.CollisionResult()
        self.checks = 0

    def _rotation(self, i: int) -> NDArray[np.float64]:
        d = self._data
        if i < self._n_arm:
            return d.geom_xmat[self._arm_geoms[i]].reshape(3, 3)
        return d.site_xmat[self._site].reshape(3, 3) @ self._held_T[i - self._n_arm][:3, :3]

    def _transform(self, i: int) -> coal.Transform3s:
        if i >= self._n_mov:
            return self._static_tf[i]
        tf = self._mover_tf[i]
        if self._mover_stamp[i] != self.checks:
            tf.setTransform(self._rotation(i), self._buf[i])
            self._mover_stamp[i] = self.checks
        return tf

    def valid(self, q: NDArray[np.float64]) -> bool:
        """True when the arm (and what it holds) keeps ``margin`` from everything at q."""
        self.checks += 1
        d, buf = self._data, self._buf
        d.qpos[self._qpos_slice] = q
        mujoco.mj_kinematics(self.scene.model, d)
        buf[: self._n_arm] = d.geom_xpos[self._arm_rows]
        if self._held_T:
            R_s, p_s = d.site_xmat[self._site].reshape(3, 3), d.site_xpos[self._site]
            for k, T in enumerate(self._held_T):
                buf[self._n_arm + k] = R_s @ T[:3, 3] + p_s
        n = self._n_mov
        sq = self._sq  # squared norms of all points: statics fixed, movers refreshed here
        movers = buf[:n]
        sq[:n] = np.einsum("ij,ij->i", movers, movers)
        d2 = sq[:n, None] + sq[None, :] - 2.0 * (movers @ buf.T)  # |a - b|^2 for every mover a and point b
        near = self._pair_index[d2 < self._reach2].tolist()
        request, result, tf = self._request, self._result, self._transform
        # The result is empty on entry: it is cleared only after a hit, right before returning.
        for k in near:
            a, b = self._pair_list[k]
            if self._fns[k](tf(a), tf(b), request, result):
                result.clear()
                return False
        if self._plane_fns:
            for k in np.flatnonzero(movers @ self._plane_normals.T < self._plane_reach).tolist():
                if self._plane_fns[k](tf(self._plane_a[k]), self._static_tf[self._plane_j[k]], request, result):
                    result.clear()
                    return False
        return True
