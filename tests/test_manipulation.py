"""Manipulation-set data: generated deterministically, up to date, and resolved into reachable members."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT

from arms_bt.executive.atomic import generate_manipulation_set
from arms_bt.manipulation.behaviours import implementation
from arms_bt.manipulation.call import Call
from arms_bt.manipulation.sets import load_set
from arms_bt.physics.estimator import Estimator
from arms_bt.physics.sim import Simulation
from arms_bt.planning.budget import Budget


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
    result = generate_manipulation_set(ctx, world, implementation("power_grasp"), Call(("block",), "right"), Budget.for_timeout(2.0))
    assert result.members and sum(result.counts.values()) + len(result.members) == 8
    for m in result.members:
        for q, T in ((m.q_pre, m.poses.pre), (m.q_contact, m.poses.contact), (m.q_after, m.poses.after)):
            reached = ctx.ik["right"].fk(q, ctx.qpos(world))
            assert np.linalg.norm(reached[:3, 3] - T[:3, 3]) < 2e-3
    costs = [m.cost for m in result.members]
    assert costs == sorted(costs)  # grasps ranked by joint distance from where the arm is


def test_caches_clear_makes_a_rewritten_set_file_read_again(tmp_path):
    from arms_bt import caches

    folder = tmp_path / "thing"
    folder.mkdir()
    entry = {"id": "a", "rank": 0, "T": np.eye(4).tolist(), "approach": 0.1, "lift": 0.1}
    (folder / "power_grasp.json").write_text(json.dumps({"candidates": [entry]}))
    assert [c.id for c in load_set("thing", "power_grasp", root=tmp_path).candidates] == ["a"]
    (folder / "power_grasp.json").write_text(json.dumps({"candidates": [{**entry, "id": "b"}]}))
    assert [c.id for c in load_set("thing", "power_grasp", root=tmp_path).candidates] == ["a"]  # kept for the process
    caches.clear()
    assert [c.id for c in load_set("thing", "power_grasp", root=tmp_path).candidates] == ["b"]


@pytest.mark.parametrize(("change", "message"), [
    (lambda c: c.pop("id"), "candidate '#0': 'id' is a required property"),
    (lambda c: c.update(approach=float("nan")), "candidate 'a': approach holds a number that is not finite"),
    (lambda c: c["T"][0].__setitem__(0, 2.0), "candidate 'a': T is not a rigid transform"),
    (lambda c: c.update(T=[[1, 0, 0]]), "candidate 'a': field T: [[1, 0, 0]] is too short"),
])
def test_a_damaged_set_file_is_an_input_error_naming_file_candidate_and_field(tmp_path, change, message):
    from arms_bt import caches
    from arms_bt.errors import InputError

    folder = tmp_path / "thing"
    folder.mkdir()
    entry = {"id": "a", "rank": 0, "T": np.eye(4).tolist(), "approach": 0.1, "lift": 0.1}
    change(entry)
    (folder / "power_grasp.json").write_text(json.dumps({"candidates": [entry]}))
    caches.clear()
    with pytest.raises(InputError) as raised:
        load_set("thing", "power_grasp", root=tmp_path)
    assert str(raised.value).startswith(f"{folder / 'power_grasp.json'}: {message}")
