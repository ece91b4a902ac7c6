"""Throughput of `arms-bt eval` beside its baselines, measured in the same run.

    python tools/bench_eval.py [--seeds 100] [--noise 0.003] [--repeat 2] [--no-ray]

Each figure is the whole command's wall time (interpreter start, workers'
start-up, summary and plots included), as a user sees it:
  1. a loop of `arms-bt run` processes, one per seed (the old tools/eval_pick_place.py way): the baseline;
  2. `arms-bt eval --workers 1`, against 1 (target >= 2.5x);
  3. `arms-bt eval --workers 2`, against 2 (target >= 1.8x);
  4. `arms-bt eval --backend ray` (a local Ray, all CPUs), against 3;
  5. per-job overhead of eval beyond the sessions' own verify + execute time, from 2's rows (target <= 5%).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TASK = ROOT / "tasks" / "pick_place.task"
sys.path.insert(0, str(ROOT))

from arms_bt.evaluation.runner import comparable_row  # noqa: E402


def _arms_bt(*args: str) -> tuple[float, subprocess.CompletedProcess]:
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "arms_bt", *args], capture_output=True, text=True, cwd=ROOT)
    return time.perf_counter() - t0, p


def loop_of_runs(n: int, noise: float, tmp: Path) -> tuple[float, int]:
    t0, ok = time.perf_counter(), 0
    for seed in range(n):
        _, p = _arms_bt("run", str(TASK), "--seed", str(seed), "--noise", str(noise), "--report", str(tmp / "r.json"))
        ok += p.returncode == 0
    return time.perf_counter() - t0, ok


def eval_command(n: int, noise: float, out: Path, *extra: str) -> tuple[float, float, float, float, list[dict]]:
    """(whole command, the jobs' part as eval reports it, of that the workers' start-up, the last row's time [s]; rows)."""
    wall, p = _arms_bt("eval", str(TASK), "--seeds", f"0-{n - 1}", "--noise", str(noise), "--out", str(out), *extra)
    if p.returncode != 0:
        raise SystemExit(f"arms-bt eval {' '.join(extra)} failed ({p.returncode}): {p.stderr[-2000:]}")
    m = re.search(r"job\(s\) run in ([0-9.]+) s \((?:([0-9.]+) s starting workers, )?last row at ([0-9.]+) s", p.stderr)
    assert m is not None, p.stderr
    rows = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    return wall, float(m.group(1)), float(m.group(2) or 0.0), float(m.group(3)), rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=100, help="seeds 0..N-1 (default 100)")
    ap.add_argument("--noise", type=float, default=0.003)
    ap.add_argument("--repeat", type=int, default=1,
                    help="run the eval configurations this many times, interleaved, and keep each one's fastest "
                         "(the least disturbed on a shared machine); the loop runs once")
    ap.add_argument("--no-ray", action="store_true", help="skip the Ray figure")
    args = ap.parse_args()
    n = args.seeds
    configs = {"1 worker": ("--workers", "1"), "2 workers": ("--workers", "2")}
    if not args.no_ray:
        configs["ray"] = ("--backend", "ray")
    print(f"arms-bt eval, {n} pick_place seeds, noise {args.noise:g} m, {os.cpu_count()} CPUs, "
          f"load average {os.getloadavg()[0]:.1f} at the start; eval configurations run {args.repeat}x interleaved, fastest kept")
    with tempfile.TemporaryDirectory() as tmp:
        t = Path(tmp)
        loop, loop_ok = loop_of_runs(n, args.noise, t)
        best: dict[str, tuple[float, float, float, float, list[dict]]] = {}
        walls: dict[str, list[float]] = {name: [] for name in configs}
        for r in range(args.repeat):
            for name, extra in configs.items():
                result = eval_command(n, args.noise, t / f"{name}-{r}".replace(" ", "_"), *extra)
                walls[name].append(result[0])
                if name not in best or result[0] < best[name][0]:
                    best[name] = result
        print(f"  load average {os.getloadavg()[0]:.1f} at the end")

        def runs(name: str) -> str:
            return ", ".join(f"{w:.1f}" for w in walls[name]) + " s"

        one, one_jobs, one_start, one_last, rows1 = best["1 worker"]
        two, rows2 = best["2 workers"][0], best["2 workers"][4]
        ok1 = sum(r["status"] == "success" for r in rows1)

        def same_rows(rows: list[dict]) -> bool:
            by_key = {r["key"]: comparable_row(r) for r in rows}
            return len(by_key) == n and all(by_key.get(r["key"]) == comparable_row(r) for r in rows1)

        print(f"  loop of {n} `arms-bt run` processes: {loop:6.1f} s  {n / loop:5.2f} jobs/s  ({loop_ok} succeeded)")
        print(f"  arms-bt eval --workers 1:          {one:6.1f} s  {n / one:5.2f} jobs/s  ({ok1} succeeded)  "
              f"ratio to the loop {loop / one:.2f}x (target >= 2.5x)   runs: {runs('1 worker')}")
        print(f"  arms-bt eval --workers 2:          {two:6.1f} s  {n / two:5.2f} jobs/s  ratio to 1 worker {one / two:.2f}x "
              f"(target >= 1.8x); rows identical to 1 worker's, timings aside: {same_rows(rows2)}   runs: {runs('2 workers')}")
        if "ray" in best:
            ray, rows_ray = best["ray"][0], best["ray"][4]
            print(f"  arms-bt eval --backend ray (a local Ray, {os.cpu_count()} CPUs): {ray:6.1f} s  {n / ray:5.2f} jobs/s  "
                  f"ratio to the local pool of 2 {two / ray:.2f}x; rows identical to 1 worker's, timings aside: "
                  f"{same_rows(rows_ray)}   runs: {runs('ray')}")
        session = sum(r["verify_time"] + r["execute_time"] for r in rows1 if r["verify_time"] is not None)
        in_job = sum(r["job_time"] for r in rows1)
        steady = one_last - one_start
        print(f"  overhead beyond the sessions' own verify + execute, 1 worker, {n} jobs (target <= 5%):")
        print(f"    verify + execute, summed over the rows   {session:6.1f} s")
        print(f"    whole sessions in the worker              {in_job:6.1f} s  +{(in_job / session - 1) * 100:4.1f}%  "
              "(task load, final settle and check: the session's own, as in arms-bt run)")
        print(f"    first worker ready to the last row        {steady:6.1f} s  +{(steady / session - 1) * 100:4.1f}%  "
              f"({(steady - in_job) / n * 1000:.1f} ms per job of eval's own: dispatch, row, fsync)")
        print(f"    eval's jobs, workers' start and stop      {one_jobs:6.1f} s  +{(one_jobs / session - 1) * 100:4.1f}%  "
              f"(start-up {one_start:.1f} s, once)")
        print(f"    the whole command                         {one:6.1f} s  +{(one / session - 1) * 100:4.1f}%  "
              "(interpreter, checking the file, summary, Parquet, plots)")


if __name__ == "__main__":
    main()
