"""The JSON report of a verification or a run."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from arms_bt.executive.plan import Failure, Plan


@dataclass
class Report:
    task: str
    file: str
    command: str  # "verify" or "run"
    seed: int
    noise: float
    status: str = "failure"  # success, failure or interrupted
    timings: dict[str, float] = field(default_factory=dict)  # [s] verify, execute
    behaviours: list[dict[str, Any]] = field(default_factory=list)
    routes: dict[str, str] = field(default_factory=dict)
    failure: dict[str, Any] | None = None
    route_failures: list[dict[str, Any]] = field(default_factory=list)
    final_check: list[dict[str, Any]] = field(default_factory=list)
    events: list[dict[str, Any]] = field(default_factory=list)
    simulated_time: float = 0.0  # [s]

    def add_plan(self, plan: Plan) -> None:
        self.behaviours = [
            {
                "node": s.node, "behaviour": s.behaviour, "objects": list(s.objects), "arm": s.arm,
                "candidate": s.member.candidate, "planning_time": round(s.planning_time, 4),
                "path_waypoints": len(s.waypoints), "path_duration": round(s.path.duration, 3),
            }
            for s in plan.steps.values()
        ]
        self.routes = dict(plan.routes)
        self.route_failures = [asdict(f) for f in plan.failures]

    def set_failure(self, failure: Failure) -> None:
        self.failure = asdict(failure)

    def to_json(self) -> str:
        return json.dumps(asdict(self), indent=2, sort_keys=False) + "\n"

    def write(self, path: Path | None) -> None:
        if path is not None:
            tmp = Path(str(path) + ".tmp")
            tmp.write_text(self.to_json())
            tmp.replace(path)


def comparable(report: dict[str, Any]) -> dict[str, Any]:
    """A report without its timings, for 'same seed, same outcome' comparisons."""
    out = {k: v for k, v in report.items() if k not in ("timings",)}
    out["behaviours"] = [{k: v for k, v in b.items() if k != "planning_time"} for b in report.get("behaviours", [])]
    return out
