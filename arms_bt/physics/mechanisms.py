"""The mechanisms inside a scene's objects, run by the Simulation before every physics step.

Nothing else writes what these write: no behaviour sets a socket motor or
switches an equality. A scene declares its mechanisms in ``<custom>`` (the
numbers are read from the compiled MjModel, so MuJoCo must be loaded) and
names their parts by convention:

``arms_bt:trigger:TOOL`` = ``on off speed``
    A trigger switch. The slide joint ``TOOL/trigger`` (0 = released) runs the
    velocity actuator ``TOOL/socket_motor`` at ``speed`` [rad/s] once it is
    pressed past ``on`` [m] and stops it when it is back below ``off`` [m].

``arms_bt:engage:TOOL`` = ``angle lateral press angle_out lateral_out press_out``
    The socket ``TOOL/socket`` (a hinge about the tool's axis, a body of the
    same name whose geoms are the socket, a site of the same name on its seat
    with z out of the tool) floats on the slide ``TOOL/socket_slide``
    (positive = pushed into the tool). The socket is *engaged* on a nut when,
    read from MuJoCo: the nut is still on its thread, the socket axis is
    within ``angle`` [rad] of the nut's axis (pointing into it), the seat
    centre lies within ``lateral`` [m] of the nut's axis, the float is pushed
    in by at least ``press`` [m], and a socket geom touches a nut geom. It
    stays engaged while the looser ``*_out`` limits hold. While engaged, the
    joint equality ``TOOL/drive`` (joint1: the nut's hinge, joint2: the
    socket's hinge) couples the two turns, offset to the angles at which the
    socket seated; the socket motor then turns the nut through it (and the
    nut's reaction reaches the tool through the socket).

``arms_bt:thread_length:NUT`` = ``length``
    A nut on a thread: hinge ``NUT/turn``, slide ``NUT/rise`` along the bolt
    axis (coupled by a joint equality in the scene), a weld ``NUT/hold`` of
    its carrier to the fixture and an inactive joint equality ``NUT/lock`` on
    ``NUT/turn`` alone. When the rise reaches ``length`` [m] the nut is off
    the thread: ``NUT/hold`` is switched off and ``NUT/lock`` on (fixed at
    the turn where the nut left, and the rise with it), for good: from then on the nut is one rigid
    body on its carrier's free joint.

Engaging writes the offset of ``TOOL/drive`` and releasing that of
``NUT/lock`` into ``model.eq_data``; the Simulation therefore steps a
private copy of the scene's MjModel.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from arms_bt.errors import InputError

__all__ = ["Mechanisms", "SocketDrive", "Thread", "TriggerSwitch"]

_PREFIX = "arms_bt:"


def _numerics(model: mujoco.MjModel, kind: str) -> dict[str, np.ndarray]:
    out = {}
    for i in range(model.nnumeric):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_NUMERIC, i) or ""
        if name.startswith(_PREFIX + kind + ":"):
            adr, size = model.numeric_adr[i], model.numeric_size[i]
            out[name[len(_PREFIX + kind) + 1:]] = model.numeric_data[adr : adr + size].copy()
    return out


def _id(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str, what: str) -> int:
    i = mujoco.mj_name2id(model, kind, name)
    if i < 0:
        raise InputError(f"{what} needs a {kind.name[6:].lower()} named {name!r}, which the scene lacks")
    return int(i)


def _values(values: np.ndarray, n: int, what: str) -> tuple[float, ...]:
    if len(values) != n:
        raise InputError(f"{what} must hold {n} numbers, got {len(values)}")
    return tuple(float(v) for v in values)


@dataclass
class TriggerSwitch:
    """The trigger of ``tool``: sets the socket motor's speed from the trigger's travel."""

    tool: str
    qpos_adr: int
    ctrl: int
    on: float
    off: float
    speed: float
    running: bool = False

    def step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        travel = float(data.qpos[self.qpos_adr])
        self.running = travel >= self.on or (self.running and travel > self.off)
        data.ctrl[self.ctrl] = self.speed if self.running else 0.0


@dataclass
class Thread:
    """A nut on a bolt: released (its hold weld switched off) when the rise reaches ``length``."""

    nut: str
    turn_qpos: int
    rise_qpos: int
    turn_joint: int
    hold_eq: int
    lock_eq: int
    length: float
    body: int
    geoms: frozenset[int]
    released: bool = False

    def step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        if not self.released and data.qpos[self.rise_qpos] >= self.length:
            self.released = True
            t = self.turn_qpos
            model.eq_data[self.lock_eq, 0] = data.qpos[t] - model.qpos0[t]
        if self.released:
            data.eq_active[self.hold_eq] = 0
            data.eq_active[self.lock_eq] = 1

    def on_thread(self, data: mujoco.MjData) -> bool:
        return not self.released and bool(data.eq_active[self.hold_eq])

    def rise(self, data: mujoco.MjData) -> float:
        """How far [m] the nut has come along the bolt from where it started."""
        return float(data.qpos[self.rise_qpos])


@dataclass
class SocketDrive:
    """The socket of ``tool`` and the nut it may drive (see the module docstring)."""

    tool: str
    thread: Thread
    socket_qpos: int
    slide_qpos: int
    site: int
    geoms: frozenset[int]
    drive_eq: int
    engage: tuple[float, float, float]  # angle [rad], lateral [m], press [m]
    stay: tuple[float, float, float]
    engaged: bool = False

    def alignment(self, data: mujoco.MjData) -> tuple[float, float, float]:
        """(axis angle [rad], lateral offset [m], float compression [m]) of the socket on the nut."""
        j = self.thread.turn_joint
        axis, anchor = data.xaxis[j], data.xanchor[j]  # the nut's axis, out of the fixture
        z = data.site_xmat[self.site].reshape(3, 3)[:, 2]
        angle = float(np.arccos(np.clip(-z @ axis, -1.0, 1.0)))
        r = data.site_xpos[self.site] - anchor
        lateral = float(np.linalg.norm(r - (r @ axis) * axis))
        return angle, lateral, float(data.qpos[self.slide_qpos])

    def _touching(self, data: mujoco.MjData) -> bool:
        nut = self.thread.geoms
        for c in data.contact[: data.ncon]:
            g1, g2 = int(c.geom1), int(c.geom2)
            if (g1 in self.geoms and g2 in nut) or (g2 in self.geoms and g1 in nut):
                return True
        return False

    def step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        angle, lateral, press = self.alignment(data)
        if not self.thread.on_thread(data):
            ok = False
        elif self.engaged:
            a, lat, p = self.stay
            ok = angle <= a and lateral <= lat and press >= p
        else:
            a, lat, p = self.engage
            ok = angle <= a and lateral <= lat and press >= p and self._touching(data)
            if ok:  # seat the coupling at the angles where the socket met the nut
                t, s = self.thread.turn_qpos, self.socket_qpos
                model.eq_data[self.drive_eq, 0] = (data.qpos[t] - model.qpos0[t]) - (data.qpos[s] - model.qpos0[s])
        self.engaged = ok
        data.eq_active[self.drive_eq] = int(ok)


class Mechanisms:
    """Every mechanism a scene declares; ``step`` runs them all."""

    def __init__(self, model: mujoco.MjModel) -> None:
        J, A, E = mujoco.mjtObj.mjOBJ_JOINT, mujoco.mjtObj.mjOBJ_ACTUATOR, mujoco.mjtObj.mjOBJ_EQUALITY
        self.triggers: dict[str, TriggerSwitch] = {}
        for tool, v in _numerics(model, "trigger").items():
            what = f"arms_bt:trigger:{tool}"
            on, off, speed = _values(v, 3, what)
            j = _id(model, J, f"{tool}/trigger", what)
            self.triggers[tool] = TriggerSwitch(tool, int(model.jnt_qposadr[j]), _id(model, A, f"{tool}/socket_motor", what), on, off, speed)
        self.threads: dict[str, Thread] = {}
        for nut, v in _numerics(model, "thread_length").items():
            what = f"arms_bt:thread_length:{nut}"
            (length,) = _values(v, 1, what)
            turn, rise = _id(model, J, f"{nut}/turn", what), _id(model, J, f"{nut}/rise", what)
            body = int(model.jnt_bodyid[turn])
            geoms = frozenset(g for g in range(model.ngeom) if int(model.geom_bodyid[g]) == body)
            self.threads[nut] = Thread(nut, int(model.jnt_qposadr[turn]), int(model.jnt_qposadr[rise]), turn,
                                       _id(model, E, f"{nut}/hold", what), _id(model, E, f"{nut}/lock", what),
                                       length, body, geoms)
        by_turn = {t.turn_joint: t for t in self.threads.values()}
        self.drives: dict[str, SocketDrive] = {}
        for tool, v in _numerics(model, "engage").items():
            what = f"arms_bt:engage:{tool}"
            a0, l0, p0, a1, l1, p1 = _values(v, 6, what)
            eq = _id(model, E, f"{tool}/drive", what)
            thread = by_turn.get(int(model.eq_obj1id[eq]))
            if model.eq_type[eq] != mujoco.mjtEq.mjEQ_JOINT or thread is None:
                raise InputError(f"{what}: equality {tool}/drive must couple a declared nut's turn (joint1) to the socket")
            sock = _id(model, J, f"{tool}/socket", what)
            body = _id(model, mujoco.mjtObj.mjOBJ_BODY, f"{tool}/socket", what)
            geoms = frozenset(g for g in range(model.ngeom) if int(model.geom_bodyid[g]) == body and model.geom_contype[g])
            self.drives[tool] = SocketDrive(
                tool, thread, int(model.jnt_qposadr[sock]),
                int(model.jnt_qposadr[_id(model, J, f"{tool}/socket_slide", what)]),
                _id(model, mujoco.mjtObj.mjOBJ_SITE, f"{tool}/socket", what), geoms, eq,
                (a0, l0, p0), (a1, l1, p1),
            )

    def __bool__(self) -> bool:
        return bool(self.triggers or self.threads or self.drives)

    def step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Run every mechanism once; call before each ``mj_step``."""
        for trigger in self.triggers.values():
            trigger.step(model, data)
        for thread in self.threads.values():
            thread.step(model, data)
        for drive in self.drives.values():
            drive.step(model, data)
