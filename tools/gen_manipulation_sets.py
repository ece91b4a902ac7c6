"""Generate the manipulation sets under models/manipulation/ from object geometry.

Deterministic: the same scene gives byte-identical files. Run from the
checkout: ``python tools/gen_manipulation_sets.py`` (``--check`` exits 1 if
the files on disk differ from what would be generated).

Grasps of a box: top-down grasps with the fingers closing across each pair of
opposite vertical faces (four hand yaws), then side grasps from each vertical
face. Places: a grid of object poses on each supporting surface (the tray's
floor inside its walls, the table top), centre first, two yaws each.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import mujoco
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "models" / "scenes" / "tabletop.xml"
OUT = ROOT / "models" / "manipulation"
PREGRASP = 0.10  # [m]
TOP_GRASP_HEIGHT = 0.01  # [m] tool site above the box centre in a top grasp
LIFT = 0.15  # [m]
PLACE_CLEARANCE = 0.004  # [m] object released this high above the surface
PLACE_APPROACH = 0.10  # [m]
RETREAT = 0.10  # [m]


def site_frame(approach: np.ndarray, closing: np.ndarray) -> np.ndarray:
    """Rotation whose z is the approach direction and y the closing direction."""
    z = approach / np.linalg.norm(approach)
    y = closing - z * (closing @ z)
    y /= np.linalg.norm(y)
    return np.column_stack([np.cross(y, z), y, z])


def T(rot: np.ndarray, pos) -> list[list[float]]:
    M = np.eye(4)
    M[:3, :3], M[:3, 3] = rot, pos
    return np.round(M, 9).tolist()


def box_grasps(half: np.ndarray) -> list[dict]:
    out = []
    down = np.array([0.0, 0.0, -1.0])
    for k in range(4):
        yaw = k * np.pi / 2
        closing = np.array([np.cos(yaw), np.sin(yaw), 0.0])
        # 1 cm above the centre: the fingertips stay 15 mm clear of the support under estimation noise
        out.append({"id": f"top_{k * 90}", "rank": len(out), "T": T(site_frame(down, closing), [0, 0, TOP_GRASP_HEIGHT]),
                    "approach": PREGRASP, "lift": LIFT})
    for k in range(4):
        yaw = k * np.pi / 2
        approach = -np.array([np.cos(yaw), np.sin(yaw), 0.0])
        out.append({"id": f"side_{k * 90}", "rank": len(out), "T": T(site_frame(approach, np.cross([0, 0, 1.0], approach)), [0, 0, 0.004]),
                    "approach": PREGRASP, "lift": LIFT})
    return out


def surface_grid(half_extent: np.ndarray, object_half_height: float, step: float) -> list[dict]:
    nx = int(half_extent[0] // step)
    ny = int(half_extent[1] // step)
    cells = [(i * step, j * step) for i in range(-nx, nx + 1) for j in range(-ny, ny + 1)]
    cells.sort(key=lambda c: (round(c[0] ** 2 + c[1] ** 2, 9), c))
    out = []
    for x, y in cells:
        for yaw in (0.0, np.pi / 2):
            c, s = np.cos(yaw), np.sin(yaw)
            rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
            out.append({"id": f"at_{x:+.3f}_{y:+.3f}_yaw{int(round(np.degrees(yaw)))}", "rank": len(out),
                        "T": T(rot, [x, y, object_half_height + PLACE_CLEARANCE]),
                        "approach": PLACE_APPROACH, "lift": RETREAT})
    return out


def generate() -> dict[Path, str]:
    m = mujoco.MjModel.from_xml_path(str(SCENE))
    block = m.geom("block")
    assert block.type[0] == mujoco.mjtGeom.mjGEOM_BOX
    half = block.size.copy()
    files: dict[Path, dict] = {}
    files[OUT / "block" / "power_grasp.json"] = {
        "object": "block", "behaviour": "power_grasp", "generator": "tools/gen_manipulation_sets.py",
        "candidates": box_grasps(half),
    }
    floor, wall = m.geom("tray_floor"), m.geom("tray_wall_px")
    inner = floor.size[:2] - 2 * wall.size[0] - half[:2] - 0.01  # room for the block's centre
    table = m.geom("table")
    files[OUT / "block" / "place.json"] = {
        "object": "block", "behaviour": "place", "generator": "tools/gen_manipulation_sets.py",
        "surfaces": {
            # frames: the tray's floor top (site tray_surface), the table's top centre
            "tray": surface_grid(np.maximum(inner, 0.0), half[2], 0.03),
            "table": surface_grid(table.size[:2] - 0.15, half[2], 0.1),
        },
    }
    return {p: json.dumps(d, indent=1, sort_keys=True) + "\n" for p, d in files.items()}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="exit 1 if the files on disk are stale")
    args = ap.parse_args()
    stale = 0
    for path, text in generate().items():
        if args.check:
            if not path.is_file() or path.read_text() != text:
                print(f"stale: {path.relative_to(ROOT)}")
                stale += 1
            continue
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        print(f"wrote {path.relative_to(ROOT)}")
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
