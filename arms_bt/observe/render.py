"""Pictures of a compiled tree: py_trees' own dot export, styled for arms-bt.

``py_trees.display.dot_tree`` lays the tree out as a pydot graph; this module
then restyles its nodes so that each kind of node reads at a glance (task,
``seq``, route, ``linked``, ``choose``, define call, ``beh``, retry, atomic
leaf), writes labels without py_trees' unicode symbols in a font that has
every glyph used (DejaVu Sans), and, given a run report, fills nodes by
outcome. ``collapse`` hides each beh's five atomic leaves through py_trees'
own blackbox mechanism: a beh is marked a COMPONENT blackbox for the export
and the export runs at COMPONENT visibility.

The output format follows the suffix: ``.dot`` (text, never needs Graphviz),
``.svg`` or ``.png`` (Graphviz's ``dot``; without it the ``.dot`` is written
beside the requested file and the result says so).

Nothing here imports physics: only py_trees, pydot and the tree's classes.
"""

from __future__ import annotations

import html
import shutil
import subprocess
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

from arms_bt.errors import ArmsBtError, InputError
from arms_bt.observe.outputs import write_atomic
from arms_bt.outcomes import RunStatus

if TYPE_CHECKING:
    import py_trees
    import pydot

    from arms_bt.executive.tree import BehSeq

__all__ = ["FORMATS", "RenderResult", "check_report", "dot_graph", "render", "to_dot"]

FORMATS = (".dot", ".svg", ".png")
FONT = "DejaVu Sans"  # has every glyph used below; labels are plain ASCII besides the names themselves
NO_DOT = "Graphviz's dot is not installed: wrote {dot} instead; apt-get install graphviz"

# kind -> (shape, style, fill, border)
KINDS: dict[str, tuple[str, str, str, str]] = {
    "task": ("box", "filled,bold", "#cfd8dc", "#37474f"),
    "seq": ("box", "filled", "#ffe0b2", "#e65100"),
    "route": ("cds", "filled", "#fff9c4", "#f9a825"),
    "linked": ("component", "filled", "#d1c4e9", "#4527a0"),
    "choose": ("octagon", "filled", "#b2ebf2", "#00838f"),
    "define": ("folder", "filled", "#f8bbd0", "#ad1457"),
    "beh": ("box", "rounded,filled,bold", "#bbdefb", "#1565c0"),
    "retry": ("ellipse", "filled,dashed", "#ffffff", "#616161"),
    "atomic": ("ellipse", "filled", "#eeeeee", "#9e9e9e"),
    "parallel": ("parallelogram", "filled", "#fff176", "#f57f17"),
}
# outcome -> fill (report mode: nodes without an outcome are white with grey text)
OUTCOMES: dict[str, str] = {
    "success": "#81c784",  # green
    "failure": "#e57373",  # red
    "chosen": "#ffb300",  # amber: the route a choose took
    "running": "#64b5f6",  # blue: still running when the report was written (an interrupt)
    "planned": "#c8e6c9",  # pale green: verified, never executed
}
UNREACHED_FONT = "#9e9e9e"
FINAL_FAILURE = "#b71c1c"  # the border of the report's failure node


@dataclass(frozen=True)
class RenderResult:
    path: Path  # the file written
    format: str  # "dot", "svg" or "png": what path holds
    note: str | None = None  # e.g. why a .dot was written instead, or report nodes missing from the tree


def render(root: py_trees.behaviour.Behaviour, out: Path, *, collapse: bool = False,
           report: dict[str, Any] | None = None) -> RenderResult:
    """Draw the tree to ``out`` (.dot, .svg or .png); InputError for another suffix or a malformed report."""
    out = Path(out)
    suffix = out.suffix.lower()
    if suffix not in FORMATS:
        raise InputError(f"{out}: cannot render to {out.suffix or 'a file without a suffix'}; use .dot, .svg or .png")
    graph, unmatched = _graph(root, collapse=collapse, report=report)
    notes = []
    if unmatched:
        shown = ", ".join(unmatched[:3]) + (f" and {len(unmatched) - 3} more" if len(unmatched) > 3 else "")
        notes.append(f"{len(unmatched)} report node(s) not in this tree: {shown}")
    text = graph.to_string()
    if suffix == ".dot":
        write_atomic(out, text.encode("utf-8"))
        return RenderResult(out, "dot", "; ".join(notes) or None)
    dot = shutil.which("dot")
    if dot is None:
        beside = out.with_suffix(".dot")
        write_atomic(beside, text.encode("utf-8"))
        notes.insert(0, NO_DOT.format(dot=beside))
        return RenderResult(beside, "dot", "; ".join(notes))
    fmt = suffix[1:]
    done = subprocess.run([dot, f"-T{fmt}"], input=text.encode("utf-8"), capture_output=True, check=False)
    if done.returncode != 0:
        message = done.stderr.decode("utf-8", "replace").strip().splitlines()
        raise ArmsBtError(f"Graphviz's dot failed on {out}: {message[0] if message else f'exit status {done.returncode}'}")
    write_atomic(out, done.stdout)  # dot's picture whole or not at all, never half a file at OUT
    return RenderResult(out, fmt, "; ".join(notes) or None)


def dot_graph(root: py_trees.behaviour.Behaviour, *, collapse: bool = False,
              report: dict[str, Any] | None = None) -> pydot.Dot:
    """The styled pydot graph of a tree; each node's ``id`` attribute is the tree's node_id."""
    return _graph(root, collapse=collapse, report=report)[0]


def to_dot(root: py_trees.behaviour.Behaviour, *, collapse: bool = False, report: dict[str, Any] | None = None) -> str:
    """The styled dot text of a tree (what ``render`` writes to a .dot file)."""
    return dot_graph(root, collapse=collapse, report=report).to_string()


# --- the graph ---------------------------------------------------------------------------------------------------


def _graph(root: py_trees.behaviour.Behaviour, *, collapse: bool,
           report: dict[str, Any] | None) -> tuple[pydot.Dot, list[str]]:
    import py_trees

    from arms_bt.executive.tree import BehSeq, node_path

    common = py_trees.common
    level = common.VisibilityLevel.COMPONENT if collapse else common.VisibilityLevel.DETAIL
    marked = []
    if collapse:
        for node in root.iterate():
            if isinstance(node, BehSeq) and node.blackbox_level == common.BlackBoxLevel.NOT_A_BLACKBOX:
                node.blackbox_level = common.BlackBoxLevel.COMPONENT
                marked.append(node)
    # Export under unique names (the node paths): py_trees de-duplicates equal names by a linear
    # search per node, which makes a tree with thousands of same-named leaves take hours.
    paths = {node: node_path(node) for node in root.iterate()}
    original = {node: node.name for node in paths}
    try:
        for node, path in paths.items():
            node.name = path
        graph = py_trees.display.dot_tree(root, visibility_level=level)
    finally:
        for node, name in original.items():
            node.name = name
        for node in marked:
            node.blackbox_level = common.BlackBoxLevel.NOT_A_BLACKBOX
    by_path = {path: node for node, path in paths.items()}
    nodes = {_unquote(n.get_name()): n for n in graph.get_nodes() if _unquote(n.get_name()) not in ("graph", "node", "edge")}
    if not set(nodes) <= set(by_path):  # py_trees changed how it names dot nodes
        raise ArmsBtError(f"py_trees' dot export named {len(nodes)} nodes that are not the tree's: cannot style the tree")
    names = {path: by_path[path] for path in nodes}

    ids = {name: node_path(b) for name, b in names.items()}
    outcomes, reasons, unmatched = _outcomes(root, report) if report is not None else ({}, {}, [])
    details = _report_details(report) if report is not None else {}
    final_failure = ((report or {}).get("failure") or {}).get("node")

    # py_trees set its defaults (times-roman) through pseudo-nodes named graph, node and edge: restyle those
    for pseudo, attrs in (("graph", {"fontname": FONT}), ("node", {"fontname": FONT}),
                          ("edge", {"fontname": FONT, "color": "#757575", "arrowsize": 0.6})):
        found = graph.get_node(pseudo)
        if not found:
            graph.add_node(_pydot().Node(pseudo))
            found = graph.get_node(pseudo)
        for key, value in attrs.items():
            for n in found:
                n.set(key, value)
    for edge in graph.get_edges():
        edge.set("color", "#757575")
        edge.set("arrowsize", 0.6)
    graph.set_name(root.name)
    graph.set("rankdir", "TB")
    graph.set("nodesep", 0.25)
    graph.set("ranksep", 0.35)
    graph.set("bgcolor", "white")
    for name, behaviour in names.items():
        node_id = ids[name]
        kind = _kind(behaviour)
        shape, style, fill, border = KINDS[kind]
        fontcolor = "black"
        extra: list[str] = []
        if report is not None:
            outcome = outcomes.get(node_id)
            fill = OUTCOMES[outcome] if outcome else "#ffffff"
            fontcolor = "black" if outcome else UNREACHED_FONT
            why = reasons.get(node_id)
            extra = details.get(node_id, []) + (_wrap(f"failed: {why}", 36, 4) if why else [])
            if outcome == "chosen":
                extra.insert(0, "chosen")
        if collapse and kind == "beh":
            extra.append(f"({len(behaviour.children)} atomic tasks hidden)")
        n = nodes[name]
        n.set("label", _label(kind, behaviour, extra))
        n.set("shape", shape)
        n.set("style", style)
        n.set("fillcolor", fill)
        n.set("color", border)
        n.set("fontcolor", fontcolor)
        n.set("penwidth", 2.0 if kind in ("task", "beh") else 1.2)
        n.set("fontname", FONT)
        n.set("fontsize", 9 if kind in ("atomic", "retry") else 10)
        if report is not None and node_id == final_failure:
            n.set("color", FINAL_FAILURE)
            n.set("penwidth", 3.0)
        n.set("id", node_id)
        n.set("tooltip", node_id)
        if kind in ("atomic", "retry"):
            n.set("margin", "0.05,0.03")
            n.set("height", 0.3)
    return graph, unmatched


def _pydot() -> Any:
    import pydot

    return pydot


def _unquote(name: str) -> str:
    return name[1:-1].replace('\\"', '"') if len(name) >= 2 and name[0] == name[-1] == '"' else name


def _kind(node: py_trees.behaviour.Behaviour) -> str:
    import py_trees

    from arms_bt.executive.tree import BehSeq, ChooseNode, LinkedSeq, SeqNode, TaskRoot

    if isinstance(node, py_trees.decorators.Decorator):
        return "retry"
    if isinstance(node, TaskRoot):
        return "task"
    if isinstance(node, BehSeq):
        return "beh"
    if isinstance(node, LinkedSeq):
        return "linked"
    if isinstance(node, ChooseNode | py_trees.composites.Selector):
        return "choose"
    if isinstance(node, SeqNode):
        if node.name == "seq":
            return "seq"
        return "route" if node.name.startswith("route ") else "define"
    if isinstance(node, py_trees.composites.Sequence):
        return "seq"
    if isinstance(node, py_trees.composites.Parallel):
        return "parallel"
    return "atomic"


# --- labels --------------------------------------------------------------------------------------------------------


def _label(kind: str, node: py_trees.behaviour.Behaviour, extra: list[str]) -> str:
    """An HTML-like label: a small kind tag, the name in bold, then details."""
    tag, title, lines = None, node.name, []
    if kind == "task":
        tag = "task"
    elif kind == "route":
        tag, title = "route", node.name.removeprefix("route ")
    elif kind == "define":
        tag = "define"
    elif kind == "beh":
        beh = cast("BehSeq", node)
        tag = "beh"
        title = f"{beh.behaviour}({', '.join(beh.objects)})"
        lines.append(f"arm {beh.arm}" if beh.arm else "either arm")
        lines.extend(_options(beh.options))
    elif kind == "retry":
        attempts = getattr(node, "num_failures", None)
        title = "retry"
        if attempts is not None:
            lines.append(f"up to {attempts} attempts")
    elif kind == "atomic":
        title = "\n".join(_wrap(node.name, 16, 3))
    parts = []
    if tag:
        parts.append(f'<FONT POINT-SIZE="8" COLOR="#616161">{tag}</FONT>')
    title_html = "<BR/>".join(html.escape(t) for t in title.split("\n"))
    parts.append(title_html if kind == "atomic" else f"<B>{title_html}</B>")
    parts.extend(html.escape(line) for line in lines)
    parts.extend(f'<FONT POINT-SIZE="8">{html.escape(line)}</FONT>' for line in extra)
    return "<" + "<BR/>".join(parts) + ">"


def _options(options: Any) -> list[str]:
    """The beh's options that differ from the defaults, one ``key=value`` each."""
    from arms_bt.executive.plan import NodeOptions

    default = NodeOptions()
    out = []
    if options.max_candidates != default.max_candidates:
        out.append(f"max_candidates={options.max_candidates}")
    if options.timeout != default.timeout:
        out.append(f"timeout={_seconds(options.timeout)}")
    if options.retry != default.retry:
        out.append(f"retry={options.retry}")
    if options.tolerance != default.tolerance:
        out.append(f"tolerance={_metres(options.tolerance)}")
    out.extend(f"{key}={value}" for key, value in options.extra)
    return out


def _seconds(value: float) -> str:
    return f"{value * 1000:g}ms" if value < 1 else f"{value:g}s"


def _metres(value: float) -> str:
    return f"{value * 1000:g}mm" if value < 1 else f"{value:g}m"


def _wrap(text: str, width: int, lines: int) -> list[str]:
    if not text:
        return []
    if len(text) <= width:
        return [text]
    if width <= 16 and " " in text:  # a short name: break at the space nearest the middle
        spaces = [i for i, c in enumerate(text) if c == " "]
        cut = min(spaces, key=lambda i: abs(i - len(text) / 2))
        return [text[:cut], text[cut + 1:]]
    return textwrap.wrap(text, width, max_lines=lines, placeholder=" ...")


# --- report --------------------------------------------------------------------------------------------------------


def check_report(report: Any) -> None:
    """InputError unless ``report`` has the shape of a verify or run report (the fields used here)."""
    if not isinstance(report, dict):
        raise InputError("the report is not a JSON object")
    for key, kind in (("behaviours", list), ("route_failures", list), ("events", list), ("routes", dict)):
        if key in report and not isinstance(report[key], kind):
            raise InputError(f"the report's {key!r} is not a JSON {'list' if kind is list else 'object'}")
    if report.get("failure") is not None and not isinstance(report["failure"], dict):
        raise InputError("the report's 'failure' is not a JSON object or null")
    for key in ("behaviours", "route_failures", "events"):
        for item in report.get(key, []):
            if not isinstance(item, dict) or not isinstance(item.get("node"), str):
                raise InputError(f"the report's {key!r} holds an entry without a 'node' string")


def _outcomes(root: py_trees.behaviour.Behaviour,
              report: dict[str, Any]) -> tuple[dict[str, str], dict[str, str], list[str]]:
    """node_id -> outcome, node_id -> failure reason, and the report's node ids that the tree lacks.

    In order, later rules winning: nodes that failed during the search
    (route_failures); behs of the verified plan (behaviours: success, or
    'planned' when the report also has execution events); their ancestors
    (success) and the ancestors of failed nodes that hold no verified beh
    (failure); the last status of each node in the events; the route each
    choose took (chosen, unless it failed); the report's failure node.
    """
    import py_trees

    from arms_bt.executive.tree import BehSeq, node_path

    check_report(report)
    by_id: dict[str, py_trees.behaviour.Behaviour] = {}
    for node in root.iterate():
        by_id[node_path(node)] = node
    wanted: list[str] = []
    out: dict[str, str] = {}
    reasons: dict[str, str] = {}
    events = report.get("events") or []
    failed = []
    for f in report.get("route_failures") or []:
        wanted.append(f["node"])
        out[f["node"]] = "failure"
        reasons.setdefault(f["node"], _reason(f))
        failed.append(f["node"])
    verified = [b["node"] for b in report.get("behaviours") or []]
    for node_id in verified:
        wanted.append(node_id)
        out[node_id] = "planned" if events else "success"
    good = {a for n in verified if n in by_id for a in _ancestors(by_id[n])}
    bad = {a for n in failed if n in by_id for a in _ancestors(by_id[n])} - good
    for a in good:
        out[node_path(a)] = "planned" if events else "success"
    for a in bad:
        out[node_path(a)] = "failure"
    for node_id in verified + failed:  # a Retry decorator shares its beh's outcome
        found = by_id.get(node_id)
        if found is not None and isinstance(found.parent, py_trees.decorators.Decorator):
            out[node_path(found.parent)] = out[node_id]
    if not events:  # a standalone leaf (estimate) passed when the search got past it: W_model is observed perfectly
        for node in by_id.values():
            parent = node.parent
            if node.children or parent is None or isinstance(parent, BehSeq) or node_path(node) in out:
                continue
            later = parent.children[parent.children.index(node) + 1:]
            if out.get(node_path(parent)) == "success" or any(node_path(c) in out for c in later):
                out[node_path(node)] = "success"
    statuses = {"SUCCESS": "success", "FAILURE": "failure", "RUNNING": "running"}
    for e in events:
        wanted.append(e["node"])
        status = str(e.get("message", "")).split(":", 1)[0].strip()
        if status in statuses:
            out[e["node"]] = statuses[status]
    for choose_id, route in (report.get("routes") or {}).items():
        wanted.append(choose_id)
        choose = by_id.get(choose_id)
        for child in choose.children if choose is not None else ():
            target = child.decorated if isinstance(child, py_trees.decorators.Decorator) else child
            if target.name == route and out.get(node_path(target)) != "failure":
                out[node_path(target)] = "chosen"
    failure = report.get("failure")
    if failure and isinstance(failure.get("node"), str):
        wanted.append(failure["node"])
        out[failure["node"]] = "failure"
        reasons[failure["node"]] = _reason(failure)
    if report.get("status") == RunStatus.SUCCESS:
        out.setdefault(node_path(root), "success")
    unmatched = sorted({n for n in wanted if n not in by_id})
    return ({k: v for k, v in out.items() if k in by_id}, {k: v for k, v in reasons.items() if k in by_id and v}, unmatched)


def _reason(failure: dict[str, Any]) -> str:
    reason = str(failure.get("message") or failure.get("reason") or "")
    counts = failure.get("counts")
    if isinstance(counts, dict) and counts:
        reason += " (" + ", ".join(f"{k}: {v}" for k, v in counts.items()) + ")"
    return reason


def _ancestors(node: py_trees.behaviour.Behaviour) -> list[py_trees.behaviour.Behaviour]:
    out = []
    up = node.parent
    while up is not None:
        out.append(up)
        up = up.parent
    return out


def _report_details(report: dict[str, Any]) -> dict[str, list[str]]:
    """Extra label lines per node: the arm and candidate that verification chose for each beh."""
    out: dict[str, list[str]] = {}
    for b in report.get("behaviours") or []:
        if isinstance(b, dict) and isinstance(b.get("node"), str):
            bits = [f"{b['arm']} arm" if b.get("arm") else "", f"candidate {b['candidate']}" if b.get("candidate") else ""]
            line = ", ".join(x for x in bits if x)
            if line:
                out[b["node"]] = _wrap(line, 34, 2)
    return out
