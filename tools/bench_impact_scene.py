"""Stepping cost of the impact_nut scene and its mechanisms, beside bare stepping, in one run.

    python tools/bench_impact_scene.py [--steps 5000]

Prints steps per second of Simulation.step (the tool's mechanism run before every
step) and of bare mujoco.mj_step on the same model and state, for impact_nut and
for tabletop (which has no mechanism), with the ratio of each to its baseline.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import mujoco  # noqa: E402

from arms_bt.physics.sim import Simulation  # noqa: E402
from arms_bt.scene.model import SceneModel  # noqa: E402


def rate(step, n: int) -> float:
    t0 = time.perf_counter()
    step(n)
    return n / (time.perf_counter() - t0)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=5000)
    args = ap.parse_args()
    for name in ("tabletop", "impact_nut"):
        sim = Simulation(SceneModel(ROOT / "models" / "scenes" / f"{name}.xml"), 0)
        bare_step = lambda n, s=sim: mujoco.mj_step(s.model, s.data, nstep=n)  # noqa: E731
        rate(sim.step, 500)  # warm up
        rate(bare_step, 500)
        ours = rate(sim.step, args.steps)
        bare = rate(bare_step, args.steps)
        rtf = ours * sim.model.opt.timestep
        print(f"{name:10s}  Simulation.step {ours:8.0f} steps/s ({rtf:5.1f}x real time)  "
              f"bare mj_step {bare:8.0f} steps/s  ratio {ours / bare:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
