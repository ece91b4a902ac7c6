"""Print the figures of the foundation issue (planning, validity checks, IK, pick_place).

    python tools/bench.py [--pairs 100] [--ik 200] [--seeds 0 1 2]

Each figure is measured beside its baseline in the same run: RRTConnect with
coal against RRTConnect with MuJoCo's own collision detection as validity
checker, coal checks against MuJoCo checks. Single-threaded; timings are wall
clock on this machine.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mujoco
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from arms_bt.kinematics.ik import ArmIK  # noqa: E402
from arms_bt.planning.collision import ArmCollisionChecker  # noqa: E402
from arms_bt.planning.joint_planner import JointPlanner, seed_planning  # noqa: E402
from arms_bt.scene.model import SceneModel  # noqa: E402


def mujoco_checker(scene: SceneModel, qpos: np.ndarray, arm: str):
    m, d = scene.model, mujoco.MjData(scene.model)
    d.qpos[:] = qpos
    info = scene.arms[arm]
    geoms = info.geoms

    mask = np.zeros(m.ngeom, dtype=bool)
    mask[list(geoms)] = True

    def valid(q: np.ndarray) -> bool:
        d.qpos[info.qpos_adr] = q
        mujoco.mj_kinematics(m, d)
        mujoco.mj_collision(m, d)
        n = d.ncon
        if n == 0:
            return True
        pairs = d.contact.geom[:n]
        hits = (mask[pairs[:, 0]] | mask[pairs[:, 1]]) & (d.contact.dist[:n] < 0)
        return not bool(hits.any())

    return valid


def stats(times: list[float], solved: list[bool]) -> str:
    t = np.array(times) * 1e3
    ok = np.array(solved)
    within = np.mean(ok & (np.array(times) <= 1.0)) * 100
    return f"median {np.median(t):7.2f} ms  p95 {np.percentile(t, 95):7.2f} ms  solved within 1 s {within:5.1f}%"


def bench_planning(scene: SceneModel, pairs: int) -> None:
    qpos = scene.model.qpos0.copy()
    for a in scene.arms.values():
        qpos[a.qpos_adr] = scene.home
    arm = scene.arms["left"]
    coal_valid = ArmCollisionChecker(scene, "left", qpos, margin=0.0).valid
    mj_valid = mujoco_checker(scene, qpos, "left")
    rng = np.random.default_rng(0)
    queries = []
    while len(queries) < pairs:
        a, b = rng.uniform(arm.lower, arm.upper, (2, 7))
        if coal_valid(a) and coal_valid(b) and mj_valid(a) and mj_valid(b):
            queries.append((a, b))
    planner = JointPlanner(arm.lower, arm.upper)
    print(f"RRTConnect, left arm, tabletop, {pairs} seeded pairs of random valid configurations (timeout 1 s):")
    medians = {}
    for name, valid in (("coal  ", coal_valid), ("mujoco", mj_valid)):
        times, solved = [], []
        for a, b in queries:
            r = planner.plan(valid, a, b, timeout=1.0)
            times.append(r.planning_time)
            solved.append(r.solved)
        medians[name] = np.median(times)
        print(f"  {name} checker: {stats(times, solved)}")
    print(f"  ratio coal/mujoco median: {medians['coal  '] / medians['mujoco']:.2f}")
    samples = rng.uniform(arm.lower, arm.upper, (20000, 7))
    rates = {}
    for name, valid in (("coal  ", coal_valid), ("mujoco", mj_valid)):
        t0 = time.perf_counter()
        for q in samples:
            valid(q)
        rates[name] = len(samples) / (time.perf_counter() - t0)
    print("validity checks per second, one core:")
    for name, rate in rates.items():
        print(f"  {name}: {rate / 1000:7.1f} k/s")
    print(f"  ratio coal/mujoco: {rates['coal  '] / rates['mujoco']:.2f}")


def bench_ik(scene: SceneModel, n: int) -> None:
    ik = ArmIK(scene, "left")
    arm = scene.arms["left"]
    rng = np.random.default_rng(1)
    targets = [ik.fk(rng.uniform(arm.lower, arm.upper)) for _ in range(n)]
    times, ok = [], 0
    for T in targets:
        t0 = time.perf_counter()
        r = ik.solve(T, scene.home, restarts=8, rng=rng)
        times.append(time.perf_counter() - t0)
        ok += r.success
    print(f"IK, {n} hand poses from FK of random joint values, start at home, up to 8 restarts:")
    print(f"  success {ok / n * 100:.1f}%  median {np.median(times) * 1e3:.2f} ms  p95 {np.percentile(times, 95) * 1e3:.2f} ms")


def _run_once(seed: int, rrd: Path | None) -> tuple[dict, float, int]:
    """One `arms-bt run` in a fresh process: (report, whole wall time [s], peak RSS [KiB])."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "r.json"
        args = ["run", str(ROOT / "tasks" / "pick_place.task"), "--seed", str(seed), "--noise", "0.003", "--report", str(out)]
        if rrd is not None:
            args += ["--rerun", str(rrd)]
        cmd = [sys.executable, "-c",
               "import resource,sys; from arms_bt.cli import main; rc=main(sys.argv[1:]); "
               "print('MAXRSS', resource.getrusage(resource.RUSAGE_SELF).ru_maxrss); sys.exit(rc)", *args]
        t0 = time.perf_counter()
        p = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
        wall = time.perf_counter() - t0
        rss = next((int(line.split()[1]) for line in p.stdout.splitlines() if line.startswith("MAXRSS")), 0)
        return json.loads(out.read_text()), wall, rss


def bench_pick_place(seeds: list[int]) -> None:
    if not seeds:
        return
    print("pick_place (arms-bt run --noise 0.003), one process per run, recording off then on:")
    walls: dict[bool, list[float]] = {False: [], True: []}
    executes: dict[bool, list[float]] = {False: [], True: []}
    processes: dict[bool, list[float]] = {False: [], True: []}
    sizes = []
    for seed in seeds:
        with tempfile.TemporaryDirectory() as tmp:
            rrd = Path(tmp) / "run.rrd"
            for recording in (False, True):
                r, wall, rss = _run_once(seed, rrd if recording else None)
                t = r["timings"]
                walls[recording].append(t["verify"] + t.get("execute", 0.0))
                executes[recording].append(t.get("execute", 0.0))
                processes[recording].append(wall)
                rtf = r["simulated_time"] / t["execute"] if t.get("execute") else float("nan")
                tag = "rec on " if recording else "rec off"
                print(f"  seed {seed:2d} {tag}: {r['status']:8s} verify {t['verify']:.2f} s  execute {t.get('execute', 0):.2f} s "
                      f"for {r['simulated_time']:.1f} s simulated (real-time factor {rtf:5.1f})  "
                      f"process {wall:.1f} s  peak memory {rss / 1024:.0f} MiB")
                if recording:
                    sizes.append(rrd.stat().st_size / max(r["simulated_time"], 1e-9))
    phases = (("whole process", processes), ("verify+execute (includes importing rerun-sdk)", walls), ("execute", executes))
    for label, values in phases:
        off, on = np.median(values[False]), np.median(values[True])
        print(f"  {label} median: off {off:.2f} s, on {on:.2f} s, ratio on/off {on / off:.2f}")
    print(f"  .rrd size {np.median(sizes) / 1024:.0f} KiB per simulated second")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", type=int, default=100)
    ap.add_argument("--ik", type=int, default=200)
    ap.add_argument("--seeds", type=int, nargs="*", default=[0, 1, 2])
    args = ap.parse_args()
    seed_planning(0)
    scene = SceneModel(ROOT / "models" / "scenes" / "tabletop.xml")
    bench_planning(scene, args.pairs)
    bench_ik(scene, args.ik)
    bench_pick_place(args.seeds)


if __name__ == "__main__":
    main()
