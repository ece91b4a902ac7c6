"""tool_use_grasp(TOOL): grasp the tool's handle with the trigger under the trigger finger, its working end free."""

from __future__ import annotations

from arms_bt.manipulation.grasping import GraspBehaviour
from arms_bt.manipulation.spec import BehaviourSpec

SPEC = BehaviourSpec("tool_use_grasp", 1, 1, None, roles=("tool",),
                     doc="grasp that leaves the tool's trigger under a finger and its working end free")


class ToolUseGrasp(GraspBehaviour):
    spec = SPEC


BEHAVIOUR = ToolUseGrasp
