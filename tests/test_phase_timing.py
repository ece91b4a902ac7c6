"""A behaviour's own motion is timed by toppra once, while W_model simulates it, and execution reuses that timing."""

from __future__ import annotations

import numpy as np
import pytest

from arms_bt.manipulation import phases
from arms_bt.manipulation.phases import BEHAVIOUR_SPEED, ArmMotion


class _ModelWorld:
    def __init__(self) -> None:
        self.arms: dict[str, np.ndarray] = {}

    def set_arm(self, arm: str, q: np.ndarray) -> None:
        self.arms[arm] = q


def _no_toppra(*args: object, **kwargs: object) -> None:
    raise AssertionError("toppra was called again")


def test_execution_reuses_the_timing_of_the_motion_that_verification_simulated(monkeypatch: pytest.MonkeyPatch) -> None:
    q0, q1 = np.linspace(-0.3, 0.3, 7), np.linspace(-0.3, 0.3, 7) + 0.2
    simulated = ArmMotion.between("left", q0, q1)
    world = _ModelWorld()
    simulated.simulate(world)  # type: ignore[arg-type]
    assert np.array_equal(world.arms["left"], q1)
    monkeypatch.setattr(phases, "time_path", _no_toppra)
    executed = ArmMotion.between("left", q0.copy(), q1.copy())  # the same member's motion, built again at execution
    traj = executed.trajectory
    assert traj is simulated.trajectory
    assert np.allclose(traj.q[0], q0) and np.allclose(traj.q[-1], q1)
    speed = np.max(np.abs(np.diff(traj.q, axis=0))) / traj.dt
    assert speed <= BEHAVIOUR_SPEED * 1.01  # timed at the behaviour's slow speed, not the planner's


def test_a_different_path_is_timed_afresh(monkeypatch: pytest.MonkeyPatch) -> None:
    q0 = np.zeros(7)
    ArmMotion.between("left", q0, q0 + 0.1).simulate(_ModelWorld())  # type: ignore[arg-type]
    monkeypatch.setattr(phases, "time_path", _no_toppra)
    with pytest.raises(AssertionError, match="toppra was called again"):
        _ = ArmMotion.between("left", q0, q0 + 0.1 + 1e-6).trajectory
