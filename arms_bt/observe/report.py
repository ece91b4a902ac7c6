"""The JSON report of a verification or a run."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from arms_bt.errors import InputError
from arms_bt.executive.plan import BehStep, Failure, Plan
from arms_bt.observe.outputs import write_atomic
from arms_bt.outcomes import RunPhase, RunStatus

if TYPE_CHECKING:
    from arms_bt.world.state import WorldState


@dataclass
class Report:
    task: str
    file: str
    command: str  # "verify" or "run"
    seed: int
    noise: float
    status: RunStatus = RunStatus.FAILURE  # agrees with the exit status (RunStatus.of_exit)
    phase: RunPhase = RunPhase.START_UP  # the phase reached
    error: str | None = None  # for status error: the one-line message
    options: dict[str, Any] = field(default_factory=dict)  # the request's: all_routes; for run perturb, monitor, recovery
    timings: dict[str, float] = field(default_factory=dict)  # [s] verify, execute
    work: dict[str, int] = field(default_factory=dict)  # verification's checks, IK iterations and solves, RRT queries
    behaviours: list[dict[str, Any]] = field(default_factory=list)
    routes: dict[str, str] = field(default_factory=dict)
    route_outcomes: list[dict[str, Any]] = field(default_factory=list)
    failure: dict[str, Any] | None = None
    route_failures: list[dict[str, Any]] = field(default_factory=list)
    final_check: list[dict[str, Any]] = field(default_factory=list)
    events: list[dict[str, Any]] = field(default_factory=list)
    simulated_time: float = 0.0  # [s]
    measured: list[dict[str, Any]] = field(default_factory=list)  # per beh as it starts: W_est against W_model (mm, deg, rad)
    outcomes: dict[str, Any] = field(default_factory=dict)  # per beh that ran: its end-conditions read from physics
    replans: list[dict[str, Any]] = field(default_factory=list)  # during execution: node, why, time, seconds, drift, before/after
    recoveries: list[dict[str, Any]] = field(default_factory=list)  # re-entries into linked groups after a lost fact
    perturbations: list[dict[str, Any]] = field(default_factory=list)  # what --perturb changed, and when

    def add_plan(self, plan: Plan) -> None:
        self.behaviours = [
            {
                "node": s.node, "behaviour": s.behaviour, "objects": list(s.objects), "arm": s.arm,
                "candidate": s.member.id, "planning_time": round(s.planning_time, 4), "work": s.work,
                "path_waypoints": len(s.waypoints), "path_duration": round(s.path.duration, 3),
                "predicted": predicted_facts(s.after),
                # every candidate this node looked at during the search, in order, and what became of it: a
                # linked member that planned but was backtracked over shows "planned" before the one chosen
                "tried": [[t.candidate, str(t.outcome)] for t in plan.tried.get(s.node, [])],
                **({"idle_arm": {"arm": s.member.idle.arm, "to": "rest pose", "path_waypoints": len(s.member.idle.waypoints),
                                 "path_duration": round(s.member.idle.trajectory.duration, 3)}} if s.member.idle is not None else {}),
                **_both_arms(s),
            }
            for s in plan.steps.values()
        ]
        self.routes = dict(plan.routes)
        self.route_outcomes = [o.as_dict() for o in plan.route_outcomes]
        self.route_failures = [f.as_dict() for f in plan.failures]
        self.work = {k: plan.work.get(k, 0) for k in ("checks", "ik_iterations", "ik_solves", "rrt_queries")}

    def set_failure(self, failure: Failure) -> None:
        self.failure = failure.as_dict()

    def to_json(self) -> str:
        return json.dumps(asdict(self), indent=2, sort_keys=False, allow_nan=False) + "\n"

    def write(self, path: Path | None) -> None:
        """Write the report whole or not at all: a unique temporary file in the target's folder, then a rename."""
        if path is None:
            return
        write_atomic(path, self.to_json().encode("utf-8"))


def predicted_facts(world: WorldState) -> dict[str, list[list[str]]]:
    """Gr and L of a world: which hand holds what, which objects are linked."""
    return {"grasps": [[g.arm, g.object] for g in world.grasps], "links": [list(link) for link in world.links]}


def comparable(report: dict[str, Any]) -> dict[str, Any]:
    """A report without its timings, for 'same seed, same outcome' comparisons."""
    out = {k: v for k, v in report.items() if k not in ("timings",)}
    out["behaviours"] = [{k: v for k, v in b.items() if k != "planning_time"} for b in report.get("behaviours", [])]
    out["replans"] = [{k: v for k, v in r.items() if k != "seconds"} for r in report.get("replans", [])]
    return out


def _both_arms(step: BehStep) -> dict[str, Any]:
    """For a behaviour whose own motion moves both arms (a two-hand grasp or carry): the arms and its motion's size."""
    from arms_bt.manipulation.behaviours import implementation

    paths = implementation(step.behaviour).arm_paths(step.member)
    if len(paths) < 2:
        return {}
    return {"arms": list(paths), "motion_waypoints": max(len(p) for p in paths.values())}


def read_report_json(path: Path) -> object:
    """The parsed JSON of a report file (``verify --report``, ``run --report``), not yet checked for its shape;
    InputError (one line) when the file cannot be read or is not JSON. ``render --report`` and ``explain`` read so."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{path}: cannot read the report: {exc.strerror or exc}") from exc
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: not a JSON report: not UTF-8 text") from exc
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}:{exc.lineno}:{exc.colno}: not a JSON report: {exc.msg}") from exc
    except RecursionError as exc:
        raise InputError(f"{path}: not a JSON report: nested too deeply") from exc


def counts_text(counts: Mapping[str, int]) -> str:
    """A failure's candidates by reason, as every command prints them: "7 no IK (contact), 1 in collision with table"."""
    return ", ".join(f"{n} {reason}" for reason, n in counts.items())


def failure_line(failure: Mapping[str, Any], recoveries: Sequence[Mapping[str, Any]] = ()) -> str:
    """The failed node and why, as the one line of a failed verify or run says it (after "verification failed at "
    or "execution failed at "): where recovery had re-entered the group at that node, what sent it there; where
    the node had failed before, what physics showed the first time. Explain rebuilds the same line from a report."""
    text = f"{failure.get('node')}: {failure.get('message') or failure.get('reason')}"
    last = recoveries[-1] if recoveries else None
    if last is not None and last.get("at") == failure.get("node"):
        text += f" (re-entered there after: {last.get('why')})"
    if failure.get("first_cause"):
        text += f"; first: {failure['first_cause']}"
    return text
