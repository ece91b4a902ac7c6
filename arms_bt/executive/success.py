"""The final check of a run, read from MuJoCo: every placed object rests on its surface, untouched."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from arms_bt.execution.sim import Simulation

AT_REST_SPEED = 0.01  # [m/s]
ABOVE_SURFACE = 0.06  # [m] an object's centre may be at most this high above the surface


@dataclass(frozen=True)
class PlacedCheck:
    object: str
    surface: str
    inside: bool
    at_rest: bool
    untouched: bool
    position: tuple[float, float, float]

    @property
    def ok(self) -> bool:
        return self.inside and self.at_rest and self.untouched


def surface_extent(sim: Simulation, surface: str) -> tuple[np.ndarray, np.ndarray]:
    """World AABB (lo, hi) of the surface object's geoms, shape (3,) each."""
    m, d = sim.model, sim.data
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for g in sim.scene.objects[surface].geoms:
        c = d.geom_xpos[g] + d.geom_xmat[g].reshape(3, 3) @ m.geom_aabb[g][:3]
        half = np.abs(d.geom_xmat[g].reshape(3, 3)) @ m.geom_aabb[g][3:]
        lo, hi = np.minimum(lo, c - half), np.maximum(hi, c + half)
    return lo, hi


def check_placed(sim: Simulation, obj: str, surface: str) -> PlacedCheck:
    mujoco.mj_forward(sim.model, sim.data)
    p = sim.object_pose(obj)[:3, 3]
    lo, hi = surface_extent(sim, surface)
    surface_z = (sim.object_pose(surface) @ sim.scene.surfaces[surface])[2, 3] if surface in sim.scene.surfaces else hi[2]
    inside = bool(np.all(p[:2] > lo[:2]) and np.all(p[:2] < hi[:2]) and surface_z < p[2] < surface_z + ABOVE_SURFACE)
    hands = frozenset().union(*(a.geoms for a in sim.scene.arms.values()))
    untouched = not sim.touching(sim.scene.objects[obj].geoms, hands)
    position = (float(p[0]), float(p[1]), float(p[2]))
    return PlacedCheck(obj, surface, inside, sim.object_speed(obj) < AT_REST_SPEED, untouched, position)
