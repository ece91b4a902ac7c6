"""carry_bar end to end: bimanual_grasp(bar) then a two-hand place(bar, stand), verified and run in MuJoCo physics.

Each run's closed-chain legs (the lift, the carry, the lowering) are recorded at every servo update: the hand-to-hand
transform along the planned legs stays within 1 mm / 0.5 deg, along the executed ones within 10 mm / 3 deg of the
one the hands had when the leg started, and both hands hold the bar (contacts) throughout. The failure side: a hand
opened mid-carry is a lost grasp of the place; the stand out of reach fails verification at the place, counted.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT

from arms_bt.dsl.checker import check_source
from arms_bt.errors import TaskFailed
from arms_bt.executive.worlds import PhysicalWorld
from arms_bt.manipulation.bimanual import TwoArmMove, TwoHandMember, chain_now
from arms_bt.physics.estimator import Estimator
from arms_bt.planning.closed_chain import chain_error
from arms_bt.reasons import Reason
from arms_bt.session import Request, Session

TASK = ROOT / "tasks" / "carry_bar.task"
SEEDS = (0, 7)
STAND = np.array([0.66, 0.0, 0.80])  # the stand's top face, middle (models/scenes/carry_bar.xml)


_last_session: Session | None = None


class _Leg:
    """One closed-chain leg as executed: the arms' joint values (14,) at its start and at every servo update, and
    which hands held what there."""

    def __init__(self, phase: TwoArmMove, start: np.ndarray) -> None:
        self.phase, self.start = phase, start
        self.rows: list[np.ndarray] = []
        self.held: list[set[tuple[str, str]]] = []
        self.grasps: tuple[str, ...] = ()  # the arms in a separate estimator's Gr at the leg's start


def _run(seed: int, **kwargs: object) -> tuple[Session, list[_Leg]]:
    legs: list[_Leg] = []
    recording: list[_Leg] = []
    execute, check = TwoArmMove.execute, PhysicalWorld.check

    def measured(world: PhysicalWorld, phase: TwoArmMove) -> np.ndarray:
        return np.concatenate([world.joint_values(phase.arm), world.joint_values(phase.other)])

    def execute_recorded(self: TwoArmMove, world: PhysicalWorld):  # type: ignore[no-untyped-def]
        if not self.rechain:
            yield from execute(self, world)
            return
        leg = _Leg(self, measured(world, self))
        # a second estimator (its own random draws: the run's are untouched) reads Gr from the contacts
        leg.grasps = tuple(g.arm for g in Estimator(world.sim, 0.003, 99).estimate().grasps if g.object == "bar")
        legs.append(leg)
        recording.append(leg)
        try:
            yield from execute(self, world)
        finally:
            recording.clear()

    def check_recorded(self: PhysicalWorld, q_cmd: np.ndarray | None = None) -> None:
        if recording:
            leg = recording[0]
            leg.rows.append(measured(self, leg.phase))
            leg.held.append(set(self.sim.held()))
        check(self, q_cmd)

    mp = pytest.MonkeyPatch()
    mp.setattr(TwoArmMove, "execute", execute_recorded)
    mp.setattr(PhysicalWorld, "check", check_recorded)
    try:
        session = Session(Request(TASK, None, seed=seed, noise=0.003, **kwargs), "run")  # type: ignore[arg-type]
        global _last_session
        _last_session = session
        try:
            session.run()
        finally:
            session.close()
    finally:
        mp.undo()
    return session, legs


@pytest.fixture(scope="module")
def rrd(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("carry_bar") / "run.rrd"


@pytest.fixture(scope="module")
def runs(rrd) -> dict[int, tuple[Session, list[_Leg]]]:
    return {seed: _run(seed, **({"rerun": rrd} if seed == SEEDS[-1] else {})) for seed in SEEDS}


@pytest.mark.parametrize("seed", SEEDS)
def test_both_hands_put_the_bar_on_the_stand(runs, seed):
    session, _ = runs[seed]
    r = session.report
    assert r.status == "success", r.failure
    assert [b["behaviour"] for b in r.behaviours] == ["bimanual_grasp", "place"]
    assert r.behaviours[0]["predicted"]["grasps"] == [["left", "bar"], ["right", "bar"]]  # Gr: both hands
    assert r.behaviours[1]["predicted"]["grasps"] == []
    for b in r.behaviours:  # the report lists the two-arm nodes with both arms, the master first
        assert b["arms"][0] == b["arm"] and sorted(b["arms"]) == ["left", "right"] and b["motion_waypoints"] > 10
    (check,) = r.final_check
    assert check["ok"] and check["surface"] == "stand"
    assert session.sim is not None
    T = session.sim.object_pose("bar")
    assert abs(T[0, 3] - STAND[0]) < 0.03 and abs(T[1, 3] - STAND[1]) < 0.03  # on the stand's middle
    assert abs(T[2, 3] - (STAND[2] + 0.02)) < 0.003  # lying on it (half its 4 cm height above the top)
    assert np.degrees(np.arccos(min(1.0, T[2, 2]))) < 2.0  # level
    for a in session.sim.scene.arms:
        assert not session.sim.holds(a, "bar")


@pytest.mark.parametrize("seed", SEEDS)
def test_the_hand_to_hand_transform_holds_along_planned_and_executed_closed_chain_legs(runs, seed):
    session, legs = runs[seed]
    assert session.executor is not None
    scene = session.sim.scene  # type: ignore[union-attr]
    planned = 0
    for step in session.executor.steps.values():
        member = step.member
        assert isinstance(member, TwoHandMember)
        chained = member.legs[1:2] if step.behaviour == "bimanual_grasp" else member.legs[:2]  # the lift; carry, lowering
        for rows in chained:
            T = chain_now(scene, member.arm, member.slave, rows[0, :7], rows[0, 7:])
            position, angle = chain_error(scene, member.arm, member.slave, rows, T)
            assert position <= 1e-3 and np.degrees(angle) <= 0.5, (step.node, position, np.degrees(angle))
            planned += 1
    assert planned == 3
    assert len(legs) == 3  # lift, carry, lowering
    for leg in legs:
        master, slave = leg.phase.arm, leg.phase.other
        T = chain_now(scene, master, slave, leg.start[:7], leg.start[7:])
        position, angle = chain_error(scene, master, slave, np.array(leg.rows), T)
        assert position <= 0.010 and np.degrees(angle) <= 3.0, (position, np.degrees(angle))
        assert len(leg.rows) > 50
        assert all({("left", "bar"), ("right", "bar")} <= held for held in leg.held)  # in both hands all along
    assert all(leg.grasps == ("left", "right") for leg in legs)  # the estimator's Gr: both hands on the bar


def test_a_hand_opened_mid_carry_is_a_lost_grasp_of_the_place():
    from arms_bt.physics.perturb import Perturbation

    opened = Perturbation.parse("open:right@before=place(bar, stand)/MOVE FOR BEHAVIOR+1.0")
    with pytest.raises(TaskFailed) as failed:
        _run(1, perturb=(opened,), recovery=False)
    assert "lost grasp" in str(failed.value)
    r = _last_session.report
    assert r.status == "failure"
    assert r.failure["node"] == "carry_bar/linked/place(bar, stand)"
    assert r.failure["reason"] == Reason.LOST_GRASP.value and "right hand" in r.failure["message"]
    assert r.perturbations and r.perturbations[0]["time"] <= r.events[-1]["time"]



def test_with_recovery_the_failure_says_what_sent_the_group_back_to_the_grasp():
    """Recovery on: the lost grasp re-enters the linked group at bimanual_grasp, whose set is empty with the bar
    now by the stand; the one line that ends the run names that node and what sent the group back there."""
    from arms_bt.physics.perturb import Perturbation

    opened = Perturbation.parse("open:right@before=place(bar, stand)/MOVE FOR BEHAVIOR+1.0")
    with pytest.raises(TaskFailed) as failed:
        _run(7, perturb=(opened,))
    r = _last_session.report
    assert [x["at"] for x in r.recoveries] == ["carry_bar/linked/bimanual_grasp(bar)"]
    assert r.failure["node"] == "carry_bar/linked/bimanual_grasp(bar)"
    assert str(failed.value).endswith(f"(re-entered there after: {r.recoveries[0]['why']})")
    assert "lost grasp of bar (out of the right hand)" in str(failed.value)

def test_verification_fails_at_the_place_when_the_stand_is_out_of_reach():
    from arms_bt.dsl.load import load_task
    from arms_bt.executive.tree import compile_task
    from arms_bt.executive.verify import Verifier
    from arms_bt.planning.context import PlanningContext
    from arms_bt.world.pose import translation

    session, _ = _run_verify_only(3)
    _, task, _ = load_task(TASK, None)
    world = Estimator(session.sim, 0.0, 3).estimate()  # type: ignore[arg-type]
    far = world.with_object("stand", translation(0.6, 0.0, 0.0) @ world.objects["stand"])
    plan = Verifier(PlanningContext(session.sim.scene, 3)).verify(compile_task(task), far)  # type: ignore[union-attr]
    assert plan.failure is not None and plan.failure.node == "carry_bar/linked/place(bar, stand)"
    assert plan.failure.reason is Reason.EMPTY_SET and plan.failure.tried > 0
    assert all(r.reason is Reason.NO_IK for r in plan.failure.counts)


def _run_verify_only(seed: int) -> tuple[Session, None]:
    session = Session(Request(TASK, None, seed=seed, noise=0.003), "verify")
    session.verify()
    return session, None


def test_verifying_twice_gives_the_same_choices_and_predictions():
    reports = []
    for _ in range(2):
        session = Session(Request(TASK, None, seed=5, noise=0.003), "verify")
        session.verify()
        reports.append([(b["node"], b["arm"], b["candidate"], b["predicted"]) for b in session.report.behaviours])
    assert reports[0] == reports[1]


def test_the_checker_accepts_carry_bar_and_rejects_bimanual_grasp_in_a_one_arm_scene(tmp_path):
    assert check_source(TASK.read_text(), TASK).ok
    scene = tmp_path / "one_arm.xml"
    scene.write_text('<mujoco model="one_arm"><custom><text name="arms_bt:arms" data="left"/>'
                     '<text name="arms_bt:objects" data="table bar"/><text name="arms_bt:movable" data="bar"/>'
                     '<numeric name="arms_bt:seed_range:bar" data="0.4 0.44 -0.02 0.02 0 0"/></custom></mujoco>\n')
    task = tmp_path / "t.task"
    source = 'scene "one_arm.xml"\ntask t {\n    beh bimanual_grasp(bar)\n}\n'
    task.write_text(source)
    result = check_source(source, task)
    assert not result.ok
    (d,) = result.diagnostics
    assert d.code == "E019" and (d.span.line, d.span.column) == (3, 9) and "2 hands" in d.message


def test_the_recording_draws_both_arms_along_each_two_hand_motion(runs, rrd):
    import shutil
    import subprocess
    import sys

    rerun = shutil.which("rerun") or str(Path(sys.executable).parent / "rerun")
    printed = subprocess.run([rerun, "rrd", "print", str(rrd)], capture_output=True, text=True)
    assert printed.returncode == 0, printed.stderr
    for node in ("bimanual_grasp\\(bar\\)", "place\\(bar\\,\\ stand\\)"):
        for arm in ("left", "right"):
            assert f"/plan/carry_bar/linked/{node}/motion/{arm}" in printed.stdout, (node, arm)


@pytest.mark.slow
def test_where_the_straight_closed_chain_breaks_ompl_plans_the_lift_and_the_carry(monkeypatch):
    """With the straight master motions refused, the lift and the carry come from the OMPL closed-chain planner,
    and still keep the chain (the lowering, short and straight, is kept straight)."""
    from arms_bt.manipulation import bimanual

    straight = bimanual.straight_chain
    refused: list[int] = []

    def refuse_long(planner, q_start, q_goal, max_states=10_000):  # type: ignore[no-untyped-def]
        if float(np.max(np.abs(np.asarray(q_goal) - np.asarray(q_start)[:7]))) > 0.2:
            refused.append(1)
            return None
        return straight(planner, q_start, q_goal, max_states)

    monkeypatch.setattr(bimanual, "straight_chain", refuse_long)
    session = Session(Request(TASK, None, seed=2, noise=0.003), "verify")
    _, plan = session.verify()
    assert session.report.status == "success" and refused
    scene = session.ctx.scene  # type: ignore[union-attr]
    steps = list(plan.steps.values())
    assert [s.behaviour for s in steps] == ["bimanual_grasp", "place"]
    for step, rows in ((steps[0], steps[0].member.legs[1]), (steps[1], steps[1].member.legs[0])):
        m = step.member
        T = chain_now(scene, m.arm, m.slave, rows[0, :7], rows[0, 7:])
        position, angle = chain_error(scene, m.arm, m.slave, rows, T)  # the lift, the carry: OMPL's
        assert position <= 1e-3 and np.degrees(angle) <= 0.5


def test_a_two_arm_leg_beyond_the_joint_range_is_refused_before_anything_moves(runs):
    from arms_bt.physics.monitor import MotionStopped
    from arms_bt.physics.sim import Simulation

    scene = runs[SEEDS[0]][0].sim.scene  # type: ignore[union-attr]
    sim = Simulation(scene, 0)
    ctrl = np.concatenate([scene.arms["left"].ctrl_adr, scene.arms["right"].ctrl_adr])
    q, t0 = sim.data.ctrl[ctrl].copy(), sim.time
    beyond = q.copy()
    beyond[7 + 3] = scene.arms["right"].upper[3] + 0.3  # the right arm's elbow past its range

    class World:  # what the phase reads of a PhysicalWorld
        pass

    world = World()
    world.sim = sim  # type: ignore[attr-defined]
    with pytest.raises(MotionStopped) as stopped:
        list(TwoArmMove("left", "right", np.array([q, beyond])).execute(world))  # type: ignore[arg-type]
    assert stopped.value.rejection.reason is Reason.UNSAFE and not stopped.value.moving
    assert stopped.value.rejection.detail.startswith("right arm: joint 4")
    assert np.array_equal(sim.data.ctrl[ctrl], q) and sim.time == t0  # no sample sent, no step taken
