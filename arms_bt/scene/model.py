"""A loaded MuJoCo scene and the name lookups that the rest of arms-bt needs.

Conventions a robot model follows (models/robot/wam_arm.xml attached with a
prefix per arm): joints ``ARM/j1`` .. ``ARM/j7``, fingers ``ARM/finger_a`` and
``ARM/finger_b``, position actuators with the joints' names and ``ARM/grip``,
the tool-centre site ``ARM/grasp`` (z: approach, y: closing direction) and
the finger pads ``ARM/pad_a``, ``ARM/pad_b``. The trigger finger is the
slide joint ``ARM/trigger`` (along the site's +z, 0 = retracted) with the
position actuator ``ARM/trigger`` and the pad geom ``ARM/trigger_pad``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray

from arms_bt.errors import InputError
from arms_bt.scene.declaration import SceneDeclaration, load_declaration

ARM_DOF = 7
GRIP_OPEN = 0.05  # [m] finger travel when open
GRIP_CLOSED = 0.0
TRIGGER_RETRACTED = 0.0  # [m] trigger finger travel: 0 is in the palm, clear of any grasped object
TRIGGER_EXTENDED = 0.06  # [m] its full travel along the approach direction


@dataclass(frozen=True)
class ArmInfo:
    name: str
    qpos_adr: NDArray[np.int64]  # shape (7,)
    dof_adr: NDArray[np.int64]  # shape (7,)
    ctrl_adr: NDArray[np.int64]  # shape (7,)
    grip_ctrl: int
    finger_qpos_adr: NDArray[np.int64]  # shape (2,)
    trigger_qpos_adr: int  # the trigger finger's slide joint
    trigger_dof_adr: int
    trigger_ctrl: int  # its position actuator
    trigger_pad: int  # its pad geom
    lower: NDArray[np.float64]  # joint limits [rad], shape (7,)
    upper: NDArray[np.float64]
    site_id: int
    pad_geoms: frozenset[int]
    hand_geoms: frozenset[int]  # palm, pads and trigger pad
    geoms: frozenset[int]  # every geom of the arm
    bodies: frozenset[int]

    def hand_ctrl(self, actuator: str) -> int:
        """The actuator index of one of the hand's actuators (``grip``, ``trigger``)."""
        if actuator == "grip":
            return self.grip_ctrl
        if actuator == "trigger":
            return self.trigger_ctrl
        raise InputError(f"the {self.name} hand has no {actuator!r} actuator")


@dataclass(frozen=True)
class ObjectInfo:
    name: str
    body_id: int
    geoms: frozenset[int]
    qpos_adr: int | None  # address of the free joint it moves on (its root body's), else None
    dof_adr: int | None


class SceneModel:
    """An MjModel with its declaration, arms and objects resolved by name."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path).resolve()
        self.declaration: SceneDeclaration = load_declaration(self.path)
        try:
            # MuJoCo resolves nested asset paths correctly only from an absolute path.
            self.model = mujoco.MjModel.from_xml_path(str(self.path))
        except ValueError as exc:
            raise InputError(f"{self.path}: cannot load scene: {exc}") from None
        self.arms = {name: self._arm(name) for name in self.declaration.arms}
        self.objects = {name: self._object(name) for name in self.declaration.objects}
        self._rest = mujoco.MjData(self.model)  # the scene at qpos0: fixed frames (shoulders, surfaces) are read here
        mujoco.mj_kinematics(self.model, self._rest)
        self.home = self._custom_numeric("arms_bt:home", np.zeros(ARM_DOF))
        self.surfaces = self._surfaces()

    @property
    def name(self) -> str:
        return self.declaration.name

    def _id(self, kind: mujoco.mjtObj, name: str) -> int:
        i = mujoco.mj_name2id(self.model, kind, name)
        if i < 0:
            raise InputError(f"{self.path}: the scene has no {kind.name[5:].lower()} named {name!r}")
        return int(i)

    def _arm(self, arm: str) -> ArmInfo:
        m = self.model
        J = mujoco.mjtObj.mjOBJ_JOINT
        joints = [self._id(J, f"{arm}/j{i}") for i in range(1, ARM_DOF + 1)]
        fingers = [self._id(J, f"{arm}/finger_a"), self._id(J, f"{arm}/finger_b")]
        trigger = self._id(J, f"{arm}/trigger")
        A = mujoco.mjtObj.mjOBJ_ACTUATOR
        G = mujoco.mjtObj.mjOBJ_GEOM
        base = self._id(mujoco.mjtObj.mjOBJ_BODY, f"{arm}/link1")
        bodies = frozenset(b for b in range(m.nbody) if _is_descendant(m, b, base))
        geoms = frozenset(g for g in range(m.ngeom) if int(m.geom_bodyid[g]) in bodies)
        hand = self._id(mujoco.mjtObj.mjOBJ_BODY, f"{arm}/link7")
        hand_bodies = {b for b in bodies if _is_descendant(m, b, hand)}
        return ArmInfo(
            name=arm,
            qpos_adr=np.array([m.jnt_qposadr[j] for j in joints]),
            dof_adr=np.array([m.jnt_dofadr[j] for j in joints]),
            ctrl_adr=np.array([self._id(A, f"{arm}/j{i}") for i in range(1, ARM_DOF + 1)]),
            grip_ctrl=self._id(A, f"{arm}/grip"),
            finger_qpos_adr=np.array([m.jnt_qposadr[j] for j in fingers]),
            trigger_qpos_adr=int(m.jnt_qposadr[trigger]),
            trigger_dof_adr=int(m.jnt_dofadr[trigger]),
            trigger_ctrl=self._id(A, f"{arm}/trigger"),
            trigger_pad=self._id(G, f"{arm}/trigger_pad"),
            lower=m.jnt_range[joints, 0].copy(),
            upper=m.jnt_range[joints, 1].copy(),
            site_id=self._id(mujoco.mjtObj.mjOBJ_SITE, f"{arm}/grasp"),
            pad_geoms=frozenset({self._id(G, f"{arm}/pad_a"), self._id(G, f"{arm}/pad_b")}),
            hand_geoms=frozenset(g for g in geoms if int(m.geom_bodyid[g]) in hand_bodies),
            geoms=geoms,
            bodies=bodies,
        )

    def _object(self, name: str) -> ObjectInfo:
        """An object's body; a movable one moves on the free joint of its root body.

        The root is the body itself or, for an object nested in a free body (the nut in its carrier,
        which turns and rises on inner joints), its top-level ancestor: with the inner joints at
        qpos0 the object's frame is the root's, so writing a pose into the root's free joint places
        the object there (as planning does).
        """
        m = self.model
        body = self._id(mujoco.mjtObj.mjOBJ_BODY, name)
        geoms = frozenset(g for g in range(m.ngeom) if _is_descendant(m, int(m.geom_bodyid[g]), body))
        root = int(m.body_rootid[body])
        qadr = dadr = None
        if m.body_jntnum[root] == 1 and m.jnt_type[m.body_jntadr[root]] == mujoco.mjtJoint.mjJNT_FREE:
            j = m.body_jntadr[root]
            qadr, dadr = int(m.jnt_qposadr[j]), int(m.jnt_dofadr[j])
        return ObjectInfo(name=name, body_id=body, geoms=geoms, qpos_adr=qadr, dof_adr=dadr)

    def arm_names(self) -> tuple[str, ...]:
        return tuple(self.arms)

    def arm_base(self, arm: str) -> NDArray[np.float64]:
        """World position [m] of the arm's shoulder (its first joint), shape (3,)."""
        return self._rest.xpos[self._id(mujoco.mjtObj.mjOBJ_BODY, f"{arm}/link1")].copy()

    def T_object_site(self, obj: str, site: str) -> NDArray[np.float64]:
        """Where the site ``site`` is in the frame of object ``obj``, at the scene's rest configuration, (4, 4)."""
        d, s = self._rest, self._id(mujoco.mjtObj.mjOBJ_SITE, site)
        b = self.objects[obj].body_id
        T_wb, T_ws = np.eye(4), np.eye(4)
        T_wb[:3, :3], T_wb[:3, 3] = d.xmat[b].reshape(3, 3), d.xpos[b]
        T_ws[:3, :3], T_ws[:3, 3] = d.site_xmat[s].reshape(3, 3), d.site_xpos[s]
        return np.linalg.inv(T_wb) @ T_ws

    def site_at_rest(self, site: str) -> NDArray[np.float64] | None:
        """T_world_site of a fixed site at the scene's rest configuration, or None if there is none of that name."""
        s = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SITE, site)
        if s < 0:
            return None
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = self._rest.site_xmat[s].reshape(3, 3), self._rest.site_xpos[s]
        return T

    def numeric(self, name: str) -> NDArray[np.float64]:
        """A ``<numeric>`` of the scene's ``<custom>`` (``arms_bt:...``); InputError naming it if missing."""
        value = self._custom_numeric(name, np.empty(0))
        if not len(value):
            raise InputError(f"{self.path}: the scene declares no <numeric name={name!r}>")
        return value

    def _custom_numeric(self, name: str, default: NDArray[np.float64]) -> NDArray[np.float64]:
        i = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_NUMERIC, name)
        if i < 0:
            return default
        adr, size = self.model.numeric_adr[i], self.model.numeric_size[i]
        return self.model.numeric_data[adr : adr + size].copy()

    def _surfaces(self) -> dict[str, NDArray[np.float64]]:
        """T_object_surface of every object with a site ``NAME_surface`` (where a place puts things)."""
        m, d = self.model, self._rest
        out = {}
        for name, obj in self.objects.items():
            s = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"{name}_surface")
            if s < 0:
                continue
            T_wb, T_ws = np.eye(4), np.eye(4)
            T_wb[:3, :3], T_wb[:3, 3] = d.xmat[obj.body_id].reshape(3, 3), d.xpos[obj.body_id]
            T_ws[:3, :3], T_ws[:3, 3] = d.site_xmat[s].reshape(3, 3), d.site_xpos[s]
            out[name] = np.linalg.inv(T_wb) @ T_ws
        return out


def _is_descendant(m: mujoco.MjModel, body: int, ancestor: int) -> bool:
    while body > 0:
        if body == ancestor:
            return True
        body = int(m.body_parentid[body])
    return ancestor == 0


def as_slice(adr: NDArray[np.int64]) -> slice | NDArray[np.int64]:
    """Consecutive addresses as a slice (NumPy reads and writes a slice in place, an index array by copying)."""
    a = np.asarray(adr)
    return slice(int(a[0]), int(a[-1]) + 1) if len(a) and bool((np.diff(a) == 1).all()) else a
