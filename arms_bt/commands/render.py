"""``arms-bt render``: draw a task's compiled behaviour tree.

Wired into the CLI by ``add_parser(sub)`` (the subcommand and its options)
and ``run(args)`` (returns 0; raises InputError for bad input). Loads no
physics beyond what compiling a tree imports.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from arms_bt.errors import InputError, OutputFailed
from arms_bt.observe.outputs import check_outputs


def add_parser(sub: Any) -> argparse.ArgumentParser:
    """Add ``render FILE [--task NAME] -o OUT [--collapse] [--report RUN.json]`` to the CLI's subparsers."""
    text = "draw a task's behaviour tree as Graphviz dot, SVG or PNG (no physics)"
    p = sub.add_parser(
        "render", help=text,
        description="Draw a task's compiled behaviour tree with py_trees' dot export, styled by node kind: task, seq, "
                    "route, linked, choose, define call, beh (with its options), retry and atomic tasks. "
                    ".svg and .png need Graphviz's dot; without it the .dot is written beside OUT.")
    p.add_argument("file", type=Path, metavar="FILE", help="a .task file")
    p.add_argument("--task", help="the task to draw when the file holds several")
    p.add_argument("-o", "--output", type=Path, required=True, metavar="OUT",
                   help="OUT.dot (dot text), OUT.svg or OUT.png (run Graphviz's dot)")
    p.add_argument("--collapse", action="store_true", help="hide each beh's five atomic tasks")
    p.add_argument("--report", type=Path, metavar="RUN.json",
                   help="colour nodes by outcome from a verify or run report (--report of those commands): "
                        "green success, red failure, amber the route a choose took, blue still running")
    return p


def run(args: argparse.Namespace) -> int:
    """Render ``args.file``'s task to ``args.output``; 0 on success, InputError for bad input."""
    from arms_bt.observe.render import FORMATS  # here: every command builds the CLI's parsers, only render draws

    out: Path = args.output
    if out.suffix.lower() not in FORMATS:
        raise InputError(f"{out}: cannot render to {out.suffix or 'a file without a suffix'}; use .dot, .svg or .png")
    check_outputs([("-o", out)], inputs=[args.file] + ([args.report] if args.report is not None else []))
    report = load_report(args.report) if args.report is not None else None

    from arms_bt.dsl.load import load_task
    from arms_bt.executive.tree import compile_task
    from arms_bt.observe.render import render

    _, task, _ = load_task(args.file, args.task)
    name = task.name.text
    if report is not None and report.get("task") not in (None, name):
        raise InputError(f"{args.report}: the report is for task {report.get('task')!r}, not {name!r}")
    root = compile_task(task)
    try:
        result = render(root, out, collapse=args.collapse, report=report)
    except OSError as exc:
        raise OutputFailed(f"{out}: cannot write: {exc.strerror or exc}") from exc
    print(f"wrote {result.path}")
    if result.note:
        print(f"arms-bt: note: {result.note}", file=sys.stderr)
    return 0


def load_report(path: Path) -> dict[str, Any]:
    """A report written by ``verify --report`` or ``run --report``; InputError when it cannot be one."""
    from arms_bt.observe.render import check_report
    from arms_bt.observe.report import read_report_json

    data = read_report_json(path)
    if not isinstance(data, dict):
        raise InputError(f"{path}: not a report: the JSON is not an object")
    try:
        check_report(data)
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from exc
    return data
