"""``arms-bt fmt FILE... [--check]``: the canonical layout of task files, in place.

Exit status: 0 done (with ``--check``: already formatted); 1 ``--check`` found
files to reformat (as black does); 2 bad input (unreadable, not UTF-8, syntax
errors: printed as ``check`` prints them, the file untouched).
"""

from __future__ import annotations

import os
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

from arms_bt.dsl.diagnostics import format_diagnostic
from arms_bt.dsl.fmt import format_bytes
from arms_bt.errors import InputError

EXIT_OK, EXIT_FAILED, EXIT_INPUT = 0, 1, 2


def _fmt_paths(names: Sequence[str]) -> list[Path | None]:
    """The files named on the command line, folders expanded to their .task files; ``None`` for standard input."""
    out: list[Path | None] = []
    for name in names:
        path = Path(name)
        if name == "-":
            out.append(None)
        elif path.is_dir():
            found = sorted(p for p in path.rglob("*.task") if p.is_file())
            if not found:
                raise InputError(f"{path}: the folder holds no .task file")
            out.extend(found)
        else:
            out.append(path)
    return out


def run_fmt(names: Sequence[str], check: bool) -> int:
    """``arms-bt fmt``: rewrite (or with ``check``, only list) the files whose layout is not canonical."""
    worst, changed, unchanged, bad = EXIT_OK, 0, 0, 0
    paths = _fmt_paths(names)
    for path in paths:
        shown = "<stdin>" if path is None else str(path)
        if path is None:
            data = sys.stdin.buffer.read()
        else:
            try:
                data = path.read_bytes()
            except OSError as exc:
                print(f"arms-bt: cannot read {path}: {exc.strerror or exc}", file=sys.stderr)
                worst, bad = EXIT_INPUT, bad + 1
                continue
        result = format_bytes(data, shown)
        if result.formatted is None:
            for d in result.diagnostics:
                print(format_diagnostic(d, result.source), file=sys.stderr)
            print(f"{shown}: not formatted: {len(result.diagnostics)} error(s)", file=sys.stderr)
            worst, bad = EXIT_INPUT, bad + 1
            continue
        if path is None and not check:
            sys.stdout.buffer.write(result.data)
            sys.stdout.flush()
        if not result.changed:
            unchanged += 1
            continue
        changed += 1
        if check:
            print(f"would reformat {shown}", file=sys.stderr)
            worst = max(worst, EXIT_FAILED)
        elif path is not None:
            # write beside the file, then rename over it: an interrupted write never leaves half a file
            fd, temp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
            try:
                with os.fdopen(fd, "wb") as out:
                    out.write(result.data)
                os.chmod(temp, path.stat().st_mode & 0o7777)
                os.replace(temp, path)
            except BaseException:
                Path(temp).unlink(missing_ok=True)
                raise
            print(f"reformatted {shown}", file=sys.stderr)
    if paths == [None]:  # a filter: the text (or the exit status) says it all
        return worst
    verb = "would be reformatted" if check else "reformatted"
    parts = [f"{changed} file{'s' * (changed != 1)} {verb}", f"{unchanged} unchanged"]
    if bad:
        parts.append(f"{bad} with errors")
    print(", ".join(parts), file=sys.stderr)
    return worst
