"""What an arm collides with at given joint values, named for a report ("table", "the left arm").

The planners' checkers answer yes or no as fast as they can; when a candidate
is rejected, this asks MuJoCo's own collision detection which contact made it
so, once per rejection. The held object moves with the hand.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from arms_bt.scene.model import SceneModel
from arms_bt.world.pose import Mat4, make, quat

__all__ = ["collision_partner"]


def collision_partner(
    scene: SceneModel, arm: str, qpos: NDArray[np.float64], q: NDArray[np.float64],
    held: tuple[str, Mat4] | None = None, margin: float = 0.0, ignore: frozenset[str] = frozenset(),
) -> str:
    """The name of what ``arm`` (and what it holds) touches within ``margin`` at q, or "" if nothing does."""
    m = scene.model
    d = mujoco.MjData(m)
    d.qpos[:] = qpos
    info = scene.arms[arm]
    d.qpos[info.qpos_adr] = q
    if held is not None:
        obj, T_site_object = held
        adr = scene.objects[obj].qpos_adr
        if adr is not None:
            mujoco.mj_kinematics(m, d)
            site = make(d.site_xpos[info.site_id], d.site_xmat[info.site_id]) @ T_site_object
            d.qpos[adr : adr + 3], d.qpos[adr + 3 : adr + 7] = site[:3, 3], quat(site)
    saved = m.geom_margin.copy()
    m.geom_margin[:] = margin
    try:
        mujoco.mj_forward(m, d)
    finally:
        m.geom_margin[:] = saved
    movers = set(info.geoms) | (set(scene.objects[held[0]].geoms) if held else set())
    ignored = set().union(*(scene.objects[n].geoms for n in ignore)) if ignore else set()
    best, best_dist = "", np.inf
    for i in range(d.ncon):
        c = d.contact[i]
        g1, g2 = int(c.geom1), int(c.geom2)
        for mine, other in ((g1, g2), (g2, g1)):
            if mine in movers and other not in movers and other not in ignored and c.dist < best_dist:
                best, best_dist = _owner(scene, other), c.dist
        if g1 in info.geoms and g2 in info.geoms and c.dist < best_dist:
            best, best_dist = f"the {arm} arm itself", c.dist
    return best


def _owner(scene: SceneModel, geom: int) -> str:
    for name, obj in scene.objects.items():
        if geom in obj.geoms:
            return name
    for name, a in scene.arms.items():
        if geom in a.geoms:
            return f"the {name} arm"
    return mujoco.mj_id2name(scene.model, mujoco.mjtObj.mjOBJ_GEOM, geom) or f"geom {geom}"

