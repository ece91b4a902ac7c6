"""How the arms' servos pace a motion in MuJoCo: ticks, control period, settling and deadlines.

Read by every motion that runs in physics: the executive's PhysicalWorld and the behaviours' own
two-arm phases (arms_bt/manipulation/bimanual.py).
"""

from __future__ import annotations

__all__ = ["CONTROL_PERIOD", "DEADLINE_FACTOR", "DEADLINE_SLACK", "HAND_RAMP", "HAND_STRIDE", "SETTLE_MAX", "SETTLE_TOL",
           "STEPS_PER_TICK"]

STEPS_PER_TICK = 50  # physics steps per tree tick while a motion runs (0.1 s)
CONTROL_PERIOD = 0.01  # [s] the arm servos take a new trajectory sample every 10 ms (100 Hz); physics steps at 2 ms
SETTLE_TOL = 0.01  # [rad] tracking error at which a motion counts as finished
SETTLE_MAX = 0.6  # [s]
DEADLINE_FACTOR, DEADLINE_SLACK = 1.1, 0.5  # a motion ends by 1.1 x its planned duration + 0.5 s (simulated time)
HAND_RAMP = 0.6  # share of a hand action's time over which its command is ramped
HAND_STRIDE = 10  # physics steps per update of a hand's ramped command
