"""remove_nut(TOOL, NUT): bring the held tool onto the nut, press the trigger until the nut is off the bolt.

A candidate is T_nut_socketsite: where the tool's working end (site
``TOOL/socket``, z out of the tool) seats on the nut's outer face (the site
``NUT``, z out along the bolt), in the nut's frame; the contact pose presses
PRESS past the face so that the socket's spring float is compressed. The
candidates differ by the tool's roll about the bolt axis. The hand's poses follow from the grasp offset in Gr.

The expected motion: approach along the bolt axis to the seat; then, with the
trigger finger pressing the trigger, follow the nut as it rises (the socket
turns it through the tool's own mechanism, which alone runs the socket motor)
until the nut leaves the thread; release the trigger; retreat along the axis.
On W_model the end-condition is the linkage list without (NUT, its bolt) and
the nut where the scene's site ``NUT_rest`` says it comes to rest; in physics it is read from
MuJoCo: the nut's thread released, the nut clear of the bolt's tip by
CLEAR_OF_TIP, and no nut-bolt contact.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from arms_bt.manipulation.behaviour import Behaviour, Member, Outcome, Poses, held_by
from arms_bt.manipulation.call import Call
from arms_bt.manipulation.parts import model, phases, pose, sets
from arms_bt.manipulation.spec import BehaviourSpec
from arms_bt.reasons import Reason, Rejection

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

    from arms_bt.manipulation.set_geometry import SetSource
    from arms_bt.manipulation.sets import Candidate
    from arms_bt.manipulation.world import PhysicalWorld, PredictedWorld
    from arms_bt.physics.sim import Simulation
    from arms_bt.scene.model import SceneModel
    from arms_bt.world.pose import Mat4
    from arms_bt.world.state import WorldState

SPEC = BehaviourSpec("remove_nut", 2, 2, None, roles=("tool", "nut"),
                     doc="bring the held tool (primary) onto the nut (secondary), press the trigger until the nut is off")

PRESS = 0.004  # [m] the seat is commanded this far past the nut's face: the float (12 mm) engages past 1 mm
FOLLOW_POINTS = 4  # poses along the bolt axis the follow passes (IK solved for each in verification)
RUN_OUT = PRESS + 0.006  # [m] the follow ends this far past the thread's length: the seat lets go of the freed nut
CORRECT_EVERY = 25  # slices of 10 steps (0.5 s) between corrections of the follow from W_est
CORRECT_GAIN = 0.5  # share of a correction applied (an exponential average of the estimates, not the last alone)
TRIGGER_DEADLINE = 8.0  # [s] of pressing before the behaviour gives up (9 turns take about 3.3 s)
CLEAR_OF_TIP = 0.005  # [m] a removed nut is at least this far past the bolt's tip, along its axis
OFF_NUT_TIME = 0.2  # [s] the float out this long, while the nut is on its thread, means the socket came off it


class RemoveNut(Behaviour):
    spec = SPEC
    lasting = True

    def precondition(self, world: WorldState, call: Call) -> Rejection | None:
        return held_by(world, call.arm, call.primary)

    def lasting_key(self, call: Call) -> str:
        return call.objects[1]

    def candidates(self, scene: SceneModel, world: WorldState, call: Call) -> tuple[Candidate, ...]:
        tool, nut = call.objects
        return sets.load_set(tool, self.name, nut, frame="T_nutsite_socketsite").candidates

    def poses(self, scene: SceneModel, world: WorldState, call: Call, c: Candidate) -> Poses:
        tool, nut = call.objects
        grasp = world.grasp_of(call.arm)
        assert grasp is not None and grasp.object == tool  # the precondition
        axis = (world.objects[nut] @ scene.T_object_site(nut, nut))[:3, 2]  # out along the bolt, where the nut goes
        T_site_socket = grasp.T_site_object @ scene.T_object_site(tool, f"{tool}/socket")
        contact = _along(world.objects[nut] @ c.T @ pose.inv(T_site_socket), axis, -PRESS)
        length = thread_length(scene, nut)
        along = [length * (k + 1) / FOLLOW_POINTS for k in range(FOLLOW_POINTS - 1)] + [length + RUN_OUT]
        return Poses(_along(contact, axis, c.approach), contact, _along(contact, axis, length + RUN_OUT + c.lift),
                     tuple(_along(contact, axis, d) for d in along))

    def motion(self, call: Call, member: Member) -> tuple[phases.Phase, ...]:
        (tool, nut), arm, touches = call.objects, member.arm, self.touches(call)
        return (
            SeatAndFollow(arm, tool, nut, member.candidate, (member.q_contact, *member.q_via)),
            phases.HandAction(arm, "trigger", model.TRIGGER_RETRACTED, 0.2, phases.Watch((tool,), touches=touches)),
            phases.ArmMotion.between(arm, member.q_via[-1], member.q_after, keeps=(tool,), touches=touches),
        )

    def effect(self, scene: SceneModel, world: WorldState, call: Call, member: Member) -> WorldState:
        nut = call.objects[1]
        w = world.without_link(nut)
        rest = scene.site_at_rest(f"{nut}_rest")  # where the scene says the freed nut comes to rest
        return w.with_object(nut, rest) if rest is not None else w

    def success(self, sim: Simulation, call: Call, member: Member, predicted: WorldState) -> Outcome:
        return nut_removed(sim, call.objects[1])


@dataclass(frozen=True)
class SeatAndFollow:
    """Seat the socket on the nut, press the trigger and follow the nut as it rises until its thread lets it go.

    At the pre-pose the seat and follow poses are solved again from W_est (the tool may have crept in
    the hand on the way; the planned joint values serve if IK fails), the arm moves onto the seat,
    and the trigger finger presses. The seat is then commanded along the bolt axis by the nut's rise
    plus the float's compression beyond PRESS (read from the tool's float, as a wrist force sensor
    would read the push), so that the socket keeps pressing the nut about as hard as it seated
    however the arm lags; the deadline is TRIGGER_DEADLINE. Every CORRECT_EVERY slices the seat and
    follow poses are solved again from W_est and the arm moves CORRECT_GAIN of the way to them.
    """

    arm: str
    tool: str
    nut: str
    candidate: Candidate
    planned: tuple[NDArray[np.float64], ...]  # the arm at the seat and at each follow pose along the bolt axis

    @property
    def watch(self) -> phases.Watch:
        """The driver must stay in the hand while it seats and turns the nut."""
        return phases.Watch((self.tool,), touches=frozenset((self.tool, self.nut)), slip=True)

    def simulate(self, world: PredictedWorld) -> None:
        world.set_arm(self.arm, self.planned[-1])

    def execute(self, world: PhysicalWorld) -> Iterator[None]:
        import numpy as np  # here, not at the top: `arms-bt check` imports this module and must not load NumPy

        sim = world.sim
        info, thread, drive = sim.scene.arms[self.arm], sim.mechanisms.threads[self.nut], sim.mechanisms.drives[self.tool]
        length = thread_length(sim.scene, self.nut)
        marks = np.array([length * k / FOLLOW_POINTS for k in range(FOLLOW_POINTS)] + [length + RUN_OUT])
        qs = self._targets(world, np.array(self.planned))
        yield from phases.ArmMotion.between(self.arm, world.joint_values(self.arm), qs[0]).execute(world)
        start = thread.rise(sim.data)
        sim.data.ctrl[info.hand_ctrl("trigger")] = model.TRIGGER_EXTENDED
        t_end, k = sim.time + TRIGGER_DEADLINE, 0
        socket = SocketWatch(world, self.arm, self.tool, self.nut)
        while sim.time < t_end and not thread.released:
            press = drive.alignment(sim.data)[2]  # the float's compression: the push on the nut, as a wrist sensor reads it
            back = thread.rise(sim.data) - start + max(0.0, press - PRESS)
            sim.data.ctrl[info.ctrl_adr] = [np.interp(back, marks, qs[:, j]) for j in range(qs.shape[1])]
            sim.step(10)
            world.check()  # the monitor: the driver still in the hand, MuJoCo stable
            k += 1
            if k % 5 == 0:
                world.estimator.observe()
                socket.check(press)
                yield
            if k % CORRECT_EVERY == 0:  # the seat and follow poses again from W_est, from the nut as it is now,
                # moved CORRECT_GAIN of the way there: each estimate of the tool in the hand is off by its noise (a few
                # mm at the socket at 10 mm of noise, more than the socket's lateral play); a running average is not
                qs, start = qs + CORRECT_GAIN * (self._targets(world, qs) - qs), thread.rise(sim.data)
        sim.data.ctrl[info.ctrl_adr] = qs[-1]
        yield

    def _targets(self, world: PhysicalWorld, fallback: NDArray[np.float64]) -> NDArray[np.float64]:
        """The arm at the seat and the follow poses, solved from W_est (``fallback`` where IK finds none)."""
        import numpy as np

        sim = world.sim
        w = world.estimate()
        # the candidate's roll is about the nut's frame as it lies on the bolt unturned: undo the turn it has made since
        thread = sim.mechanisms.threads[self.nut]
        turn = float(sim.data.qpos[thread.turn_qpos] - sim.model.qpos0[thread.turn_qpos])
        w = w.with_object(self.nut, w.objects[self.nut] @ pose.make(np.zeros(3), pose.rot_z(-turn)))
        poses = RemoveNut().poses(sim.scene, w, Call((self.tool, self.nut), self.arm), self.candidate)
        fresh = world.resolve(self.arm, [poses.contact, *poses.via], world.joint_values(self.arm))
        return np.array(fresh) if fresh is not None else fallback


class SocketWatch:
    """The socket staying on the nut while it turns it, read from W_est (the monitor's part that only this
    behaviour knows): the seat's distance from the nut's axis, the tool's pose being its hand's composed with
    W_est's in-hand offset (the nut on its bolt is a fixture, known exactly), and the float's compression.

    The socket is off when the seat lies more than the drive's ``stay`` lateral limit, plus six sigmas of the
    in-hand estimate, from the axis, or when the float, pressed in once, has been out (under the ``stay``
    press) for OFF_NUT_TIME: then MotionStopped(SOCKET_OFF) with the simulated time.
    """

    def __init__(self, world: PhysicalWorld, arm: str, tool: str, nut: str) -> None:
        import numpy as np

        self.world, self.arm, self.tool = world, arm, tool
        sim = world.sim
        drive, thread = sim.mechanisms.drives[tool], sim.mechanisms.threads[nut]
        _, self.lateral, self.press = drive.stay
        # the tool's and the bolt's geometry, as designed: the seat in the tool's frame, the axis in the nut's
        site = np.eye(4)
        site[:3, :3], site[:3, 3] = sim.data.site_xmat[drive.site].reshape(3, 3), sim.data.site_xpos[drive.site]
        self.T_tool_seat = pose.inv(sim.object_pose(tool)) @ site
        T_nut = sim.object_pose(nut)
        self.nut = nut
        j = thread.turn_joint
        self.axis = T_nut[:3, :3].T @ sim.data.xaxis[j]
        self.anchor = T_nut[:3, :3].T @ (sim.data.xanchor[j] - T_nut[:3, 3])
        self.pressed = False
        self.out_since: float | None = None

    def check(self, press: float) -> None:
        import numpy as np

        from arms_bt.physics.monitor import MotionStopped

        if not self.world.monitor.enabled:
            return  # --monitor off: a baseline that watches nothing
        sim = self.world.sim
        held = self.world.estimator.in_hand(self.arm, self.tool)
        if held is None:
            return  # not in the hand: the monitor's LOST_GRASP says so
        offset, sigma = held
        seat = sim.site_pose(self.arm) @ offset @ self.T_tool_seat
        T_nut = sim.object_pose(self.nut)  # on its bolt the nut is welded to the fixture: W_est has it exactly
        axis, anchor = T_nut[:3, :3] @ self.axis, T_nut[:3, :3] @ self.anchor + T_nut[:3, 3]
        r = seat[:3, 3] - anchor
        lateral = float(np.linalg.norm(r - (r @ axis) * axis))
        why = None
        if lateral > self.lateral + 6 * sigma:
            why = f"the seat {lateral * 1000:.0f} mm from the nut's axis"
        self.pressed |= press >= self.press
        if self.pressed and press < self.press:
            since = self.out_since = sim.time if self.out_since is None else self.out_since
            if sim.time - since >= OFF_NUT_TIME:
                why = f"the socket's float out for {sim.time - since:.2f} s"
        else:
            self.out_since = None
        if why is not None:
            raise MotionStopped(Rejection(Reason.SOCKET_OFF, why), sim.time)


def _along(T: Mat4, axis: NDArray[np.float64], d: float) -> Mat4:
    """T moved by d [m] along a world axis."""
    dx, dy, dz = (float(v) * d for v in axis)
    return pose.translation(dx, dy, dz) @ T


def thread_length(scene: SceneModel, nut: str) -> float:
    """[m] how far the nut rises along the bolt before it is off (the scene's ``arms_bt:thread_length:NUT``)."""
    return float(scene.numeric(f"arms_bt:thread_length:{nut}")[0])


def nut_half_thickness(scene: SceneModel, nut: str) -> float:
    """[m] from the nut's centre to its outer face (the site ``NUT``)."""
    return float(scene.T_object_site(nut, nut)[2, 3])


def nut_removed(sim: Simulation, nut: str) -> Outcome:
    """Whether ``nut`` is off its bolt, read from MuJoCo: thread released, clear of the tip, not touching the bolt."""
    thread = sim.mechanisms.threads[nut]
    bolt = sim.scene.declaration.threads.get(nut)
    p = sim.object_pose(nut)[:3, 3]
    details: dict[str, object] = {"position": [round(float(v), 4) for v in p], "rise": round(thread.rise(sim.data), 4)}
    if not thread.released:
        return Outcome.failed(Reason.NOT_REMOVED, f"{nut} is still on its thread (rise {thread.rise(sim.data) * 1000:.1f} mm)",
                              nut, **details)
    if bolt is not None:
        T_tip = sim.site_pose_named(f"{bolt}_tip")
        past = float((p - T_tip[:3, 3]) @ T_tip[:3, 2])
        details["past_tip"] = round(past, 4)
        if past < CLEAR_OF_TIP:
            return Outcome.failed(Reason.NOT_REMOVED, f"{nut} is only {past * 1000:.1f} mm past the tip of {bolt}", nut, **details)
        if sim.touching(sim.scene.objects[nut].geoms, sim.scene.objects[bolt].geoms):
            return Outcome.failed(Reason.NOT_REMOVED, f"{nut} still touches {bolt}", nut, **details)
    return Outcome(True, f"{nut} is off {bolt or 'its bolt'}", None, details)


SOCKET_APPROACH = 0.04  # [m] the set's pre-pose distance along the bolt axis, and its retreat


def generate(source: SetSource, obj: str) -> dict[str, Any] | None:
    """The seats of tool ``obj``'s socket on each nut of the scene that a tool may act on (T_nutsite_socketsite):
    the socket's seat site against the nut's outer face (socket z against the nut's axis), twelve rolls about the
    axis (the hex repeats every 60 degrees; ``symmetry`` says so), handle down first; ``approach`` is the
    pre-pose distance along the axis, ``press`` how far past the face the seat is commanded. None for an object
    with no socket."""
    import numpy as np

    from arms_bt.manipulation import set_geometry as g

    nuts = [n for n, roles in source.declaration.roles.items() if "nut" in roles]
    if not source.has(f"{obj}/socket", "site") or len(nuts) != 1:
        return None
    nut = nuts[0]
    T_face = source.in_body(nut, nut, kind="site")
    flip = np.diag([1.0, -1.0, -1.0])
    sockets: list[dict[str, Any]] = []
    for roll_deg in sorted(range(0, 360, 30), key=lambda r: (abs(r - 180), r)):
        rotation = T_face[:3, :3] @ flip @ g.rot("z", np.radians(roll_deg))
        sockets.append({"id": f"roll{roll_deg:03d}", "rank": len(sockets), "T": g.transform(rotation, T_face[:3, 3]),
                        "approach": SOCKET_APPROACH, "lift": SOCKET_APPROACH})
    return {**g.header(obj, SPEC.name, __name__), "secondary": nut, "frame": f"T_nut_socket (site {obj}/socket on the nut)",
            "symmetry": {"axis": "z", "order": 6}, "press": PRESS, "candidates": sockets}


BEHAVIOUR = RemoveNut
