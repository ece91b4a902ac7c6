"""The failure story of a verify or run report, told for a person (``arms-bt explain``).

Pure: :func:`check_shape` says whether a parsed JSON value is an arms-bt report (InputError if not), and
:func:`story` turns one into lines of text. Neither prints nor touches a file; commands/explain.py does both.
"""

from __future__ import annotations

import shlex
from typing import Any

from arms_bt.errors import InputError
from arms_bt.observe.report import counts_text, failure_line

__all__ = ["check_shape", "rerun_command", "story"]

MAX_ITEMS = 12  # per list (behaviours, search failures, execution events): the rest is counted, not printed
COLLISION = "in collision with "  # str(Rejection(Reason.IN_COLLISION, partner)) starts so (arms_bt/reasons.py)

_LISTS = ("behaviours", "route_outcomes", "route_failures", "final_check", "replans", "recoveries", "perturbations")


def check_shape(data: object) -> dict[str, Any]:
    """``data`` itself if it has the shape of a verify or run report (the fields the story reads); InputError if not."""
    if not isinstance(data, dict):
        raise InputError("not an arms-bt report: the JSON is not an object")
    for key, kind in (("task", str), ("file", str), ("command", str), ("seed", int), ("status", str)):
        if not isinstance(data.get(key), kind) or isinstance(data.get(key), bool):
            raise InputError(f"not an arms-bt report: no {key!r} {'string' if kind is str else 'integer'}")
    if data["command"] not in ("verify", "run"):
        raise InputError(f"not an arms-bt report: 'command' is {data['command']!r}, not 'verify' or 'run'")
    if not isinstance(data.get("noise"), int | float) or isinstance(data.get("noise"), bool):
        raise InputError("not an arms-bt report: no 'noise' number")
    if data.get("failure") is not None and not isinstance(data["failure"], dict):
        raise InputError("not an arms-bt report: 'failure' is not an object or null")
    for key in _LISTS:
        value = data.get(key, [])
        if not isinstance(value, list) or not all(isinstance(item, dict) for item in value):
            raise InputError(f"not an arms-bt report: {key!r} is not a list of objects")
    if not isinstance(data.get("outcomes", {}), dict):
        raise InputError("not an arms-bt report: 'outcomes' is not an object")
    return data


def story(report: dict[str, Any], rerun: str | None = None) -> list[str]:
    """The lines that tell what happened in ``report`` (checked by :func:`check_shape`), and how to see it again.

    ``rerun``: a recording of this job, if the user has one (the report names none): opened, not re-made.
    """
    lines = [_headline(report)]
    failure = report.get("failure")
    if isinstance(failure, dict):
        lines += _candidates(failure, "  ")
    lines += _routes(report)
    lines += _search(report)
    lines += _plan(report)
    lines += _execution(report)
    lines += ["recording:"]
    if rerun is not None:
        lines += [f"  open it: {shlex.join(['rerun', rerun])}"]
    else:
        out = f"{report['task'] or 'task'}-seed{report['seed']}.rrd"
        lines += [f"  record it: {rerun_command(report, out)}", f"  then open it: {shlex.join(['rerun', out])}"]
        if not isinstance(report.get("options"), dict):  # a report of an older arms-bt
            unrecorded = "--monitor, --recovery or --all-routes" if report["command"] == "run" else "--all-routes"
            lines += [f"  (the report does not record {unrecorded}: add it if the job used it)"]
    return lines


def rerun_command(report: dict[str, Any], out: str) -> str:
    """The command line that does the report's job again, with the same perturbations, recording to ``out``."""
    words = ["arms-bt", report["command"], report["file"]]
    if report["task"]:
        words += ["--task", report["task"]]
    words += ["--seed", str(report["seed"]), "--noise", f"{report['noise']:g}"]
    options = report.get("options")
    if isinstance(options, dict):  # the request's own options (arms-bt records them in every report)
        words += ["--scene", str(options["scene"])] if options.get("scene") else []
        words += ["--all-routes"] if options.get("all_routes") else []
        if report["command"] == "run":
            for spec in options.get("perturb") or []:
                words += ["--perturb", str(spec)]
            words += ["--monitor", "off"] if options.get("monitor") is False else []
            words += ["--recovery", "off"] if options.get("recovery") is False else []
    elif report["command"] == "run":  # an older report: the perturbations that were applied
        for p in report.get("perturbations", []):
            if isinstance(p.get("perturbation"), str):
                words += ["--perturb", p["perturbation"]]
    return shlex.join(words + ["--rerun", out])


def failure_text(report: dict[str, Any]) -> str:
    """The one line that verify or run printed for the report's failure (arms_bt/session.py makes it)."""
    f = report.get("failure") or {}
    message = str(f.get("message") or f.get("reason"))
    if report.get("phase") == "execution" and message.startswith("final check: "):
        return f"arms-bt: {message}"
    stage = "verification" if report.get("phase") == "verification" or report["command"] == "verify" else "execution"
    recoveries = (report.get("recoveries") or []) if stage == "execution" else []
    return f"arms-bt: {stage} failed at {failure_line(f, recoveries)}"


def _headline(report: dict[str, Any]) -> str:
    head = f"{report['task'] or report['file']} ({report['command']}, seed {report['seed']}, noise {report['noise']:g}): {report['status']}"
    if report["status"] == "error":
        return f"{head}: arms-bt: {report.get('error') or 'an error'}"
    if report["status"] == "interrupted":
        return f"{head} in phase {report.get('phase', '?')}"
    if report.get("failure"):
        return f"{head}: {failure_text(report)}"
    return head


def _counts(failure: dict[str, Any]) -> dict[str, int]:
    counts = failure.get("counts")
    return {str(k): v for k, v in counts.items() if isinstance(v, int)} if isinstance(counts, dict) else {}


def _candidates(failure: dict[str, Any], indent: str) -> list[str]:
    """The counts of candidates by reason, and the collision partners they name."""
    counts = _counts(failure)
    if not counts:
        return []
    lines = [f"{indent}{failure.get('tried', sum(counts.values()))} candidates: {counts_text(counts)}"]
    hits = [f"{n} with {k[len(COLLISION):]}" for k, n in counts.items() if k.startswith(COLLISION)]
    if hits:
        lines.append(f"{indent}collisions: {', '.join(hits)}")
    return lines


def _routes(report: dict[str, Any]) -> list[str]:
    """Each choose, each of its routes: chosen, feasible, failed (where, why, the counts) or not tried."""
    lines: list[str] = []
    choose = None
    for o in report.get("route_outcomes", []):
        if not lines:
            lines.append("routes:")
        if o.get("choose") != choose:
            choose = o.get("choose")
            lines.append(f"  {choose}:")
        f = o.get("failure")
        if isinstance(f, dict):
            lines.append(f"    {o.get('route')}: {o.get('status')} at {f.get('node')}")
            lines.append(f"      why: {f.get('message') or f.get('reason')}")
            lines += _candidates(f, "      ")
        else:
            lines.append(f"    {o.get('route')}: {o.get('status')}")
    return lines


def _search(report: dict[str, Any]) -> list[str]:
    """Nodes that failed during verification's search, beyond the failure and the routes' own failures."""
    shown = {(report.get("failure") or {}).get("node")}
    shown |= {(o.get("failure") or {}).get("node") for o in report.get("route_outcomes", [])}
    rest = [f for f in report.get("route_failures", []) if f.get("node") not in shown]
    if not rest:
        return []
    lines = ["other nodes that failed during the search:"]
    for f in rest[:MAX_ITEMS]:
        lines.append(f"  {f.get('node')}: {f.get('message') or f.get('reason')}")
        lines += _candidates(f, "    ")
    return lines + _more(rest, "  ")


def _plan(report: dict[str, Any]) -> list[str]:
    """The behaviours verification planned, in order, and for a run what became of each."""
    behaviours = report.get("behaviours", [])
    if not behaviours:
        return ["planned: no behaviour (verification found no complete plan)"] if report.get("failure") else []
    failed = (report.get("failure") or {}).get("node")
    outcomes = report.get("outcomes") or {}
    ran = report["command"] == "run" and report.get("phase") in ("execution", "done")
    lines = ["planned:"]
    for b in behaviours[:MAX_ITEMS]:
        tried = b.get("tried")
        line = f"  {b.get('node')}: {b.get('arm')} arm, candidate {b.get('candidate')}"
        if isinstance(tried, list) and len(tried) > 1:
            line += f" ({len(tried)} looked at)"
        outcome = outcomes.get(b.get("node"))
        if b.get("node") == failed:
            line += "; failed here"
        elif isinstance(outcome, dict):
            line += f"; ran: {outcome.get('message')}"
        elif ran:
            line += "; did not run"
        lines.append(line)
    return lines + _more(behaviours, "  ")


def _execution(report: dict[str, Any]) -> list[str]:
    """Perturbations, re-plans and recoveries in time order, then the final check's failed entries."""
    events: list[tuple[float, str]] = []
    for p in report.get("perturbations", []):
        events.append((_time(p), f"perturbed: {p.get('what') or p.get('perturbation')}"))
    for r in report.get("replans", []):
        change = f" ({r.get('before')} -> {r.get('after')})" if r.get("after") is not None else ""
        events.append((_time(r), f"re-planned {r.get('node')}: {r.get('why')}; {r.get('outcome', 'no outcome')}{change}"))
    for r in report.get("recoveries", []):
        events.append((_time(r), f"recovery: re-entered {r.get('group')} at {r.get('at')} after {r.get('after')} failed: {r.get('why')}"))
    bad = [c for c in report.get("final_check", []) if c.get("ok") is False]
    if not events and not bad:
        return []
    simulated = report.get("simulated_time")
    lines = ["execution" + (f" ({simulated:g} s simulated):" if isinstance(simulated, int | float) else ":")]
    for t, text in sorted(events, key=lambda e: e[0])[:MAX_ITEMS]:
        lines.append(f"  t={t:.2f} s {text}")
    lines += _more(events, "  ")
    for c in bad[:MAX_ITEMS]:
        lines.append(f"  final check failed: {c.get('node')}: {c.get('message') or c.get('reason')}")
    return lines + _more(bad, "  ")


def _time(entry: dict[str, Any]) -> float:
    t = entry.get("time")
    return float(t) if isinstance(t, int | float) else 0.0


def _more(items: list[Any], indent: str) -> list[str]:
    return [f"{indent}... and {len(items) - MAX_ITEMS} more"] if len(items) > MAX_ITEMS else []
