"""What monitoring and recovery are worth: a drop mid-carry, detected and recovered, and what watching costs.

    python tools/bench_recovery.py [--seeds 0-19] [--noise 0.003] [--rtf-seeds 0-9]

For each seed, pick_place runs with every hand opened half a second into the
carry towards the tray (``--perturb open:all@before=place(block, tray)/MOVE ARM
USING PLAN+0.5``) three ways: monitoring and recovery on, recovery off, both
off; it prints how many succeed. For the runs with recovery on it prints the
drop-to-detection latency in physics steps, from the first servo update (every
CONTROL_PERIOD, 5 steps) at which MuJoCo's contacts, read by this script, show
no hand holding the block, to the step at which the monitor stopped the motion
(the loss itself lies at most one servo period before that update), and the
re-plan latency (from the detection to the new plan, simulated time with the
hand cleared first, and the wall time of the re-plan itself). Then the execution real-time factor of plain
pick_place runs with the monitor on and off, beside bare mj_step of the same
scene in the same run (the ratio to bare stepping), and with the monitor on and a
recording written.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import mujoco  # noqa: E402

from arms_bt.errors import TaskFailed  # noqa: E402
from arms_bt.evaluation.jobs import parse_seeds  # noqa: E402
from arms_bt.physics import perturb  # noqa: E402
from arms_bt.physics.perturb import Perturbation  # noqa: E402
from arms_bt.physics.sim import Simulation  # noqa: E402
from arms_bt.session import Request, Session  # noqa: E402

TASK = ROOT / "tasks" / "pick_place.task"
DROP = "open:all@before=place(block, tray)/MOVE ARM USING PLAN+0.5"
SCENES: dict = {}


class _Truth:
    """The first simulated time after the drop at which no hand holds the block, read from MuJoCo (not the monitor)."""

    lost_at: float | None = None

    @classmethod
    def install(cls) -> None:
        apply = perturb.Perturber._apply

        def watched(self: perturb.Perturber, p: Perturbation) -> None:
            apply(self, p)
            sim = self.sim

            def look(data: mujoco.MjData) -> None:
                if cls.lost_at is None and not any(sim.holds(a, "block") for a in sim.scene.arms):
                    cls.lost_at = float(data.time)

            sim.observers.append(look)

        perturb.Perturber._apply = watched  # type: ignore[method-assign]


def _run(seed: int, noise: float, perturb_specs: tuple[str, ...], rerun: Path | None = None, **options: bool) -> Session:
    _Truth.lost_at = None
    request = Request(TASK, None, seed, noise, rerun=rerun, perturb=tuple(Perturbation.parse(p) for p in perturb_specs),
                      **options)
    session = Session(request, "run", scenes=SCENES)
    try:
        session.run()
    except TaskFailed:
        pass
    return session


def drops(seeds: list[int], noise: float) -> None:
    ok = {"monitor and recovery on": 0, "recovery off": 0, "monitor and recovery off": 0}
    latency_steps, replan_sim, replan_wall = [], [], []
    for seed in seeds:
        s = _run(seed, noise, (DROP,))
        r = s.report
        ok["monitor and recovery on"] += r.status == "success"
        dt = s.sim.model.opt.timestep if s.sim else 0.002
        stop = next((e for e in r.events if e["message"].startswith("lost grasp of block")), None)
        if stop is not None and _Truth.lost_at is not None:
            latency_steps.append(round((stop["time"] - _Truth.lost_at) / dt))
            after = [p for p in r.replans if p["time"] >= stop["time"] and p["outcome"] == "planned"]
            if after:
                replan_sim.append(after[0]["time"] - stop["time"])
                replan_wall.append(after[0]["seconds"])
        ok["recovery off"] += _run(seed, noise, (DROP,), recovery=False).report.status == "success"
        ok["monitor and recovery off"] += _run(seed, noise, (DROP,), recovery=False, monitor=False).report.status == "success"
    n = len(seeds)
    print(f"pick_place, every hand opened 0.5 s into the carry, noise {noise} m, seeds {seeds[0]}-{seeds[-1]}:")
    for mode, k in ok.items():
        print(f"  {mode:25s}: {k}/{n} succeed")
    if latency_steps:
        print(f"  drop-to-detection latency: median {statistics.median(latency_steps):.0f} steps, max {max(latency_steps)}"
              f" steps after the first servo update that shows the loss (2 ms steps, an update every 5; {len(latency_steps)} drops)")
    if replan_sim:
        print(f"  detection to a new plan: median {statistics.median(replan_sim):.2f} s simulated (hand cleared first), "
              f"max {max(replan_sim):.2f} s; the re-plan itself median {statistics.median(replan_wall) * 1000:.0f} ms wall,"
              f" max {max(replan_wall) * 1000:.0f} ms")


def rtf(seeds: list[int], noise: float) -> None:
    import tempfile

    out: dict[str, list[float]] = {"monitor on, recording on": [], "monitor on": [], "monitor off": [], "bare": []}
    with tempfile.TemporaryDirectory() as tmp:
        for seed in seeds:
            for mode, monitor, rerun in (("monitor on, recording on", True, Path(tmp) / f"{seed}.rrd"),
                                         ("monitor on", True, None), ("monitor off", False, None)):
                r = _run(seed, noise, (), monitor=monitor, rerun=rerun).report
                out[mode].append(r.simulated_time / r.timings["execute"])
        sim = Simulation(SCENES[next(iter(SCENES))], seed)
        n = int(5.0 / sim.model.opt.timestep)
        t0 = time.perf_counter()
        mujoco.mj_step(sim.model, sim.data, nstep=n)
        out["bare"].append(n * sim.model.opt.timestep / (time.perf_counter() - t0))
    bare = statistics.median(out["bare"])
    print(f"execution real-time factor of pick_place (median over seeds {seeds[0]}-{seeds[-1]}):")
    for mode, values in out.items():
        m = statistics.median(values)
        print(f"  {mode:24s}: {m:7.1f}x real time" + (f"  ({m / bare:.2f} of bare stepping)" if mode != "bare" else ""))


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", default="0-19")
    p.add_argument("--noise", type=float, default=0.003)
    p.add_argument("--rtf-seeds", default="0-9")
    args = p.parse_args()
    _Truth.install()
    drops(parse_seeds(args.seeds), args.noise)
    rtf(parse_seeds(args.rtf_seeds), args.noise)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
