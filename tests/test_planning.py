"""coal validity checks agree with MuJoCo's; RRTConnect paths are collision-free; toppra respects limits."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from arms_bt.planning.collision import ArmCollisionChecker
from arms_bt.planning.joint_planner import JointPlanner
from arms_bt.planning.timing import ACCELERATION_LIMIT, VELOCITY_LIMIT, time_path


def _home_qpos(scene):
    q = scene.model.qpos0.copy()
    for a in scene.arms.values():
        q[a.qpos_adr] = scene.home
    return q


def _mujoco_valid(scene, qpos, arm, q):
    m = scene.model
    d = mujoco.MjData(m)
    d.qpos[:] = qpos
    d.qpos[scene.arms[arm].qpos_adr] = q
    mujoco.mj_kinematics(m, d)
    mujoco.mj_collision(m, d)
    geoms = scene.arms[arm].geoms
    return not any((c.geom1 in geoms or c.geom2 in geoms) and c.dist < 0 for c in d.contact[: d.ncon])


def test_coal_checker_agrees_with_mujoco(scene):
    qpos = _home_qpos(scene)
    checker = ArmCollisionChecker(scene, "left", qpos, margin=0.0)
    arm = scene.arms["left"]
    rng = np.random.default_rng(0)
    samples = rng.uniform(arm.lower, arm.upper, (400, 7))
    ours = np.array([checker.valid(q) for q in samples])
    theirs = np.array([_mujoco_valid(scene, qpos, "left", q) for q in samples])
    assert 0.2 < ours.mean() < 0.95  # both kinds of answer occur
    assert (ours == theirs).mean() > 0.98


def test_home_is_free_and_arm_in_table_is_not(scene, ctx):
    qpos = _home_qpos(scene)
    checker = ArmCollisionChecker(scene, "right", qpos)
    assert checker.valid(scene.home)
    down = np.array([0.0, 1.9, 0.0, 0.3, 0.0, 0.0, 0.0])  # shoulder pitched down into the table
    assert not checker.valid(down)


def test_rrtconnect_path_is_valid_and_timed_within_limits(scene):
    qpos = _home_qpos(scene)
    arm = scene.arms["left"]
    checker = ArmCollisionChecker(scene, "left", qpos)
    rng = np.random.default_rng(5)
    goals = [q for q in rng.uniform(arm.lower, arm.upper, (60, 7)) if checker.valid(q)][:3]
    planner = JointPlanner(arm.lower, arm.upper)
    for goal in goals:
        r = planner.plan(checker.valid, scene.home, goal, timeout=5.0)
        assert r.solved, r.reason
        assert np.allclose(r.path[0], scene.home) and np.allclose(r.path[-1], goal)
        traj = time_path(r.path, 0.002)
        assert all(checker.valid(q) for q in traj.q[::5])
        v = np.diff(traj.q, axis=0) / traj.dt
        assert np.abs(v).max() < VELOCITY_LIMIT * 1.05
        a = np.diff(v, axis=0) / traj.dt
        assert np.percentile(np.abs(a), 99) < ACCELERATION_LIMIT * 1.5


def test_planner_reports_a_goal_in_collision(scene):
    qpos = _home_qpos(scene)
    arm = scene.arms["left"]
    checker = ArmCollisionChecker(scene, "left", qpos)
    r = JointPlanner(arm.lower, arm.upper).plan(checker.valid, scene.home, np.array([0.0, 1.9, 0.0, 0.3, 0.0, 0.0, 0.0]))
    assert not r.solved and r.reason == "goal in collision"


def test_toppra_times_paths_of_a_few_microradians_to_a_few_radians():
    """A re-grasp's pre-pose can lie 1.3 mrad from where the place retreated to (move_twice seed 21): still timed."""
    regrasp = np.array([[0.35057, 1.0426, -0.00369, 1.50923, 0.00572, 0.58954, 0.34395],
                        [0.35057, 1.04302, -0.00369, 1.50792, 0.00572, 0.59065, 0.34395]])
    rng = np.random.default_rng(2)
    paths = [regrasp] + [np.cumsum(rng.normal(0.0, size, (3, 7)), axis=0) for size in (1e-6, 1e-5, 1e-4, 1e-3, 0.1, 1.0)]
    durations = []
    for path in paths:
        traj = time_path(path, 0.002)
        assert np.allclose(traj.q[0], path[0]) and np.allclose(traj.q[-1], path[-1])
        v = np.diff(traj.q, axis=0) / traj.dt
        assert np.abs(v).max() < VELOCITY_LIMIT * 1.05
        durations.append(traj.dt * (len(traj.q) - 1))
    assert durations[1:] == sorted(durations[1:])  # longer paths take longer


def test_a_damaged_compiled_kernel_is_built_again_not_loaded(tmp_path, monkeypatch, capsys):
    """A kernel truncated to 1 kB in the cache would crash the process when loaded (SIGBUS): it is found by its seal
    and built again, saying so in one line. (The build itself is stood in for by a copy of this process's own.)"""
    import shutil

    from arms_bt import settings
    from arms_bt.planning import compiled

    good = compiled._path(settings.cache_dir() / compiled._tag())
    compiled.kernel()  # this process's kernel, built and sealed if it was not
    assert compiled._intact(good)
    folder = tmp_path / compiled._tag()
    folder.mkdir()
    damaged = compiled._path(folder)
    damaged.write_bytes(good.read_bytes()[:1024])
    shutil.copy(compiled._seal(good), compiled._seal(damaged))
    rebuilt: list[Path] = []

    def build(target_folder: Path) -> Path:
        rebuilt.append(target_folder)
        shutil.copy(good, compiled._path(target_folder))
        shutil.copy(compiled._seal(good), compiled._seal(compiled._path(target_folder)))
        return compiled._path(target_folder)

    monkeypatch.setattr(compiled, "build", build)
    monkeypatch.setenv("ARMS_BT_CACHE", str(tmp_path))
    compiled.kernel.cache_clear()
    try:
        module = compiled.kernel()
    finally:
        compiled.kernel.cache_clear()
    assert rebuilt == [folder] and compiled._intact(damaged)
    assert all(callable(getattr(module, name)) for name in compiled.SIGNATURES)
    (line,) = [ln for ln in capsys.readouterr().err.splitlines() if "damaged" in ln]
    assert str(folder) in line and "building them again" in line
