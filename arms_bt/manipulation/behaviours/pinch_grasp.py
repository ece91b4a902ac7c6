"""pinch_grasp(OBJECT): fingertip grasp of a small object, then lift."""

from __future__ import annotations

from arms_bt.manipulation.grasping import GraspBehaviour
from arms_bt.manipulation.spec import BehaviourSpec

SPEC = BehaviourSpec("pinch_grasp", 1, 1, None, roles=("movable",), doc="fingertip grasp of a small object")


class PinchGrasp(GraspBehaviour):
    spec = SPEC


BEHAVIOUR = PinchGrasp
