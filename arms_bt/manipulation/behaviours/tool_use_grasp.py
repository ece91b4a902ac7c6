"""tool_use_grasp(TOOL): grasp the tool's handle with the trigger under the trigger finger, its working end free.

Its set (``generate``): the handle (``TOOL/handle``) from its back, the grasp site on the handle's centre
line at the trigger's height (the site ``TOOL/trigger``), so that the trigger lies under the trigger finger;
the hand upright or turned over. ``trigger_finger`` gives the finger's travel [m] at which its pad touches
the trigger, presses it to the motor's switch point, and presses it fully (with 2 mm to spare for the finger
servo's force), and 5 mm short of it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from arms_bt.manipulation.grasping import GraspBehaviour
from arms_bt.manipulation.spec import BehaviourSpec

if TYPE_CHECKING:
    from arms_bt.manipulation.set_geometry import SetSource

SPEC = BehaviourSpec("tool_use_grasp", 1, 1, None, roles=("tool",),
                     doc="grasp that leaves the tool's trigger under a finger and its working end free")

PAD_FACE_RETRACTED = 0.054  # [m] the trigger finger's pad face, retracted, is this far short of the site (wam_arm.xml)


class ToolUseGrasp(GraspBehaviour):
    spec = SPEC


def generate(source: SetSource, obj: str) -> dict[str, Any] | None:
    """The tool-use grasps of ``obj`` (T_object_site), or None where it has no handle with a trigger."""
    import numpy as np

    from arms_bt.manipulation import set_geometry as g

    if not (source.has(f"{obj}/handle") and source.has(f"{obj}/trigger", "site")):
        return None
    m = source.model
    T_handle = source.in_body(obj, f"{obj}/handle")
    T_trigger = source.in_body(obj, f"{obj}/trigger", kind="site")  # on the trigger's back face, z into the handle
    approach = T_trigger[:3, 2]
    closing = np.array([0.0, 1.0, 0.0])
    centre = T_handle[:3, 3].copy()
    centre[2] = T_trigger[2, 3]
    tool_use: list[dict[str, Any]] = []
    for name, flip in (("handle_back", 1.0), ("handle_back_turned", -1.0)):
        tool_use.append({"id": name, "rank": len(tool_use), "T": g.transform(g.site_frame(approach, flip * closing), centre),
                         "approach": 0.08, "lift": g.LIFT})
    trigger_gap = float((centre - T_trigger[:3, 3]) @ approach)  # trigger face short of the site
    touch = PAD_FACE_RETRACTED - trigger_gap
    jt = m.joint(f"{obj}/trigger")
    travel, on = float(jt.range[1]), float(m.numeric(f"arms_bt:trigger:{obj}").data[0])
    spring_full = float(jt.stiffness[0] * (travel - m.qpos_spring[jt.qposadr[0]]))  # [N] the spring at full travel
    finger_kp = float(m.actuator("left/trigger").gainprm[0])  # the finger servo lags by force / kp
    return {
        **g.header(obj, SPEC.name, __name__),
        "trigger_finger": {"clear_5mm": round(touch - 0.005, 6), "touch": round(touch, 6), "on": round(touch + on, 6),
                           "press": round(touch + travel + spring_full / finger_kp + 0.002, 6)},
        "candidates": tool_use,
    }


BEHAVIOUR = ToolUseGrasp
