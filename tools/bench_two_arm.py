"""Print the two-arm planning figures: both arms planned at once (14 DOF) beside the arms planned one after the other.

    python tools/bench_two_arm.py [--queries 100] [--seed 0] [--timeout 2.0]

Scene models/scenes/handover.xml, nothing held. Two query sets, each seeded:

- uniform: start and goal drawn uniformly within both arms' joint limits, kept when both are valid (the one-arm
  benchmark's queries, for both arms at once);
- meet: from a uniform valid start to a goal where the hands meet face to face above the table, 12-16 cm apart
  (IK of each hand at a seeded meeting point), the handover's kind of motion.

Each query: TwoArmPlanner.plan (one OMPL query in 14 DOF, the checker of both arms) and, on the same query,
plan_in_turn (the left arm planned alone with the right at its start, then the right with the left at its goal).
Work budget 40 000 checks per query (per arm in turn), wall-clock guard --timeout. Reports median, p95, solved
within the timeout and each unsolved query with its reason. Single-threaded; wall-clock times on this machine.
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
from arms_bt.planning.dual_planner import TwoArmPlanner, plan_in_turn  # noqa: E402
from arms_bt.planning.joint_planner import seed_planning  # noqa: E402
from arms_bt.scene.model import SceneModel  # noqa: E402

SCENE = ROOT / "models" / "scenes" / "handover.xml"


def home_qpos(scene: SceneModel) -> np.ndarray:
    qpos = scene.model.qpos0.copy()
    for a in scene.arms.values():
        qpos[a.qpos_adr] = scene.home
    return qpos


def uniform_valid(checker, planner: TwoArmPlanner, rng: np.random.Generator) -> np.ndarray:  # type: ignore[no-untyped-def]
    while True:
        q = rng.uniform(planner.lower, planner.upper)
        if checker.valid(q):
            return q


def meeting_goal(scene: SceneModel, checker, iks: dict, rng: np.random.Generator) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Both hands face to face about a seeded point above the table, approach axes along -y (left) and +y (right)."""
    while True:
        p = rng.uniform([0.35, -0.12, 0.85], [0.6, 0.12, 1.1])
        gap = rng.uniform(0.06, 0.08)
        roll = rng.uniform(-0.8, 0.8)
        c, s = np.cos(roll), np.sin(roll)
        q = []
        for arm, sign in (("left", 1.0), ("right", -1.0)):
            z = np.array([0.0, -sign, 0.0])  # approach: towards the other hand
            y = np.array([c, 0.0, s])  # closing direction, rolled about the approach axis
            T = np.eye(4)
            T[:3, :3] = np.column_stack([np.cross(y, z), y, z])
            T[:3, 3] = p + np.array([0.0, sign * gap, 0.0])
            r = iks[arm].solve(T, scene.home, restarts=8, rng=rng)
            if not r.success:
                break
            q.append(r.q)
        if len(q) == 2:
            goal = np.concatenate(q)
            if checker.valid(goal):
                return goal


def run(scene: SceneModel, label: str, pairs: list, timeout: float) -> None:  # type: ignore[type-arg]
    planner = TwoArmPlanner(scene)
    qpos = home_qpos(scene)
    checker = planner.checker(qpos)
    rows = {"both at once (14 DOF)": [], "in turn (7 + 7 DOF)": []}  # type: ignore[var-annotated]
    unsolved = {k: [] for k in rows}  # type: ignore[var-annotated]
    for i, (a, b) in enumerate(pairs):
        start, goal = {"left": a[:7], "right": a[7:]}, {"left": b[:7], "right": b[7:]}
        for key in rows:
            t0 = time.perf_counter()
            if key.startswith("both"):
                r = planner.plan(qpos, start, goal, checker=checker, timeout=timeout)
            else:
                r = plan_in_turn(scene, qpos, planner.arms, start, goal, timeout=timeout)
            t = time.perf_counter() - t0
            ok = r.solved and t <= timeout
            rows[key].append(t if ok else np.inf)
            if not ok:
                unsolved[key].append(f"query {i}: {r.reason or 'over the time limit'} ({r.checks} checks, {t:.2f} s)")
    print(f"{label}: {len(pairs)} queries, timeout {timeout:g} s")
    base = None
    for key, times in rows.items():
        t = np.sort(np.array(times))  # unsolved count as infinitely slow (nearest-rank percentiles)
        med, p95 = float(t[int(np.ceil(0.50 * len(t))) - 1]), float(t[int(np.ceil(0.95 * len(t))) - 1])
        solved = int(np.isfinite(t).sum())
        ratio = "" if base is None else f"  (in turn / at once: median x{med / base:.2f})" if np.isfinite(med) and base else ""
        print(f"  {key:24s} median {med * 1e3:8.1f} ms  p95 {p95 * 1e3:8.1f} ms  solved {solved}/{len(t)}{ratio}")
        base = med if base is None else base
        for line in unsolved[key]:
            print(f"      unsolved {line}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--queries", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--timeout", type=float, default=2.0)
    args = ap.parse_args()
    scene = SceneModel(SCENE)
    planner = TwoArmPlanner(scene)
    checker = planner.checker(home_qpos(scene))
    iks = {a: ArmIK(scene, a) for a in scene.arms}
    rng = np.random.default_rng(args.seed)
    uniform = [(uniform_valid(checker, planner, rng), uniform_valid(checker, planner, rng)) for _ in range(args.queries)]
    rng = np.random.default_rng(args.seed + 1)
    meet = [(uniform_valid(checker, planner, rng), meeting_goal(scene, checker, iks, rng)) for _ in range(args.queries)]
    seed_planning(args.seed)
    run(scene, "uniform (start and goal uniform valid)", uniform, args.timeout)
    run(scene, "meet (uniform valid start, hands meeting above the table)", meet, args.timeout)


if __name__ == "__main__":
    main()
