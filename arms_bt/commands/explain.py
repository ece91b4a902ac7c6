"""``arms-bt explain``: tell the failure story of a verify or run report, for a person.

Wired into the CLI by ``add_parser(sub)`` and ``run(args)`` (returns 0 whenever the report was read,
whatever its status; raises InputError for a missing file, a file that is not JSON or JSON that is not an
arms-bt report). The story itself is :func:`arms_bt.observe.story.story`; no physics is loaded.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from arms_bt.errors import InputError
from arms_bt.outcomes import ExitCode

__all__ = ["add_parser", "read_report", "run"]


def add_parser(sub: Any) -> argparse.ArgumentParser:
    """Add ``explain REPORT.json [--rerun FILE.rrd]`` to the CLI's subparsers."""
    text = "tell what happened in a verify or run report: the failure, the routes, the plan, re-plans and recoveries"
    p = sub.add_parser("explain", help=text, description=text[0].upper() + text[1:] + ".")
    p.add_argument("report", type=Path, metavar="REPORT.json", help="a report written by verify --report or run --report")
    p.add_argument("--rerun", metavar="FILE.rrd",
                   help="the recording of the same job, if there is one: print the command that opens it "
                        "(without it: the command that re-runs the job with a recording)")
    return p


def run(args: argparse.Namespace) -> int:
    """Print the story of ``args.report``; 0 once it is read, InputError when it cannot be."""
    from arms_bt.observe.story import story  # here: every command builds the CLI's parsers, only explain tells

    print("\n".join(story(read_report(args.report), rerun=args.rerun)))
    return ExitCode.OK


def read_report(path: Path) -> dict[str, Any]:
    """The report at ``path``; InputError (one line) when it is missing, not JSON or not an arms-bt report."""
    from arms_bt.observe.report import read_report_json
    from arms_bt.observe.story import check_shape

    data = read_report_json(path)
    try:
        return check_shape(data)
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from exc
