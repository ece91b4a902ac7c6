"""arms-bt view: a recording in rerun's web viewer where there is no display, its URL printed, Ctrl-C stops it."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request

import pytest
from conftest import ROOT, TASKS

from arms_bt.commands.cli import main


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture(scope="module")
def recording(tmp_path_factory) -> str:
    rrd = tmp_path_factory.mktemp("view") / "pick_place.rrd"
    assert main(["verify", str(TASKS / "pick_place.task"), "--rerun", str(rrd)]) == 0
    return str(rrd)


def test_without_a_display_the_web_viewer_is_served_and_its_url_printed(recording):
    port, grpc = _free_port(), _free_port()
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    proc = subprocess.Popen([sys.executable, "-m", "arms_bt", "view", recording, "--port", str(port), "--grpc-port", str(grpc)],
                            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()  # printed once the viewer listens
        assert line.startswith("no display here: serving ") and f"http://127.0.0.1:{port}/?url=rerun%2Bhttp" in line
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=10) as page:
            assert page.status == 200 and b"<html" in page.read(4096).lower()
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=15) == 130
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        proc.stdout.close()
        proc.stderr.close()
    time.sleep(0.5)
    with socket.socket() as s:  # the viewer stopped with it
        assert s.connect_ex(("127.0.0.1", port)) != 0


def test_a_missing_recording_is_one_line_and_exit_2(tmp_path, capsys):
    assert main(["view", str(tmp_path / "none.rrd")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"arms-bt: {tmp_path / 'none.rrd'}: no such recording"]
