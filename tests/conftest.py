"""Shared, expensive fixtures: the tabletop scene is loaded once per session."""

from __future__ import annotations

from pathlib import Path

from arms_bt import settings

settings.one_blas_thread()  # as the console entry does, before NumPy loads (importing arms_bt sets nothing)

import pytest  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TABLETOP = ROOT / "models" / "scenes" / "tabletop.xml"
DATA = Path(__file__).resolve().parent / "data"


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
