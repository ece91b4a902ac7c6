"""The real CLI in a subprocess, signalled at seeded instants; readers of what it leaves behind.

An instant is (phase, delay): the test watches the report that arms-bt rewrites
when each phase begins (``start-up``, ``verification``, ``execution``), and
sends the signal ``delay`` seconds after that phase shows.
"""

from __future__ import annotations

import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from conftest import ROOT

TASK = ROOT / "tasks" / "pick_place.task"
PHASES = ("start-up", "verification", "execution")
STATUS_OF_EXIT = {0: "success", 1: "failure", 2: "error", 3: "error", 130: "interrupted", 143: "interrupted"}


def cli() -> list[str]:
    script = Path(sys.executable).with_name("arms-bt")
    return [str(script)] if script.exists() else [sys.executable, "-m", "arms_bt"]


def rerun_cli() -> list[str]:
    exe = Path(sys.executable).with_name("rerun")
    if exe.exists():
        return [str(exe)]
    found = shutil.which("rerun")
    return [found] if found else [sys.executable, "-m", "rerun"]


def rrd_verify(path: Path) -> subprocess.CompletedProcess[str]:
    """``rerun rrd verify PATH``: the recording loads and has its footer."""
    return subprocess.run([*rerun_cli(), "rrd", "verify", str(path)], capture_output=True, text=True, timeout=60)


def rrd_last_time(path: Path) -> float:
    """The latest ``sim`` time [s] that ``rerun rrd print`` reads in a recording (footer or not)."""
    out = subprocess.run([*rerun_cli(), "rrd", "print", "-vvv", "--continue-on-error", "true", str(path)],
                         capture_output=True, text=True, timeout=60).stdout
    times = [float(t) for t in re.findall(r"┆ PT([0-9.]+)S", out)]
    return max(times, default=0.0)


def read_report(path: Path) -> dict[str, Any] | None:
    """The report if it is there and whole (strict JSON: no NaN or Infinity), else None."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError:
        return None

    def strict(name: str) -> None:
        raise ValueError(f"not strict JSON: {name}")

    try:
        return json.loads(text, parse_constant=strict)
    except ValueError:
        return None


@dataclass(frozen=True)
class Instant:
    phase: str
    delay: float  # [s] after the phase shows in the report
    signum: int
    realtime: bool

    def __str__(self) -> str:
        mode = " --realtime" if self.realtime else ""
        return f"{signal.Signals(self.signum).name} {self.delay * 1000:.0f} ms into {self.phase}{mode}"


def instants(n: int, seed: int = 11) -> list[Instant]:
    """``n`` seeded instants, cycling through phases x {SIGINT, SIGTERM} x {plain, --realtime} (execution)."""
    rng = random.Random(seed)
    combos = [(phase, sig, rt) for phase in PHASES for sig in (signal.SIGINT, signal.SIGTERM)
              for rt in ((False, True) if phase == "execution" else (False,))]
    out = []
    for k in range(n):
        phase, sig, rt = combos[k % len(combos)]
        longest = {"start-up": 0.25, "verification": 0.08, "execution": 2.5 if rt else 0.1}[phase]
        out.append(Instant(phase, rng.uniform(0.0, longest), sig, rt))
    return out


@dataclass(frozen=True)
class Outcome:
    returncode: int
    stderr: str
    report: dict[str, Any] | None
    phase_seen: str | None
    signalled_at: float  # [s] after start
    exited_after: float  # [s] after the (first) signal


def launch(args: list[str], cwd: Path) -> subprocess.Popen[str]:
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    return subprocess.Popen([*cli(), *args], cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=env)


def wait_for_phase(proc: subprocess.Popen[str], report: Path, phase: str, timeout: float = 60.0) -> str | None:
    """Poll the report until it shows ``phase`` (or a later one); None if the process ended first."""
    want = PHASES.index(phase)
    end = time.monotonic() + timeout
    while time.monotonic() < end and proc.poll() is None:
        r = read_report(report)
        if r is not None and r.get("phase") in PHASES and PHASES.index(r["phase"]) >= want:
            return str(r["phase"])
        time.sleep(0.003)
    return None


def signal_run(tmp: Path, instant: Instant, second: tuple[int, float] | None = None,
               extra: tuple[str, ...] = ()) -> Outcome:
    """Run pick_place with a report and a recording in ``tmp``; signal it at ``instant`` (and maybe a second time)."""
    report = tmp / "r.json"
    args = ["run", str(TASK), "--seed", "0", "--report", str(report), "--rerun", str(tmp / "r.rrd"), *extra]
    if instant.realtime:
        args.append("--realtime")
    t0 = time.monotonic()
    proc = launch(args, tmp)
    seen = wait_for_phase(proc, report, instant.phase)
    time.sleep(instant.delay)
    ts = time.monotonic()
    if proc.poll() is None:
        proc.send_signal(instant.signum)
        if second is not None:
            time.sleep(second[1])
            if proc.poll() is None:
                proc.send_signal(second[0])
    _, err = proc.communicate(timeout=120)
    return Outcome(proc.returncode, err, read_report(report), seen, ts - t0, time.monotonic() - ts)
