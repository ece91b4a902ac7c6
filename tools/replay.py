"""The executive's own overhead: the run's commands replayed through bare mj_step, for tools/bench.py.

``install()`` wraps ``tick_to_end`` (what ``Session.run`` times as "execute") so that the run records
MuJoCo's integration state as execution begins and, after every slice of physics that
``Simulation.step`` takes and after every update of the compiled servo (``Simulation.trace``), the commands
it stepped with (``ctrl``, and ``qfrc_applied``: the payload controller's feed-forward) and the number of
steps, and every ``Simulation.forward`` between
them (a behaviour's end-condition reads the contacts afresh). ``replay()`` then sets a fresh MjData of
the same model to that state and steps the same slices with the same commands through bare
``mujoco.mj_step``: the same motion and the same contacts (the grasp's included), none of the
executive's work (tree, monitor, estimator, servo loop, recording). Its final state is compared
with the run's, so that a replay that diverged is seen (it is bit-identical when nothing else
wrote to the data: no perturbations, no mechanisms, as in pick_place).

The ratio of the run's execution real-time factor to the replay's is the executive's overhead
alone; the ratio to idle stepping of the scene (``idle_stepping``, tools/bench.py's first baseline)
also counts the grasp's contacts, which make each mj_step dearer.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

STATE = mujoco.mjtState.mjSTATE_INTEGRATION


@dataclass
class Trace:
    model: Any = None
    start: np.ndarray | None = None  # integration state as execution began
    end: np.ndarray | None = None  # ... and as it ended
    slices: list[tuple[int, np.ndarray, np.ndarray]] = field(default_factory=list)  # (steps, ctrl, qfrc_applied); 0: mj_forward
    cpu: float = 0.0  # [s] CPU time of the process (every thread: rerun's too) while the tree ran


@dataclass(frozen=True)
class Replayed:
    rtf: float  # real-time factor of the replay (simulated seconds per wall second)
    simulated: float  # [s] simulated during execution (and the replay)
    difference: float  # largest difference of the replay's final integration state from the run's
    cpu_rtf: float  # the replay's simulated seconds per CPU second
    execution_cpu_rtf: float  # the run's: simulated seconds per CPU second of the process while the tree ran


TRACE = Trace()


def _state(model: Any, data: Any) -> np.ndarray:
    out = np.empty(mujoco.mj_stateSize(model, STATE))
    mujoco.mj_getState(model, data, out, STATE)
    return out


def install() -> None:
    """Record the next execution's commands (patches arms_bt.executive.execute.tick_to_end)."""
    from arms_bt.executive import execute

    real = execute.tick_to_end

    def recorded(root: Any, executor: Any, *args: Any, **kwargs: Any) -> Any:
        sim = executor.world.sim
        TRACE.model, TRACE.start, TRACE.slices = sim.model, _state(sim.model, sim.data), []
        step, forward = sim.step, sim.forward

        def logged(n: int = 1) -> None:
            step(n)
            TRACE.slices.append((n, sim.data.ctrl.copy(), sim.data.qfrc_applied.copy()))

        def logged_forward() -> None:
            forward()
            TRACE.slices.append((0, sim.data.ctrl.copy(), sim.data.qfrc_applied.copy()))

        sim.step, sim.forward = logged, logged_forward
        sim.trace = lambda n, ctrl, qfrc: TRACE.slices.append((n, ctrl, qfrc))  # the compiled servo's updates
        cpu = time.process_time()
        try:
            return real(root, executor, *args, **kwargs)
        finally:
            TRACE.cpu = time.process_time() - cpu
            del sim.step, sim.forward  # the class's methods again
            sim.trace = None
            TRACE.end = _state(sim.model, sim.data)

    execute.tick_to_end = recorded


def idle_stepping(seconds: float = 3.0) -> tuple[float, float]:
    """The first baseline: bare mj_step of the tabletop scene at rest (no executive, no Python per step), as
    simulated seconds per wall second and per CPU second."""
    from pathlib import Path

    from arms_bt.physics.sim import Simulation
    from arms_bt.scene.model import SceneModel

    sim = Simulation(SceneModel(Path(__file__).resolve().parents[1] / "models" / "scenes" / "tabletop.xml"), 0)
    n = int(seconds / sim.model.opt.timestep)
    t0, cpu = time.perf_counter(), time.process_time()
    mujoco.mj_step(sim.model, sim.data, nstep=n)
    return seconds / (time.perf_counter() - t0), seconds / (time.process_time() - cpu)


def replay() -> Replayed:
    """The recorded execution's commands stepped again through bare mj_step, timed (wall and CPU)."""
    m = TRACE.model
    if m is None or TRACE.start is None or TRACE.end is None:
        nan = float("nan")
        return Replayed(nan, 0.0, nan, nan, nan)
    d = mujoco.MjData(m)
    mujoco.mj_setState(m, d, TRACE.start, STATE)
    mujoco.mj_forward(m, d)
    t_sim = d.time
    step, forward, ctrl, qfrc = mujoco.mj_step, mujoco.mj_forward, d.ctrl, d.qfrc_applied
    t0, cpu = time.perf_counter(), time.process_time()
    for n, c, f in TRACE.slices:
        ctrl[:] = c
        qfrc[:] = f
        if n:
            step(m, d, nstep=n)
        else:
            forward(m, d)
    wall, cpu = time.perf_counter() - t0, time.process_time() - cpu
    simulated = d.time - t_sim
    return Replayed(simulated / wall, simulated, float(np.max(np.abs(_state(m, d) - TRACE.end))), simulated / max(cpu, 1e-9),
                    simulated / max(TRACE.cpu, 1e-9))
