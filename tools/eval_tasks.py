"""Run task files over a range of seeds in physics and count the successes of each.

    python tools/eval_tasks.py tasks/move_twice.task tasks/linked_three.task [--seeds 0-49] [--noise 0.003] [--jobs 2]

Each run is ``arms-bt run FILE --seed S --noise N`` in a fresh interpreter
(a process per run: OMPL takes its seed once per process, so a run that
follows another in the same process can differ from the command line's), so
a seed's outcome here is the command line's, whatever --jobs is. Prints one line per run (a failure with its reason)
and, per file, ``K of N seeds succeeded`` with the failing seeds. Exits 1 if
any run failed.
"""

from __future__ import annotations

import argparse
import multiprocessing
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from arms_bt import settings  # noqa: E402

settings.one_blas_thread()  # as the arms-bt entry does, before NumPy loads (importing arms_bt sets nothing)

from arms_bt.errors import ArmsBtError  # noqa: E402
from arms_bt.session import Request, Session  # noqa: E402


def run_one(job: tuple[Path, int, float]) -> tuple[Path, int, str | None]:
    """(file, seed, None on success or the reason of the failure)."""
    path, seed, noise = job
    try:
        Session(Request(path, None, seed, noise), "run").run()
    except ArmsBtError as exc:  # TaskFailed, and any other error the CLI would report
        return path, seed, f"{type(exc).__name__}: {exc}"
    return path, seed, None


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("tasks", nargs="+", type=Path, help="task files (each must hold one task)")
    ap.add_argument("--seeds", default="0-49", help="a range A-B (inclusive)")
    ap.add_argument("--noise", type=float, default=0.003)
    ap.add_argument("--jobs", type=int, default=1, help="runs at a time (processes)")
    args = ap.parse_args()
    a, b = (int(x) for x in args.seeds.split("-"))
    jobs = [(path, seed, args.noise) for path in args.tasks for seed in range(a, b + 1)]
    failed: dict[Path, list[int]] = {path: [] for path in args.tasks}
    spawn = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=max(1, args.jobs), mp_context=spawn, max_tasks_per_child=1) as pool:
        for path, seed, why in pool.map(run_one, jobs):
            print(f"{path.name} seed {seed:2d}: {'success' if why is None else 'failure: ' + why}", flush=True)
            if why is not None:
                failed[path].append(seed)
    n = b - a + 1
    for path, seeds in failed.items():
        print(f"{path}: {n - len(seeds)} of {n} seeds succeeded (noise {args.noise}, seeds {a}-{b})"
              + (f"; failed: {' '.join(map(str, seeds))}" if seeds else ""))
    return 1 if any(failed.values()) else 0


if __name__ == "__main__":
    sys.exit(main())
