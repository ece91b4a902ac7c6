"""The package's layers point one way: each imports only those below it, every kind of import counted.

The order (bottom first) is LAYERS. An import counts wherever it stands: at the top of a module, inside a
function, under ``if TYPE_CHECKING:``, or as a lazy import (``lazy_module("arms_bt.x")``,
``import_module("arms_bt.x")``). The check reads the source with :mod:`ast` (no import-linter: its graph
misses the lazy imports that name a module in a string), and its message names the importing file and line.
"""

from __future__ import annotations

import ast
import shutil
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

from conftest import ROOT

PACKAGE = ROOT / "arms_bt"

BASE = ("__init__", "errors", "reasons", "outcomes", "settings", "caches", "resources", "lazy", "interrupts")
"""Modules of the package's top that every layer may use (they import no layer)."""

LAYERS = ("world", "scene", "kinematics", "planning", "physics", "manipulation", "dsl", "executive", "observe",
          "session", "evaluation", "commands", "entry", "__main__")
"""The layers, bottom first: a module may import its own layer, the ones before it in this tuple, and BASE."""

LAZY_CALLS = ("lazy_module", "import_module")
MAX_FILE_CYCLE = 2  # files of one package may import each other in pairs (a type named both ways), never in longer rings


@dataclass(frozen=True)
class Import:
    source: str  # the importing module, dotted
    target: str  # the imported module, dotted
    path: Path
    line: int

    def where(self, root: Path) -> str:
        return f"{self.path.relative_to(root)}:{self.line}"


def _module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(root: Path) -> list[Import]:
    """Every import of a module of the package ``root`` by another of its modules."""
    modules = {_module_name(p, root): p for p in root.rglob("*.py")}
    found: list[Import] = []
    for source, path in modules.items():
        package = source if path.name == "__init__.py" else source.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
            names: list[str] = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join(up + ([node.module] if node.module else []))
                names = [base] + [f"{base}.{a.name}" for a in node.names]
            elif (isinstance(node, ast.Call) and node.args and isinstance(node.args[0], ast.Constant)
                  and isinstance(node.args[0].value, str)
                  and getattr(node.func, "id", getattr(node.func, "attr", None)) in LAZY_CALLS):
                names = [node.args[0].value]
            for name in names:
                if name in modules and name != source:
                    found.append(Import(source, name, path, node.lineno))
    return found


def _layer(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def upward(root: Path) -> list[str]:
    """Each import of a layer above the importer's own (or of an unknown layer), as 'file:line: a imports b'."""
    rank = {name: i for i, name in enumerate(LAYERS)}
    problems = []
    for imp in imports(root):
        a, b = _layer(imp.source), _layer(imp.target)
        if a in BASE and b not in BASE:
            problems.append(f"{imp.where(root)}: {imp.source} (base) imports {imp.target} (layer {b})")
        elif a not in BASE and a not in rank:
            problems.append(f"{imp.path.relative_to(root)}: {imp.source} is in no layer (add it to LAYERS or BASE)")
        elif b not in BASE and a not in BASE and rank.get(b, len(rank)) > rank[a]:
            problems.append(f"{imp.where(root)}: {imp.source} (layer {a}) imports {imp.target} (layer {b}, above it)")
    return sorted(set(problems))


def file_cycles(root: Path) -> list[list[str]]:
    """Strongly connected sets of modules larger than MAX_FILE_CYCLE (Tarjan's algorithm over the import graph)."""
    graph: dict[str, set[str]] = defaultdict(set)
    for imp in imports(root):
        # a package's __init__ re-exporting its modules is not a ring through them
        if not imp.target.startswith(imp.source + "."):
            graph[imp.source].add(imp.target)
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    rings: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            ring = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                ring.append(w)
                if w == v:
                    break
            if len(ring) > MAX_FILE_CYCLE:
                rings.append(sorted(ring))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return rings


def test_no_layer_imports_one_above_it() -> None:
    problems = upward(PACKAGE)
    assert not problems, "imports that point up the layers:\n" + "\n".join(problems)


def test_no_ring_of_more_than_two_files() -> None:
    rings = file_cycles(PACKAGE)
    assert not rings, "modules that import each other in a ring:\n" + "\n".join(", ".join(r) for r in rings)


def test_every_package_is_in_a_layer() -> None:
    top = {p.stem if p.is_file() else p.name for p in PACKAGE.iterdir() if p.suffix == ".py" or (p / "__init__.py").exists()
           or (p.is_dir() and any(p.glob("*.py")))}
    assert top <= set(LAYERS) | set(BASE), sorted(top - set(LAYERS) - set(BASE))


def test_a_planted_upward_import_is_named_with_its_file_and_line(tmp_path: Path) -> None:
    copy = tmp_path / "arms_bt"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    target = copy / "world" / "state.py"
    lines = target.read_text(encoding="utf-8").splitlines()
    # lazily, in a function: the kinds of import a top-level-only check would miss
    lines += ["", "", "def _planted():", "    return lazy_module('arms_bt.executive.verify')"]
    target.write_text("\n".join(lines) + "\n", encoding="utf-8")
    problems = upward(copy)
    assert problems == [f"world/state.py:{len(lines)}: arms_bt.world.state (layer world) imports arms_bt.executive.verify "
                        "(layer executive, above it)"]


def test_a_planted_ring_of_three_files_is_found(tmp_path: Path) -> None:
    copy = tmp_path / "arms_bt"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    for name, nxt in (("a", "b"), ("b", "c"), ("c", "a")):
        (copy / "world" / f"ring_{name}.py").write_text(f"from arms_bt.world import ring_{nxt}\n", encoding="utf-8")
    assert ["arms_bt.world.ring_a", "arms_bt.world.ring_b", "arms_bt.world.ring_c"] in file_cycles(copy)


def test_no_module_but_settings_reads_the_environment() -> None:
    """Every environment variable arms-bt reads is read in arms_bt/settings.py (``os.environ``, ``os.getenv``)."""
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if path == PACKAGE / "settings.py":
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Attribute) and node.attr in ("environ", "getenv", "putenv") and \
                    isinstance(node.value, ast.Name) and node.value.id == "os":
                found.append(f"{path.relative_to(PACKAGE)}:{node.lineno}: os.{node.attr}")
    assert found == [], found


def test_importing_the_package_changes_no_environment_variable() -> None:
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")}
    code = "import os, arms_bt, arms_bt.session; print(os.environ.get('OPENBLAS_NUM_THREADS'))"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout
    assert out.strip() == "None"
