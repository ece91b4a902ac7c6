"""Write the manipulation sets of the carry_bar scene's bar: models/manipulation/bar/{bimanual_grasp,place}.json.

bimanual_grasp: pairs of top grasps across the bar (site z down, the fingers closing across its 4 cm width),
one hand at each end, ALONG metres from the middle; ``T`` is the grasp at the +y end (T_object_site), ``other``
the one at the -y end; the master takes the end nearer its own base. Both hands may be turned half a turn about
the vertical (the fingers are symmetric; the wrist's range decides).
place: per surface, T_surface_object poses of the bar lying flat, along the surface's y axis, a few cm across it.

    python tools/gen_bar_sets.py
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

OUT = Path(__file__).resolve().parents[1] / "models" / "manipulation" / "bar"
HALF_HEIGHT = 0.02  # [m] the bar's half extent along z
GRASP_DEPTH = 0.01  # [m] the site's height above the bar's middle (1 cm below its top face)
ALONGS = (0.17, 0.15, 0.19, 0.13)  # [m] preferred first


def _top(along: float, flip: bool) -> np.ndarray:
    R = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # x_site = y_bar, y_site = x_bar, z_site = -z_bar
    if flip:
        R = R @ np.diag([-1.0, -1.0, 1.0])
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, [0.0, along, GRASP_DEPTH]
    return T


def _rows(T: np.ndarray) -> list[list[float]]:
    return [[round(float(v), 6) + 0.0 for v in row] for row in T]


def bimanual() -> dict:
    candidates = []
    for flip in (False, True):
        for along in ALONGS:
            candidates.append({"id": f"ends_{along:.2f}" + ("_turned" if flip else ""), "rank": len(candidates),
                               "T": _rows(_top(along, flip)), "other": _rows(_top(-along, flip)),
                               "approach": 0.08, "lift": 0.15})
    return {"behaviour": "bimanual_grasp", "generator": "tools/gen_bar_sets.py", "object": "bar", "candidates": candidates}


def place() -> dict:
    out = []
    for yaw in (0.0,):  # turned half a turn the hands would swap ends: no closed chain gets there
        for dx in (0.0, 0.01, -0.01, 0.02, -0.02):
            c, s = np.cos(yaw), np.sin(yaw)
            T = np.array([[c, -s, 0.0, dx], [s, c, 0.0, 0.0], [0.0, 0.0, 1.0, HALF_HEIGHT + 0.001], [0.0, 0.0, 0.0, 1.0]])
            out.append({"id": f"at_{dx:+.3f}_yaw{int(round(np.degrees(yaw)))}", "rank": len(out), "T": _rows(T),
                        "approach": 0.08, "lift": 0.1})
    return {"behaviour": "place", "generator": "tools/gen_bar_sets.py", "object": "bar", "surfaces": {"stand": out}}


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    for name, data in (("bimanual_grasp", bimanual()), ("place", place())):
        (OUT / f"{name}.json").write_text(json.dumps(data, indent=1) + "\n")
        print(OUT / f"{name}.json")


if __name__ == "__main__":
    main()
