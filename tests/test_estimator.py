"""W_est: noisy object poses with the requested spread, exact joints, grasp state from contacts."""

from __future__ import annotations

import numpy as np

from arms_bt.physics.estimator import RESTING_LOOKS, Estimator
from arms_bt.physics.sim import Simulation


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


def test_contact_readings_are_read_again_after_each_physics_update(scene):
    """Simulation caches its contact pairs and Gr per physics update (step or forward): a state written by hand and
    recomputed through forward() is read afresh; the same state asked twice gives the same reading object."""
    sim = Simulation(scene, 0)
    assert sim.held() == () and sim.held() is sim.held()
    pairs, key = sim.contact_pairs()
    block = scene.objects["block"]
    sim.data.qpos[block.qpos_adr + 2] += 0.2  # lifted off the table: its contacts with the table are gone
    assert sim.contact_pairs()[1] == key  # not recomputed by MuJoCo yet, so not read again
    sim.forward()
    assert sim.contact_pairs()[1] != key and len(sim.contact_pairs()[0]) < len(pairs)
