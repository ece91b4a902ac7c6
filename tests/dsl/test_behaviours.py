"""The behaviour registry, and that the checker reads nothing else about behaviours."""

from __future__ import annotations

import types
from pathlib import Path

import pytest
from dsl_support import HEAD, codes

from arms_bt.dsl import sets_index
from arms_bt.manipulation import behaviours
from arms_bt.manipulation.behaviours import NODE_OPTIONS, REGISTRY, BehaviourSpec, OptionSpec, get

MINIMUM = {  # the contract's behaviour library (TASK-LANGUAGE.md): name -> objects
    "power_grasp": 1, "tool_use_grasp": 1, "pinch_grasp": 1, "place": 2, "remove_nut": 2, "handover": 1, "bimanual_grasp": 1,
}


def test_the_registry_holds_the_minimum_library() -> None:
    assert {n: REGISTRY[n].min_objects for n in MINIMUM if n in REGISTRY} == MINIMUM


@pytest.mark.parametrize("name", sorted(REGISTRY))
def test_every_registry_entry_is_a_whole_spec(name: str) -> None:
    spec = REGISTRY[name]
    assert isinstance(spec, BehaviourSpec) and spec.name == name and spec.doc
    assert 1 <= spec.min_objects <= spec.max_objects == len(spec.roles)
    assert spec.hands in (1, 2)
    assert len({o.key for o in spec.options}) == len(spec.options)
    assert not {o.key for o in spec.options} & {o.key for o in NODE_OPTIONS}  # a behaviour's option shadows no node option


def test_handover_declares_its_receiver() -> None:
    assert get("handover").option("to") == OptionSpec("to", "arm", "the receiving arm", required=True)
    assert {o.key for o in NODE_OPTIONS} == {"max_candidates", "timeout", "retry", "tolerance"}


def test_get_unknown_lists_the_known() -> None:
    with pytest.raises(KeyError, match="power_grasp"):
        get("powr_grasp")


SAMPLE = {"arm": "right", "length": "10cm", "duration": "1s", "int": "1", "float": "1.0", "bool": "true"}  # a value per kind

PLAYERS = {  # an object of each role, per test scene
    "tabletop": {"movable": "block", "surface": "tray"},
    "impact_nut": {"movable": "impact", "tool": "impact", "nut": "nut", "surface": "table"},
}


@pytest.mark.parametrize("name", sorted(REGISTRY))
def test_every_behaviour_checks_with_its_object_count(name: str) -> None:
    spec = REGISTRY[name]
    scene = next(s for s, players in PLAYERS.items() if all(r in players for r in spec.roles))
    head = f'scene "{scene}"\n'
    objects = ", ".join(PLAYERS[scene][r] for r in spec.roles)
    required = [o for o in spec.options if o.required]
    extra = " with " + ", ".join(f"{o.key}={SAMPLE[o.kind]}" for o in required) if required else ""
    found = codes(head + f"task t {{ beh {name}({objects}) arm left{extra} }}\n")
    assert [c for c in found if c[0] != "E060"] == []  # whether these objects have its data: test_data_check.py
    too_many = objects + ", table" * (spec.max_objects + 1 - spec.min_objects)
    assert [c for c, _, _ in codes(head + f"task t {{ beh {name}({too_many}) arm left{extra} }}\n")] == ["E014"]


def test_a_new_behaviour_is_checked_from_the_registry_alone(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    spec = BehaviourSpec(
        "wipe", 1, 2, ("left",),
        options=(OptionSpec("strokes", "int", "how many", minimum=1), OptionSpec("press", "length", "depth")),
    )
    registry = types.MappingProxyType({**REGISTRY, "wipe": spec})
    monkeypatch.setattr(behaviours, "REGISTRY", registry)
    assert codes(HEAD + "task t { beh wipe(table) arm left }\n") == [("E060", 2, 14)]  # the module, but no data yet
    (tmp_path / "table").mkdir()
    (tmp_path / "table" / "wipe.json").write_text('{"candidates": []}')
    shipped = sets_index.set_entry
    monkeypatch.setattr(sets_index, "set_entry", lambda o, b, root=None: shipped(o, b, tmp_path if b == "wipe" else root))
    assert codes(HEAD + "task t { beh wipe(table) arm left with strokes=3, press=2mm }\n") == []
    assert codes(HEAD + "task t { beh wipe(table, tray) }\n") == []
    assert codes(HEAD + "task t { beh wipe(table) arm right with strokes=0, press=2 }\n") == [
        ("E015", 2, 30), ("E035", 2, 41), ("E032", 2, 52)]
    assert codes(HEAD + "task t { beh power_grasp(block) with strokes=3 }\n") == [("E030", 2, 38)]
