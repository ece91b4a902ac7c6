"""``arms-bt view FILE.rrd [--port N] [--grpc-port N]``: a recording in rerun's viewer, anywhere.

Where a window can open (arms_bt.settings.can_show_viewer), rerun's own viewer opens on the file. Where none can
(a machine without a display: a CI runner, a server that ran ``arms-bt eval``), rerun's web viewer is served on
localhost (rerun's ``--serve-web``) and its URL printed, to open in any browser (through an SSH tunnel from
another machine); Ctrl-C stops it. The viewer is rerun's own; this command only finds it and says where it is.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any
from urllib.parse import quote

from arms_bt import settings
from arms_bt.errors import InputError, OutputFailed
from arms_bt.outcomes import ExitCode

if TYPE_CHECKING:
    import subprocess

# subprocess, socket and the like are imported where the viewer starts: every command builds the CLI's parsers

__all__ = ["add_parser", "run", "web_url"]

WEB_PORT = 9090  # rerun's own defaults
GRPC_PORT = 9876
START_TIMEOUT = 30.0  # [s] for the web viewer to listen (loading a large recording takes a while)


def add_parser(sub: Any) -> None:
    v = sub.add_parser("view", help="open a recording in rerun's viewer (served on localhost where there is no display)",
                       description="Open FILE.rrd in rerun's viewer. Without a display, serve rerun's web viewer on "
                                   "localhost and print its URL; Ctrl-C stops it. Exit status: 0 closed; 2 bad input; "
                                   "4 the viewer could not be started; 130 interrupted.")
    v.add_argument("file", type=Path, metavar="FILE.rrd")
    v.add_argument("--port", type=int, default=WEB_PORT, help=f"the web viewer's port (default {WEB_PORT})")
    v.add_argument("--grpc-port", type=int, default=GRPC_PORT, help=f"the recording's gRPC port (default {GRPC_PORT})")


def web_url(port: int, grpc_port: int) -> str:
    """The web viewer's address with the recording's stream in it, as rerun serves them."""
    return f"http://127.0.0.1:{port}/?url={quote(f'rerun+http://127.0.0.1:{grpc_port}/relay', safe='')}"


def run(args: argparse.Namespace) -> int:
    import subprocess
    import tempfile

    path: Path = args.file
    if not path.is_file():
        raise InputError(f"{path}: no such recording")
    rerun = [sys.executable, "-m", "rerun_cli", str(path)]
    if settings.can_show_viewer():
        return ExitCode.OK if subprocess.run(rerun).returncode == 0 else ExitCode.OUTPUT
    for name, port in (("--port", args.port), ("--grpc-port", args.grpc_port)):
        if not 0 < port < 65536:
            raise InputError(f"{name} {port}: not a port (1 to 65535)")
    log = tempfile.TemporaryFile("w+")  # rerun's own log (a pipe left unread could fill and stall it)
    # its own session: rerun_cli's wrapper starts the viewer's binary as a child, and both must stop together
    proc = subprocess.Popen([*rerun, "--serve-web", "--web-viewer-port", str(args.port), "--port", str(args.grpc_port)],
                            stdout=subprocess.DEVNULL, stderr=log, text=True, start_new_session=True)
    try:
        _wait_listening(proc, args.port, log)
        print(f"no display here: serving {path} in rerun's web viewer at {web_url(args.port, args.grpc_port)} "
              "(Ctrl-C stops it)", flush=True)
        proc.wait()
    finally:  # Ctrl-C (KeyboardInterrupt, which the command line turns into exit 130), or the viewer's end
        _stop(proc)
        log.close()
    return ExitCode.OK


def _stop(proc: subprocess.Popen[str]) -> None:
    """The viewer and whatever it started: SIGTERM to its process group, SIGKILL after 5 s."""
    import os
    import signal
    import subprocess

    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(proc.pid, sig)
        except (ProcessLookupError, PermissionError):
            return
        try:
            proc.wait(timeout=5)
            return
        except subprocess.TimeoutExpired:
            continue


def _wait_listening(proc: subprocess.Popen[str], port: int, log: IO[str]) -> None:
    """Until the web viewer accepts connections; OutputFailed with rerun's last words if it ends first or never does."""
    import socket
    import time

    deadline = time.monotonic() + START_TIMEOUT
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            log.seek(0)
            said = log.read().strip().splitlines()
            raise OutputFailed(f"rerun's web viewer did not start: {said[-1] if said else f'exit {proc.returncode}'}")
        with socket.socket() as s:
            s.settimeout(0.2)
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.1)
    raise OutputFailed(f"rerun's web viewer did not listen on port {port} within {START_TIMEOUT:g} s")
