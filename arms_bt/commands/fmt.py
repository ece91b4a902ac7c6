"""``arms-bt fmt FILE... [--check]``: the canonical layout of task files, in place.

Exit status: 0 done (with ``--check``: already formatted); 1 ``--check`` found
files to reformat (as black does); 2 bad input (unreadable, not UTF-8, syntax
errors, a file with no ``scene`` line as ``check`` says, a read-only file: printed as ``check`` prints
them, the file untouched); 4 a file could not be rewritten (its formatted text is left in a temporary copy,
named in the message).

A file keeps its identity: the formatted text is first written whole to a
temporary copy (beside the file, or in the system's temporary folder when the
file's folder is read-only), then the file itself is rewritten in place, with
SIGINT and SIGTERM held until it is done (arms_bt/interrupts.py): its mode, its
hard links and its inode stay, and a symlink is written through to its target.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from arms_bt import interrupts
from arms_bt.errors import InputError
from arms_bt.outcomes import ExitCode

if TYPE_CHECKING:
    from arms_bt.dsl.diagnostics import Diagnostic


def add_parser(sub: Any) -> None:
    f = sub.add_parser(
        "fmt", help="lay task files out canonically (rewrites them in place)",
        description="Rewrite .task files in the canonical layout, comments kept; say on stderr which changed. "
                    "A folder stands for its .task files (recursively); - reads standard input and writes standard "
                    "output. A file with syntax errors is not touched: its errors are printed and the exit status "
                    "is 2. Exit status: 0 done (or, with --check, already formatted); 1 --check found files to "
                    "reformat; 2 bad input; 3 internal error.")
    f.add_argument("files", nargs="+", metavar="FILE", help="a .task file, a folder, or - for standard input")
    f.add_argument("--check", action="store_true",
                   help="write nothing; list the files that would change and exit 1 if there are any")


def run(args: argparse.Namespace) -> int:
    return run_fmt(args.files, args.check)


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
    from arms_bt.dsl.diagnostics import format_diagnostic  # here: every command builds the CLI's parsers, only fmt formats
    from arms_bt.dsl.fmt import format_bytes

    worst, changed, unchanged, bad = ExitCode.OK, 0, 0, 0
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
                worst, bad = ExitCode.INPUT, bad + 1
                continue
        if path is not None and (why := _not_writable(path)) is not None and not check:
            print(f"arms-bt: {shown}: {why}: not reformatted", file=sys.stderr)
            worst, bad = max(worst, ExitCode.INPUT), bad + 1
            continue
        result = format_bytes(data, shown)
        diagnostics = result.diagnostics if result.formatted is None else _no_scene(result.source, result.formatted, shown)
        if diagnostics:
            for d in diagnostics:
                print(format_diagnostic(d, result.source), file=sys.stderr)
            print(f"{shown}: not formatted: {len(diagnostics)} error(s)", file=sys.stderr)
            worst, bad = max(worst, ExitCode.INPUT), bad + 1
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
            worst = max(worst, ExitCode.FAILED)
        elif path is not None:
            try:
                rewrite_in_place(path, result.data)
            except OSError as exc:
                print(f"arms-bt: {shown}: cannot rewrite: {exc}", file=sys.stderr)
                worst, bad = max(worst, ExitCode.OUTPUT), bad + 1
                continue
            print(f"reformatted {shown}", file=sys.stderr)
    if paths == [None]:  # a filter: the text (or the exit status) says it all
        return worst
    verb = "would be reformatted" if check else "reformatted"
    parts = [f"{changed} file{'s' * (changed != 1)} {verb}", f"{unchanged} unchanged"]
    if bad:
        parts.append(f"{bad} with errors")
    print(", ".join(parts), file=sys.stderr)
    return worst


def _not_writable(path: Path) -> str | None:
    """Why a file must not be rewritten (read-only, even for root), or None."""
    try:
        st = os.stat(path)
    except OSError:
        return None  # reading it will say
    if not st.st_mode & 0o222 or not os.access(path, os.W_OK):
        return "the file is read-only"
    return None


def _no_scene(source: str, formatted: str, shown: str) -> tuple[Diagnostic, ...]:
    """check's E004 for a file without a ``scene`` line (an empty file, say), so that fmt and check agree."""
    if any(line.startswith("scene") for line in formatted.splitlines()):
        return ()
    from arms_bt.dsl.checker import check_source

    return tuple(d for d in check_source(source, shown).diagnostics if d.code == "E004")


def rewrite_in_place(path: Path, data: bytes) -> None:
    """``data`` into the file ``path`` names (through symlinks), keeping its inode, mode and hard links.

    A complete temporary copy is written and synced first; then the file is
    rewritten in place with SIGINT and SIGTERM held. If the rewrite fails
    half-way, the OSError names the copy that holds the whole text.
    """
    target = Path(os.path.realpath(path))
    copy = _temporary_copy(target, data)
    try:
        with interrupts.deferred(), open(target, "r+b") as f:
            f.write(data)
            f.truncate()
            f.flush()
            os.fsync(f.fileno())
    except OSError as exc:
        raise OSError(f"{exc.strerror or exc}; the formatted text is whole in {copy}") from None
    os.unlink(copy)


def _temporary_copy(target: Path, data: bytes) -> str:
    for folder in (target.parent, Path(tempfile.gettempdir())):
        try:
            fd, copy = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".fmt", dir=folder)
        except OSError:
            continue
        try:
            with os.fdopen(fd, "wb") as out:
                out.write(data)
                out.flush()
                os.fsync(out.fileno())
        except BaseException:
            os.unlink(copy)
            raise
        return copy
    raise OSError(f"no folder takes a temporary copy of {target}")
