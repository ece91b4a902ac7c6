"""handover(OBJECT) arm GIVER with to=RECEIVER: pass the held object from one hand to the other.

Known to the language (checked); it has no motion yet: both arms must be
planned together, which is the two-arm planner's work.
"""

from __future__ import annotations

from arms_bt.manipulation.spec import BehaviourSpec, OptionSpec

SPEC = BehaviourSpec(
    "handover", 1, 1, None, "handover", roles=("movable",),
    options=(OptionSpec("to", "arm", "the receiving arm", required=True),),
    doc="pass the held object from one hand to the other; both arms move",
)
