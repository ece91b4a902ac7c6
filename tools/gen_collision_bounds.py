"""Generate models/robot/collision_bounds.json: the robot's sphere bounds and never-in-collision pairs.

Deterministic: the same robot model gives a byte-identical file. Run from the
checkout: ``python tools/gen_collision_bounds.py`` (``--check`` exits 1 if the
file on disk differs from what would be generated). Regenerate after any
change to models/robot/ (a new finger, say).

Spheres: ``arms_bt.planning.bounds.fit_spheres`` of every collidable geom of
the robot, in the geom's frame.

Never in collision (after MoveIt Setup Assistant's matrix): every pair of
robot geoms that MuJoCo's filter would check and that stays more than
NEVER_MARGIN apart in each of SAMPLES joint configurations drawn uniformly
within the joint limits (fixed seed). The margin keeps a pair that merely
came close in the sampling out of the matrix.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import mujoco
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from arms_bt.planning.bounds import fit_spheres  # noqa: E402
from arms_bt.planning.collision import collidable_geoms, mujoco_checks_pair  # noqa: E402

ROBOT = ROOT / "models" / "robot" / "robot.xml"
OUT = ROOT / "models" / "robot" / "collision_bounds.json"
SAMPLES = 40_000
NEVER_MARGIN = 0.03  # [m]
SEED = 20260913


def generate() -> str:
    m = mujoco.MjModel.from_xml_path(str(ROBOT))
    d = mujoco.MjData(m)
    geoms = collidable_geoms(m)
    name = {g: mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) for g in geoms}
    spheres = {name[g]: [[round(float(x), 12) for x in row] for row in fit_spheres(int(m.geom_type[g]), m.geom_size[g])] for g in geoms}
    candidates = {(a, b) for i, a in enumerate(geoms) for b in geoms[i + 1:] if mujoco_checks_pair(m, a, b)}
    m.geom_margin[:] = NEVER_MARGIN  # contacts within NEVER_MARGIN are reported
    moving = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
    limited = [j for j in range(m.njnt) if m.jnt_limited[j] and int(m.jnt_type[j]) in moving]
    adr = np.array([m.jnt_qposadr[j] for j in limited], dtype=int)
    lo, hi = m.jnt_range[limited, 0], m.jnt_range[limited, 1]
    rng = np.random.default_rng(SEED)
    seen: set[tuple[int, int]] = set()
    for q in rng.uniform(lo, hi, (SAMPLES, len(limited))):
        d.qpos[adr] = q
        mujoco.mj_kinematics(m, d)
        mujoco.mj_collision(m, d)
        for g1, g2 in d.contact.geom[: d.ncon]:
            seen.add((min(int(g1), int(g2)), max(int(g1), int(g2))))
    never = sorted(sorted((name[a], name[b])) for a, b in candidates - seen)
    data = {
        "generator": "tools/gen_collision_bounds.py",
        "samples": SAMPLES, "never_margin": NEVER_MARGIN, "seed": SEED,
        "spheres": spheres,
        "never_in_collision": never,
    }
    return json.dumps(data, indent=1, sort_keys=True) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="exit 1 if the file on disk is stale")
    args = ap.parse_args()
    text = generate()
    if args.check:
        if not OUT.exists() or OUT.read_text() != text:
            print(f"{OUT.relative_to(ROOT)} is stale: run python tools/gen_collision_bounds.py", file=sys.stderr)
            return 1
        return 0
    OUT.write_text(text)
    print(f"wrote {OUT.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
