"""ArmIK's step is mink's own: the QP that mink.solve_ik builds and solves, to the last bit (DAQP called directly)."""

from __future__ import annotations

import mink
import numpy as np

from arms_bt.kinematics.ik import DAMPING, ArmIK


def test_each_step_equals_mink_solve_ik_with_its_configuration_limit(scene) -> None:
    ik = ArmIK(scene, "left")
    arm = scene.arms["left"]
    reference_limits = [mink.ConfigurationLimit(ik._model)]
    rng = np.random.default_rng(5)
    for i in range(40):
        ik._task.set_target(mink.SE3.from_matrix(ik.fk(rng.uniform(arm.lower, arm.upper))))
        q = rng.uniform(arm.lower, arm.upper)
        if i % 2:  # a joint at its limit: the constraint is active
            k = int(rng.integers(7))
            q[k] = (arm.lower if i % 4 == 1 else arm.upper)[k]
        ik._config.update(q)
        ours = ik._step(ik._config)
        theirs = mink.solve_ik(ik._config, [ik._task], dt=1.0, solver="daqp", damping=DAMPING, limits=reference_limits)
        assert ours is not None
        assert np.array_equal(ours, theirs)


def test_the_limits_constraint_equals_minks(scene) -> None:
    ik = ArmIK(scene, "right")
    arm = scene.arms["right"]
    reference = mink.ConfigurationLimit(ik._model)
    rng = np.random.default_rng(6)
    for _ in range(20):
        ik._config.update(rng.uniform(arm.lower, arm.upper))
        ours, theirs = ik._limits[0].compute_qp_inequalities(ik._config, 1.0), reference.compute_qp_inequalities(ik._config, 1.0)
        assert np.array_equal(ours.G, theirs.G) and np.array_equal(ours.h, theirs.h)
