"""Scene declarations: read from MJCF custom elements, includes followed, no physics."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from dsl_support import DATA

from arms_bt.errors import InputError
from arms_bt.scene.declaration import SeedRange, find_scene, load_declaration

SCENES = DATA / "models" / "scenes"


def write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return path


def test_tabletop_declaration() -> None:
    scene = load_declaration(SCENES / "tabletop.xml")
    assert scene.name == "tabletop"
    assert scene.arms == ("left", "right")
    assert scene.objects == ("table", "tray", "block")
    assert scene.movable == ("block",)
    assert scene.seed_ranges["block"] == SeedRange((0.35, 0.55), (-0.15, 0.15), (-3.14159, 3.14159))


def test_declaration_in_an_included_file() -> None:
    scene = load_declaration(SCENES / "impact_nut.xml")
    assert scene.objects == ("table", "impact", "nut", "bolt") and scene.movable == ("impact",)


def test_nested_includes_relative_to_the_including_file(tmp_path: Path) -> None:
    write(tmp_path / "a" / "b" / "decl.xml",
          '<mujoco><custom><text name="arms_bt:arms" data="l"/><text name="arms_bt:objects" data="o"/>'
          "</custom></mujoco>")
    write(tmp_path / "a" / "mid.xml", '<mujoco><include file="b/decl.xml"/></mujoco>')
    scene = write(tmp_path / "scene.xml", '<mujoco><include file="a/mid.xml"/><include file="a/mid.xml"/></mujoco>')
    assert load_declaration(scene).objects == ("o",)


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("<mujoco><worldbody/></mujoco>", "declares no arms and no objects"),
        ("<mujoco", "not well-formed XML"),
        ('<mujoco><include file="missing.xml"/></mujoco>', "missing.xml"),
        ('<mujoco><custom><text name="arms_bt:arms" data="l"/><text name="arms_bt:objects" data="o"/>'
         '<text name="arms_bt:movable" data="p"/></custom></mujoco>', "not among its objects"),
        ('<mujoco><custom><text name="arms_bt:arms" data="l"/><text name="arms_bt:objects" data="o"/>'
         '<text name="arms_bt:movable" data="o"/><numeric name="arms_bt:seed_range:o" data="1 2 3"/>'
         "</custom></mujoco>", "six numbers"),
        ('<mujoco><custom><text name="arms_bt:arms" data="l"/><text name="arms_bt:objects" data="o"/>'
         '<text name="arms_bt:movable" data="o"/><numeric name="arms_bt:seed_range:o" data="2 1 0 1 0 1"/>'
         "</custom></mujoco>", "x min > max"),
        ('<mujoco><custom><text name="arms_bt:arms" data="l"/><text name="arms_bt:objects" data="l"/>'
         "</custom></mujoco>", "both as arm and as object"),
    ],
)
def test_bad_declarations(tmp_path: Path, text: str, words: str) -> None:
    with pytest.raises(InputError, match=words):
        load_declaration(write(tmp_path / "bad.xml", text))


def test_unreadable_file(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="cannot read"):
        load_declaration(tmp_path / "absent.xml")


def test_find_scene_nearest_models_scenes_upwards(tmp_path: Path) -> None:
    near = write(tmp_path / "proj" / "models" / "scenes" / "s.xml", "<mujoco/>")
    write(tmp_path / "models" / "scenes" / "s.xml", "<mujoco/>")
    task = tmp_path / "proj" / "tasks" / "deep" / "x.task"
    assert find_scene("s", task) == near


def test_find_scene_path_relative_to_the_task_file(tmp_path: Path) -> None:
    scene = write(tmp_path / "here" / "my.xml", "<mujoco/>")
    assert find_scene("here/my.xml", tmp_path / "x.task") == scene
    assert find_scene("nope.xml", tmp_path / "x.task") is None


def test_find_scene_falls_back_to_shipped_scenes(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    shipped = write(tmp_path / "shipped" / "tabletop.xml", "<mujoco/>")
    monkeypatch.setattr("arms_bt.scene.declaration.shipped_scenes_dir", lambda: shipped.parent)
    write(tmp_path / "proj" / "models" / "scenes" / "other.xml", "<mujoco/>")
    assert find_scene("tabletop", tmp_path / "proj" / "x.task") == shipped
    assert find_scene("absent", tmp_path / "proj" / "x.task") is None


def test_checking_imports_no_physics() -> None:
    code = (
        "import sys\nfrom arms_bt.dsl import check_file\n"
        f"r = check_file({str(DATA / 'pick_and_place.task')!r})\n"
        "assert r.ok, r.diagnostics\n"
        "heavy = ('mujoco', 'ompl', 'rerun', 'mink', 'coal', 'toppra', 'py_trees', 'numpy')\n"
        "heavy = [m for m in heavy if m in sys.modules]\n"
        "assert not heavy, heavy\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=Path(__file__).resolve().parents[2])
