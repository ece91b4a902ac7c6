"""The carry_bar scene: the bar is too long and heavy for one hand (held at one end and lifted, it turns out of the
grip in physics)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from arms_bt.execution.sim import Simulation
from arms_bt.kinematics.ik import ArmIK
from arms_bt.scene.model import GRIP_CLOSED, GRIP_OPEN, SceneModel
from arms_bt.world.pose import translation

SCENE = Path(__file__).resolve().parents[1] / "models" / "scenes" / "carry_bar.xml"
END = 0.2  # [m] the grasp's distance from the bar's middle, along it


@pytest.fixture(scope="module")
def carry_bar():
    return SceneModel(SCENE)


def _bar_end_grasp(T_world_bar: np.ndarray, along: float) -> np.ndarray:
    """A top grasp across the bar ``along`` metres from its middle: site z down, fingers closing across it."""
    R = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # x_site = y_bar, y_site = x_bar, z_site = -z_bar
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, [0.0, along, 0.01]
    return T_world_bar @ T


def _drive(sim: Simulation, ctrl: np.ndarray, q_from: np.ndarray, q_to: np.ndarray, seconds: float) -> None:
    steps = int(seconds / sim.model.opt.timestep)
    for k in range(0, steps, 10):
        sim.data.ctrl[ctrl] = q_from + (q_to - q_from) * min(1.0, (k + 10) / steps)
        sim.step(10)


def test_a_one_hand_grasp_at_the_end_of_the_bar_turns_out_of_the_hand(carry_bar):
    sim = Simulation(carry_bar, 0)
    arm, ik = carry_bar.arms["left"], ArmIK(carry_bar, "left")
    T_bar = sim.object_pose("bar")
    contact = _bar_end_grasp(T_bar, END)
    q_contact = ik.solve(contact, carry_bar.home, restarts=8, rng=np.random.default_rng(0))
    q_pre = ik.solve(translation(0.0, 0.0, 0.1) @ contact, q_contact.q)
    q_lift = ik.solve(translation(0.0, 0.0, 0.2) @ contact, q_contact.q)
    assert q_contact.success and q_pre.success and q_lift.success
    sim.data.qpos[arm.qpos_adr] = sim.data.ctrl[arm.ctrl_adr] = q_pre.q  # the test's start: the open hand above the end
    sim.data.ctrl[arm.grip_ctrl] = GRIP_OPEN
    sim.forward()
    _drive(sim, arm.ctrl_adr, q_pre.q, q_contact.q, 1.0)
    _drive(sim, np.array([arm.grip_ctrl]), np.array([GRIP_OPEN]), np.array([GRIP_CLOSED]), 0.5)
    sim.run(0.3)
    assert sim.holds("left", "bar")  # the fingers did close on it
    _drive(sim, arm.ctrl_adr, q_contact.q, q_lift.q, 1.5)
    sim.run(1.0)
    T = sim.object_pose("bar")
    tilt = np.degrees(np.arcsin(abs(T[2, 1])))  # the bar's long axis against the horizontal
    far_end = (T @ np.array([0.0, -0.25, 0.0, 1.0]))[2]
    assert tilt > 15.0 or not sim.holds("left", "bar"), f"tilt {tilt:.1f} deg"
    assert far_end < T_bar[2, 3] + 0.1  # the far end is not carried up with the hand
