"""The execution monitor: what W_est shows while a motion runs, against what verification predicted.

Each phase declares what it expects (:class:`~arms_bt.physics.watch.Watch`):
the objects that stay in the hand, and whether the arm may touch anything
at all. :meth:`Monitor.check` reads the estimator's tactile Gr (both pads on
the object) and MuJoCo's contact list and joint encoders, never a
perturbation's own record, and gives the first violation as a
:class:`~arms_bt.reasons.Rejection`:

- ``LOST_GRASP``: an object the phase keeps is no longer held by the hand (or by
  one of the other hands that the phase says keep it too);
- ``SLIPPED``: where the phase watches slip, a kept object's in-hand offset in W_est has moved from its
  value when the phase began by more than SLIP_BOUND / SLIP_ANGLE_BOUND beyond six sigmas of noise;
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
from arms_bt.physics.estimator import ORIENTATION_NOISE_PER_METRE, Estimator
from arms_bt.physics.sim import Simulation
from arms_bt.physics.watch import Watch
from arms_bt.reasons import Reason, Rejection
from arms_bt.scene.model import as_slice
from arms_bt.world.pose import angle_between, distance

__all__ = ["TRACKING_BOUND", "Monitor", "MotionStopped"]

TRACKING_BOUND = 0.25  # [rad] commanded sample minus measured joint value, beyond which the arm is not following
SLIP_BOUND = 0.01  # [m] an object watched for slip may move this far in the hand (beyond the estimate's noise)
SLIP_ANGLE_BOUND = 0.1  # [rad] and turn this far
_largest = np.maximum.reduce  # ndarray.max() without its Python wrapper (a check runs at every servo update)
_LATCHING = (mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL, mujoco.mjtWarning.mjWARN_BADQACC,
             mujoco.mjtWarning.mjWARN_CONTACTFULL, mujoco.mjtWarning.mjWARN_CNSTRFULL)


class MotionStopped(ArmsBtError):
    """A motion was stopped (by the monitor) or never started (refused by the safety check) at simulated time ``time``."""

    def __init__(self, rejection: Rejection, time: float, moving: bool = True) -> None:
        super().__init__(f"{rejection} at t={time:.3f} s")
        self.rejection, self.time = rejection, time
        self.moving = moving  # False: refused before its first sample was sent (nothing to hold)


class Monitor:
    """Checks one arm's phase at a time; ``enabled=False`` watches only MuJoCo's warnings (a baseline).

    A check runs at every servo update, so it is written for speed: ``begin`` turns the phase's Watch
    into boolean masks over MuJoCo's geoms, and a check reads the contact list as arrays (and the hands'
    grasps through Simulation.held, the one tactile reading of Gr).
    """

    def __init__(self, sim: Simulation, enabled: bool = True, estimator: Estimator | None = None) -> None:
        self.sim, self.enabled, self.estimator = sim, enabled, estimator
        self._slip_from: dict[str, NDArray[np.float64]] = {}  # object -> its in-hand offset when the phase began
        m, scene = sim.model, sim.scene
        self._arm_of = np.full(m.ngeom, -1)
        self._object_of = np.full(m.ngeom, -1)
        self._arms = list(scene.arms)
        self._objects = list(scene.objects)
        for i, info in enumerate(scene.arms.values()):
            self._arm_of[list(info.geoms)] = i
        for i, obj in enumerate(scene.objects.values()):
            self._object_of[list(obj.geoms)] = i
        self._movable = np.array([obj.qpos_adr is not None for obj in scene.objects.values()] + [False])  # [-1]: none
        self._latching = np.array([int(w) for w in _LATCHING])
        self._warning_number = sim.data.warning.number  # a view of MuJoCo's warning counters (read in place)
        self._warnings = self._warning_counts()
        self._warning_bytes = self._warning_number.tobytes()  # every counter as last read: unchanged bytes, no new warning
        self.arm: str | None = None
        self.watch = Watch()
        self.latched: Rejection | None = None
        self._mine = np.zeros(m.ngeom, dtype=bool)
        self._bad: NDArray[np.bool_] | None = None  # [a, b]: a contact between geoms a and b breaks the phase's watch
        self._clear: bytes | None = None
        self._tables: dict[tuple[str, Watch], tuple[slice | NDArray[np.int64], NDArray[np.bool_],
                                                    NDArray[np.bool_] | None]] = {}  # per (arm, Watch), built once
        self._q: slice | NDArray[np.int64] = np.zeros(0, dtype=int)
        self._kept: tuple[tuple[str, str], ...] = ()
        self._held_ok: tuple[tuple[str, str], ...] | None = None

    def _warning_counts(self) -> NDArray[np.int64]:
        return np.asarray(self._warning_number)[self._latching].copy()

    def begin(self, arm: str, watch: Watch) -> None:
        """The phase that starts now: its masks of what is the arm's own and what it must not touch."""
        self.arm, self.watch = arm, watch
        tables = self._tables.get((arm, watch))
        if tables is None:
            tables = self._tables[arm, watch] = self._phase_tables(arm, watch)
        self._q, self._mine, self._bad = tables
        self._clear = None  # the contact pairs last found clear in this phase (the same pairs are clear again)
        self._kept = tuple((hand, obj) for hand in (arm, *watch.also) for obj in watch.keeps)  # what must stay held, in order
        self._held_ok = None  # the last tactile reading that held all of it
        self._slip_from = {}
        if watch.slip and self.estimator is not None:
            for obj in watch.keeps:
                now = self.estimator.in_hand(arm, obj)
                if now is not None:
                    self._slip_from[obj] = now[0]

    def _phase_tables(self, arm: str, watch: Watch) -> tuple[slice | NDArray[np.int64], NDArray[np.bool_],
                                                             NDArray[np.bool_] | None]:
        """For one (arm, Watch), a pure function of the scene: the arm's qpos addresses, its own geoms (which side
        of a contact is the arm's), and the table over geom pairs of the contacts that break the watch (None: no
        contact is watched)."""
        me = self._arms.index(arm)
        info = self.sim.scene.arms[arm]
        q = as_slice(info.qpos_adr)  # a slice reads qpos without a copy
        ngeom = len(self._arm_of)
        kept = self._of_objects(watch.keeps)
        if watch.contact_free:
            mine = (self._arm_of == me) | kept  # the arm and what it holds
            foreign = ~mine  # anything else
        elif watch.touches is not None:
            allowed = self._of_objects((*watch.keeps, *watch.touches))
            mine = self._arm_of == me
            foreign = ((self._arm_of >= 0) & (self._arm_of != me)) | (self._movable[self._object_of] & ~allowed)
        else:
            mine = foreign = np.zeros(ngeom, dtype=bool)
        # one table over geom pairs: a contact is bad when one side is the arm's own and the other foreign
        bad = np.outer(mine, foreign)
        return q, mine, ((bad | bad.T) if bad.any() else None)

    def _of_objects(self, names: tuple[str, ...]) -> NDArray[np.bool_]:
        """The geoms that belong to any of the objects ``names``."""
        out = np.zeros(len(self._object_of), dtype=bool)
        for name in names:
            out |= self._object_of == self._objects.index(name)
        return out

    def check(self, q_cmd: NDArray[np.float64] | None = None) -> Rejection | None:
        """The first violation now of the current phase's expectations, or None."""
        if self.latched is None and self._warning_number.tobytes() != self._warning_bytes:
            self._warning_bytes = self._warning_number.tobytes()  # some counter grew: was it one that latches?
            counts = self._warning_counts()
            which = [w.name for w, a, b in zip(_LATCHING, counts, self._warnings) if a != b]
            if which:
                self.latched = Rejection(Reason.UNSTABLE, ", ".join(which))
        if self.latched is not None:
            return self.latched
        if not self.enabled or self.arm is None:
            return None
        if self._kept:
            held = self.sim.held()  # both pads on the object: the tactile Gr that the estimator reads too
            if held is not self._held_ok:  # the reading changed since it last had every kept object in its hands
                lost = next(((hand, obj) for hand, obj in self._kept if (hand, obj) not in held), None)
                if lost is not None:
                    hand, obj = lost
                    return Rejection(Reason.LOST_GRASP, obj if hand == self.arm else f"{obj} (out of the {hand} hand)")
                self._held_ok = held
        if self._slip_from:
            slipped = self._slipped()
            if slipped is not None:
                return slipped
        d = self.sim.data
        if self._bad is not None and d.ncon:
            pairs, key = self.sim.contact_pairs()
            if key != self._clear:
                bad = self._bad[pairs[:, 0], pairs[:, 1]]
                if bad.any():
                    k = int(np.argmax(bad))
                    a, b = int(pairs[k, 0]), int(pairs[k, 1])
                    ours, other = (a, b) if self._mine[a] else (b, a)
                    return Rejection(Reason.UNPLANNED_CONTACT, f"{self._name(ours)} with {self._name(other)}")
                self._clear = key
        if q_cmd is not None:
            err = np.abs(d.qpos[self._q] - q_cmd)
            if _largest(err) > TRACKING_BOUND:
                j = int(np.argmax(err))
                return Rejection(Reason.TRACKING, f"joint {j + 1} {err[j]:.2f} rad behind")
        return None

    def _slipped(self) -> Rejection | None:
        assert self.estimator is not None and self.arm is not None
        for obj, T0 in self._slip_from.items():
            now = self.estimator.in_hand(self.arm, obj)
            if now is None:
                continue  # not held any more: LOST_GRASP says so
            T, sigma = now
            moved, turned = distance(T0, T), angle_between(T0, T)
            if moved > SLIP_BOUND + 6 * sigma or turned > SLIP_ANGLE_BOUND + 6 * ORIENTATION_NOISE_PER_METRE * sigma:
                return Rejection(Reason.SLIPPED, f"{obj} moved {moved * 1000:.0f} mm and turned {np.degrees(turned):.0f} deg "
                                                 f"in the {self.arm} hand")
        return None

    def _name(self, g: int) -> str:
        if self._object_of[g] >= 0:
            return self._objects[self._object_of[g]]
        m = self.sim.model
        return m.body(int(m.geom_bodyid[g])).name or "world"
