"""Master-slave planning with both hands on the bar: the hand-to-hand transform holds along planned paths (within
1 mm and 0.5 deg, at the path's states and halfway between them) and the paths are collision-free by MuJoCo."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from arms_bt.kinematics.ik import ArmIK
from arms_bt.planning.closed_chain import ClosedChainPlanner, chain_error
from arms_bt.planning.collision import ArmsCollisionChecker, Held
from arms_bt.planning.joint_planner import seed_planning
from arms_bt.planning.mujoco_reference import ArmsReference
from arms_bt.scene.model import SceneModel
from arms_bt.world.pose import inv

SCENE = Path(__file__).resolve().parents[1] / "models" / "scenes" / "carry_bar.xml"
DOWN_ACROSS = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # site z down, fingers across the bar


def bar_pose(x, y, z, yaw):
    c, s = np.cos(yaw), np.sin(yaw)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]], (x, y, z)
    return T


def grasp(T_bar, along):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = DOWN_ACROSS, [0.0, along, 0.01]
    return T_bar @ T


@pytest.fixture(scope="module")
def carry():
    scene = SceneModel(SCENE)
    iks = {a: ArmIK(scene, a) for a in scene.arms}
    rng = np.random.default_rng(0)
    T_bar = bar_pose(0.42, 0.0, 0.82, 0.0)  # lifted 10 cm from where it lies
    q_left = iks["left"].solve(grasp(T_bar, 0.17), scene.home, restarts=8, rng=rng).q
    q_right = iks["right"].solve(grasp(T_bar, -0.17), scene.home, restarts=8, rng=rng).q
    T_left, T_right = iks["left"].fk(q_left), iks["right"].fk(q_right)
    T_master_slave = inv(T_left) @ T_right  # the chain as the hands closed it
    held = {"left": Held("bar", inv(T_left) @ T_bar)}
    checker = ArmsCollisionChecker(scene, ("left", "right"), scene.model.qpos0.copy(), held, also_holding=("right",))
    planner = ClosedChainPlanner(scene, "left", "right", T_master_slave, checker)
    start = np.concatenate([q_left, planner.ik.solve(T_left @ T_master_slave, q_right)])
    return scene, iks, planner, start, held


def test_the_hand_to_hand_transform_holds_along_planned_paths_and_nothing_collides(carry):
    scene, iks, planner, start, held = carry
    reference = ArmsReference(scene, scene.model.qpos0.copy(), ("left", "right"), held)
    bar = scene.objects["bar"].geoms
    reference.skip |= {(min(g, b), max(g, b)) for g in scene.arms["right"].hand_geoms for b in bar}
    seed_planning(4)
    rng = np.random.default_rng(3)
    solved = 0
    for _ in range(5):
        T_goal = bar_pose(rng.uniform(0.45, 0.6), rng.uniform(-0.08, 0.08), rng.uniform(0.85, 0.98), rng.uniform(-0.3, 0.3))
        goal = iks["left"].solve(grasp(T_goal, 0.17), start[:7], restarts=4, rng=rng)
        assert goal.success
        r = planner.plan(start, goal.q, timeout=3.0)
        if not r.solved:
            continue
        solved += 1
        assert np.allclose(r.path[0], start) and np.allclose(r.path[-1][:7], goal.q)
        halfway = 0.5 * (r.path[:-1] + r.path[1:])
        for states in (r.path, halfway):
            position, angle = chain_error(scene, "left", "right", states, planner.T)
            assert position <= 1e-3 and np.degrees(angle) <= 0.5
            assert not [h for q in states for h in reference.penetrating(q)]
    assert solved >= 4


def test_a_master_goal_the_slave_cannot_follow_is_not_reached(carry):
    scene, iks, planner, start, _ = carry
    far = start[:7].copy()
    far[0] += 1.2  # the master's shoulder swung far round: the slave's hand cannot stay on the bar
    r = planner.plan(start, far, timeout=1.0, max_states=1500)
    assert not r.solved and r.reason.startswith("no path") and r.path.shape == (0, 14)
