"""The compiled servo loop (arms_bt/physics/servo.py): the same motion as the Python loop, the same stops."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
from conftest import ROOT

from arms_bt.errors import TaskFailed
from arms_bt.physics.perturb import Perturbation
from arms_bt.reasons import Reason
from arms_bt.session import Request, Session

PICK_PLACE = ROOT / "tasks" / "pick_place.task"
DROP = "open:all@before=place(block, tray)/MOVE ARM USING PLAN+0.5"


def _run(scene, monkeypatch, seed: int, compiled: bool, *perturb: str, **options: bool) -> Session:
    if compiled:
        monkeypatch.delenv("ARMS_BT_SERVO", raising=False)
    else:
        monkeypatch.setenv("ARMS_BT_SERVO", "python")
    request = Request(PICK_PLACE, None, seed, 0.003, perturb=tuple(Perturbation.parse(p) for p in perturb), **options)
    session = Session(request, "run", scenes={ROOT / "models" / "scenes" / "tabletop.xml": scene})
    try:
        session.run()
    except TaskFailed:
        pass
    assert session.sim.compiled is compiled  # the loop this run was meant to take
    return session


def _same(a: Session, b: Session) -> None:
    ra, rb = a.report, b.report
    assert ra.status == rb.status
    assert ra.events == rb.events and ra.outcomes == rb.outcomes and ra.recoveries == rb.recoveries
    assert ra.simulated_time == rb.simulated_time
    assert np.array_equal(a.sim.data.qpos, b.sim.data.qpos) and np.array_equal(a.sim.data.qvel, b.sim.data.qvel)


def test_the_compiled_servo_reaches_the_python_loops_state_bit_for_bit(scene, monkeypatch):
    compiled, python = _run(scene, monkeypatch, 2, True), _run(scene, monkeypatch, 2, False)
    assert compiled.report.status == "success"
    _same(compiled, python)


def test_a_drop_under_the_compiled_servo_is_stopped_where_the_python_loop_stops_it(scene, monkeypatch):
    # the fingers open from a perturbation observer's due time, the kernel hands back at the contact pairs' change
    compiled = _run(scene, monkeypatch, 0, True, DROP, recovery=False)
    python = _run(scene, monkeypatch, 0, False, DROP, recovery=False)
    assert compiled.report.failure["reason"] == Reason.LOST_GRASP.value
    _same(compiled, python)


def test_without_the_compiled_servo_the_python_loop_runs_the_task(scene, monkeypatch):
    session = _run(scene, monkeypatch, 1, False)
    assert session.report.status == "success"


def test_the_kernel_reads_index_arrays_of_any_integer_type(scene, monkeypatch):
    # MuJoCo's address arrays are int32; the ahead-of-time kernel reads int64 (servo.run converts)
    monkeypatch.delenv("ARMS_BT_SERVO", raising=False)
    from arms_bt.physics.sim import Simulation

    sim = Simulation(scene, 0)
    arm = scene.arms["left"]
    q0 = sim.data.qpos[arm.qpos_adr].copy()
    samples = np.ascontiguousarray(np.tile(q0, (3, 1)))
    k, look = sim.servo(samples, 0, 3, arm.ctrl_adr.astype(np.int32), 5, arm.qpos_adr.astype(np.int32), 0.25)
    assert (k, look) == (3, False) and sim.steps > 0
    assert np.max(np.abs(sim.data.qpos[arm.qpos_adr] - q0)) < 0.01  # held where it was


def test_the_kernel_hands_back_at_a_tracking_lag(scene, monkeypatch):
    monkeypatch.delenv("ARMS_BT_SERVO", raising=False)
    from arms_bt.physics.sim import Simulation

    sim = Simulation(scene, 0)
    arm = scene.arms["left"]
    samples = np.ascontiguousarray(np.tile(sim.data.qpos[arm.qpos_adr] + 0.1, (5, 1)))  # 0.1 rad ahead of every joint
    k, look = sim.servo(samples, 0, 5, arm.ctrl_adr, 5, arm.qpos_adr, 0.05)
    assert (k, look) == (1, True)  # after the first update: the joints lag their samples by more than the bound


# a model whose arena is too small for its first narrow phase: mj_step stops with MuJoCo's stack overflow error
_TINY = """
import ctypes, sys, mujoco
from arms_bt.physics import servo
xml = '<mujoco><size memory="20K"/><worldbody><geom type="plane" size="1 1 .1"/>' + ''.join(
    f'<body pos="{0.01 * i} 0 {0.05 + 0.02 * i}"><freejoint/><geom type="box" size=".05 .05 .05"/></body>' for i in range(30)
) + '</worldbody></mujoco>'
m = mujoco.MjModel.from_xml_string(xml)
d = mujoco.MjData(m)
"""

_FATAL = _TINY + """
from arms_bt import interrupts
step, _ = servo._functions()
interrupts.last_words.append(lambda text: open(sys.argv[1], "w").write(text))
try:
    mujoco.mj_step(m, d)  # through the bindings: their FatalError, as before
except mujoco.FatalError:
    print("FatalError")
ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_void_p)(step)(m._address, d._address)  # as the kernel calls it
print("went on")
"""


def test_a_mujoco_error_inside_the_kernel_runs_the_last_hooks_and_exits_as_an_internal_error(tmp_path):
    # MuJoCo's own handler would end the process at once (exit 1) with nothing written
    marker = tmp_path / "fatal.txt"
    p = subprocess.run([sys.executable, "-c", _FATAL, str(marker)], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert p.returncode == 3
    assert p.stdout.split() == ["FatalError"]  # the bindings' error unchanged; nothing after the raw call's error
    assert "stack overflow" in marker.read_text()  # the hook ran (the command line's writes the final report there)
    assert "arms-bt: internal error: MuJoCo: mj_stackAlloc: out of memory" in p.stderr


_RUN_MEETS_A_FATAL_ERROR = _TINY + """

def run(self, *args):  # the kernel's first call meets a MuJoCo error (a stack overflow), raw as the kernel calls MuJoCo
    ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_void_p)(servo._functions()[0])(m._address, d._address)

servo.CompiledServo.run = run
from arms_bt.commands.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_a_run_whose_kernel_meets_a_mujoco_error_leaves_its_report_and_recording(tmp_path):

    report, rrd = tmp_path / "r.json", tmp_path / "r.rrd"
    args = ["run", str(PICK_PLACE), "--seed", "0", "--report", str(report), "--rerun", str(rrd)]
    p = subprocess.run([sys.executable, "-c", _RUN_MEETS_A_FATAL_ERROR, *args], capture_output=True, text=True, cwd=ROOT,
                       timeout=300)
    assert p.returncode == 3, p.stderr
    r = json.loads(report.read_text())
    assert r["status"] == "error" and r["error"].startswith("internal error: MuJoCo: mj_stackAlloc: out of memory")
    import warnings

    from rerun.chunk import RrdReader

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # rerun warns of a file with no footer (a process that died writing it)
        assert RrdReader(str(rrd)).recordings()  # closed with its footer
