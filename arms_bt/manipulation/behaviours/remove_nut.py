"""remove_nut(TOOL, NUT): bring the held tool onto the nut, press the trigger until the nut is off the bolt."""

from __future__ import annotations

from arms_bt.manipulation.spec import BehaviourSpec

SPEC = BehaviourSpec("remove_nut", 2, 2, None, "tool", roles=("tool", "nut"),
                     doc="bring the held tool (primary) onto the nut (secondary), press the trigger until the nut is off")
