"""Shared, expensive fixtures: the tabletop scene is loaded once per session."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TABLETOP = ROOT / "models" / "scenes" / "tabletop.xml"
DATA = Path(__file__).resolve().parent / "data"


@pytest.fixture(scope="session")
def scene():
    from arms_bt.scene.model import SceneModel

    return SceneModel(TABLETOP)


@pytest.fixture(scope="session")
def ctx(scene):
    from arms_bt.executive.context import PlanningContext

    return PlanningContext(scene, seed=0)
