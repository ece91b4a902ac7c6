"""The compiled servo loop bound to one simulation: what ``servo_kernel.servo`` needs of MuJoCo's memory.

A servo update in Python costs some 10 us beside MuJoCo's 100 (five steps); a pick and place makes about 700 of
them, plus the monitor's check after each. :class:`CompiledServo` runs the updates between two looks of the
monitor in compiled code instead (see ``servo_kernel``): the same writes, the same MuJoCo calls, the same state
after each update. It needs four things that MuJoCo's Python bindings do not hand out, and checks each once
against what the bindings say before it is used; where any check fails (another MuJoCo layout, no library file
found; or ``ARMS_BT_SERVO=python`` in the environment) :func:`bind` gives None and the Python loop runs as before:

- the C addresses of ``mj_step`` and ``mj_jac``, from the library file that the bindings load;
- ``mjData.ncon`` (and ``ne, nf, nl, nefc`` after it, to check the place): the first field after the timers;
- the contact array, which MuJoCo keeps at the start of mjData's arena: a view from contact 0's geom pair;
- simulated time, which the kernel advances as MuJoCo does (``time += timestep``) and which is compared with
  ``data.time`` after every run.
"""

from __future__ import annotations

import ctypes
import os
import sys
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING

import mujoco
import numpy as np
from numpy.typing import NDArray

from arms_bt import interrupts, settings
from arms_bt.errors import ArmsBtError
from arms_bt.outcomes import ExitCode
from arms_bt.planning.compiled import kernel

if TYPE_CHECKING:
    from arms_bt.physics.sim import Simulation

__all__ = ["CompiledServo", "bind"]

DONE, PAIRS, WARNING, TRACKING, DUE = 0, 1, 2, 3, 4  # why the kernel's run of updates stopped (servo_kernel.servo)




class _LogMessage(ctypes.Structure):  # the leading fields of MuJoCo's mjLogMessage (mjtype.h)
    _fields_ = [("level", ctypes.c_int), ("topic", ctypes.c_int), ("subject", ctypes.c_char * 1024)]


_LOG_HANDLER = ctypes.CFUNCTYPE(None, ctypes.POINTER(_LogMessage))
_LOG_ERROR = 3  # mjLOG_ERROR
_handlers: list[object] = []  # the installed handler and the one before it (kept referenced)


def _install_log_handler(lib: ctypes.CDLL) -> None:
    """MuJoCo's global log handler, for what it says inside the kernel (calls through the bindings have their own).

    MuJoCo's own handler ends the process at an error (a stack overflow, say) without a word to Python, and an
    error handler must not return; this one first runs interrupts.last_words (the command line's: hold the arms,
    close the recording, write the final report saying why), then exits with ExitCode.INTERNAL. Warnings go to the
    handler that was there before.
    """
    set_handler = lib.mju_setLogHandler
    set_handler.restype, set_handler.argtypes = ctypes.c_void_p, [ctypes.c_void_p]

    def handle(message: ctypes._Pointer[_LogMessage]) -> None:
        if message.contents.level != _LOG_ERROR:
            previous(message)
            return
        text = message.contents.subject.decode(errors="replace")
        for hook in interrupts.last_words:
            try:
                hook(text)
            except BaseException:  # noqa: BLE001 - nothing may keep the process from ending here
                pass
        print(f"arms-bt: internal error: MuJoCo: {text}", file=sys.stderr, flush=True)
        os._exit(ExitCode.INTERNAL)

    ours = _LOG_HANDLER(handle)
    previous = _LOG_HANDLER(set_handler(ctypes.cast(ours, ctypes.c_void_p)))
    _handlers.extend((ours, previous))


@cache
def _functions() -> tuple[int, int] | None:
    """The addresses of mj_step and mj_jac in the MuJoCo library that the bindings use (None: no library file);
    MuJoCo's log handler is ours from then on (_install_log_handler)."""
    for path in sorted(Path(mujoco.__file__).parent.glob("libmujoco*")):
        try:
            lib = ctypes.CDLL(str(path))  # already loaded by the bindings: the same library, not a second copy
            functions = (ctypes.cast(lib.mj_step, ctypes.c_void_p).value or 0, ctypes.cast(lib.mj_jac, ctypes.c_void_p).value or 0)
            _install_log_handler(lib)
            return functions
        except (OSError, AttributeError):
            continue
    return None


def _ints(address: int, count: int) -> NDArray[np.int32]:
    out: NDArray[np.int32] = np.ctypeslib.as_array((ctypes.c_int32 * count).from_address(address))
    return out


class CompiledServo:
    def __init__(self, sim: Simulation, functions: tuple[int, int], counts: NDArray[np.int32]) -> None:
        m, d = sim.model, sim.data
        self.sim = sim
        self._kernel = kernel().servo
        self._fn = np.array([functions[0], functions[1], m._address, d._address], dtype=np.int64)
        self._counts = counts
        self._con: NDArray[np.int32] | None = None  # from contact 0's geom pair on: found once MuJoCo has a contact
        self._con_stride = 0
        self._jac = np.zeros((3, m.nv))
        self._clock = np.array([0.0, m.opt.timestep])
        # views of MjData's arrays, read once (each read of an MjData attribute makes a new array object)
        self._views = (d.ctrl, d.qpos, d.subtree_com, d.qfrc_applied)
        self._warn = d.warning.number  # the warning counters (int32, every 8 bytes)
        self._no_trace = np.zeros((0, 0))

    def _contacts(self) -> NDArray[np.int32]:
        """The int32 view of MuJoCo's contact array from contact 0's geom pair (found at the first contact)."""
        if self._con is None:
            d = self.sim.data
            if not d.ncon:
                return self._counts  # not read while there is no contact
            geom = d.contact.geom
            stride = geom.strides[0]
            if stride % 4 or geom.strides[1] != 4:
                raise ArmsBtError(f"MuJoCo's contact layout is not the one the compiled servo reads (strides {geom.strides})")
            start = geom.ctypes.data
            end = d.contact.dist.ctypes.data + d.narena  # contact 0's first field is the arena's first byte
            self._con = _ints(start, (end - start) // 4)
            self._con_stride = stride // 4
            view = self._con[: d.ncon * self._con_stride].reshape(d.ncon, self._con_stride)[:, :2]
            if not np.array_equal(view, geom):
                raise ArmsBtError("MuJoCo's contact array is not where the compiled servo reads it")
        return self._con

    def run(self, samples: NDArray[np.float64], k: int, stop: int, ctrl_idx: NDArray[np.int64], stride: int,
            q_idx: NDArray[np.int64], bound: float, t_stop: float) -> tuple[int, bool]:
        """Updates k .. stop - 1 of ``samples``, up to the first that the monitor must look at: (the next update,
        whether the monitor must look at the last one)."""
        sim = self.sim
        d = sim.data
        if self._counts[0] != d.ncon:
            raise ArmsBtError("MuJoCo's contact count is not where the compiled servo reads it")
        # (the ahead-of-time build checks no argument's type: an int32 index array would be read as int64)
        ctrl_idx, q_idx = np.asarray(ctrl_idx, dtype=np.int64), np.asarray(q_idx, dtype=np.int64)
        pay_i, pay_w, pay_adr = sim.payload.plan_arrays(sim)
        ctrl, qpos, com, qfrc = self._views
        self._fn[2] = sim.model._address  # (a friction perturbation gives the run a copy of the model)
        clock = self._clock
        clock[0] = d.time
        trace = sim.trace
        if trace is None:
            trace_ctrl = trace_qfrc = self._no_trace
        else:
            trace_ctrl, trace_qfrc = np.empty((stop - k, len(ctrl))), np.empty((stop - k, len(qfrc)))
        k_next, why = self._kernel(self._fn, ctrl, ctrl_idx, samples, k, stop, stride, qpos, q_idx, bound, pay_i, pay_w,
                                   pay_adr, com, qfrc, self._jac, self._counts, self._contacts(), self._con_stride,
                                   self._warn, clock, t_stop, trace_ctrl, trace_qfrc)
        if clock[0] != d.time:
            raise ArmsBtError(f"the compiled servo's clock ({clock[0]!r}) left MuJoCo's ({d.time!r})")
        if trace is not None:
            for row in range(k_next - k):
                trace(stride, trace_ctrl[row], trace_qfrc[row])
        sim.steps += (k_next - k) * stride
        sim.generation += 1
        generation = sim.generation
        for observe in sim.observers:  # none was due before this update (the kernel stopped at the first due)
            observe(d)
        # the monitor looks where the kernel saw something new, or an observer wrote a new state (a perturbation)
        return k_next, why not in (DONE, DUE) or sim.generation != generation


def bind(sim: Simulation) -> CompiledServo | None:
    """The compiled servo for ``sim``, or None where MuJoCo's memory is not laid out as the kernel reads it (or
    ``ARMS_BT_SERVO=python`` asks for the Python loop)."""
    if settings.python_servo():
        return None
    functions = _functions()
    if functions is None or not all(functions):
        return None
    d = sim.data
    timers = d.timer.duration
    counts = _ints(timers.ctypes.data + timers.strides[0] * timers.shape[0], 5)
    if counts.tolist() != [d.ncon, d.ne, d.nf, d.nl, d.nefc]:
        return None
    return CompiledServo(sim, functions, counts)
