"""W_est: noisy object poses with the requested spread, exact joints, grasp state from contacts."""

from __future__ import annotations

import numpy as np

from arms_bt.execution.estimator import RESTING_LOOKS, Estimator
from arms_bt.execution.sim import Simulation


def test_noise_has_the_requested_spread(scene):
    """Noise is the sigma of one look; a block at rest is estimated from RESTING_LOOKS looks (sigma / 2)."""
    sim = Simulation(scene, seed=1)
    truth = sim.object_pose("block")[:3, 3]
    est = Estimator(sim, noise=0.003, seed=1)
    errors = np.array([est.estimate().objects["block"][:3, 3] - truth for _ in range(300)])
    assert np.allclose(errors.mean(axis=0), 0.0, atol=0.0008)
    assert np.allclose(errors.std(axis=0), 0.003 / np.sqrt(RESTING_LOOKS), rtol=0.2)
    w = est.estimate()
    assert np.allclose(w.arms["left"], sim.data.qpos[scene.arms["left"].qpos_adr])
    assert w.grasps == ()  # nothing is held after settling


def test_zero_noise_reads_the_simulation(scene):
    sim = Simulation(scene, seed=2)
    w = Estimator(sim, noise=0.0, seed=2).estimate()
    assert np.allclose(w.objects["block"], sim.object_pose("block"))
    r = scene.declaration.seed_ranges["block"]
    x, y = w.objects["block"][:2, 3]
    assert r.x[0] - 0.01 <= x <= r.x[1] + 0.01 and r.y[0] - 0.01 <= y <= r.y[1] + 0.01
