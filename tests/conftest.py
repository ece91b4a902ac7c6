"""What the whole suite shares: the repository's paths, a run of a task file, and models loaded once per session.

Tests are grouped as the code is (tests/dsl, tests/faults, tests/manipulation, and a file per area at the
top); ``slow`` marks the physics sweeps and fuzzing (``python -m pytest -m "not slow"`` is the quick loop).
"""

from __future__ import annotations

from pathlib import Path

from arms_bt import settings

settings.one_blas_thread()  # as the console entry does, before NumPy loads (importing arms_bt sets nothing)

import pytest  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TASKS = ROOT / "tasks"
SCENES_DIR = ROOT / "models" / "scenes"
TABLETOP = SCENES_DIR / "tabletop.xml"
DATA = Path(__file__).resolve().parent / "data"
SCENES: dict = {}  # every scene a run_task loads, loaded once for the session (a friction perturbation copies its model)


def run_task(path: Path, seed: int = 0, *perturb: str, noise: float = 0.003, command: str = "run", scenes: dict | None = None,
             on_phase=None, **options):
    """``arms-bt run`` (or ``verify``) of a task file in this process; the session, whatever the outcome (its report
    says it). ``perturb``: ``--perturb`` specs; ``on_phase(session)``: called as each phase begins (the report's
    ``phase`` says which); ``options``: the Request's (monitor, recovery, ...)."""
    from arms_bt.errors import TaskFailed
    from arms_bt.physics.perturb import Perturbation
    from arms_bt.session import Request, Session

    request = Request(path, None, seed, noise, perturb=tuple(Perturbation.parse(p) for p in perturb), **options)
    session = Session(request, command, scenes=SCENES if scenes is None else scenes,
                      on_phase=None if on_phase is None else lambda _report: on_phase(session))
    try:
        session.verify() if command == "verify" else session.run()
    except TaskFailed:
        pass
    return session


@pytest.fixture(scope="session")
def scene():
    from arms_bt.scene.model import SceneModel

    return SceneModel(TABLETOP)


@pytest.fixture(scope="session")
def ctx(scene):
    from arms_bt.planning.context import PlanningContext

    return PlanningContext(scene, seed=0)


def _strict_constant(name: str) -> None:
    raise ValueError(f"a report holds {name}, which strict JSON readers reject")


@pytest.fixture(autouse=True, scope="session")
def _every_report_is_strict_json():
    """Every report the suite writes in this process is read back with a strict parser (no NaN, no Infinity).

    (The fault-injection suite's subprocesses parse theirs strictly in tests/faults.)
    """
    import json

    from arms_bt.observe.report import Report

    write = Report.write
    written: list[Path] = []

    def checked(self: Report, path: Path | None) -> None:
        write(self, path)
        if path is not None and path.is_file():
            json.loads(path.read_text(encoding="utf-8"), parse_constant=_strict_constant)
            written.append(path)

    Report.write = checked  # type: ignore[method-assign]
    yield written
    Report.write = write  # type: ignore[method-assign]
