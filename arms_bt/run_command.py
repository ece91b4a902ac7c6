"""``arms-bt verify`` and ``arms-bt run`` as a command: outputs guarded, interrupts honoured, statuses agreeing.

The order of things, so that nothing is lost and nothing clobbered:

1. the output paths are checked (``observe/outputs.py``: exit 2 before any work)
   and locked (exit 5 at once when another run holds them);
2. the report is written at once, saying ``interrupted`` in phase ``start-up``,
   and the recording is opened (written in place from now on): both exist
   before the task file is read or the scene loads;
3. the report is rewritten when verification and execution begin (phase),
   still saying ``interrupted``: a process that dies without its final report
   (SIGKILL, a second signal) leaves one that says so;
4. on SIGINT or SIGTERM (``interrupts.py``) the running nodes are terminated
   (executive/execute.py), the arms hold, and clean-up runs with further first
   signals deferred: the recording is flushed and closed (footer written), then
   the final report is written, then the status is printed; exit 130 or 143;
5. the final report's ``status`` agrees with the exit status: 0 success,
   1 failure, 2 and 3 error, 130 and 143 interrupted. A failure to write an
   output at the end is exit 4, printed after the outcome.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from arms_bt import interrupts
from arms_bt.errors import InputError, OutputFailed, TaskFailed
from arms_bt.observe.outputs import OutputLock, check_outputs

if TYPE_CHECKING:
    from arms_bt.observe.recording import Recorder
    from arms_bt.observe.report import Report
    from arms_bt.session import Session

EXIT_OK, EXIT_FAILED, EXIT_INPUT, EXIT_INTERNAL, EXIT_OUTPUT, EXIT_BUSY = 0, 1, 2, 3, 4, 5
STATUS_OF_EXIT = {EXIT_OK: "success", EXIT_FAILED: "failure", EXIT_INPUT: "error", EXIT_INTERNAL: "error"}


def report_status(code: int) -> str:
    """The report's status that agrees with an exit status."""
    return STATUS_OF_EXIT.get(code, "interrupted")


def run(args: argparse.Namespace, summary: Callable[[Report], None], failure: Callable[[Report, TaskFailed], None],
        input_error: Callable[[InputError], None]) -> int:
    """One verify or run from the command line; returns the exit status (raises only OutputBusy, InputError before work)."""
    report_path, rerun_path = args.report, (None if args.spawn else args.rerun)
    targets = check_outputs([("--report", report_path), ("--rerun", rerun_path)], inputs=[args.file])
    with OutputLock(targets):
        return _locked(args, summary, failure, input_error)


def _locked(args: argparse.Namespace, summary: Callable[[Report], None], failure: Callable[[Report, TaskFailed], None],
            input_error: Callable[[InputError], None]) -> int:
    from arms_bt.observe.report import Report

    report = Report(args.task or "", str(args.file), args.command, args.seed, args.noise, status="interrupted")
    writes: list[OSError] = []

    def save(r: Report) -> None:  # an interim report: a failure to write it is kept for the end, not fatal now
        try:
            with interrupts.deferred():
                dataclasses.replace(r, status="interrupted").write(args.report)
        except OSError as exc:
            writes.append(exc)

    save(report)
    state = _State()

    def last_words(text: str) -> None:  # MuJoCo failed inside the compiled servo: the process ends after this
        state.code, state.exc, state.message = EXIT_INTERNAL, None, f"internal error: MuJoCo: {text.splitlines()[0]}"
        _finish(state, report, args.report, writes)

    if args.rerun is not None and not args.spawn:  # opened at once; a viewer (--spawn) may take seconds to start
        state.recorder = _recorder(args)
    interrupts.last_words.append(last_words)
    try:
        while True:  # at most one Interrupted is ever raised (interrupts.py): wherever it lands, clean-up runs once
            try:
                if state.code is None:
                    state.code = _work(args, report, state, save)
                with interrupts.deferred():
                    state.code = _finish(state, report, args.report, writes)
                    interrupts.finish()
                break
            except KeyboardInterrupt as exc:
                if state.code is None or state.code < 128:
                    state.code = interrupts.exit_status(exc)
    finally:
        interrupts.last_words.remove(last_words)
    code = state.code
    if code == EXIT_OK:
        _print_ok(args, report, summary)
    elif code == EXIT_FAILED and isinstance(state.exc, TaskFailed):
        failure(report, state.exc)
    elif code == EXIT_INPUT and isinstance(state.exc, InputError):
        input_error(state.exc)
    elif code == EXIT_INTERNAL:
        print(f"arms-bt: {state.message}", file=sys.stderr)
    elif code >= 128:
        print(f"arms-bt: interrupted ({interrupts.signal_name(code - 128)}) in phase {report.phase}; "
              "the arms hold where they are", file=sys.stderr)
    if writes:
        print(f"arms-bt: the outcome above stands, but an output could not be written: {writes[-1]}", file=sys.stderr)
        return EXIT_OUTPUT
    return code


class _State:
    code: int | None = None
    message = ""
    exc: Exception | None = None
    session: Session | None = None
    recorder: Recorder | None = None


def _work(args: argparse.Namespace, report: Report, state: _State, save: Callable[[Report], None]) -> int:
    """The verification or run itself; its exit status (an interrupt is caught by the caller)."""
    from arms_bt.session import Request, Session

    interrupts.release()  # a signal held since start-up is raised here, with the report and recording open
    try:
        if args.spawn:
            state.recorder = _recorder(args)
        request = Request(args.file, args.task, args.seed, args.noise, args.report, args.rerun, args.spawn,
                          realtime=getattr(args, "realtime", False), all_routes=args.all_routes,
                          perturb=tuple(getattr(args, "perturb", ())), monitor=getattr(args, "monitor", "on") == "on",
                          recovery=getattr(args, "recovery", "on") == "on")
        state.session = Session(request, args.command, report=report, recorder=state.recorder, on_phase=save)
        if args.command == "verify":
            state.session.verify()
        else:
            state.session.run()
        return EXIT_OK
    except TaskFailed as exc:
        state.exc = exc
        return EXIT_FAILED
    except InputError as exc:
        state.exc, state.message = exc, str(exc)
        return EXIT_INPUT
    except Exception as exc:  # the boundary: no traceback reaches the user
        first = str(exc).splitlines()[0] if str(exc) else ""
        state.exc, state.message = exc, f"internal error: {type(exc).__name__}: {first}"
        return EXIT_INTERNAL


def _recorder(args: argparse.Namespace) -> Recorder:
    from arms_bt.observe.recording import Recorder
    from arms_bt.session import recording_name

    name = recording_name(args.task or args.file.stem, args.seed)
    return Recorder(None, None if args.spawn else args.rerun, args.spawn, name=name)


def _finish(state: _State, report: Report, report_path: Path | None, writes: list[OSError]) -> int:
    """Hold the arms, close the recording, write the final report; the exit status (interrupted if a signal came)."""
    assert state.code is not None
    code, session = state.code, state.session
    if session is not None and session.sim is not None and code != EXIT_OK:
        session.sim.hold()
    recorder = session.recorder if session is not None and session.recorder is not None else state.recorder
    state.recorder = None
    if session is not None:
        session.recorder = None
    if recorder is not None:
        try:
            recorder.close()
        except OSError as exc:  # the file could not be written (Recorder.close says which and why)
            writes.append(exc)
        except Exception as exc:  # rerun's own failure to write: an output failure, not the task's
            writes.append(OSError(f"the recording: {exc}"))
    signum = interrupts.received()
    if signum is not None and code < 128:
        code = 128 + signum
    report.status = report_status(code)
    report.error = state.message if report.status == "error" else None
    if report.status == "success":
        report.phase = "done"
    try:
        report.write(report_path)
    except OSError as exc:
        writes.append(exc)
    return code


def _print_ok(args: argparse.Namespace, report: Report, summary: Callable[[Report], None]) -> None:
    if args.command == "verify":
        print(f"verified {report.task} (seed {args.seed}) in {report.timings['verify']:.2f} s")
    else:
        print(f"ran {report.task} (seed {args.seed}): success; verify {report.timings['verify']:.2f} s, "
              f"execute {report.timings['execute']:.2f} s for {report.simulated_time:.1f} s simulated")
    summary(report)


__all__ = ["EXIT_BUSY", "EXIT_OUTPUT", "OutputFailed", "report_status", "run"]
