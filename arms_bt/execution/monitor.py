"""The execution monitor: what W_est shows while a motion runs, against what verification predicted.

Each phase declares what it expects (:class:`~arms_bt.manipulation.phases.Watch`):
the objects that stay in the hand, and whether the arm may touch anything
at all. :meth:`Monitor.check` reads the estimator's tactile Gr (both pads on
the object) and MuJoCo's contact list and joint encoders, never a
perturbation's own record, and gives the first violation as a
:class:`~arms_bt.reasons.Rejection`:

- ``LOST_GRASP``: an object the phase keeps is no longer held by the hand;
- ``UNPLANNED_CONTACT``: during a contact-free (planned) motion the arm, or
  what it holds, touches something other than its own hand's object; during
  a behaviour's own motion the arm touches the other arm or a movable object
  that the behaviour does not name;
- ``TRACKING``: a joint lags its commanded sample by more than TRACKING_BOUND;
- ``UNSTABLE``: MuJoCo raised a warning (NaN or huge accelerations, contact
  or constraint buffers full), which latches until the run ends.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from arms_bt.errors import ArmsBtError
from arms_bt.execution.sim import Simulation
from arms_bt.manipulation.phases import Watch
from arms_bt.reasons import Reason, Rejection

__all__ = ["TRACKING_BOUND", "Monitor", "MotionStopped"]

TRACKING_BOUND = 0.25  # [rad] commanded sample minus measured joint value, beyond which the arm is not following
_LATCHING = (mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL, mujoco.mjtWarning.mjWARN_BADQACC,
             mujoco.mjtWarning.mjWARN_CONTACTFULL, mujoco.mjtWarning.mjWARN_CNSTRFULL)


class MotionStopped(ArmsBtError):
    """A motion was stopped (by the monitor) or never started (refused by the safety check) at simulated time ``time``."""

    def __init__(self, rejection: Rejection, time: float, moving: bool = True) -> None:
        super().__init__(f"{rejection} at t={time:.3f} s")
        self.rejection, self.time = rejection, time
        self.moving = moving  # False: refused before its first sample was sent (nothing to hold)


class Monitor:
    """Checks one arm's phase at a time; ``enabled=False`` watches only MuJoCo's warnings (a baseline)."""

    def __init__(self, sim: Simulation, enabled: bool = True) -> None:
        self.sim, self.enabled = sim, enabled
        m, scene = sim.model, sim.scene
        self._arm_of = np.full(m.ngeom, -1)
        self._object_of = np.full(m.ngeom, -1)
        self._arms = list(scene.arms)
        self._objects = list(scene.objects)
        for i, info in enumerate(scene.arms.values()):
            self._arm_of[list(info.geoms)] = i
        for i, obj in enumerate(scene.objects.values()):
            self._object_of[list(obj.geoms)] = i
        self._movable = [i for i, obj in enumerate(scene.objects.values()) if obj.qpos_adr is not None]
        self._warnings = self._warning_counts()
        self.arm: str | None = None
        self.watch = Watch()
        self.latched: Rejection | None = None

    def _warning_counts(self) -> list[int]:
        return [int(self.sim.data.warning[int(w)].number) for w in _LATCHING]

    def begin(self, arm: str, watch: Watch) -> None:
        self.arm, self.watch = arm, watch

    def check(self, q_cmd: NDArray[np.float64] | None = None) -> Rejection | None:
        """The first violation now of the current phase's expectations, or None."""
        if self.latched is None and self._warning_counts() != self._warnings:
            which = [w.name for w, a, b in zip(_LATCHING, self._warning_counts(), self._warnings) if a != b]
            self.latched = Rejection(Reason.UNSTABLE, ", ".join(which))
        if self.latched is not None:
            return self.latched
        if not self.enabled or self.arm is None:
            return None
        sim, arm = self.sim, self.arm
        for obj in self.watch.keeps:
            if not sim.holds(arm, obj):
                return Rejection(Reason.LOST_GRASP, obj)
        if self.watch.contact_free or self.watch.touches is not None:
            hit = self._unplanned_contact()
            if hit is not None:
                return Rejection(Reason.UNPLANNED_CONTACT, hit)
        if q_cmd is not None:
            err = np.abs(sim.data.qpos[sim.scene.arms[arm].qpos_adr] - q_cmd)
            j = int(np.argmax(err))
            if err[j] > TRACKING_BOUND:
                return Rejection(Reason.TRACKING, f"joint {j + 1} {err[j]:.2f} rad behind")
        return None

    def _unplanned_contact(self) -> str | None:
        """'A with B' for the first contact the phase does not allow.

        A contact-free phase: the arm, or what its hand keeps, touching anything else. Any other phase:
        the arm touching the other arm or a movable object outside the phase's ``touches``.
        """
        d = self.sim.data
        n = d.ncon
        if not n:
            return None
        assert self.arm is not None
        me = self._arms.index(self.arm)
        pairs = d.contact.geom[:n]
        arm_of, object_of = self._arm_of[pairs], self._object_of[pairs]
        if self.watch.contact_free:
            kept = [self._objects.index(o) for o in self.watch.keeps]
            mine = (arm_of == me) | np.isin(object_of, kept)  # the arm and what it holds
            bad = mine[:, 0] ^ mine[:, 1]  # exactly one side is ours: the other is something else
        else:
            assert self.watch.touches is not None
            allowed = [self._objects.index(o) for o in (*self.watch.keeps, *self.watch.touches)]
            foreign = ((arm_of >= 0) & (arm_of != me)) | (np.isin(object_of, self._movable) & ~np.isin(object_of, allowed))
            mine = arm_of == me
            bad = (mine[:, 0] & foreign[:, 1]) | (mine[:, 1] & foreign[:, 0])
        k = int(np.argmax(bad)) if bad.any() else -1
        if k < 0:
            return None
        a, b = (int(g) for g in pairs[k])
        return f"{self._name(a)} with {self._name(b)}"

    def _name(self, g: int) -> str:
        if self._object_of[g] >= 0:
            return self._objects[self._object_of[g]]
        m = self.sim.model
        return m.body(int(m.geom_bodyid[g])).name or "world"
