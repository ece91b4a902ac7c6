"""The command line: arms-bt check | fmt | render | verify | run | eval.

Exit codes: 0 success; 1 the task failed or cannot be verified (``fmt
--check``: a file is not formatted); 2 bad input; 3 an internal error (one
line, no traceback); 4 an output could not be written at the end (after the
outcome is printed); 5 another run is writing the same outputs; 130 SIGINT,
143 SIGTERM (interrupted: the arms hold, the report says so).

The signal handlers are installed by :func:`entry` before anything heavy is
imported (this module imports only the standard library, arms_bt.errors and
the render command's light parts at load time).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn, TextIO

from arms_bt import __version__, interrupts
from arms_bt.errors import InputError, OutputBusy, OutputFailed, TaskFailed
from arms_bt.observe import render_command

if TYPE_CHECKING:
    from arms_bt.observe.report import Report

EXIT_OK, EXIT_FAILED, EXIT_INPUT, EXIT_INTERNAL, EXIT_OUTPUT, EXIT_BUSY = 0, 1, 2, 3, 4, 5
EXIT_INTERRUPTED, EXIT_TERMINATED = 130, 143  # 128 + SIGINT, 128 + SIGTERM


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # argparse's own exit status is 2 already; keep it one line
        self.print_usage(sys.stderr)
        print(f"arms-bt: error: {message}", file=sys.stderr)
        raise SystemExit(EXIT_INPUT)


MAX_SEED = 2**63  # seeds are 0 <= seed < 2^63; OMPL takes (seed mod (2^32 - 1)) + 1 (planning/joint_planner.py)
MAX_NOISE = 0.05  # [m] estimator noise beyond this is no estimate of a 5 cm block at all
NOISE_WARNING = 0.01  # [m] a failure under this much noise or more says that the noise may be the cause


def _bounded(kind: type[int] | type[float], upper: float) -> Callable[[str], int | float]:
    """0 <= value < upper (ints) or <= upper (floats), finite; a one-line argparse error otherwise."""

    def parse(text: str) -> int | float:
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
        too_big = value >= upper if kind is int else value > upper
        if not value >= 0 or too_big or value != value:  # also rejects nan and inf
            limit = f"less than {upper}" if kind is int else f"at most {upper:g}"
            raise argparse.ArgumentTypeError(f"must be 0 or more and {limit}: {text!r}")
        return value

    parse.__name__ = kind.__name__
    return parse


def _perturbation(text: str) -> Any:
    from arms_bt.execution.perturb import Perturbation

    try:
        return Perturbation.parse(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="arms-bt", description="Behaviour-tree executive for two-armed manipulation.",
                epilog="exit status: 0 success; 1 the task failed or cannot be verified; 2 bad input; 3 internal error; "
                       "4 an output could not be written at the end (after the outcome is printed); 5 another run holds "
                       "the outputs' lock; 130 SIGINT, 143 SIGTERM (the arms hold, the report says interrupted)")
    p.add_argument("--version", action="version", version=f"arms-bt {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    c = sub.add_parser("check", help="check task files without loading physics",
                       description="Check .task files: syntax, scene, objects, arms, behaviours, options.")
    c.add_argument("files", nargs="+", type=Path, metavar="FILE")
    c.add_argument("--format", choices=("text", "json"), default="text", help="json: one JSON list of diagnostics on stdout")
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
    for name, text in (("verify", "verify a task kinematically on the model world (moves no arm)"),
                       ("run", "verify, then execute a task in MuJoCo physics")):
        s = sub.add_parser(name, help=text, description=text[0].upper() + text[1:] + ".")
        s.add_argument("file", type=Path, metavar="FILE")
        s.add_argument("--task", help="the task to use when the file holds several")
        s.add_argument("--seed", type=_bounded(int, MAX_SEED), default=0,
                       help="seeds object placement, noise and planning, 0 <= seed < 2^63 (default 0)")
        s.add_argument("--noise", type=_bounded(float, MAX_NOISE), default=0.0, metavar="METRES",
                       help="estimator noise: position sigma per axis [m], orientation sigma ten times that in radians; "
                            "at most 0.05 (default 0)")
        s.add_argument("--report", type=Path, metavar="OUT.json", help="write the JSON report here")
        s.add_argument("--rerun", type=Path, metavar="OUT.rrd", help="write a rerun recording here")
        s.add_argument("--spawn", action="store_true", help="stream the recording to a live rerun viewer instead")
        s.add_argument("--all-routes", action="store_true",
                       help="verify every alternative of every choose, not only up to the first feasible one, "
                            "and report which are feasible from the current world")
        if name == "run":
            s.add_argument("--realtime", action="store_true", help="execute no faster than real time (to watch it live)")
            s.add_argument("--perturb", action="append", default=[], type=_perturbation, metavar="KIND:ARGS@WHEN",
                           help="change the world during execution (repeatable): open:ARM, move:OBJ:DX,DY,DZ, "
                                "rotate:OBJ:DEG or friction:NAME:SCALE, @start, @t=S, @before=NODE or @after=NODE, "
                                "each optionally +S seconds; see README.md")
            s.add_argument("--monitor", choices=("on", "off"), default="on",
                           help="watch every motion and stop it on a lost grasp, an unplanned contact or a tracking error")
            s.add_argument("--recovery", choices=("on", "off"), default="on",
                           help="after a failure, clear the hand and re-enter the linked group at the member whose fact was lost")
    render_command.add_parser(sub)
    from arms_bt.evaluation.arguments import add_parser as add_eval

    add_eval(sub)
    return p


MAX_SHOWN = 50  # diagnostics printed per file; the rest are counted ("and N more"); --format json lists them all


def _print_diagnostics(diagnostics: Sequence[Any], sources: dict[str, str]) -> None:
    from arms_bt.dsl.diagnostics import format_diagnostic

    shown: Counter[str] = Counter()
    for d in diagnostics:
        shown[d.path] += 1
        if shown[d.path] <= MAX_SHOWN:
            if d.path not in sources:
                sources[d.path] = _read(Path(d.path))
            print(format_diagnostic(d, sources[d.path]), file=sys.stderr)
    for path, n in shown.items():
        if n > MAX_SHOWN:
            print(f"{path}: and {n - MAX_SHOWN} more error(s) not shown", file=sys.stderr)


def _print_input_error(exc: InputError) -> None:
    if exc.diagnostics:
        _print_diagnostics(exc.diagnostics, {})
    else:
        print(f"arms-bt: {exc}", file=sys.stderr)


def _check(files: Sequence[Path], fmt: str) -> int:
    from arms_bt.dsl.checker import check_file
    from arms_bt.dsl.diagnostics import to_json

    everything: list[dict[str, Any]] = []
    worst = EXIT_OK
    for path in files:
        result = check_file(path)
        source = result.program.source if result.program is not None else _read(path)
        everything.extend(to_json(d) for d in result.diagnostics)
        _print_diagnostics(result.diagnostics, {d.path: source for d in result.diagnostics})
        if not result.ok:
            worst = EXIT_INPUT
        elif fmt == "text":
            print(f"{path}: ok", file=sys.stderr)
    if fmt == "json":
        print(json.dumps(everything, indent=2))
    return worst


def _read(path: Path) -> str:
    try:
        return path.read_bytes().decode("utf-8", errors="backslashreplace")
    except OSError:
        return ""


def _summary(report: Report) -> None:
    for b in report.behaviours:
        facts = b.get("predicted") or {}
        held = ", ".join(f"{arm} holds {obj}" for arm, obj in facts.get("grasps", [])) or "nothing held"
        links = ", ".join(f"{a}-{b2}" for a, b2 in facts.get("links", [])) or "none"
        idle = f"; the {b['idle_arm']['arm']} arm to its rest pose first (out of the way)" if "idle_arm" in b else ""
        arms = f"{b['arm']} arm" if "arms" not in b else f"{b['arm']} arm (master) with the {' and '.join(b['arms'][1:])} arm"
        print(f"  {b['node']}: {arms}, candidate {b['candidate']}, planned in {b['planning_time'] * 1000:.0f} ms"
              f" ({b.get('work', 0)} work units){idle}; then Gr: {held}; L: {links}")
    _routes(report, sys.stdout)


def _routes(report: Report, out: TextIO) -> None:
    """Each choose's alternatives: the route taken, why each one before it was not, and those not tried."""
    for o in report.route_outcomes:
        line = f"  {o['choose']}: {o['route']}: {o['status']}"
        f = o.get("failure")
        if f:
            counts = ", ".join(f"{n} {k}" for k, n in f["counts"].items())
            line += f" at {f['node']}: {f['message']}" + (f"; {f['tried']} candidates: {counts}" if f["tried"] else "")
        print(line, file=out)


def _failed(report: Report, exc: TaskFailed) -> None:
    print(f"arms-bt: {exc}", file=sys.stderr)
    f = report.failure
    if f and f.get("counts"):
        counts = ", ".join(f"{n} {k}" for k, n in f["counts"].items())
        print(f"  {f['tried']} candidates: {counts}", file=sys.stderr)
    if report.noise >= NOISE_WARNING:
        print(f"  note: with --noise {report.noise:g} the estimate is off by about {report.noise * 1000:.0f} mm per axis "
              "(and ten times that in radians): the noise may be the cause", file=sys.stderr)
    _routes(report, sys.stderr)


def _session(args: argparse.Namespace) -> int:
    from arms_bt import run_command

    return run_command.run(args, _summary, _failed, _print_input_error)


def main(argv: Sequence[str] | None = None) -> int:
    try:
        args = _parser().parse_args(argv)
        if args.command not in ("verify", "run"):
            interrupts.release()  # verify and run release it once their report and recording are open
        if args.command == "check":
            return _check(args.files, args.format)
        if args.command == "fmt":
            from arms_bt.dsl.fmt_command import run_fmt

            return run_fmt(args.files, args.check)
        if args.command == "render":
            return render_command.run(args)
        if args.command == "eval":
            from arms_bt.evaluation.command import run as run_eval

            return run_eval(args)
        return _session(args)
    except InputError as exc:
        _print_input_error(exc)
        return EXIT_INPUT
    except OutputBusy as exc:
        print(f"arms-bt: {exc}", file=sys.stderr)
        return EXIT_BUSY
    except OutputFailed as exc:
        print(f"arms-bt: {exc}", file=sys.stderr)
        return EXIT_OUTPUT
    except KeyboardInterrupt as exc:
        print("arms-bt: interrupted", file=sys.stderr)
        return interrupts.exit_status(exc)
    except SystemExit as exc:
        return int(exc.code or 0) if not isinstance(exc.code, str) else EXIT_INPUT
    except Exception as exc:  # the boundary: no traceback reaches the user
        message = str(exc).splitlines()[0] if str(exc) else ""
        print(f"arms-bt: internal error: {type(exc).__name__}: {message}", file=sys.stderr)
        return EXIT_INTERNAL


def entry() -> None:
    interrupts.install()
    sys.exit(main())


if __name__ == "__main__":
    entry()
