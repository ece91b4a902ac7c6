"""Safety before anything moves: bad trajectories at MOVE ARM USING PLAN never reach an actuator."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from arms_bt.executive.atomic import move_arm_using_plan, run_to_end
from arms_bt.executive.worlds import PhysicalWorld
from arms_bt.planning.timing import Trajectory, time_path
from arms_bt.reasons import Reason
from arms_bt.session import Request, Session
from arms_bt.world.pose import translation

TASK = Path(__file__).resolve().parents[1] / "tasks" / "pick_place.task"
TABLE_TOP = 0.70  # [m]


@pytest.fixture(scope="module")
def verified():
    session = Session(Request(TASK, None, seed=0, noise=0.0), "run")
    _, plan = session.verify()
    step = plan.steps["pick_place/linked/power_grasp(block)"]
    return session, step


def _bad(session, step, kind):
    q, dt = step.path.q.copy(), step.path.dt
    info = session.sim.scene.arms[step.arm]
    if kind == "nan":
        q[len(q) // 2, 2] = np.nan
        return Trajectory(dt, q)
    if kind == "reversed times":
        return Trajectory(-dt, q)
    if kind == "position over the limit":
        q[len(q) // 2 :, 0] = info.upper[0] + 0.2
        return Trajectory(dt, q)
    if kind == "velocity over the limit":
        return Trajectory(dt / 4, q)
    if kind == "far start":
        return Trajectory(dt, q + 0.05)
    if kind == "through the table":
        ctx = session.ctx
        w = session.estimator.estimate()
        T = ctx.site_pose(w, step.arm, step.member.q_contact)
        under = ctx.ik[step.arm].solve(translation(0, 0, -(T[2, 3] - TABLE_TOP) - 0.05) @ T, step.member.q_contact, ctx.qpos(w))
        assert under.success
        return time_path(np.array([q[0], step.member.q_contact, under.q]), dt)
    raise AssertionError(kind)


@pytest.mark.parametrize("kind, words", [
    ("nan", "not finite"), ("reversed times", "times do not increase"), ("position over the limit", "outside"),
    ("velocity over the limit", "rad/s exceeds"), ("far start", "from the measured joint state"),
    ("through the table", "in collision with the estimated world"),
])
def test_a_bad_trajectory_is_refused_whole_and_no_sample_reaches_an_actuator(verified, kind, words):
    session, step = verified
    sim = session.sim
    world = PhysicalWorld(sim, session.estimator, session.ctx)
    world.estimate()
    adr = sim.scene.arms[step.arm].ctrl_adr
    before, steps = sim.data.ctrl[adr].copy(), sim.steps
    sent: list[np.ndarray] = []
    sim.observers.append(lambda d: sent.append(d.ctrl[adr].copy()))
    try:
        traj = _bad(session, step, kind)
        outcome = run_to_end(move_arm_using_plan(world, step.arm, traj))
    finally:
        sim.observers.pop()
    assert not outcome.ok and outcome.rejection.reason is Reason.UNSAFE and words in outcome.message, outcome.message
    assert sim.steps == steps and not sent and np.array_equal(sim.data.ctrl[adr], before)


def test_the_verified_trajectory_passes_the_same_check_and_moves_the_arm(verified):
    session, step = verified
    sim = session.sim
    world = PhysicalWorld(sim, session.estimator, session.ctx)
    world.estimate()
    q_start = world.joint_values(step.arm)
    outcome = run_to_end(move_arm_using_plan(world, step.arm, step.path))
    assert outcome.ok, outcome.message
    assert np.max(np.abs(world.joint_values(step.arm) - step.path.q[-1])) < 0.02
    assert np.max(np.abs(world.joint_values(step.arm) - q_start)) > 0.1


def test_a_mujoco_warning_mid_motion_latches_a_stop_with_the_arm_held(verified):
    import mujoco

    session, step = verified
    sim = session.sim
    world = PhysicalWorld(sim, session.estimator, session.ctx)
    world.estimate()
    start = sim.steps

    def instability(data):
        if sim.steps - start >= 50:  # 0.1 s into the motion MuJoCo reports huge accelerations
            data.warning[int(mujoco.mjtWarning.mjWARN_BADQACC)].number += 1

    sim.observers.append(instability)
    try:
        q0 = world.joint_values(step.arm)
        outcome = run_to_end(move_arm_using_plan(world, step.arm, time_path(np.vstack([q0, step.path.q[-1]]), step.path.dt)))
    finally:
        sim.observers.pop()
    assert not outcome.ok and outcome.rejection.reason is Reason.UNSTABLE and "BADQACC" in outcome.message
    adr = sim.scene.arms[step.arm]
    assert np.allclose(sim.data.ctrl[adr.ctrl_adr], sim.data.qpos[adr.qpos_adr])  # held where it stopped
    assert sim.steps - start < 60  # stopped at the next servo update
    again = world.monitor.check()  # latched: every later check says so too
    assert again is not None and again.reason is Reason.UNSTABLE


def test_the_monitor_names_an_unplanned_contact_and_allows_a_behaviours_own(verified):
    from arms_bt.physics.monitor import Monitor
    from arms_bt.physics.watch import Watch

    session, step = verified
    sim = session.sim
    info = sim.scene.arms[step.arm]
    saved = sim.data.qpos.copy()
    try:
        sim.data.qpos[info.qpos_adr] = _bad(session, step, "through the table").q[-1]  # through the block, into the table
        sim.forward()
        monitor = Monitor(sim)
        monitor.begin(step.arm, Watch(contact_free=True))  # a transit may touch nothing
        hit = monitor.check()
        assert hit is not None and hit.reason is Reason.UNPLANNED_CONTACT and hit.detail.startswith("right/"), hit
        monitor.begin(step.arm, Watch(touches=frozenset({"block"})))  # a grasp may touch its block, and fixtures
        assert monitor.check() is None
        monitor.begin(step.arm, Watch(touches=frozenset()))  # but not a movable object it does not name
        hit = monitor.check()
        assert hit is not None and "block" in hit.detail, hit
    finally:
        sim.data.qpos[:] = saved
        sim.forward()

