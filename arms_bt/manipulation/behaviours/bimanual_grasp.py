"""bimanual_grasp(OBJECT): both hands grasp one object (master and slave).

Known to the language (checked); it has no motion yet: the closed chain of
two arms needs the two-arm planner.
"""

from __future__ import annotations

from arms_bt.manipulation.spec import BehaviourSpec

SPEC = BehaviourSpec("bimanual_grasp", 1, 1, None, "grasp", roles=("movable",),
                     doc="both hands grasp one object (master and slave); a following place puts it down with both")
