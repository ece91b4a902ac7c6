"""Manipulation-set data: generated deterministically, up to date, and resolved into reachable members."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np

from arms_bt.executive.atomic import generate_manipulation_set
from arms_bt.manipulation.behaviours import implementation
from arms_bt.manipulation.sets import load_set
from arms_bt.physics.estimator import Estimator
from arms_bt.physics.sim import Simulation
from arms_bt.planning.budget import Budget

ROOT = Path(__file__).resolve().parents[1]


def test_shipped_sets_are_what_the_generator_makes():
    r = subprocess.run([sys.executable, str(ROOT / "tools" / "gen_manipulation_sets.py"), "--check"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def test_grasp_candidates_close_across_the_block():
    grasps = load_set("block", "power_grasp").candidates
    assert len({c.id for c in grasps}) == len(grasps) == 8
    for c in grasps:
        R = c.T[:3, :3]
        assert np.allclose(R.T @ R, np.eye(3), atol=1e-9)
        closing = R[:, 1]
        assert np.isclose(np.max(np.abs(closing)), 1.0)  # fingers close along a face normal of the box
    places = load_set("block", "place", "tray").candidates
    assert places[0].id.startswith("at_+0.000_+0.000")  # the tray's centre is preferred


def test_generated_members_reach_their_poses(scene, ctx):
    sim = Simulation(scene, seed=0)
    world = Estimator(sim, noise=0.0, seed=0).estimate()
    result = generate_manipulation_set(ctx, world, implementation("power_grasp"), ("block",), "right", Budget.for_timeout(2.0))
    assert result.members and sum(result.counts.values()) + len(result.members) == 8
    for m in result.members:
        for q, T in ((m.q_pre, m.poses.pre), (m.q_contact, m.poses.contact), (m.q_after, m.poses.after)):
            reached = ctx.ik["right"].fk(q, ctx.qpos(world))
            assert np.linalg.norm(reached[:3, 3] - T[:3, 3]) < 2e-3
    costs = [m.cost for m in result.members]
    assert costs == sorted(costs)  # grasps ranked by joint distance from where the arm is
