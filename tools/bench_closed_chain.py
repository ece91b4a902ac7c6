"""Print the closed-chain planning figures for carry_bar: both hands on the bar, the master planned by OMPL and the
slave solved by mink per state, beside free two-arm planning to the same hand poses (no chain kept).

    python tools/bench_closed_chain.py [--queries 50] [--seed 0] [--timeout 2.0]

Each query: the bar held level 10 cm above where it lies, to a seeded bar pose above the table or the stand
(x 0.45-0.62 m, y +-0.1 m, z 0.85-1.0 m, yaw +-0.4 rad). Reports planning time median and p95, solved, and the
hand-to-hand transform's error along the planned paths (at the path's states and halfway between them), max
and mean. Single-threaded; wall-clock times on this machine.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from arms_bt.kinematics.ik import ArmIK  # noqa: E402
from arms_bt.planning.closed_chain import ClosedChainPlanner, chain_error  # noqa: E402
from arms_bt.planning.collision import ArmsCollisionChecker, Held  # noqa: E402
from arms_bt.planning.dual_planner import TwoArmPlanner  # noqa: E402
from arms_bt.planning.joint_planner import seed_planning  # noqa: E402
from arms_bt.scene.model import SceneModel  # noqa: E402
from arms_bt.world.pose import inv  # noqa: E402

SCENE = ROOT / "models" / "scenes" / "carry_bar.xml"
DOWN_ACROSS = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])


def bar_pose(x, y, z, yaw):  # type: ignore[no-untyped-def]
    c, s = np.cos(yaw), np.sin(yaw)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]], (x, y, z)
    return T


def grasp(T_bar, along):  # type: ignore[no-untyped-def]
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = DOWN_ACROSS, [0.0, along, 0.01]
    return T_bar @ T


def pct(t: np.ndarray, q: float) -> float:
    t = np.sort(t)
    return float(t[int(np.ceil(q * len(t))) - 1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--queries", type=int, default=50)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--timeout", type=float, default=2.0)
    args = ap.parse_args()
    scene = SceneModel(SCENE)
    iks = {a: ArmIK(scene, a) for a in scene.arms}
    rng = np.random.default_rng(args.seed)
    T_bar = bar_pose(0.42, 0.0, 0.82, 0.0)
    q_left = iks["left"].solve(grasp(T_bar, 0.17), scene.home, restarts=8, rng=rng).q
    q_right = iks["right"].solve(grasp(T_bar, -0.17), scene.home, restarts=8, rng=rng).q
    T_left, T_right = iks["left"].fk(q_left), iks["right"].fk(q_right)
    T_ms = inv(T_left) @ T_right
    qpos = scene.model.qpos0.copy()
    held = {"left": Held("bar", inv(T_left) @ T_bar)}
    checker = ArmsCollisionChecker(scene, ("left", "right"), qpos, held, also_holding=("right",))
    chain = ClosedChainPlanner(scene, "left", "right", T_ms, checker)
    start = np.concatenate([q_left, chain.ik.solve(T_left @ T_ms, q_right)])
    free = TwoArmPlanner(scene)
    goals = []
    while len(goals) < args.queries:
        T_goal = bar_pose(rng.uniform(0.45, 0.62), rng.uniform(-0.1, 0.1), rng.uniform(0.85, 1.0), rng.uniform(-0.4, 0.4))
        gl = iks["left"].solve(grasp(T_goal, 0.17), q_left, restarts=4, rng=rng)
        gr = iks["right"].solve(grasp(T_goal, -0.17), q_right, restarts=4, rng=rng)
        if gl.success and gr.success and checker.valid(np.concatenate([gl.q, gr.q])):
            goals.append((gl.q, gr.q))
    seed_planning(args.seed)
    t_chain, t_free, errs_p, errs_r, unsolved = [], [], [], [], []
    for i, (gl, gr) in enumerate(goals):
        t0 = time.perf_counter()
        r = chain.plan(start, gl, timeout=args.timeout)
        t = time.perf_counter() - t0
        t_chain.append(t if r.solved else np.inf)
        if r.solved:
            for states in (r.path, 0.5 * (r.path[:-1] + r.path[1:])):
                p, a = chain_error(scene, "left", "right", states, T_ms)
                errs_p.append(p)
                errs_r.append(a)
        else:
            unsolved.append(f"query {i}: {r.reason} ({r.states} IK-solved states, {t:.2f} s)")
        t0 = time.perf_counter()
        f = free.plan(qpos, {"left": start[:7], "right": start[7:]}, {"left": gl, "right": gr}, held, checker=checker,
                      timeout=args.timeout)
        t = time.perf_counter() - t0
        t_free.append(t if f.solved else np.inf)
    tc, tf = np.array(t_chain), np.array(t_free)
    print(f"carry_bar closed chain: {len(goals)} queries, timeout {args.timeout:g} s")
    print(f"  master-slave (OMPL RRT on the master, mink IK for the slave)  median {pct(tc, 0.5) * 1e3:7.1f} ms  "
          f"p95 {pct(tc, 0.95) * 1e3:7.1f} ms  solved {int(np.isfinite(tc).sum())}/{len(tc)}")
    print(f"  baseline: free two-arm motion to the same hand poses (no chain) median {pct(tf, 0.5) * 1e3:7.1f} ms  "
          f"p95 {pct(tf, 0.95) * 1e3:7.1f} ms  solved {int(np.isfinite(tf).sum())}/{len(tf)}  "
          f"(chain / free: median x{pct(tc, 0.5) / pct(tf, 0.5):.1f})")
    if errs_p:
        print(f"  hand-to-hand error along planned paths (states and halfway): position max {max(errs_p) * 1e3:.3f} mm, "
              f"mean of path maxima {np.mean(errs_p) * 1e3:.3f} mm; angle max {np.degrees(max(errs_r)):.3f} deg, "
              f"mean of path maxima {np.degrees(np.mean(errs_r)):.3f} deg")
    for line in unsolved:
        print(f"      unsolved {line}")


if __name__ == "__main__":
    main()
