"""One verification or run of a task file, from source to report.

The steps the CLI chains: check the file (no physics), pick the task, expand
defines, compile the tree, load the scene, seed and settle the simulation,
estimate W_est, verify on W_model, and (for ``run``) execute in MuJoCo.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from arms_bt.dsl.checker import check_file
from arms_bt.dsl.expand import expand_task
from arms_bt.errors import InputError, TaskFailed
from arms_bt.executive.plan import Failure
from arms_bt.observe.report import Report

if TYPE_CHECKING:
    from arms_bt.dsl.ast import Program, Task
    from arms_bt.execution.sim import Simulation
    from arms_bt.executive.execute import Executor
    from arms_bt.executive.plan import BehStep, Plan
    from arms_bt.executive.tree import TaskRoot
    from arms_bt.observe.recording import Recorder
    from arms_bt.scene.model import SceneModel


@dataclass(frozen=True)
class Request:
    path: Path
    task: str | None
    seed: int = 0
    noise: float = 0.0
    report: Path | None = None
    rerun: Path | None = None  # write a rerun recording here
    spawn: bool = False  # or stream it to a live rerun viewer
    realtime: bool = False  # execute no faster than real time


def load_task(path: Path, task: str | None) -> tuple[Program, Task, Path]:
    """Checked program, the chosen expanded task and the scene's path; InputError otherwise."""
    result = check_file(path)
    if not result.ok:
        raise InputError(f"{path}: {len(result.diagnostics)} error(s)", diagnostics=result.diagnostics)
    program, scene = result.program, result.scene
    assert program is not None and scene is not None  # a clean check has both
    names = [t.name.text for t in program.tasks]
    if task is None:
        if len(names) != 1:
            raise InputError(f"{path} holds {len(names)} tasks; choose one with --task: {', '.join(names)}")
        task = names[0]
    elif task not in names:
        raise InputError(f"{path} has no task {task!r}; its tasks: {', '.join(names)}")
    return program, expand_task(program, task), scene.path


class Session:
    """Holds what a verify or run builds, so that an interrupt can still report."""

    def __init__(self, request: Request, command: str, scenes: dict[Path, SceneModel] | None = None) -> None:
        self.request = request
        self.scenes = scenes  # a long-lived worker's cache: each scene loaded once, shared by its sessions
        _, self.task, self.scene_path = load_task(request.path, request.task)
        self.report = Report(self.task.name.text, str(request.path), command, request.seed, request.noise)
        self.sim: Simulation | None = None  # set by verify(); the CLI holds its arms on an interrupt
        self.executor: Executor | None = None
        self.recorder: Recorder | None = None

    def verify(self) -> tuple[TaskRoot, Plan]:
        from arms_bt.execution.estimator import Estimator
        from arms_bt.execution.sim import Simulation
        from arms_bt.executive.context import PlanningContext
        from arms_bt.executive.tree import compile_task
        from arms_bt.executive.verify import Verifier
        from arms_bt.scene.model import SceneModel

        t0 = time.perf_counter()
        root = compile_task(self.task)
        scene = self.scenes.get(self.scene_path) if self.scenes is not None else None
        if scene is None:
            scene = SceneModel(self.scene_path)
            if self.scenes is not None:
                self.scenes[self.scene_path] = scene
        self.sim = sim = Simulation(scene, self.request.seed)
        self.estimator = Estimator(sim, self.request.noise, self.request.seed)
        self.ctx = PlanningContext(scene, self.request.seed)
        if self.request.rerun is not None or self.request.spawn:
            from arms_bt.observe.recording import Recorder

            name = f"{self.task.name.text}-seed{self.request.seed}"
            self.recorder = recorder = Recorder(scene, self.request.rerun, self.request.spawn, name=name)
            recorder.log_tree(root, sim.time)
            recorder.sample(sim.data)
            sim.observers.append(recorder.sample)
        w0 = self.estimator.estimate()
        plan = Verifier(self.ctx).verify(root, w0)
        if self.recorder is not None:
            self.recorder.log_plan(plan, self._site_positions, sim.time)
        self.report.timings["verify"] = round(time.perf_counter() - t0, 4)
        self.report.add_plan(plan)
        if plan.final is None:
            self.report.set_failure(plan.failures[-1] if plan.failures else Failure(root.node_id, "nothing to verify", {}))
            raise TaskFailed(f"verification failed at {self._failure_text()}")
        self.report.status = "success"
        return root, plan

    def _site_positions(self, step: BehStep) -> list[np.ndarray]:
        """The tool site's positions along a step's path, about every 20 ms of motion, shape (3,) each."""
        ik, qpos = self.ctx.ik[step.arm], self.ctx.qpos(step.before)
        return [ik.fk(q, qpos)[:3, 3] for q in step.path.q[::10]] + [ik.fk(step.path.q[-1], qpos)[:3, 3]]

    def close(self) -> None:
        """Flush and close the recording, if any (also after a failure or an interrupt)."""
        if self.recorder is not None:
            self.recorder.close()
            self.recorder = None

    def run(self) -> None:
        from arms_bt.executive.execute import Executor, tick_to_end
        from arms_bt.executive.success import check_placed
        from arms_bt.executive.worlds import PhysicalWorld
        from arms_bt.manipulation.behaviours import REGISTRY

        root, plan = self.verify()
        sim = self.sim
        assert sim is not None
        self.report.status = "failure"
        t0 = time.perf_counter()
        if self.request.realtime:
            sim.realtime()
        self.executor = executor = Executor(self.ctx, plan, PhysicalWorld(sim, self.estimator),
                                            on_event=self.recorder.log_event if self.recorder else None)
        try:
            status = tick_to_end(root, executor)
        finally:
            self.report.timings["execute"] = round(time.perf_counter() - t0, 4)
            self.report.simulated_time = round(sim.time, 4)
            self.report.events = [e.__dict__ for e in executor.events]
        sim.hold()
        sim.run(0.5)
        final_places = {s.objects[0]: s.objects[1] for s in executor.steps.values() if REGISTRY[s.behaviour].kind == "place"}
        checks = [check_placed(sim, obj, surface) for obj, surface in final_places.items()]  # each object's last place
        self.report.final_check = [c.__dict__ | {"ok": c.ok} for c in checks]
        if status.value != "SUCCESS":
            self.report.set_failure(executor.failure or Failure(root.node_id, "the tree failed", {}))
            raise TaskFailed(f"execution failed at {self._failure_text()}")
        bad = [c for c in checks if not c.ok]
        if bad:
            c = bad[0]
            why = ", ".join(w for w, ok in (("not inside", c.inside), ("not at rest", c.at_rest), ("touched by a hand", c.untouched)) if not ok)
            self.report.set_failure(Failure(root.node_id, f"final check: {c.object} on {c.surface}: {why}", {}))
            raise TaskFailed(f"final check: {c.object} on {c.surface}: {why}")
        self.report.status = "success"

    def _failure_text(self) -> str:
        f = self.report.failure or {}
        return f"{f.get('node')}: {f.get('reason')}"
