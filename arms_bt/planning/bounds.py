"""Conservative sphere bounds of collision primitives and the robot's "never in collision" pairs.

Every primitive is covered by spheres given in the geom's own frame. Each
sphere has two radii: the outer radius makes the union of spheres contain
the primitive (so spheres that keep ``margin`` from an obstacle prove that
the primitive does), and the inner radius is the largest sphere about the
same centre that lies inside the primitive (so an inner sphere within
``margin`` of an obstacle proves that the primitive is). Whatever neither
proves is left to coal's exact narrow phase.

The robot's spheres and its never-in-collision pairs are generated offline
by ``tools/gen_collision_bounds.py`` into ``models/robot/collision_bounds.json``
(keyed by geom name, so no list of the hand's geoms is written here); the
spheres of anything else (a held object) are fitted by the same function.
"""

from __future__ import annotations

import json
import math
from functools import cache
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray

from arms_bt import caches
from arms_bt.resources import models_dir

BOUNDS_FILE = "collision_bounds.json"
CAPSULE_SPACING = 1.0  # sphere spacing along a capsule or cylinder, in radii: outer radius sqrt(1 + 1/4) r
BOX_CELL = 2.0  # a box is cut into cells of at most this many times its smallest half-size


def fit_spheres(geom_type: int, size: NDArray[np.float64]) -> NDArray[np.float64]:
    """Spheres (k, 5): centre (3) in the geom frame, outer radius, inner radius."""
    G = mujoco.mjtGeom
    s = [float(x) for x in size]
    if geom_type == G.mjGEOM_SPHERE:
        return np.array([[0.0, 0.0, 0.0, s[0], s[0]]])
    if geom_type in (G.mjGEOM_CAPSULE, G.mjGEOM_CYLINDER):
        r, h = s[0], s[1]
        n = max(2, math.ceil(2 * h / (CAPSULE_SPACING * r)) + 1)
        zs = np.linspace(-h, h, n)
        half_gap = h / (n - 1)
        r_out = math.sqrt(r * r + half_gap * half_gap)
        rows = []
        for z in zs:
            r_in = r if geom_type == G.mjGEOM_CAPSULE else min(r, h - abs(float(z)))
            rows.append([0.0, 0.0, float(z), r_out, max(r_in, 0.0)])
        return np.array(rows)
    if geom_type == G.mjGEOM_BOX:
        half = np.array(s[:3])
        cell = BOX_CELL * float(half.min())
        counts = [max(1, math.ceil(2 * h / cell - 1e-9)) for h in half]
        steps = 2 * half / np.array(counts)
        r_out = 0.5 * float(np.linalg.norm(steps))
        rows = []
        for i in range(counts[0]):
            for j in range(counts[1]):
                for k in range(counts[2]):
                    c = -half + steps * (np.array([i, j, k]) + 0.5)
                    r_in = float(np.min(half - np.abs(c)))
                    rows.append([*(float(x) for x in c), r_out, r_in])
        return np.array(rows)
    raise ValueError(f"no sphere bounds for geom type {geom_type}")


def bounds_path() -> Path:
    return models_dir() / "robot" / BOUNDS_FILE


@cache
def load_bounds() -> tuple[dict[str, NDArray[np.float64]], frozenset[frozenset[str]]]:
    """The robot's spheres by geom name and its never-in-collision pairs (names), from the generated file."""
    path = bounds_path()
    if not path.exists():
        return {}, frozenset()
    data = json.loads(path.read_text())
    spheres = {name: np.array(rows, dtype=float) for name, rows in data["spheres"].items()}
    never = frozenset(frozenset(p) for p in data["never_in_collision"])
    return spheres, never


caches.register(load_bounds.cache_clear)


def sphere_sizes_match(spheres: NDArray[np.float64], geom_type: int, size: NDArray[np.float64]) -> bool:
    """Whether stored spheres are those of this primitive (the file may be older than the model)."""
    fitted = fit_spheres(geom_type, size)
    return fitted.shape == spheres.shape and bool(np.allclose(fitted, spheres, atol=1e-9))
