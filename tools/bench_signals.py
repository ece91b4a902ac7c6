"""Print the signal and recording figures of issue 11.

    python tools/bench_signals.py [--repeat 5]

- the time from SIGINT (1 s into real-time execution of tasks/pick_place.task
  with --report and --rerun) to the process's exit: the clean-up (nodes
  terminated, recording flushed and closed, final report written), beside
  the time a second signal (SIGTERM 10 ms after the first) takes to end it;
- the execution time of ``arms-bt run tasks/pick_place.task --rerun`` (the
  recording flushed to disk every 0.5 s of simulated time) beside the same
  run without a recording (the report's ``timings.execute``), and the ratio.

Medians of --repeat runs; wall clock on this machine (say its load).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "faults"))

from faults_support import TASK, Instant, cli, signal_run  # noqa: E402


def execute_seconds(tmp: Path, record: bool) -> float:
    report = tmp / "e.json"
    extra = ["--rerun", str(tmp / "e.rrd")] if record else []
    subprocess.run([*cli(), "run", str(TASK), "--report", str(report), *extra], capture_output=True, check=True)
    return float(json.loads(report.read_text())["timings"]["execute"])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--repeat", type=int, default=5)
    args = p.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        first, second = [], []
        for _ in range(args.repeat):
            out = signal_run(tmp, Instant("execution", 1.0, signal.SIGINT, realtime=True))
            assert out.returncode == 130, out.stderr
            first.append(out.exited_after)
            out = signal_run(tmp, Instant("execution", 1.0, signal.SIGINT, realtime=True), second=(signal.SIGTERM, 0.01))
            assert out.returncode == 130, out.stderr
            second.append(out.exited_after)
        a, b = statistics.median(first), statistics.median(second)
        print(f"SIGINT to exit (full clean-up): {a * 1000:.0f} ms; SIGINT then SIGTERM 10 ms later: {b * 1000:.0f} ms "
              f"from the first signal; ratio {a / b:.1f}")
        started = time.perf_counter()
        plain = statistics.median(execute_seconds(tmp, False) for _ in range(args.repeat))
        recorded = statistics.median(execute_seconds(tmp, True) for _ in range(args.repeat))
        print(f"execute pick_place: {plain:.3f} s without a recording, {recorded:.3f} s with --rerun "
              f"(flushed every 0.5 s simulated): {recorded / plain:.2f}x ({time.perf_counter() - started:.0f} s)")


if __name__ == "__main__":
    main()
