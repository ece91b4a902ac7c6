"""The behaviour library's shape: every executable behaviour provides every part, and nothing else names one."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from arms_bt.manipulation.behaviour import Behaviour
from arms_bt.manipulation.behaviours import REGISTRY, executable, implementation
from arms_bt.scene.roles import ROLES

PACKAGE = Path(__file__).resolve().parents[2] / "arms_bt"
PARTS = ("precondition", "candidates", "poses", "touches", "motion", "effect", "success")


@pytest.mark.parametrize("name", executable())
def test_every_executable_behaviour_provides_every_part(name: str) -> None:
    behaviour = implementation(name)
    assert isinstance(behaviour, Behaviour) and behaviour.spec is REGISTRY[name]
    assert not type(behaviour).__abstractmethods__  # candidates, poses, effect and success are its own
    assert all(callable(getattr(behaviour, part)) for part in PARTS)
    assert len(behaviour.spec.roles) == behaviour.spec.max_objects
    assert all(role in ROLES for role in behaviour.spec.roles)


def test_every_behaviour_has_roles_for_its_objects() -> None:
    for spec in REGISTRY.values():
        assert len(spec.roles) == spec.max_objects and all(r in ROLES for r in spec.roles), spec.name


def _string_constants(path: Path) -> list[tuple[int, str]]:
    tree = ast.parse(path.read_text())
    docstrings = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef) and node.body:
            first = node.body[0]
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant):
                docstrings.add(id(first.value))
    return [(n.lineno, n.value) for n in ast.walk(tree)
            if isinstance(n, ast.Constant) and isinstance(n.value, str) and id(n) not in docstrings]


def test_no_module_outside_manipulation_names_a_behaviour() -> None:
    names = set(REGISTRY)
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if (PACKAGE / "manipulation") in path.parents:
            continue
        found += [f"{path.relative_to(PACKAGE)}:{line}: {value!r}" for line, value in _string_constants(path) if value in names]
    assert found == []


def test_check_loads_no_physics(tmp_path: Path) -> None:
    task = Path(__file__).resolve().parents[2] / "tasks" / "pick_place.task"
    code = ("import sys\nfrom arms_bt.commands.cli import main\nassert main(['check', sys.argv[1]]) == 0\n"
            "print(sorted(m for m in ('mujoco', 'ompl', 'mink', 'coal', 'toppra', 'numpy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code, str(task)], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
