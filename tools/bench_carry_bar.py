"""Print the closed chain's hand-to-hand error of tasks/carry_bar.task run end to end in MuJoCo, over seeds.

    python tools/bench_carry_bar.py [--seeds 0-19] [--noise 0.003]

Per seed the task is verified and run as ``arms-bt run`` does; each closed-chain leg (the lift of bimanual_grasp,
the carry and the lowering of the two-hand place) is measured against the hand-to-hand transform it starts with:
along the planned leg (the plan's joint rows, by forward kinematics) and along the executed one (the arms' joint
encoders at every servo update). Also: successes, and whether both hands held the bar (contacts) at every update.
The test (tests/test_bimanual.py) asserts the same on two seeds; this prints max and mean over many. Accuracy
figures, so no baseline: the acceptance bounds are 1 mm / 0.5 deg planned, 10 mm / 3 deg executed.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from arms_bt.errors import TaskFailed  # noqa: E402
from arms_bt.executive.worlds import PhysicalWorld  # noqa: E402
from arms_bt.manipulation.bimanual import TwoArmMove, TwoHandMember, chain_now  # noqa: E402
from arms_bt.planning.closed_chain import chain_error  # noqa: E402
from arms_bt.session import Request, Session  # noqa: E402

TASK = ROOT / "tasks" / "carry_bar.task"


def seeds(text: str) -> list[int]:
    out: list[int] = []
    for part in text.split(","):
        a, _, b = part.partition("-")
        out += list(range(int(a), int(b or a) + 1))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-19")
    ap.add_argument("--noise", type=float, default=0.003)
    args = ap.parse_args()
    legs: list[dict] = []
    current: list[dict] = []
    execute, check = TwoArmMove.execute, PhysicalWorld.check

    def both(world: PhysicalWorld, p: TwoArmMove) -> np.ndarray:
        return np.concatenate([world.joint_values(p.arm), world.joint_values(p.other)])

    def execute_measured(self: TwoArmMove, world: PhysicalWorld):  # type: ignore[no-untyped-def]
        if not self.rechain:
            yield from execute(self, world)
            return
        leg = {"phase": self, "start": both(world, self), "rows": [], "held": True}
        legs.append(leg)
        current.append(leg)
        try:
            yield from execute(self, world)
        finally:
            current.clear()

    def check_measured(self: PhysicalWorld, q_cmd: np.ndarray | None = None) -> None:
        if current:
            leg = current[0]
            leg["rows"].append(both(self, leg["phase"]))
            held = self.sim.held()
            leg["held"] = leg["held"] and (leg["phase"].arm, "bar") in held and (leg["phase"].other, "bar") in held
        check(self, q_cmd)

    TwoArmMove.execute = execute_measured  # type: ignore[method-assign]
    PhysicalWorld.check = check_measured  # type: ignore[method-assign]
    planned_p, planned_a, executed_p, executed_a, held_all, ok = [], [], [], [], [], 0
    chosen = set()
    for seed in seeds(args.seeds):
        legs.clear()
        session = Session(Request(TASK, None, seed=seed, noise=args.noise), "run")
        try:
            session.run()
            ok += 1
        except TaskFailed as exc:
            print(f"  seed {seed}: {exc}")
        scene = session.sim.scene  # type: ignore[union-attr]
        for step in (session.executor.steps.values() if session.executor else ()):
            m = step.member
            if not isinstance(m, TwoHandMember):
                continue
            chosen.add(f"{step.behaviour}:{m.candidate}")
            for rows in (m.legs[1:2] if step.behaviour == "bimanual_grasp" else m.legs[:2]):
                p, a = chain_error(scene, m.arm, m.slave, rows, chain_now(scene, m.arm, m.slave, rows[0, :7], rows[0, 7:]))
                planned_p.append(p)
                planned_a.append(a)
        for leg in legs:
            ph = leg["phase"]
            T = chain_now(scene, ph.arm, ph.other, leg["start"][:7], leg["start"][7:])
            p, a = chain_error(scene, ph.arm, ph.other, np.array(leg["rows"]), T)
            executed_p.append(p)
            executed_a.append(a)
            held_all.append(leg["held"])
    n = len(seeds(args.seeds))
    print(f"carry_bar end to end, seeds {args.seeds}, noise {args.noise} m: {ok}/{n} succeeded; candidates {sorted(chosen)}")
    for name, ps, angles in (("planned", planned_p, planned_a), ("executed", executed_p, executed_a)):
        print(f"  hand-to-hand error along {len(ps)} {name} closed-chain legs: position max {1000 * max(ps):.3f} mm, "
              f"mean of leg maxima {1000 * float(np.mean(ps)):.3f} mm; angle max {np.degrees(max(angles)):.3f} deg, "
              f"mean of leg maxima {np.degrees(float(np.mean(angles))):.3f} deg")
    print(f"  both hands held the bar at every servo update of {sum(held_all)}/{len(held_all)} executed legs")


if __name__ == "__main__":
    main()
