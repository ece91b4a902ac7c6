"""tools/replay.py, the benchmark's second baseline: a run's own commands replayed through bare mj_step reach its state."""

from __future__ import annotations

from conftest import ROOT
from tools_support import load_tool


def test_replaying_a_runs_commands_through_bare_mj_step_reaches_the_same_final_state(scene, monkeypatch):
    replay = load_tool("replay")
    from arms_bt.executive import execute
    from arms_bt.physics.sim import SETTLE_TIME
    from arms_bt.session import Request, Session

    monkeypatch.setattr(execute, "tick_to_end", execute.tick_to_end)  # install() patches it; undone after the test
    replay.install()
    session = Session(Request(ROOT / "tasks" / "pick_place.task", None, 0, 0.003), "run",
                      scenes={ROOT / "models" / "scenes" / "tabletop.xml": scene})
    session.run()
    replayed = replay.replay()
    assert session.report.status == "success"
    assert abs(replayed.simulated - (session.report.simulated_time - SETTLE_TIME)) < 1e-6  # every step of execution
    assert replayed.difference == 0.0  # the same motion, the same contacts: bit-identical
    assert replayed.rtf > 0 and replayed.cpu_rtf > 0 and replayed.execution_cpu_rtf > 0
