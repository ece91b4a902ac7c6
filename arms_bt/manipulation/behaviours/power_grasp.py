"""power_grasp(OBJECT): whole-hand grasp of the primary object, then lift."""

from __future__ import annotations

from arms_bt.manipulation.grasping import GraspBehaviour
from arms_bt.manipulation.spec import BehaviourSpec

SPEC = BehaviourSpec("power_grasp", 1, 1, None, roles=("movable",),
                     doc="whole-hand grasp of the primary object, then lift")


class PowerGrasp(GraspBehaviour):
    spec = SPEC


BEHAVIOUR = PowerGrasp
