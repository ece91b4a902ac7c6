"""Run pick_place for a range of seeds and print the outcome of each.

    python tools/eval_pick_place.py [--seeds 0-19] [--noise 0.003]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from arms_bt.errors import TaskFailed  # noqa: E402
from arms_bt.session import Request, Session  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-19", help="a range A-B (inclusive)")
    ap.add_argument("--noise", type=float, default=0.003)
    ap.add_argument("--task", type=Path, default=ROOT / "tasks" / "pick_place.task")
    args = ap.parse_args()
    a, b = (int(x) for x in args.seeds.split("-"))
    ok = 0
    for seed in range(a, b + 1):
        s = Session(Request(args.task, None, seed, args.noise), "run")
        try:
            s.run()
        except TaskFailed as exc:
            print(f"seed {seed:2d}: failure: {exc}")
            continue
        ok += 1
        arm = s.report.behaviours[0]["arm"]
        print(f"seed {seed:2d}: success ({arm} arm, verify {s.report.timings['verify']:.2f} s, execute {s.report.timings['execute']:.2f} s)")
    print(f"{ok} of {b - a + 1} seeds succeeded")
    return 0 if ok == b - a + 1 else 1


if __name__ == "__main__":
    sys.exit(main())
