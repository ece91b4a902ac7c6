"""The impact_nut scene's physics: trigger, socket, thread, release and catch, seeded resting poses.

No behaviour is used: forces are applied to joints (``qfrc_applied``), a stand-in
"test hand" holds the driver by a spring on its free body where a real hand is
not the point, and the real right hand is driven joint by joint from mink IK
where it is (grasp, lift, trigger finger).
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest
from conftest import ROOT

from arms_bt.errors import InputError
from arms_bt.kinematics.ik import ArmIK
from arms_bt.physics.sim import Simulation
from arms_bt.planning.collision import ArmCollisionChecker
from arms_bt.scene.declaration import PoseClass, load_declaration
from arms_bt.scene.model import SceneModel
from arms_bt.world.pose import angle_between

SCENE = ROOT / "models" / "scenes" / "impact_nut.xml"
PITCH = 0.002  # [m per turn]
THREAD_LENGTH = 0.018  # [m]
TRIGGER_ON = 0.006  # [m]
UPRIGHT_SEED = 3  # the driver stands upright and the right hand reaches its handle


@pytest.fixture(scope="module")
def scene():
    return SceneModel(SCENE)


def _jq(sim: Simulation, joint: str) -> float:
    return float(sim.data.qpos[sim.model.jnt_qposadr[sim.model.joint(joint).id]])


def _jv(sim: Simulation, joint: str) -> float:
    return float(sim.data.qvel[sim.model.jnt_dofadr[sim.model.joint(joint).id]])


def _dof(sim: Simulation, joint: str) -> int:
    return int(sim.model.jnt_dofadr[sim.model.joint(joint).id])


def _site(sim: Simulation, name: str) -> np.ndarray:
    s = sim.model.site(name).id
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = sim.data.site_xmat[s].reshape(3, 3), sim.data.site_xpos[s]
    return T


def _touching(sim: Simulation, body_a: str, geoms_b: frozenset[int]) -> bool:
    a = frozenset(g for g in range(sim.model.ngeom) if sim.model.geom_bodyid[g] == sim.model.body(body_a).id)
    return bool(sim.touching(a, geoms_b))


# ---------------------------------------------------------------- trigger and socket, no hand


def test_a_force_on_the_trigger_spins_the_socket_with_no_hand_on_the_driver(scene):
    sim = Simulation(scene, 0)
    start = sim.object_pose("impact")[:3, 3].copy()
    sim.data.qfrc_applied[_dof(sim, "impact/trigger")] = 5.0  # [N] pushes the trigger into the handle
    sim.run(0.5)
    assert _jq(sim, "impact/trigger") >= TRIGGER_ON
    assert _jv(sim, "impact/socket") > 15.0  # [rad/s], set by the tool's mechanism alone
    assert np.linalg.norm(sim.object_pose("impact")[:3, 3] - start) < 0.002  # the driver stays where it lay
    sim.data.qfrc_applied[:] = 0.0
    sim.run(0.5)
    assert abs(_jv(sim, "impact/socket")) < 0.01


def test_a_trigger_pressed_short_of_its_travel_leaves_the_socket_still(scene):
    sim = Simulation(scene, 0)
    sim.data.qfrc_applied[_dof(sim, "impact/trigger")] = 3.0  # [N] below the 3.5 N the spring needs at 6 mm
    sim.run(0.5)
    assert 0.002 < _jq(sim, "impact/trigger") < TRIGGER_ON
    assert abs(_jv(sim, "impact/socket")) < 0.01
    assert sim.data.ctrl[sim.model.actuator("impact/socket_motor").id] == 0.0


# ---------------------------------------------------------------- the thread


def test_torque_on_the_nut_makes_it_rise_by_the_thread_pitch(scene):
    sim = Simulation(scene, 0)
    turn0, rise0 = _jq(sim, "nut/turn"), _jq(sim, "nut/rise")
    z0 = _site(sim, "nut")[:3, 3]
    sim.data.qfrc_applied[_dof(sim, "nut/turn")] = 0.2  # [Nm] above its 0.08 Nm friction
    sim.run(0.5)
    turn, rise = _jq(sim, "nut/turn") - turn0, _jq(sim, "nut/rise") - rise0
    assert turn > 2.0
    assert rise / turn * 2 * np.pi == pytest.approx(PITCH, rel=0.03)
    moved = _site(sim, "nut")[:3, 3] - z0
    axis = _site(sim, "bolt_tip")[:3, 2]
    assert moved @ axis == pytest.approx(rise, abs=3e-4)  # it rises along the bolt, out of the fixture


def test_the_nut_does_not_turn_without_torque(scene):
    sim = Simulation(scene, 0)
    turn0 = _jq(sim, "nut/turn")
    sim.run(1.0)
    assert abs(_jq(sim, "nut/turn") - turn0) < 1e-5
    sim.data.qfrc_applied[_dof(sim, "nut/turn")] = 0.05  # [Nm] less than its friction
    sim.run(1.0)
    assert abs(_jq(sim, "nut/turn") - turn0) < 2e-3


def _at_rest_off_the_bolt(sim: Simulation) -> None:
    """The freed nut lies at rest on the table past the catch's chute, far from the bolt."""
    scene = sim.scene
    nut = scene.objects["nut"]
    assert sim.touching(nut.geoms, scene.objects["table"].geoms)
    assert not sim.touching(nut.geoms, scene.objects["bolt"].geoms)
    bolt = sim.model.geom("bolt").id
    clearance = min(mujoco.mj_geomDistance(sim.model, sim.data, g, bolt, 0.5, None) for g in nut.geoms)
    assert clearance > 0.1  # [m]
    assert np.linalg.norm(sim.data.cvel[nut.body_id]) < 1e-3
    x, y, _ = sim.object_pose("nut")[:3, 3]
    assert 0.55 < x < 0.64 and -0.2 < y < -0.08


def test_torque_turns_the_nut_off_the_thread_and_it_comes_to_rest_down_the_catch(scene):
    sim = Simulation(scene, 0)
    thread = sim.mechanisms.threads["nut"]
    sim.data.qfrc_applied[_dof(sim, "nut/turn")] = 0.3
    for _ in range(60):
        sim.run(0.1)
        if thread.released:
            break
    assert thread.released and thread.rise(sim.data) == pytest.approx(THREAD_LENGTH, abs=1e-3)
    assert not sim.data.eq_active[sim.model.equality("nut/hold").id]
    sim.data.qfrc_applied[:] = 0.0
    sim.run(2.0)
    _at_rest_off_the_bolt(sim)


# ---------------------------------------------------------------- socket on the nut, held by a test hand


class _TestHand:
    """Holds the driver's free body at a pose by a stiff spring and damper (a stand-in for an arm)."""

    def __init__(self, sim: Simulation) -> None:
        self.sim = sim
        self.body = sim.model.body("impact").id
        j = sim.model.joint("impact")
        self.qadr, self.vadr = int(j.qposadr[0]), int(j.dofadr[0])
        self.mass = float(sim.model.body_subtreemass[self.body])

    def place(self, T: np.ndarray) -> None:
        d = self.sim.data
        d.qpos[self.qadr : self.qadr + 3] = T[:3, 3]
        q = np.empty(4)
        mujoco.mju_mat2Quat(q, T[:3, :3].flatten())
        d.qpos[self.qadr + 3 : self.qadr + 7] = q
        d.qvel[self.vadr : self.vadr + 6] = 0.0
        self.sim.forward()

    def hold(self, T: np.ndarray, seconds: float) -> None:
        d = self.sim.data
        for _ in range(int(round(seconds / self.sim.model.opt.timestep))):
            R = d.xmat[self.body].reshape(3, 3)
            v, w = d.qvel[self.vadr : self.vadr + 3], d.qvel[self.vadr + 3 : self.vadr + 6]
            f = 2000.0 * (T[:3, 3] - d.xpos[self.body]) - 80.0 * v + [0.0, 0.0, 9.81 * self.mass]
            q, q_target, err = np.empty(4), np.empty(4), np.empty(3)
            mujoco.mju_mat2Quat(q, R.flatten())
            mujoco.mju_mat2Quat(q_target, T[:3, :3].flatten())
            mujoco.mju_subQuat(err, q_target, q)  # body-frame rotation from now to the target
            d.xfrc_applied[self.body, :3] = f
            d.xfrc_applied[self.body, 3:] = R @ (20.0 * err - 0.5 * w)
            self.sim.step()


def _in_driver(scene: SceneModel, site: str) -> np.ndarray:
    """T_driver_site with every joint of the driver at rest (float out, trigger released)."""
    m = scene.model
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    b, s = m.body("impact").id, m.site(site).id
    T_b, T_s = np.eye(4), np.eye(4)
    T_b[:3, :3], T_b[:3, 3] = d.xmat[b].reshape(3, 3), d.xpos[b]
    T_s[:3, :3], T_s[:3, 3] = d.site_xmat[s].reshape(3, 3), d.site_xpos[s]
    return np.linalg.inv(T_b) @ T_s


def _driver_on_nut(sim: Simulation, press: float, tilt: float = 0.0) -> np.ndarray:
    """Driver pose whose socket seat is ``press`` [m] into the nut's face, handle down, tilted about y."""
    nut = _site(sim, "nut")
    flip = np.diag([1.0, -1.0, -1.0, 1.0])  # socket z against the nut's z
    roll = np.diag([-1.0, -1.0, 1.0, 1.0])  # handle down
    T_world_socket = nut @ flip @ roll
    T_world_socket[:3, 3] += press * T_world_socket[:3, 2]
    c, s = np.cos(tilt), np.sin(tilt)
    tilt_T = np.eye(4)
    tilt_T[:3, :3] = [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    return T_world_socket @ tilt_T @ np.linalg.inv(_in_driver(sim.scene, "impact/socket"))


def test_the_engaged_socket_takes_the_nut_off_and_it_comes_to_rest_down_the_catch(scene):
    sim = Simulation(scene, 0)
    hand = _TestHand(sim)
    drive, thread = sim.mechanisms.drives["impact"], sim.mechanisms.threads["nut"]
    hand.place(_driver_on_nut(sim, -0.02))
    hand.hold(_driver_on_nut(sim, -0.02), 0.2)
    assert not drive.engaged
    T_press = _driver_on_nut(sim, 0.004)
    hand.hold(T_press, 0.5)
    angle, lateral, press = drive.alignment(sim.data)
    assert drive.engaged and angle < 0.02 and lateral < 0.001 and press > 0.002
    assert abs(_jv(sim, "nut/turn")) < 1e-3  # seated, but no trigger: nothing turns
    sim.data.qfrc_applied[_dof(sim, "impact/trigger")] = 5.0
    for _ in range(60):
        hand.hold(T_press, 0.1)  # the hand holds still: the socket's float takes the rise
        if thread.released:
            break
    assert thread.released and not drive.engaged
    assert 2.5 < sim.time - 1.1 < 5.5  # 9 turns at about 2.5 rev/s, after the 1.1 s before the trigger
    sim.data.qfrc_applied[:] = 0.0
    T_back = T_press.copy()
    T_back[:3, 3] -= 0.04 * T_press[:3, 0]  # retract along the barrel axis
    hand.hold(T_back, 2.0)
    _at_rest_off_the_bolt(sim)


def test_a_socket_tilted_off_the_bolt_axis_does_not_engage(scene):
    sim = Simulation(scene, 0)
    hand = _TestHand(sim)
    drive = sim.mechanisms.drives["impact"]
    T = _driver_on_nut(sim, 0.004, tilt=np.radians(10))
    hand.place(_driver_on_nut(sim, -0.02, tilt=np.radians(10)))
    hand.hold(T, 0.5)
    turn0 = _jq(sim, "nut/turn")
    sim.data.qfrc_applied[_dof(sim, "impact/trigger")] = 5.0
    hand.hold(T, 0.5)
    assert _jv(sim, "impact/socket") > 15.0
    assert not drive.engaged
    assert abs(_jq(sim, "nut/turn") - turn0) < 0.01


def test_the_right_arm_reaches_the_socket_onto_the_nut(scene):
    sim = Simulation(scene, 0)
    T_site = _driver_on_nut(sim, 0.0) @ _in_driver(scene, "impact/handle")
    result = ArmIK(scene, "right").solve(T_site, scene.home, restarts=8, rng=np.random.default_rng(0))
    assert result.success


# ---------------------------------------------------------------- the real hand


def _move(sim: Simulation, arm: str, q_to: np.ndarray, seconds: float) -> None:
    """Ramp the arm's position servos to q_to, smoothly (a cosine profile: no velocity steps)."""
    ctrl = sim.scene.arms[arm].ctrl_adr
    q_from = sim.data.ctrl[ctrl].copy()
    n = max(1, int(seconds / 0.02))
    for i in range(1, n + 1):
        s = 0.5 - 0.5 * np.cos(np.pi * i / n)
        sim.data.ctrl[ctrl] = q_from + (q_to - q_from) * s
        sim.run(0.02)


def grasp_and_lift(scene: SceneModel, seed: int) -> tuple[Simulation, np.ndarray]:
    """The right hand grasps the upright driver's handle (trigger under the trigger finger) and lifts it."""
    sim = Simulation(scene, seed)
    assert sim.pose_classes["impact"] == "upright"
    arm, ik = scene.arms["right"], ArmIK(scene, "right")
    d = sim.data
    T_grasp = _site(sim, "impact/handle")
    checker = ArmCollisionChecker(scene, "right", d.qpos.copy(), ignore_objects=frozenset({"impact"}))

    def pre(back: float) -> np.ndarray:
        T = T_grasp.copy()
        T[:3, 3] -= back * T_grasp[:3, 2]
        return T

    q_pre = None
    rng = np.random.default_rng(0)
    for k in range(40):  # IK from home lands the elbow in the torso for some seeds: start elsewhere too
        start = scene.home if k == 0 else rng.uniform(arm.lower, arm.upper)
        r = ik.solve(T_grasp, start, qpos=d.qpos)
        if not (r.success and checker.valid(r.q)):
            continue
        r_pre = ik.solve(pre(0.08), r.q, qpos=d.qpos)
        if r_pre.success and checker.valid(r_pre.q):
            q_pre = r_pre.q
            break
    assert q_pre is not None
    d.qpos[arm.qpos_adr] = q_pre  # start from the pre-grasp (the planner's job is not under test)
    d.ctrl[arm.ctrl_adr] = q_pre
    sim.forward()
    sim.run(0.3)

    q = q_pre
    for s in np.linspace(0.0, 1.0, 9)[1:]:
        q = ik.solve(pre(0.08 * (1 - s)), q, qpos=d.qpos).q
        _move(sim, "right", q, 0.15)
    sim.run(0.3)
    d.ctrl[arm.grip_ctrl] = 0.0
    sim.run(0.6)
    T_lift = sim.site_pose("right")
    for s in np.linspace(0.0, 1.0, 9)[1:]:
        T = T_lift.copy()
        T[2, 3] += 0.12 * s
        q = ik.solve(T, q, qpos=d.qpos).q
        _move(sim, "right", q, 0.15)
    sim.run(0.5)
    return sim, q


@pytest.fixture(scope="module")
def held(scene):
    return grasp_and_lift(scene, UPRIGHT_SEED)[0]


def _hand_to_driver(sim: Simulation) -> np.ndarray:
    return np.linalg.inv(sim.site_pose("right")) @ sim.object_pose("impact")


def test_the_hand_lifts_the_driver_by_friction_and_its_trigger_finger_runs_the_socket(held, scene):
    sim = held
    arm = scene.arms["right"]
    impact = scene.objects["impact"]
    assert sim.touching(arm.pad_geoms, impact.geoms) == arm.pad_geoms
    assert sim.object_pose("impact")[2, 3] > 0.8709 + 0.1
    T0 = _hand_to_driver(sim)
    # 5 mm short of the trigger: the pad's face is 54 mm - q short of the grasp site, the trigger's 28 mm
    sim.data.ctrl[arm.trigger_ctrl] = 0.021
    sim.run(0.6)
    assert not sim.touching(frozenset({arm.trigger_pad}), impact.geoms)
    trigger_face = (np.linalg.inv(sim.site_pose("right")) @ _site(sim, "impact/trigger"))[2, 3]
    pad_face = float(sim.data.qpos[arm.trigger_qpos_adr]) - 0.054
    assert trigger_face - pad_face == pytest.approx(0.005, abs=0.0015)
    turn0 = _jq(sim, "nut/turn")
    assert abs(_jv(sim, "impact/socket")) < 0.01
    # pressed: the trigger finger pushes the trigger past its travel and the socket spins in the hand
    sim.data.ctrl[arm.trigger_ctrl] = 0.040
    sim.run(1.0)
    assert _jq(sim, "impact/trigger") >= TRIGGER_ON
    assert _jv(sim, "impact/socket") > 15.0
    assert abs(_jq(sim, "nut/turn") - turn0) < 1e-4  # the nut is not touched
    T1 = _hand_to_driver(sim)
    assert np.linalg.norm(T1[:3, 3] - T0[:3, 3]) < 0.004
    assert angle_between(T0, T1) < np.radians(2.0)
    sim.data.ctrl[arm.trigger_ctrl] = 0.0
    sim.run(0.5)
    assert abs(_jv(sim, "impact/socket")) < 0.05


# ---------------------------------------------------------------- seeded resting poses


def test_every_seeded_pose_class_puts_the_driver_at_rest_in_its_class(scene):
    classes = {c.name: c for c in scene.declaration.pose_classes["impact"]}
    seen: dict[str, int] = {}
    for seed in range(30):
        sim = Simulation(scene, seed)
        name = sim.pose_classes["impact"]
        if name in seen:
            continue
        seen[name] = seed
        sim.run(0.5)
        cls = classes[name]
        R = sim.object_pose("impact")[:3, :3]
        R_cls = np.empty(9)
        mujoco.mju_quat2Mat(R_cls, np.array(cls.quat))
        up_in_body, up_in_class = R.T[:, 2], R_cls.reshape(3, 3).T[:, 2]  # independent of the seeded yaw
        assert np.degrees(np.arccos(np.clip(up_in_body @ up_in_class, -1, 1))) < 1.5, name
        assert sim.object_pose("impact")[2, 3] == pytest.approx(cls.z, abs=0.002), name
        assert sim.object_speed("impact") < 1e-3, name
        assert _jq(sim, "impact/trigger") < 0.001, name  # nothing presses the trigger where it lies
    assert set(seen) == set(classes)


# ---------------------------------------------------------------- declaration


def test_the_scene_declares_roles_and_pose_classes():
    decl = load_declaration(SCENE)
    assert decl.roles["impact"] == {"tool", "movable"}
    assert decl.roles["nut"] == {"nut", "movable"}
    assert decl.roles["fixture"] == {"fixture"} and decl.roles["table"] == {"surface"}
    assert [c.name for c in decl.pose_classes["impact"]] == ["upright", "left_side", "right_side", "trigger_down"]
    upright = decl.pose_classes["impact"][0]
    assert isinstance(upright, PoseClass) and upright.weight == 2.0 and upright.z == pytest.approx(0.8709)
    tabletop = load_declaration(ROOT / "models" / "scenes" / "tabletop.xml")
    assert tabletop.roles == {"table": {"surface"}, "tray": {"surface"}, "block": {"movable"}}
    assert tabletop.pose_classes == {}


def _scene_file(tmp_path: Path, extra: str) -> Path:
    p = tmp_path / "s.xml"
    p.write_text(
        '<mujoco><custom><text name="arms_bt:arms" data="left"/>'
        '<text name="arms_bt:objects" data="table impact"/><text name="arms_bt:movable" data="impact"/>'
        f"{extra}</custom></mujoco>"
    )
    return p


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ('<text name="arms_bt:role:impact" data="hammer"/>', "arms_bt:role:impact has unknown role 'hammer'"),
        ('<text name="arms_bt:role:chair" data="surface"/>', "arms_bt:role:chair names no declared object"),
        ('<text name="arms_bt:pose_classes:impact" data="upright"/>', "class 'upright' of impact needs"),
        ('<text name="arms_bt:pose_classes:table" data="upright"/>', "arms_bt:pose_classes:table names no movable"),
        ('<text name="arms_bt:pose_classes:impact" data="up"/><numeric name="arms_bt:pose_class:impact:up" data="1 0 0 0.8"/>',
         "arms_bt:pose_class:impact:up must hold five numbers"),
        ('<text name="arms_bt:pose_classes:impact" data="up"/><numeric name="arms_bt:pose_class:impact:up" data="2 0 0 0 0.8"/>',
         "quaternion of norm 2.0000"),
        ('<numeric name="arms_bt:pose_class:impact:side" data="1 0 0 0 0.8"/>', "is not listed in arms_bt:pose_classes:impact"),
    ],
)
def test_a_malformed_declaration_is_a_located_input_error(tmp_path, extra, message):
    path = _scene_file(tmp_path, extra)
    with pytest.raises(InputError) as err:
        load_declaration(path)
    assert message in str(err.value) and str(path) in str(err.value)


# ---------------------------------------------------------------- the nut as an object


def test_the_nut_moves_on_its_carriers_free_joint_and_a_pose_written_there_places_it(scene):
    nut = scene.objects["nut"]
    m = scene.model
    assert nut.qpos_adr == m.jnt_qposadr[m.joint("nut/carrier").id]
    d = mujoco.MjData(m)
    d.qpos[nut.qpos_adr : nut.qpos_adr + 7] = [0.6, 0.36, 0.72, 0.0, 1.0, 0.0, 0.0]  # as planning writes a pose
    mujoco.mj_kinematics(m, d)
    assert np.allclose(d.xpos[nut.body_id], [0.6, 0.36, 0.72])
    assert np.allclose(d.xquat[nut.body_id], [0.0, 1.0, 0.0, 0.0])


def test_the_estimate_knows_the_nut_exactly_on_its_thread_and_with_noise_once_off(scene):
    from arms_bt.physics.estimator import Estimator

    sim = Simulation(scene, 0)
    estimator = Estimator(sim, 0.003, 0)
    assert np.allclose(estimator.estimate().objects["nut"], sim.object_pose("nut"))
    sim.data.qfrc_applied[_dof(sim, "nut/turn")] = 0.3
    while not sim.mechanisms.threads["nut"].released:
        sim.run(0.1)
    assert not np.allclose(estimator.estimate().objects["nut"], sim.object_pose("nut"), atol=1e-4)


def test_the_left_hand_pinches_the_freed_nut_and_lifts_it(scene):
    """The other hand picks the nut where it came to rest, with a pinch from models/manipulation/nut."""
    import json

    sim = Simulation(scene, 0)
    sim.data.qfrc_applied[_dof(sim, "nut/turn")] = 0.3
    while not sim.mechanisms.threads["nut"].released:
        sim.run(0.1)
    sim.data.qfrc_applied[:] = 0.0
    sim.run(2.0)
    pinch = json.loads((ROOT / "models" / "manipulation" / "nut" / "pinch_grasp.json").read_text())
    arm, ik, d = scene.arms["left"], ArmIK(scene, "left"), sim.data
    T_nut = sim.object_pose("nut")
    checker = ArmCollisionChecker(scene, "left", d.qpos.copy(), ignore_objects=frozenset({"nut"}))
    rng = np.random.default_rng(0)
    chosen = None
    for candidate in sorted(pinch["candidates"], key=lambda c: c["rank"]):
        T_grasp = T_nut @ np.array(candidate["T"])
        if T_grasp[:3, 2] @ [0.0, 0.0, -1.0] < 0.95:  # from above only
            continue
        for k in range(8):
            r = ik.solve(T_grasp, scene.home if k == 0 else rng.uniform(arm.lower, arm.upper), qpos=d.qpos)
            if r.success and checker.valid(r.q):
                chosen = (T_grasp, r.q, candidate["grip"])
                break
        if chosen:
            break
    assert chosen is not None
    T_grasp, q, grip = chosen

    def above(h: float) -> np.ndarray:
        T = T_grasp.copy()
        T[2, 3] += h
        return T

    q = ik.solve(above(0.1), q, qpos=d.qpos).q
    d.qpos[arm.qpos_adr] = q  # start above the nut (the planner's part is not under test)
    d.ctrl[arm.ctrl_adr] = q
    sim.forward()
    for h in np.linspace(0.1, 0.0, 6)[1:]:
        q = ik.solve(above(float(h)), q, qpos=d.qpos).q
        _move(sim, "left", q, 0.2)
    sim.run(0.3)
    d.ctrl[arm.grip_ctrl] = grip
    sim.run(0.6)
    z0 = sim.object_pose("nut")[2, 3]
    for h in np.linspace(0.0, 0.1, 6)[1:]:
        q = ik.solve(above(float(h)), q, qpos=d.qpos).q
        _move(sim, "left", q, 0.2)
    sim.run(0.5)
    nut = scene.objects["nut"]
    assert sim.touching(arm.pad_geoms, nut.geoms) == arm.pad_geoms
    assert sim.object_pose("nut")[2, 3] - z0 > 0.09
