"""The examples of dsl/README.md check as the reference says, and every code is documented."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from dsl_support import DATA

from arms_bt.dsl import CODES, check_source, format_program
from arms_bt.manipulation.behaviours import REGISTRY

README = Path(__file__).resolve().parents[2] / "dsl" / "README.md"
BLOCK = re.compile(r"^```(task(?:-errors)?)([^\n]*)\n(.*?)^```", re.M | re.S)


def blocks() -> list[tuple[str, list[str], str]]:
    text = README.read_text(encoding="utf-8")
    return [(kind, info.split(), body) for kind, info, body in BLOCK.findall(text)]


EXAMPLES = blocks()


def test_there_are_examples() -> None:
    kinds = [k for k, _, _ in EXAMPLES]
    assert kinds.count("task") >= 6 and "task-errors" in kinds


@pytest.mark.parametrize(("kind", "info", "source"), EXAMPLES, ids=[f"example{i}" for i in range(len(EXAMPLES))])
def test_example(kind: str, info: list[str], source: str) -> None:
    result = check_source(source, DATA / "readme_example.task")
    found = [d.code for d in result.diagnostics]
    if kind == "task":
        assert found == [], result.diagnostics
        assert format_program(source) == source, "README examples are written in the canonical layout"
    else:
        assert found == info


def test_every_code_is_documented() -> None:
    text = README.read_text(encoding="utf-8")
    documented = set(re.findall(r"^\| ([EW]\d{3}) \|", text, re.M))
    assert documented == set(CODES)


def behaviour_table() -> str:
    """The reference's behaviour table as the registry gives it (one row per behaviour module)."""
    rows = ["| behaviour | objects | own options | what it does |", "| --- | --- | --- | --- |"]
    for name, spec in REGISTRY.items():
        objects = ", ".join(f"{place} ({role})" for place, role in zip(("primary", "secondary"), spec.roles))
        options = ", ".join(f"`{o.key}` ({o.kind}{', required' if o.required else ''})" for o in spec.options)
        rows.append(f"| `{name}` | {objects} | {options} | {spec.doc} |")
    return "\n".join(rows) + "\n"


def test_the_behaviour_table_is_the_registrys() -> None:
    """A behaviour added as a module appears here by its spec alone; the table below is what this test expects."""
    table = behaviour_table()
    assert table in README.read_text(encoding="utf-8"), "dsl/README.md's behaviour table should read:\n" + table
