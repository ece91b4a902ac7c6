"""``arms-bt check FILE... [--format text|json]``: the task files checked without loading physics.

Also the one way every command prints located diagnostics (:func:`print_diagnostics`) and an input error
(:func:`print_input_error`): with the source line and a caret, at most MAX_SHOWN per file.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from arms_bt.errors import InputError
from arms_bt.outcomes import ExitCode

__all__ = ["MAX_SHOWN", "add_parser", "print_diagnostics", "print_input_error", "read_text", "run"]


def add_parser(sub: Any) -> None:
    c = sub.add_parser("check", help="check task files without loading physics",
                       description="Check .task files: syntax, scene, objects, arms, behaviours, options.")
    c.add_argument("files", nargs="+", type=Path, metavar="FILE")
    c.add_argument("--format", choices=("text", "json"), default="text", help="json: one JSON list of diagnostics on stdout")

MAX_SHOWN = 50  # diagnostics printed per file; the rest are counted ("and N more"); --format json lists them all


def print_diagnostics(diagnostics: Sequence[Any], sources: dict[str, str]) -> None:
    from arms_bt.dsl.diagnostics import format_diagnostic

    shown: Counter[str] = Counter()
    for d in diagnostics:
        shown[d.path] += 1
        if shown[d.path] <= MAX_SHOWN:
            if d.path not in sources:
                sources[d.path] = read_text(Path(d.path))
            print(format_diagnostic(d, sources[d.path]), file=sys.stderr)
    for path, n in shown.items():
        if n > MAX_SHOWN:
            print(f"{path}: and {n - MAX_SHOWN} more error(s) not shown", file=sys.stderr)


def print_input_error(exc: InputError) -> None:
    if exc.diagnostics:
        print_diagnostics(exc.diagnostics, {})
    else:
        print(f"arms-bt: {exc}", file=sys.stderr)


def run(args: argparse.Namespace) -> int:
    return check(args.files, args.format)


def check(files: Sequence[Path], fmt: str) -> int:
    """Check each file without loading physics; print its diagnostics (or one JSON list); exit 0 or 2."""
    from arms_bt.dsl.checker import check_file
    from arms_bt.dsl.diagnostics import to_json

    everything: list[dict[str, Any]] = []
    worst = ExitCode.OK
    for path in files:
        result = check_file(path)
        source = result.program.source if result.program is not None else read_text(path)
        everything.extend(to_json(d) for d in result.diagnostics)
        print_diagnostics(result.diagnostics, {d.path: source for d in result.diagnostics})
        if not result.ok:
            worst = ExitCode.INPUT
        elif fmt == "text":
            print(f"{path}: ok", file=sys.stderr)
    if fmt == "json":
        print(json.dumps(everything, indent=2))
    return worst


def read_text(path: Path) -> str:
    try:
        return path.read_bytes().decode("utf-8", errors="backslashreplace")
    except OSError:
        return ""
