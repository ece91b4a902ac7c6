"""Print the hostile-input figures of issue 11: `arms-bt check` of garbage and of a large valid file.

    python tools/bench_faults.py [--repeat 3]

- 5 MB of base64 text from a seeded generator (random.Random(11)): the wall
  time of ``arms-bt check`` as a new process (target < 2 s);
- a valid 10,000-line task file (the 200-line file of tools/bench_dsl.py,
  its tasks repeated under new names): the same (target < 1 s);
- a valid file of one task with 10,000 ``beh`` lines (as in
  tests/dsl/test_limits.py): the same;
- beside each, the baseline of the same run: ``arms-bt check`` of the
  3-line tasks/pick_place.task (the process start and imports alone), and the
  ratio.

Medians of --repeat runs; wall clock on this machine.
"""

from __future__ import annotations

import argparse
import base64
import os
import random
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))

from bench_dsl import two_hundred_lines  # noqa: E402

TARGETS = {"base64_5mb": 2.0, "valid_10k_lines": 1.0, "one_task_10k_behs": 1.0}


def base64_text(size: int = 5 * 1024 * 1024, seed: int = 11) -> bytes:
    """``size`` bytes of base64 text (76-character lines) from a seeded generator."""
    raw = random.Random(seed).randbytes(size * 3 // 4 + 64)
    return base64.encodebytes(raw)[:size]


def valid_lines(n: int = 10_000) -> str:
    """A valid task file of ``n`` lines: the header and defines of the 200-line file, then its tasks renamed."""
    lines = two_hundred_lines().splitlines()
    head = lines[:14]
    tasks = [ln for ln in lines[14:] if ln != "# padding"]
    out, k = list(head), 0
    while len(out) + len(tasks) <= n:
        for ln in tasks:
            out.append(ln.replace("task t", f"task r{k}_t", 1) if ln.startswith("task t") else ln)
        k += 1
    while len(out) < n:
        out.append("# padding")
    return "\n".join(out) + "\n"


def one_task(n: int = 10_000) -> str:
    """A valid file of one task with ``n`` beh lines (tests/dsl/test_limits.py's ten thousand lines)."""
    body = "".join(f"    beh place(block, tray) arm right with timeout={i % 9 + 1}s\n" for i in range(n))
    return 'scene "tabletop"\ntask t {\n' + body + "}\n"


def check_seconds(path: Path, repeat: int) -> tuple[float, float, int]:
    """Median wall and CPU (user + system) seconds of ``arms-bt check PATH`` as a new process; its exit status."""
    walls, cpus, code = [], [], 0
    for _ in range(repeat):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "arms_bt", "check", str(path)], capture_output=True)
        walls.append(time.perf_counter() - t0)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
        code = done.returncode
    return statistics.median(walls), statistics.median(cpus), code


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--repeat", type=int, default=3)
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        garbage, valid = Path(tmp) / "garbage.task", Path(tmp) / "valid.task"
        garbage.write_bytes(base64_text())
        valid.write_text(valid_lines())
        flat = Path(tmp) / "flat.task"
        flat.write_text(one_task())
        base, base_cpu, _ = check_seconds(ROOT / "tasks" / "pick_place.task", args.repeat)
        print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores (wall times grow with it, CPU times less)")
        print(f"baseline: arms-bt check tasks/pick_place.task: {base:.2f} s wall, {base_cpu:.2f} s CPU")
        for name, path in (("base64_5mb", garbage), ("valid_10k_lines", valid), ("one_task_10k_behs", flat)):
            seconds, cpu, code = check_seconds(path, args.repeat)
            size = path.stat().st_size
            print(f"{name}: arms-bt check of {size:,} bytes: {seconds:.2f} s wall, {cpu:.2f} s CPU (exit {code}); "
                  f"{cpu / base_cpu:.1f}x the baseline's CPU; target < {TARGETS[name]:g} s: "
                  f"{'met' if seconds < TARGETS[name] else 'not met'} (wall), "
                  f"{'met' if cpu < TARGETS[name] else 'not met'} (CPU)")


if __name__ == "__main__":
    main()
