"""The tool-use task's figures: verification time and work of remove_nut, seq against linked, execution speed.

    python tools/bench_remove_nut.py [--seeds 0-49] [--noise 0.003]

Each verification is a fresh Session in this process (OMPL re-seeded per
session, so the order does not matter). The real-time factor of execution is
measured beside bare stepping of the same scene in the same run: MuJoCo's
mj_step alone, and the Simulation's step (with the scene's mechanisms and the
payload controller).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import mujoco

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from arms_bt.errors import TaskFailed  # noqa: E402
from arms_bt.physics.sim import Simulation  # noqa: E402
from arms_bt.scene.model import SceneModel  # noqa: E402
from arms_bt.session import Request, Session  # noqa: E402


def _seeds(text: str) -> list[int]:
    a, _, b = text.partition("-")
    return list(range(int(a), int(b or a) + 1))


def _verify(task: Path, seed: int, noise: float) -> tuple[bool, float, dict[str, int]]:
    session = Session(Request(task, None, seed, noise), "verify")
    t0 = time.perf_counter()
    try:
        session.verify()
        ok = True
    except TaskFailed:
        ok = False
    return ok, time.perf_counter() - t0, dict(session.report.work)


def _pct(values: list[float], q: float) -> float:
    s = sorted(values)
    return s[min(len(s) - 1, int(round(q * (len(s) - 1))))]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-49")
    ap.add_argument("--noise", type=float, default=0.003)
    args = ap.parse_args()
    seeds = _seeds(args.seeds)

    times, works, ok = [], [], 0
    for seed in seeds:
        good, dt, work = _verify(ROOT / "tasks" / "remove_nut.task", seed, args.noise)
        ok += good
        times.append(dt)
        works.append(work)
    print(f"verify tasks/remove_nut.task, seeds {args.seeds}, noise {args.noise} (target median <= 1 s, p95 <= 3 s):")
    print(f"  verified {ok} of {len(seeds)}; time median {statistics.median(times):.3f} s, p95 {_pct(times, 0.95):.3f} s")
    for key in ("ik_solves", "ik_iterations", "checks", "rrt_queries"):
        values = [w.get(key, 0) for w in works]
        print(f"  {key:14s} per verification: median {statistics.median(values):8.0f}  p95 {_pct(values, 0.95):8.0f}")

    linked_src = (ROOT / "tasks" / "linked_seq.task").read_text()
    seq_task = ROOT / "tasks" / ".bench_seq.task"
    seq_task.write_text(linked_src.replace("    linked {", "    seq {"))
    try:
        linked = sum(_verify(ROOT / "tasks" / "linked_seq.task", s, args.noise)[0] for s in seeds)
        seq = sum(_verify(seq_task, s, args.noise)[0] for s in seeds)
    finally:
        seq_task.unlink()
    print(f"seq against linked, tasks/linked_seq.task, same seeds: linked verifies {linked}, seq verifies {seq} of {len(seeds)}")

    scene = SceneModel(ROOT / "models" / "scenes" / "impact_nut.xml")
    sim = Simulation(scene, 0)
    n = 5000
    t0 = time.perf_counter()
    mujoco.mj_step(sim.model, sim.data, nstep=n)
    bare = n * sim.model.opt.timestep / (time.perf_counter() - t0)
    t0 = time.perf_counter()
    for _ in range(n // 10):
        sim.step(10)
    stepped = n * sim.model.opt.timestep / (time.perf_counter() - t0)
    rtf = []
    for seed in (3, 8, 0):
        session = Session(Request(ROOT / "tasks" / "remove_nut.task", None, seed, args.noise), "run")
        try:
            session.run()
        except TaskFailed:
            pass
        rtf.append(session.report.simulated_time / max(1e-9, session.report.timings.get("execute", 0.0)))
    print("execution real-time factor of remove_nut (seeds 3, 8: direct; 0: re-grasp), beside bare stepping of impact_nut:")
    print(f"  bare mj_step {bare:7.1f}x real time; Simulation.step (mechanisms, payload) {stepped:7.1f}x")
    print("  remove_nut run: " + ", ".join(f"{r:.1f}x" for r in rtf) + f"; median ratio to bare stepping {statistics.median(rtf) / bare:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
