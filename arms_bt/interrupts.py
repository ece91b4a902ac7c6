"""SIGINT and SIGTERM for the command line: one clean stop, a second signal exits at once.

Standard library only: ``arms_bt.entry`` installs these handlers before any
heavy import. The first signal raises :class:`Interrupted` (a
``KeyboardInterrupt``, so every clean-up written for Ctrl-C runs) in the
main thread, unless the main thread is inside :func:`deferred` (a file being
rewritten in place, the tree's nodes being terminated): then it is raised when
that section ends. A second signal, while the first one's clean-up runs, is
seen by a watcher thread through ``signal.set_wakeup_fd`` (the C-level
handler writes to it even while the main thread is stuck in native code) and
ends the process at once with ``os._exit``: within milliseconds, with the exit
status of the first signal. Whatever the report says at that moment agrees
with that status: during a run the report on disk says ``interrupted`` until
the final one replaces it (arms_bt/observe/outputs.py).

Exit status: 128 + the signal's number, 130 for SIGINT, 143 for SIGTERM.

``last_words`` are run by code that must end the process at once where no exception can be raised (a MuJoCo
error inside the compiled servo: arms_bt/physics/servo.py), each with the reason, before it exits.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterator
from types import FrameType

__all__ = ["Interrupted", "deferred", "exit_status", "finish", "install", "last_words", "received", "release", "signal_name"]

SIGNALS = (signal.SIGINT, signal.SIGTERM)
last_words: list[Callable[[str], None]] = []  # the command line's clean-up where the process must end at once


class Interrupted(KeyboardInterrupt):
    """The run was asked to stop by ``signum`` (SIGINT or SIGTERM)."""

    def __init__(self, signum: int = signal.SIGINT) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


class _State:
    signum: int | None = None  # the first signal received, if any
    defer = 0  # depth of deferred() sections in the main thread
    pending = False  # a signal arrived inside a deferred section and has not been raised yet
    installed = False
    finished = False  # the final outcome is on disk: later signals are ignored
    count = 0  # signals seen by the watcher thread
    first: int | None = None  # the first of them
    start_deferred = False  # install() began a deferred section that release() ends


_state = _State()


def received() -> int | None:
    """The first signal received by this process, or None."""
    return _state.signum


def exit_status(exc: BaseException | None = None) -> int:
    """128 + the signal that interrupted the run (a plain KeyboardInterrupt counts as SIGINT)."""
    signum = getattr(exc, "signum", None) or _state.signum or signal.SIGINT
    return 128 + int(signum)


def _handler(signum: int, frame: FrameType | None) -> None:
    if _state.finished:
        return
    if _state.signum is not None:
        return  # a second signal: the watcher thread ends the process
    _state.signum = signum
    if _state.defer:
        _state.pending = True
        return
    _state.pending = False
    raise Interrupted(signum)


def _watch(read_fd: int) -> None:
    while True:
        try:
            data = os.read(read_fd, 64)
        except InterruptedError:
            continue
        except OSError:
            return
        if not data:
            return
        for b in data:
            if b not in SIGNALS or _state.finished:
                continue
            _state.count += 1
            if _state.first is None:
                _state.first = b
            if _state.count >= 2:
                with contextlib.suppress(OSError):
                    os.write(2, b"arms-bt: second signal: stopping now, clean-up cut short\n")
                os._exit(128 + int(_state.first))


def install(start_deferred: bool = True) -> None:
    """Handlers for SIGINT and SIGTERM, and the watcher thread for a second signal (main thread only; idempotent).

    ``start_deferred``: a first signal is held until :func:`release` (called once the command's outputs are
    open, so that an interrupt at any moment after start leaves them)."""
    if _state.installed:
        return
    if start_deferred:
        _state.defer += 1
        _state.start_deferred = True
    for s in SIGNALS:
        signal.signal(s, _handler)
    read_fd, write_fd = os.pipe()
    os.set_blocking(write_fd, False)
    signal.set_wakeup_fd(write_fd, warn_on_full_buffer=False)
    threading.Thread(target=_watch, args=(read_fd,), name="arms-bt-signals", daemon=True).start()
    _state.installed = True


@contextlib.contextmanager
def deferred() -> Iterator[None]:
    """A section that a first signal does not cut: it is raised when the section ends (nested sections allowed)."""
    _state.defer += 1
    try:
        yield
    finally:
        _state.defer -= 1
        _raise_pending()


def release() -> None:
    """End the deferred section that install() began (no-op otherwise); a signal that came meanwhile is raised now."""
    if not _state.start_deferred:
        return
    _state.start_deferred = False
    _state.defer -= 1
    _raise_pending()


def _raise_pending() -> None:
    """Out of every deferred section, a signal that came meanwhile is raised now."""
    if not _state.defer and _state.pending and not _state.finished:
        _state.pending = False
        assert _state.signum is not None
        raise Interrupted(_state.signum)


def finish() -> None:
    """The outcome is final and on disk: signals from now on are ignored (the process is about to exit)."""
    _state.finished = True
    if _state.installed:
        for s in SIGNALS:
            signal.signal(s, signal.SIG_IGN)
    sys.stderr.flush()


def signal_name(signum: int) -> str:
    try:
        return signal.Signals(signum).name
    except ValueError:
        return f"signal {signum}"
