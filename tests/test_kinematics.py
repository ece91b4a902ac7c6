"""IK: hand poses made by FK of random joint values are reached within tolerance."""

from __future__ import annotations

import numpy as np

from arms_bt.kinematics.ik import ORIENTATION_TOL, POSITION_TOL, ArmIK
from arms_bt.world.pose import angle_between


def test_ik_reaches_poses_made_by_fk(scene):
    ik = ArmIK(scene, "left")
    arm = scene.arms["left"]
    rng = np.random.default_rng(3)
    solved = 0
    for _ in range(25):
        target = ik.fk(rng.uniform(arm.lower, arm.upper))
        r = ik.solve(target, scene.home, restarts=5, rng=rng)
        if r.success:
            solved += 1
            reached = ik.fk(r.q)
            assert np.linalg.norm(reached[:3, 3] - target[:3, 3]) < POSITION_TOL
            assert angle_between(reached, target) < ORIENTATION_TOL
            assert np.all(r.q >= arm.lower - 1e-6) and np.all(r.q <= arm.upper + 1e-6)
    assert solved >= 24


def test_ik_reports_an_unreachable_pose(scene):
    ik = ArmIK(scene, "right")
    far = np.eye(4)
    far[:3, 3] = (2.5, 0.0, 1.0)
    r = ik.solve(far, scene.home, restarts=2)
    assert not r.success
    assert r.position_error > 0.5


def test_ik_ignores_frozen_joints_just_past_their_range(scene):
    """Fingers opened onto their stop read 0.050002 m from physics (MuJoCo's limits are soft): the other arm's IK still solves."""
    ik = ArmIK(scene, "right")
    target = ik.fk(scene.home + 0.2)
    qpos = scene.model.qpos0.copy()
    left, right = scene.arms["left"], scene.arms["right"]
    qpos[left.finger_qpos_adr] = 0.050002  # past the upper limit 0.05
    qpos[right.finger_qpos_adr] = -2e-6  # past the lower limit 0
    r = ik.solve(target, scene.home, qpos)
    assert r.success
    assert np.linalg.norm(ik.fk(r.q, qpos)[:3, 3] - target[:3, 3]) < POSITION_TOL
